//! The drive's description ⇄ its messages (`GET /v1/robot`'s
//! `controller.filter` and `controller.measurement`): the JSON's externally
//! tagged enums as a `kind` / `velocity` string beside the variant's values,
//! proto3 having no sum type that maps onto JSON as directly.

use super::fields::ConvertError;
use crate::robot::{Measurement, TorqueFilter, VelocityEstimate};
use crate::service::proto::v1 as pb;

impl From<&TorqueFilter> for pb::TorqueFilter {
    fn from(f: &TorqueFilter) -> Self {
        match f {
            TorqueFilter::None => pb::TorqueFilter {
                kind: "none".to_string(),
                time_constant: None,
            },
            TorqueFilter::FirstOrder { time_constant } => pb::TorqueFilter {
                kind: "first_order".to_string(),
                time_constant: Some(*time_constant),
            },
        }
    }
}

impl TryFrom<pb::TorqueFilter> for TorqueFilter {
    type Error = ConvertError;
    fn try_from(m: pb::TorqueFilter) -> Result<Self, ConvertError> {
        let pb::TorqueFilter {
            kind,
            time_constant,
        } = m;
        match (kind.as_str(), time_constant) {
            ("none", None) => Ok(TorqueFilter::None),
            ("first_order", Some(time_constant)) => Ok(TorqueFilter::FirstOrder { time_constant }),
            ("none", Some(_)) => Err(ConvertError::new(
                "time_constant",
                "must be unset for kind `none`",
            )),
            ("first_order", None) => Err(ConvertError::new(
                "time_constant",
                "missing field `time_constant`",
            )),
            (other, _) => Err(ConvertError::new(
                "kind",
                format!("unknown variant `{other}`, expected `none` or `first_order`"),
            )),
        }
    }
}

impl From<&Measurement> for pb::DriveMeasurement {
    fn from(m: &Measurement) -> Self {
        let Measurement {
            encoder_resolution,
            velocity,
        } = m;
        let (velocity, velocity_error, velocity_source) = match velocity {
            VelocityEstimate::BackwardDifference => {
                ("backward_difference", Vec::new(), String::new())
            }
            VelocityEstimate::Declared { error, source } => {
                ("declared", error.clone(), source.clone())
            }
        };
        pb::DriveMeasurement {
            encoder_resolution: encoder_resolution.clone(),
            velocity: velocity.to_string(),
            velocity_error,
            velocity_source,
        }
    }
}

impl TryFrom<pb::DriveMeasurement> for Measurement {
    type Error = ConvertError;
    fn try_from(m: pb::DriveMeasurement) -> Result<Self, ConvertError> {
        let pb::DriveMeasurement {
            encoder_resolution,
            velocity,
            velocity_error,
            velocity_source,
        } = m;
        let velocity = match velocity.as_str() {
            "backward_difference" if velocity_error.is_empty() && velocity_source.is_empty() => {
                VelocityEstimate::BackwardDifference
            }
            "backward_difference" => {
                return Err(ConvertError::new(
                    "velocity_error",
                    "must be empty (with velocity_source) for `backward_difference`",
                ));
            }
            "declared" => VelocityEstimate::Declared {
                error: velocity_error,
                source: velocity_source,
            },
            other => {
                return Err(ConvertError::new(
                    "velocity",
                    format!(
                        "unknown variant `{other}`, expected `backward_difference` or `declared`"
                    ),
                ));
            }
        };
        Ok(Measurement {
            encoder_resolution,
            velocity,
        })
    }
}
