//! The dynamics debugging object: what `reachguard dynamics` prints and
//! `POST /v1/dynamics` returns.

use serde::{Deserialize, Serialize};

use super::crba::inertia_matrix;
use super::data::Data;
use super::kinematics::forward_kinematics;
use super::model::RobotModel;
use super::rnea::{gravity_torque, rnea};

/// A bad input to a point evaluation of the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct InputError {
    /// The offending field (`q`, `qd`, `qdd`, or `q[3]`).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// Inertia, gravity, torque and link frames at one state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DynamicsReport {
    /// `H(q)`, n×n, kg·m² (rows).
    #[schema(value_type = crate::schema::JointMatrix)]
    pub inertia: Vec<Vec<f64>>,
    /// `g(q)`, N·m.
    #[schema(value_type = crate::schema::JointVector)]
    pub gravity: Vec<f64>,
    /// `τ = H q̈ + C q̇ + F + g`, N·m.
    #[schema(value_type = crate::schema::JointVector)]
    pub torque: Vec<f64>,
    /// Base → link-`i` transforms (standard DH), homogeneous 4×4, row-major.
    pub frames: Vec<[[f64; 4]; 4]>,
}

/// Checks that `v` has the model's DOF length and finite entries.
pub fn check_joint_vector(field: &str, v: &[f64], n: usize) -> Result<(), InputError> {
    if v.len() != n {
        return Err(InputError {
            field: field.to_string(),
            message: format!("expected {n} values (one per joint), got {}", v.len()),
        });
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(InputError {
            field: format!("{field}[{i}]"),
            message: format!("must be a finite number, got {}", v[i]),
        });
    }
    Ok(())
}

/// Largest magnitude of a `q` (rad), `q̇` (rad/s) or `q̈` (rad/s²) entry a
/// point evaluation accepts: far beyond any robot's range, and small enough
/// that no result can overflow `f64` (a JSON answer cannot carry `inf`).
pub const MAX_DYNAMICS_INPUT: f64 = 1e6;

/// Refuses an entry of `v` beyond [`MAX_DYNAMICS_INPUT`] in magnitude,
/// naming it (`field[i]`).
fn check_magnitude(field: &str, v: &[f64]) -> Result<(), InputError> {
    match v.iter().position(|x| x.abs() > MAX_DYNAMICS_INPUT) {
        Some(i) => Err(InputError {
            field: format!("{field}[{i}]"),
            message: format!("must be within ±{MAX_DYNAMICS_INPUT:e}, got {}", v[i]),
        }),
        None => Ok(()),
    }
}

impl DynamicsReport {
    /// Evaluates the model at `q` (rad), `qd` (rad/s), `qdd` (rad/s²), each
    /// entry finite and within ±[`MAX_DYNAMICS_INPUT`].
    pub fn compute(
        model: &RobotModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<DynamicsReport, InputError> {
        let n = model.dof();
        check_joint_vector("q", q, n)?;
        check_joint_vector("qd", qd, n)?;
        check_joint_vector("qdd", qdd, n)?;
        check_magnitude("q", q)?;
        check_magnitude("qd", qd)?;
        check_magnitude("qdd", qdd)?;
        let mut data = Data::<f64>::new(model);
        let h = inertia_matrix(model, &mut data, q);
        let mut gravity = vec![0.0; n];
        gravity_torque(model, &mut data, q, &mut gravity);
        let mut torque = vec![0.0; n];
        rnea(model, &mut data, q, qd, qdd, &mut torque);
        let frames = forward_kinematics(model, &mut data, q)
            .iter()
            .map(|t| t.to_homogeneous())
            .collect();
        Ok(DynamicsReport {
            inertia: (0..n).map(|i| h.row(i).iter().copied().collect()).collect(),
            gravity,
            torque,
            frames,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_beyond_the_bound_are_refused_by_name() {
        let model = RobotModel::puma560();
        let z = [0.0; 6];
        let mut qdd = z;
        qdd[4] = 1.7e308;
        let e = DynamicsReport::compute(&model, &z, &z, &qdd).unwrap_err();
        assert_eq!(e.field, "qdd[4]");
        let mut q = z;
        q[0] = -2.0 * MAX_DYNAMICS_INPUT;
        assert_eq!(
            DynamicsReport::compute(&model, &q, &z, &z)
                .unwrap_err()
                .field,
            "q[0]"
        );
        // at the bound, every result is finite
        let edge = [MAX_DYNAMICS_INPUT; 6];
        let r = DynamicsReport::compute(&model, &edge, &edge, &edge).unwrap();
        assert!(
            r.torque
                .iter()
                .chain(r.gravity.iter())
                .all(|x| x.is_finite()),
            "{r:?}"
        );
        assert!(r.inertia.iter().flatten().all(|x| x.is_finite()));
    }
}
