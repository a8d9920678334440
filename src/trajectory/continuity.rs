//! Continuity of trajectories at their joins: whether a trajectory starts
//! where another ends, and whether consecutive pieces meet, in position,
//! velocity and acceleration within a tolerance (`docs/contract.md`: a
//! candidate starts on the committed path; `docs/maths.md` §1, joins that
//! mismatch act as jumps of the error state).

use super::error::{Quantity, TrajectoryError};
use super::piecewise::Trajectory;
use super::state::JointState;

/// Tolerances of a continuity check. A quantity passes when
/// `|a − b| ≤ tol · max(1, |a|, |b|)` (absolute near zero, relative for large values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuityTolerance {
    /// Position tolerance (rad, relative above 1 rad).
    pub position: f64,
    /// Velocity tolerance (rad/s, relative above 1 rad/s).
    pub velocity: f64,
    /// Acceleration tolerance (rad/s², relative above 1 rad/s²).
    pub acceleration: f64,
}

impl ContinuityTolerance {
    /// The same tolerance for all three quantities.
    pub fn uniform(tol: f64) -> Self {
        ContinuityTolerance {
            position: tol,
            velocity: tol,
            acceleration: tol,
        }
    }

    fn of(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Position => self.position,
            Quantity::Velocity => self.velocity,
            Quantity::Acceleration => self.acceleration,
        }
    }
}

impl Default for ContinuityTolerance {
    /// `1e-9` for each quantity: far above the rounding of the planners here,
    /// far below anything a controller could notice.
    fn default() -> Self {
        ContinuityTolerance::uniform(1e-9)
    }
}

impl Trajectory {
    /// Checks that `next` starts where this trajectory ends: equal joint count
    /// and, per joint, position, velocity and acceleration within `tol`. The
    /// error names `next`'s row (`pieces[0].coeffs[j]`), the joint and the
    /// quantity that jumps.
    pub fn check_continuity(
        &self,
        next: &Trajectory,
        tol: &ContinuityTolerance,
    ) -> Result<(), TrajectoryError> {
        let end = self.end_state()?;
        let start = next.start_state()?;
        compare_states(&end, &start, tol, "pieces[0]")
    }

    /// Checks the joins between consecutive pieces of this trajectory (C²
    /// within `tol`); the error names the later piece's row.
    pub fn check_internal_continuity(
        &self,
        tol: &ContinuityTolerance,
    ) -> Result<(), TrajectoryError> {
        for (i, w) in self.pieces.windows(2).enumerate() {
            let end = w[0].state_at(w[0].duration);
            let start = w[1].state_at(0.0);
            compare_states(&end, &start, tol, &format!("pieces[{}]", i + 1))?;
        }
        Ok(())
    }
}

/// Checks that `a` ends where `b` begins; see [`Trajectory::check_continuity`].
pub fn check_continuity(
    a: &Trajectory,
    b: &Trajectory,
    tol: &ContinuityTolerance,
) -> Result<(), TrajectoryError> {
    a.check_continuity(b, tol)
}

fn compare_states(
    end: &JointState,
    start: &JointState,
    tol: &ContinuityTolerance,
    piece_field: &str,
) -> Result<(), TrajectoryError> {
    if end.joints() != start.joints() {
        return Err(TrajectoryError::WrongLength {
            field: format!("{piece_field}.coeffs"),
            expected: end.joints(),
            found: start.joints(),
        });
    }
    for j in 0..end.joints() {
        for quantity in Quantity::ALL {
            let (a, b) = match quantity {
                Quantity::Position => (end.q[j], start.q[j]),
                Quantity::Velocity => (end.qd[j], start.qd[j]),
                Quantity::Acceleration => (end.qdd[j], start.qdd[j]),
            };
            let t = tol.of(quantity);
            let scale = 1.0f64.max(a.abs()).max(b.abs());
            let within = (a - b).abs() <= t * scale; // false for NaN
            if !within {
                return Err(TrajectoryError::Discontinuous {
                    field: format!("{piece_field}.coeffs[{j}]"),
                    joint: j,
                    quantity,
                    end: a,
                    start: b,
                    tolerance: t,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Piece;
    use crate::trajectory::fixtures::two_pieces;

    #[test]
    fn continuity_reports_joint_and_quantity() {
        let a = two_pieces();
        let tol = ContinuityTolerance::default();
        let end = a.end_state().unwrap();
        let mut rows: Vec<Vec<f64>> = (0..2)
            .map(|j| vec![end.q[j], end.qd[j], end.qdd[j] / 2.0])
            .collect();
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(a.check_continuity(&b, &tol).is_ok());
        rows[1][1] += 1e-6;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        let e = check_continuity(&a, &b, &tol).unwrap_err();
        assert!(matches!(
            e,
            TrajectoryError::Discontinuous {
                joint: 1,
                quantity: Quantity::Velocity,
                ..
            }
        ));
        assert_eq!(e.field(), "pieces[0].coeffs[1]");
        rows[1][1] -= 1e-6;
        rows[0][2] += 1.0;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::Discontinuous {
                joint: 0,
                quantity: Quantity::Acceleration,
                ..
            })
        ));
        rows[0][0] += 1.0;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::Discontinuous {
                joint: 0,
                quantity: Quantity::Position,
                ..
            })
        ));
        let b = Trajectory::single(Piece::new(0.1, vec![vec![0.0]]));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::WrongLength { .. })
        ));
        // A broken internal join.
        let mut c = a.clone();
        c.pieces[1].coeffs[0][0] += 0.5;
        let e = c.check_internal_continuity(&tol).unwrap_err();
        assert_eq!(e.field(), "pieces[1].coeffs[0]");
    }
}
