//! The wire contract of `POST /v1/verify` (`docs/contract.md`) as Rust types: the
//! request a cell controller sends every major cycle and the response. Field
//! names are the JSON names; the gRPC messages mirror them.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

pub use crate::robot::StateUncertainty;
use crate::schema::JointVector;
use crate::trajectory::Trajectory;
use crate::zonotope::Zonotope;

/// The measured state at `t_k`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MeasuredState {
    /// Joint positions, rad.
    #[schema(value_type = JointVector)]
    pub q: Vec<f64>,
    /// Joint velocities, rad/s.
    #[schema(value_type = JointVector)]
    pub qd: Vec<f64>,
    /// The controller's integrated error `∫e dt`, rad·s (required for PID,
    /// optional for PD): the value the drive's law uses at its first sample
    /// at or after `t_k`, before that sample's update.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<JointVector>)]
    pub integral: Option<Vec<f64>>,
    /// Time from the drive's last sample to `t_k`, s, in `[0, T_s)`.
    /// Required when the robot file's drive is not synchronised to the major
    /// cycle (`controller.synchronised = false`); absent means 0, which is
    /// the only phase a synchronised drive may state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_phase: Option<f64>,
}

impl MeasuredState {
    /// The state `q` (rad), `qd` (rad/s) with no integral and no sample
    /// phase (a PD drive synchronised to the major cycle).
    pub fn new(q: Vec<f64>, qd: Vec<f64>) -> Self {
        MeasuredState {
            q,
            qd,
            integral: None,
            sample_phase: None,
        }
    }

    /// The same state with the PID integrator `integral` (rad·s) the drive
    /// uses at its first sample at or after `t_k`.
    pub fn with_integral(self, integral: Option<Vec<f64>>) -> Self {
        MeasuredState { integral, ..self }
    }

    /// The same state with the time from the drive's last sample to `t_k`,
    /// `phase` (s).
    pub fn with_sample_phase(self, phase: f64) -> Self {
        MeasuredState {
            sample_phase: Some(phase),
            ..self
        }
    }
}

/// One candidate for `[t_k+1, t_k+2]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    /// A name for the verdict (`follow`, `reduce`, `stop`, …).
    pub name: String,
    /// The candidate's motion, starting where `committed` ends (position and
    /// velocity continuous); absent for a stop candidate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Trajectory>,
    /// `true`: brake from t_k+1 (the end of `committed`), without a
    /// trajectory.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stop: bool,
}

impl Candidate {
    /// A candidate that moves along `trajectory` (starting where `committed`
    /// ends), named `name` in its verdict.
    pub fn follow(name: impl Into<String>, trajectory: Trajectory) -> Self {
        Candidate {
            name: name.into(),
            trajectory: Some(trajectory),
            stop: false,
        }
    }

    /// A stop candidate named `name`: brake from the end of `committed`.
    pub fn stop(name: impl Into<String>) -> Self {
        Candidate {
            name: name.into(),
            trajectory: None,
            stop: true,
        }
    }
}

/// One light curtain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LightCurtain {
    /// Unit normal pointing from the robot to the human side (base frame;
    /// `|n| = 1` within 1e-6).
    #[schema(min_items = 3, max_items = 3)]
    pub normal: [f64; 3],
    /// Plane offset `d`, m: the plane is `nᵀx = d`.
    pub offset: f64,
    /// The latched curtain state: time since the curtain was first
    /// interrupted after the zone behind it was last confirmed empty, s;
    /// absent (or `null`) while the zone is confirmed empty. The cell
    /// controller latches it from the first interruption until a reset
    /// confirms the zone empty — a curtain that reads clear again proves
    /// nothing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0)]
    pub since_interrupted: Option<f64>,
}

/// The human sensor data. Required: a cell without curtains says so with an
/// empty `light_curtains`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Human {
    /// The light curtains guarding the cell (required; may be empty).
    pub light_curtains: Vec<LightCurtain>,
    /// Maximum human speed, m/s: at least the service's floor
    /// `verifier.floors.v_max`, which it defaults to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max: Option<f64>,
    /// Curtain plus relay response time, s: at least the service's floor
    /// `verifier.floors.response_time`, which it defaults to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub response_time: Option<f64>,
}

/// Request options.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Return the reachable sets of every checked time interval.
    #[serde(default)]
    pub include_sets: bool,
}

/// One major cycle's question (`POST /v1/verify`, gRPC `Verify`): the
/// measured state, the committed trajectory and the candidates to verify.
/// Unknown fields are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VerifyRequest {
    /// The measured state at `t_k`.
    pub state: MeasuredState,
    /// Measurement error of `state` (half-widths): at least the robot file's
    /// `[state_uncertainty]` per joint, which it defaults to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state_uncertainty: Option<StateUncertainty>,
    /// The desired trajectory for `[t_k, t_k+1]`, verified in the previous
    /// cycle; starts at the measured state within its uncertainty.
    pub committed: Trajectory,
    /// Candidates for `[t_k+1, t_k+2]`, in order of preference (at least
    /// one, at most `verifier.max_candidates`).
    pub candidates: Vec<Candidate>,
    /// The human (required).
    pub human: Human,
    /// Options.
    #[serde(default)]
    pub options: Options,
}

/// Why a candidate is or is not safe: `ok` (Def. 3 holds until stationary),
/// `collision` (the robot's set may touch the human's while moving),
/// `joint_limit` (a joint may leave its limits), `velocity_limit` (a joint
/// may exceed its velocity limit), `torque_limit` (the demanded torque may
/// exceed the limits), `no_stop` (not stationary within
/// `verifier.max_horizon`), `sampling_limit` (the sampled controller's
/// deviation from the continuous law cannot be bounded for this motion).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Safe: Def. 3 holds until stationary.
    Ok,
    /// The robot's set may touch the human's while moving.
    Collision,
    /// A joint may leave its limits.
    JointLimit,
    /// A joint may exceed its velocity limit.
    VelocityLimit,
    /// The demanded torque may exceed the limits.
    TorqueLimit,
    /// The robot does not become stationary within the horizon.
    NoStop,
    /// The sampled controller's deviation from the continuous law cannot be
    /// bounded for this motion (too fast for the minor cycle).
    SamplingLimit,
}

/// Per-joint torque bounds, N·m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TorqueBounds {
    /// Lower bounds.
    #[schema(value_type = JointVector)]
    pub lo: Vec<f64>,
    /// Upper bounds.
    #[schema(value_type = JointVector)]
    pub hi: Vec<f64>,
}

/// The reachable set of one capsule of a link over one time interval: the
/// zonotope `{center + Σ β_i g_i : β_i ∈ [−1, 1]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct LinkSet {
    /// The link the capsule belongs to (0 = the link of joint 1).
    pub link: usize,
    /// Centre, m (base frame).
    #[schema(min_items = 3, max_items = 3)]
    pub center: [f64; 3],
    /// Generators, m.
    pub generators: Vec<[f64; 3]>,
}

impl LinkSet {
    /// The zonotope `z` of a capsule of link `link`.
    pub fn new(link: usize, z: &Zonotope<3>) -> Self {
        let c = z.center();
        LinkSet {
            link,
            center: [c[0], c[1], c[2]],
            generators: z.generators().iter().map(|g| [g[0], g[1], g[2]]).collect(),
        }
    }
}

/// The reachable set over one checked time interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ReachableSet {
    /// Interval start, s after `t_k`.
    pub t0: f64,
    /// Interval end, s.
    pub t1: f64,
    /// Joint position bounds, rad.
    #[schema(value_type = JointVector)]
    pub q_lo: Vec<f64>,
    /// Joint position bounds, rad.
    #[schema(value_type = JointVector)]
    pub q_hi: Vec<f64>,
    /// Joint velocity bounds, rad/s.
    #[schema(value_type = JointVector)]
    pub qd_lo: Vec<f64>,
    /// Joint velocity bounds, rad/s.
    #[schema(value_type = JointVector)]
    pub qd_hi: Vec<f64>,
    /// Demanded torque bounds, N·m (absent when torques were not evaluated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<JointVector>)]
    pub tau_lo: Option<Vec<f64>>,
    /// Demanded torque bounds, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<JointVector>)]
    pub tau_hi: Option<Vec<f64>>,
    /// Computed-torque input `ν` bounds, rad/s².
    #[schema(value_type = JointVector)]
    pub nu_lo: Vec<f64>,
    /// Computed-torque input `ν` bounds, rad/s².
    #[schema(value_type = JointVector)]
    pub nu_hi: Vec<f64>,
    /// One zonotope per capsule of every link, base frame.
    pub links: Vec<LinkSet>,
}

/// The verdict on one candidate, with the stop planned after it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Verdict {
    /// The candidate's name.
    pub name: String,
    /// Proven safe: Def. 3 holds from t_k until stationary, with the
    /// planned stop.
    pub safe: bool,
    /// Why.
    pub reason: Reason,
    /// Start of the first time interval that may violate, s after t_k;
    /// null when safe.
    pub violation_time: Option<f64>,
    /// Braking time of the planned stop, s; null when no stop was planned.
    pub braking_time: Option<f64>,
    /// When the robot is proven stationary, s after t_k; null when the
    /// candidate is not safe.
    pub stationary_time: Option<f64>,
    /// Least margin between robot and human sets over the checked horizon, m
    /// (a sound lower bound; negative when they may intersect; `null` without
    /// a human).
    pub clearance: Option<f64>,
    /// Hull of the demanded torque bounds over the checked horizon; null
    /// when no torque was evaluated.
    pub torque_bounds: Option<TorqueBounds>,
    /// The planned stop (from the candidate's end; for a stop candidate,
    /// from the end of `committed`); null when none was planned.
    pub stop: Option<Trajectory>,
    /// Present only when `options.include_sets` was true: every checked
    /// time interval from t_k to stationary (or to the violation), in time
    /// order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sets: Option<Vec<ReachableSet>>,
}

/// The verdicts. The client switches only to a candidate that was verified
/// safe; otherwise it keeps the last verified path, which ends stationary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct VerifyResponse {
    /// Index of the first safe candidate in the request's order; null when
    /// none is safe.
    pub selected: Option<usize>,
    /// One verdict per candidate, in request order.
    pub verdicts: Vec<Verdict>,
    /// Computation time, µs.
    pub compute_us: u64,
}

/// Parses a verify request from JSON, naming the offending field on error
/// (`candidates[1].trajectory.pieces[0].duration: invalid type: ...`).
pub fn parse_request(json: &[u8]) -> Result<VerifyRequest, super::ValidationError> {
    let de = &mut serde_json::Deserializer::from_slice(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        super::ValidationError::new(error_field(&path, &message), message)
    })
}

/// The field a serde error is about: its path, extended by the key for a
/// missing or unknown field (serde reports those at the enclosing object).
pub(crate) fn error_field(path: &str, message: &str) -> String {
    let path = if path == "." { "" } else { path };
    let key = ["missing field `", "unknown field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|rest| rest.split('`').next());
    match key {
        Some(k) if path.is_empty() => k.to_string(),
        Some(k) => format!("{path}.{k}"),
        None => path.to_string(),
    }
}
