//! The drive as its data sheet states it (`[controller]` of the robot file,
//! `docs/contract.md` "What the drive must do"): how many samples pass
//! between a measurement and the torque computed from it, whether its sample
//! clock is aligned with the cell controller's major cycle, the filter between
//! the law and the motor, and how it measures the state its law is evaluated
//! at. The verifier's proof (`docs/maths.md` §3) holds for the drive these
//! values describe; what it does not model yet it refuses
//! (`Verifier::new`), it never assumes.
//!
//! One type per concept on every side: the robot file, the model, and
//! `GET /v1/robot` all use these.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::schema::JointVector;

/// The filter between the computed torque and the motor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TorqueFilter {
    /// The computed torque is applied as it is (held over the sample).
    None,
    /// A first-order low pass `T_f·τ̇_m + τ_m = τ_i` on the held torque.
    FirstOrder {
        /// The filter's time constant `T_f`, s (finite, > 0).
        time_constant: f64,
    },
}

/// How the drive measures the state its law is evaluated at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// One encoder count at the joint, rad (finite, ≥ 0; 0: an exact
    /// position): a position reading is within one count of the truth,
    /// whichever way the encoder rounds.
    #[schema(value_type = JointVector)]
    pub encoder_resolution: Vec<f64>,
    /// Where the velocity comes from.
    pub velocity: VelocityEstimate,
}

/// The drive's velocity: estimated from the encoder, or measured within a
/// bound its data sheet states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityEstimate {
    /// `(q̃_i − q̃_{i−1}) / T_s` from two encoder readings one sample apart:
    /// its error is the quantisation `2r/T_s` plus the lag `T_s·max|q̈|/2`,
    /// which depends on the motion.
    BackwardDifference,
    /// A bound the drive guarantees (a tachometer, an observer with a
    /// certified error), with where it comes from.
    Declared {
        /// Half-width of the velocity error per joint, rad/s (finite, ≥ 0).
        #[schema(value_type = JointVector)]
        error: Vec<f64>,
        /// Where the bound comes from (a data sheet, a measurement), for the
        /// reviewer of the file (not empty).
        source: String,
    },
}

impl TorqueFilter {
    /// Whether the torque reaches the motor unfiltered.
    pub fn is_none(&self) -> bool {
        matches!(self, TorqueFilter::None)
    }
}
