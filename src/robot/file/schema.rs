//! The robot file's schema as serde reads it (`config/robots/puma560.toml`
//! documents every key): unknown keys are rejected, nothing is checked yet
//! (`load.rs`, `link.rs` and `controller.rs` do, through `check.rs`).

use serde::Deserialize;

use crate::robot::{ControlLaw, Measurement, TorqueFilter};

/// The whole file: the robot's name, gravity (m/s²), the friction switch,
/// `[controller]`, `[state_uncertainty]` and one `[[link]]` per joint.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileRobot {
    pub(super) name: String,
    pub(super) gravity: [f64; 3],
    #[serde(default)]
    pub(super) friction: bool,
    pub(super) controller: FileController,
    pub(super) state_uncertainty: FileUncertainty,
    pub(super) link: Vec<FileLink>,
}

/// `[controller]`: the drive's computed-torque law, gains, model error,
/// minor cycle, delay, clock, filter and measurement (every one required:
/// an assumption of the proof is never a default).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileController {
    pub(super) law: ControlLaw,
    pub(super) kp: Vec<f64>,
    pub(super) kv: Vec<f64>,
    pub(super) ki: Option<Vec<f64>>,
    pub(super) model_error: Vec<f64>,
    pub(super) sample_time: f64,
    pub(super) delay: u32,
    pub(super) synchronised: bool,
    pub(super) filter: TorqueFilter,
    pub(super) measurement: Measurement,
    /// The key of older files, refused with a message saying what replaced it.
    pub(super) measurement_error: Option<toml::Value>,
}

/// Half-widths of a state's error per joint: `q` (rad), `qd` (rad/s)
/// (`[state_uncertainty]`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileUncertainty {
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
}

/// One `[[link]]`: DH parameters, inertia, motor, limits and capsules.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileLink {
    pub(super) name: String,
    pub(super) d: f64,
    pub(super) a: f64,
    pub(super) alpha_deg: f64,
    #[serde(default)]
    pub(super) offset_deg: f64,
    pub(super) mass: f64,
    pub(super) com: [f64; 3],
    /// Principal moments `Ixx, Iyy, Izz` about the COM.
    pub(super) inertia: [f64; 3],
    /// Products `Ixy, Ixz, Iyz` (default zero).
    #[serde(default)]
    pub(super) inertia_products: [f64; 3],
    pub(super) motor_inertia: f64,
    pub(super) gear_ratio: f64,
    #[serde(default)]
    pub(super) viscous: f64,
    #[serde(default)]
    pub(super) coulomb: [f64; 2],
    pub(super) q_limits_deg: [f64; 2],
    pub(super) qd_limit: Option<f64>,
    pub(super) qd_limit_deg: Option<f64>,
    pub(super) tau_limit: f64,
    /// The capsules whose union encloses the physical link (link frame).
    pub(super) capsules: Vec<FileCapsule>,
}

/// One capsule of a link (`capsules = [{ a, b, radius }]`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileCapsule {
    /// Segment ends in the link frame, m.
    pub(super) a: [f64; 3],
    pub(super) b: [f64; 3],
    /// Radius, m.
    pub(super) radius: f64,
}
