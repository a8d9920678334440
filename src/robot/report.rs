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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicsReport {
    /// `H(q)`, n×n, kg·m² (rows).
    pub inertia: Vec<Vec<f64>>,
    /// `g(q)`, N·m.
    pub gravity: Vec<f64>,
    /// `τ = H q̈ + C q̇ + F + g`, N·m.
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

impl DynamicsReport {
    /// Evaluates the model at `q` (rad), `qd` (rad/s), `qdd` (rad/s²).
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
