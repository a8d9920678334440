//! The desired state of all joints at one instant: position, velocity and
//! acceleration. It is what a trajectory is evaluated to, what the planners
//! start from and end at (paper Sec. V: six constraints per joint for a
//! quintic, "the speed, position and acceleration at both ends").

use serde::{Deserialize, Serialize};

use super::error::{TrajectoryError, all_finite, length};

/// Joint positions (rad), velocities (rad/s) and accelerations (rad/s²), one
/// entry per joint in each.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    /// Joint positions `q` (rad).
    pub q: Vec<f64>,
    /// Joint velocities `qd` (rad/s).
    pub qd: Vec<f64>,
    /// Joint accelerations `qdd` (rad/s²).
    pub qdd: Vec<f64>,
}

impl JointState {
    /// A state from its three parts.
    pub fn new(q: Vec<f64>, qd: Vec<f64>, qdd: Vec<f64>) -> Self {
        JointState { q, qd, qdd }
    }

    /// The state at rest at `q` (rad): zero velocity and acceleration.
    pub fn at_rest(q: &[f64]) -> Self {
        JointState {
            q: q.to_vec(),
            qd: vec![0.0; q.len()],
            qdd: vec![0.0; q.len()],
        }
    }

    /// Number of joints (the length of `q`).
    pub fn joints(&self) -> usize {
        self.q.len()
    }

    /// Checks that all three parts have `joints` finite entries; errors name
    /// the field as `{name}.q[2]`, `{name}.qd`, … (`name` may be empty).
    pub fn validate(&self, joints: usize, name: &str) -> Result<(), TrajectoryError> {
        let dot = if name.is_empty() { "" } else { "." };
        for (part, v) in [("q", &self.q), ("qd", &self.qd), ("qdd", &self.qdd)] {
            let field = format!("{name}{dot}{part}");
            length(v, joints, &field)?;
            all_finite(v, &field)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_part() {
        let s = JointState::new(vec![0.0, 1.0], vec![0.0, f64::NAN], vec![0.0, 0.0]);
        assert_eq!(s.validate(2, "start").unwrap_err().field(), "start.qd[1]");
        let s = JointState::new(vec![0.0, 1.0], vec![0.0, 0.0], vec![0.0]);
        assert_eq!(s.validate(2, "").unwrap_err().field(), "qdd");
        assert!(JointState::at_rest(&[1.0, 2.0]).validate(2, "x").is_ok());
        assert_eq!(JointState::at_rest(&[1.0, 2.0]).joints(), 2);
    }
}
