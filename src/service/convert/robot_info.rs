//! The robot information ⇄ its message (`GET /v1/robot`, gRPC `GetRobot`,
//! `docs/contract.md` §7): the joints, the controller, the verifier settings
//! and the cell table's summary.

use super::fields::{ConvertError, each, optional, required, to_u64, to_usize, within};
use crate::robot::ControlLaw;
use crate::service::proto::v1 as pb;
use crate::service::robot_info::{
    ControllerInfo, JointInfo, RobotInfo, TableSource, TableSummary, VerifierInfo,
};
use crate::verify::BrakingConfig;

impl From<&JointInfo> for pb::JointInfo {
    fn from(j: &JointInfo) -> Self {
        let JointInfo {
            name,
            q_min,
            q_max,
            qd_max,
            tau_max,
        } = j;
        pb::JointInfo {
            name: name.clone(),
            q_min: *q_min,
            q_max: *q_max,
            qd_max: *qd_max,
            tau_max: *tau_max,
        }
    }
}

impl TryFrom<pb::JointInfo> for JointInfo {
    type Error = ConvertError;
    fn try_from(m: pb::JointInfo) -> Result<Self, ConvertError> {
        let pb::JointInfo {
            name,
            q_min,
            q_max,
            qd_max,
            tau_max,
        } = m;
        Ok(JointInfo {
            name,
            q_min,
            q_max,
            qd_max,
            tau_max,
        })
    }
}

/// The law's name on the wire (its JSON spelling).
fn law_name(law: ControlLaw) -> &'static str {
    match law {
        ControlLaw::Pd => "pd",
        ControlLaw::Pid => "pid",
    }
}

impl From<&ControllerInfo> for pb::ControllerInfo {
    fn from(c: &ControllerInfo) -> Self {
        let ControllerInfo {
            law,
            kp,
            kv,
            ki,
            model_error,
            sample_time,
            measurement_error,
            delay,
            synchronised,
            filter,
            measurement,
        } = c;
        pb::ControllerInfo {
            law: law_name(*law).to_string(),
            kp: kp.clone(),
            kv: kv.clone(),
            ki: ki.clone(),
            model_error: model_error.clone(),
            sample_time: *sample_time,
            measurement_error: Some(measurement_error.into()),
            delay: *delay,
            synchronised: *synchronised,
            filter: Some(filter.into()),
            measurement: Some(measurement.into()),
        }
    }
}

impl TryFrom<pb::ControllerInfo> for ControllerInfo {
    type Error = ConvertError;
    fn try_from(m: pb::ControllerInfo) -> Result<Self, ConvertError> {
        let pb::ControllerInfo {
            law,
            kp,
            kv,
            ki,
            model_error,
            sample_time,
            measurement_error,
            delay,
            synchronised,
            filter,
            measurement,
        } = m;
        let law = match law.as_str() {
            "pd" => ControlLaw::Pd,
            "pid" => ControlLaw::Pid,
            other => {
                return Err(ConvertError::new("law", format!("unknown law {other:?}")));
            }
        };
        Ok(ControllerInfo {
            law,
            kp,
            kv,
            ki,
            model_error,
            sample_time,
            measurement_error: required("measurement_error", measurement_error)?,
            delay,
            synchronised,
            filter: required("filter", filter)?,
            measurement: required("measurement", measurement)?,
        })
    }
}

impl From<&BrakingConfig> for pb::BrakingConfig {
    fn from(b: &BrakingConfig) -> Self {
        let BrakingConfig { t_min, t_max, step } = b;
        pb::BrakingConfig {
            t_min: *t_min,
            t_max: *t_max,
            step: *step,
        }
    }
}

impl TryFrom<pb::BrakingConfig> for BrakingConfig {
    type Error = ConvertError;
    fn try_from(m: pb::BrakingConfig) -> Result<Self, ConvertError> {
        let pb::BrakingConfig { t_min, t_max, step } = m;
        Ok(BrakingConfig { t_min, t_max, step })
    }
}

impl From<&VerifierInfo> for pb::VerifierInfo {
    fn from(v: &VerifierInfo) -> Self {
        let VerifierInfo {
            time_step,
            max_horizon,
            braking,
            stationary_speed,
            max_candidates,
            max_pieces,
            floor_v_max,
            floor_response_time,
        } = v;
        pb::VerifierInfo {
            time_step: *time_step,
            max_horizon: *max_horizon,
            braking: Some(braking.into()),
            stationary_speed: *stationary_speed,
            max_candidates: to_u64(*max_candidates),
            max_pieces: to_u64(*max_pieces),
            floor_v_max: *floor_v_max,
            floor_response_time: *floor_response_time,
        }
    }
}

impl TryFrom<pb::VerifierInfo> for VerifierInfo {
    type Error = ConvertError;
    fn try_from(m: pb::VerifierInfo) -> Result<Self, ConvertError> {
        let pb::VerifierInfo {
            time_step,
            max_horizon,
            braking,
            stationary_speed,
            max_candidates,
            max_pieces,
            floor_v_max,
            floor_response_time,
        } = m;
        Ok(VerifierInfo {
            time_step,
            max_horizon,
            braking: required("braking", braking)?,
            stationary_speed,
            max_candidates: to_usize("max_candidates", max_candidates)?,
            max_pieces: to_usize("max_pieces", max_pieces)?,
            floor_v_max,
            floor_response_time,
        })
    }
}

impl From<&TableSummary> for pb::TableSummary {
    fn from(t: &TableSummary) -> Self {
        let TableSummary {
            grid,
            cells,
            memory_bytes,
            engine,
            source,
            build_seconds,
            path,
        } = t;
        pb::TableSummary {
            grid: grid.clone(),
            cells: to_u64(*cells),
            memory_bytes: to_u64(*memory_bytes),
            engine: engine.clone(),
            source: source.as_str().to_string(),
            build_seconds: *build_seconds,
            path: path.clone(),
        }
    }
}

impl TryFrom<pb::TableSummary> for TableSummary {
    type Error = ConvertError;
    fn try_from(m: pb::TableSummary) -> Result<Self, ConvertError> {
        let pb::TableSummary {
            grid,
            cells,
            memory_bytes,
            engine,
            source,
            build_seconds,
            path,
        } = m;
        let source = match source.as_str() {
            "loaded" => TableSource::Loaded,
            "built" => TableSource::Built,
            "provided" => TableSource::Provided,
            other => {
                return Err(ConvertError::new(
                    "source",
                    format!("unknown source {other:?}"),
                ));
            }
        };
        Ok(TableSummary {
            grid,
            cells: to_usize("cells", cells)?,
            memory_bytes: to_usize("memory_bytes", memory_bytes)?,
            engine,
            source,
            build_seconds,
            path,
        })
    }
}

impl From<&RobotInfo> for pb::RobotInfo {
    fn from(r: &RobotInfo) -> Self {
        let RobotInfo {
            name,
            dof,
            robot_hash,
            joints,
            controller,
            state_uncertainty,
            disturbance,
            verifier,
            table,
        } = r;
        pb::RobotInfo {
            name: name.clone(),
            dof: u32::try_from(*dof).unwrap_or(u32::MAX),
            robot_hash: robot_hash.clone(),
            joints: joints.iter().map(pb::JointInfo::from).collect(),
            controller: Some(controller.into()),
            state_uncertainty: Some(state_uncertainty.into()),
            disturbance: disturbance.clone(),
            verifier: Some(verifier.into()),
            table: table.as_ref().map(pb::TableSummary::from),
        }
    }
}

impl TryFrom<pb::RobotInfo> for RobotInfo {
    type Error = ConvertError;
    /// Errors name a missing or malformed field (`verifier.braking`).
    fn try_from(m: pb::RobotInfo) -> Result<Self, ConvertError> {
        let pb::RobotInfo {
            name,
            dof,
            robot_hash,
            joints,
            controller,
            state_uncertainty,
            disturbance,
            verifier,
            table,
        } = m;
        Ok(RobotInfo {
            name,
            dof: to_usize("dof", u64::from(dof))?,
            robot_hash,
            joints: each(joints).map_err(|e| within("joints", e))?,
            controller: required("controller", controller)?,
            state_uncertainty: required("state_uncertainty", state_uncertainty)?,
            disturbance,
            verifier: required("verifier", verifier)?,
            table: optional("table", table)?,
        })
    }
}
