//! What the service tells a client about its robot and its verifier
//! (`GET /v1/robot`, gRPC `GetRobot`): the model's name and hash, the limits
//! per joint, the controller, the default state uncertainty, the disturbance
//! bound `W`, the verifier settings that shape a request, and the cell table.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::cells::TableOrigin;
use crate::robot::{ControlLaw, Measurement, RobotModel, StateUncertainty, TorqueFilter};
use crate::schema::JointVector;
use crate::verify::{BrakingConfig, VerifierConfig};

/// Limits of one joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JointInfo {
    /// Name of the link the joint moves.
    pub name: String,
    /// Lowest joint position, rad.
    pub q_min: f64,
    /// Highest joint position, rad.
    pub q_max: f64,
    /// Largest joint speed `|q̇|`, rad/s.
    pub qd_max: f64,
    /// Largest joint torque `|τ|`, N·m.
    pub tau_max: f64,
}

/// The computed-torque controller (diagonal gains, one value per joint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ControllerInfo {
    /// The control law (`"pd"` or `"pid"`).
    pub law: ControlLaw,
    /// Position gains `Kp`, 1/s².
    #[schema(value_type = JointVector)]
    pub kp: Vec<f64>,
    /// Velocity gains `Kv`, 1/s.
    #[schema(value_type = JointVector)]
    pub kv: Vec<f64>,
    /// Integral gains `Ki`, 1/s³ (zeros for PD).
    #[schema(value_type = JointVector)]
    pub ki: Vec<f64>,
    /// Model error `τ_ME` per joint, N·m.
    #[schema(value_type = JointVector)]
    pub model_error: Vec<f64>,
    /// The drive's minor cycle, s (0: the law is evaluated continuously).
    pub sample_time: f64,
    /// Half-widths of the error of the state the drive's law is evaluated
    /// at, derived from `measurement` (for a backward-difference velocity
    /// only its quantisation `2r/T_s`).
    pub measurement_error: StateUncertainty,
    /// Whole samples between the measurement at `s_i` and the application
    /// of the torque computed from it (0: applied at `s_i`).
    pub delay: u32,
    /// Whether the drive samples at `t_k + i·T_s` in every major cycle; when
    /// `false` every request states `state.sample_phase`.
    pub synchronised: bool,
    /// The filter between the computed torque and the motor.
    pub filter: TorqueFilter,
    /// How the drive measures the state its law is evaluated at.
    pub measurement: Measurement,
}

/// The verifier settings that matter to a client.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct VerifierInfo {
    /// Time step of the reachable sets' grid, s.
    pub time_step: f64,
    /// Longest horizon checked after `t_k`, s.
    pub max_horizon: f64,
    /// The braking-time grid (`t_min`, `t_max`, `step`, s).
    pub braking: BrakingConfig,
    /// Joint speed below which the robot counts as stationary, rad/s.
    pub stationary_speed: f64,
    /// Most candidates per request.
    pub max_candidates: usize,
    /// Most pieces per trajectory.
    pub max_pieces: usize,
    /// The least human speed a request may give (and its default), m/s.
    pub floor_v_max: f64,
    /// The least curtain response time a request may give (and its default), s.
    pub floor_response_time: f64,
}

impl From<&VerifierConfig> for VerifierInfo {
    fn from(c: &VerifierConfig) -> Self {
        VerifierInfo {
            time_step: c.time_step,
            max_horizon: c.max_horizon,
            braking: c.braking.clone(),
            stationary_speed: c.stationary_speed,
            max_candidates: c.max_candidates,
            max_pieces: c.max_pieces,
            floor_v_max: c.floors.v_max,
            floor_response_time: c.floors.response_time,
        }
    }
}

/// The cell table behind the verifier's torque bounds and `W`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TableSummary {
    /// The grid specification (its display form).
    pub grid: String,
    /// Number of cells.
    pub cells: usize,
    /// Memory the table occupies, bytes.
    pub memory_bytes: usize,
    /// The torque engine (`table.engine`: `table`, `direct` or
    /// `intersection`).
    #[schema(value_type = crate::service::config::EngineKind)]
    pub engine: String,
    /// Where the table came from.
    pub source: TableSource,
    /// Time taken to obtain the table at start-up (building it, or loading
    /// it from `path`), s; null when unknown.
    pub build_seconds: Option<f64>,
    /// The file the table was loaded from or saved to.
    pub path: Option<String>,
}

/// The robot and the verifier, as `GET /v1/robot` and gRPC `GetRobot` return them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RobotInfo {
    /// Human-readable robot name.
    pub name: String,
    /// Number of joints.
    pub dof: usize,
    /// FNV-1a 64 hash of the robot file ([`RobotModel::source_hash`]), as
    /// `0x` and 16 lower-case hex digits.
    pub robot_hash: String,
    /// Limits per joint, base to tip.
    pub joints: Vec<JointInfo>,
    /// The controller.
    pub controller: ControllerInfo,
    /// The least state uncertainty a request may give, and its default (half-widths).
    pub state_uncertainty: StateUncertainty,
    /// The disturbance bound `W` per joint (`|H⁻¹ τ_ME| ≤ W`), rad/s².
    #[schema(value_type = JointVector)]
    pub disturbance: Vec<f64>,
    /// The verifier settings.
    pub verifier: VerifierInfo,
    /// The cell table (`None` without one).
    pub table: Option<TableSummary>,
}

impl RobotInfo {
    /// The summary of `model` verified under `config` with the disturbance
    /// bound `disturbance` (rad/s² per joint) and the cell table `table`.
    pub fn new(
        model: &RobotModel,
        config: &VerifierConfig,
        disturbance: &[f64],
        table: Option<TableSummary>,
    ) -> RobotInfo {
        let c = &model.controller;
        RobotInfo {
            name: model.name.clone(),
            dof: model.dof(),
            robot_hash: format!("{:#018x}", model.source_hash),
            joints: model
                .links
                .iter()
                .map(|l| JointInfo {
                    name: l.name.clone(),
                    q_min: l.limits.q_min,
                    q_max: l.limits.q_max,
                    qd_max: l.limits.qd_max,
                    tau_max: l.limits.tau_max,
                })
                .collect(),
            controller: ControllerInfo {
                law: c.law,
                kp: c.kp.clone(),
                kv: c.kv.clone(),
                ki: c.ki.clone(),
                model_error: c.model_error.clone(),
                sample_time: c.sample_time,
                measurement_error: c.measurement_error.clone(),
                delay: c.delay,
                synchronised: c.synchronised,
                filter: c.filter.clone(),
                measurement: c.measurement.clone(),
            },
            state_uncertainty: model.state_uncertainty.clone(),
            disturbance: disturbance.to_vec(),
            verifier: VerifierInfo::from(config),
            table,
        }
    }
}

/// Where the service's cell table came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum TableSource {
    /// Loaded from `table.path`.
    Loaded,
    /// Built at start-up over `table.grid` (and saved to `table.path` when set).
    Built,
    /// Handed to the server by the embedding program (`Server::with_table`).
    Provided,
}

impl TableSource {
    /// The name on the wire (`loaded`, `built`, `provided`).
    pub fn as_str(self) -> &'static str {
        match self {
            TableSource::Loaded => "loaded",
            TableSource::Built => "built",
            TableSource::Provided => "provided",
        }
    }
}

/// A table the service opened itself: loaded or built.
impl From<TableOrigin> for TableSource {
    fn from(origin: TableOrigin) -> Self {
        match origin {
            TableOrigin::Loaded => TableSource::Loaded,
            TableOrigin::Built => TableSource::Built,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn puma_summary_serializes() {
        let model = RobotModel::puma560();
        let config = VerifierConfig::default();
        let w = vec![1.0; model.dof()];
        let info = RobotInfo::new(&model, &config, &w, None);
        assert_eq!(info.dof, 6);
        assert_eq!(info.joints.len(), 6);
        assert_eq!(info.robot_hash.len(), 18);
        assert!(info.robot_hash.starts_with("0x"));
        let json = serde_json::to_value(&info).unwrap();
        assert!(json["controller"]["law"] == "pd" || json["controller"]["law"] == "pid");
        assert_eq!(json["verifier"]["braking"]["t_max"], 0.5);
        assert!(json["table"].is_null());
        let back: RobotInfo = serde_json::from_value(json).unwrap();
        assert_eq!(back, info);
    }
}
