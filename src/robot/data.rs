//! Scratch data for the kinematics and dynamics algorithms (the "data" half of
//! Pinocchio's model/data split): one per computation and scalar type, sized
//! for a model once, reused without allocation.

use super::model::RobotModel;
use super::spatial::{Transform, V3, zero3};
use crate::scalar::Scalar;

/// Per-computation buffers for a model with `n` joints over scalar `S`.
#[derive(Clone, Debug)]
pub struct Data<S> {
    /// Base → frame `i+1` transforms from the last forward-kinematics call.
    pub(crate) frames: Vec<Transform<S>>,
    /// `(sin θ_i, cos θ_i)` of the last RNEA pass.
    pub(crate) sc: Vec<(S, S)>,
    pub(crate) force: Vec<V3<S>>,
    pub(crate) moment: Vec<V3<S>>,
    pub(crate) zeros: Vec<S>,
    pub(crate) mat: Vec<S>,
}

impl<S: Scalar> Data<S> {
    /// Buffers sized for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        Data {
            frames: vec![Transform::identity(); n],
            sc: vec![(S::zero(), S::one()); n],
            force: vec![zero3(); n],
            moment: vec![zero3(); n],
            zeros: vec![S::zero(); n],
            mat: vec![S::zero(); n * n],
        }
    }

    /// The base → link-frame transforms of the last
    /// [`forward_kinematics`](super::forward_kinematics) or inertia-matrix call.
    pub fn frames(&self) -> &[Transform<S>] {
        &self.frames
    }
}
