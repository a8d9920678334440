//! The torque engines the verifier can bound demanded torques with
//! (DESIGN.md "Torques"): `τ = H(q) ν + C(q, q̇) q̇ + F(q̇) + g(q)` over state boxes.

use crate::interval::Interval;
use crate::robot::{Data, RobotModel, rnea};

/// Why a torque bound could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TorqueError {
    /// The box leaves the table's grid (the joint limits).
    #[error("joint {joint} box leaves the cell grid")]
    OutOfGrid {
        /// The joint.
        joint: usize,
    },
}

/// How torques are bounded.
#[derive(Clone, Debug)]
pub enum TorqueEngine {
    /// Interval RNEA directly over the box (`q`, `q̇`, `ν`).
    Direct,
}

impl TorqueEngine {
    /// Bounds of the demanded torque (N·m) over the boxes `q` (rad), `qd`
    /// (rad/s), `nu` (rad/s²).
    pub fn bounds(
        &self,
        model: &RobotModel,
        data: &mut Data<Interval>,
        q: &[Interval],
        qd: &[Interval],
        nu: &[Interval],
    ) -> Result<Vec<Interval>, TorqueError> {
        match self {
            TorqueEngine::Direct => {
                let mut tau = vec![Interval::ZERO; model.dof()];
                rnea(model, data, q, qd, nu, &mut tau);
                Ok(tau)
            }
        }
    }
}
