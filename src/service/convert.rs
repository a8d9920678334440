//! Conversions between the gRPC messages ([`super::proto::v1`]) and the wire
//! types of the REST contract ([`crate::verify`], [`crate::trajectory`],
//! [`super::RobotInfo`]): `From<&T> for pb::T` one way, `TryFrom<pb::T> for
//! T` the other.
//!
//! Every conversion destructures both sides completely (no `..`), so a field
//! added to a message or to a wire type is a compile error here until it is
//! carried across — the messages cannot drift from the JSON contract.
//!
//! The messages mirror the JSON field for field (`docs/contract.md`); where
//! proto3 cannot say what JSON says, the proto file documents the
//! representation: an optional joint vector is a `JointVector` message field
//! (unset = absent), an optional object is a message field, an optional
//! number a proto3 `optional` scalar, a fixed 3-vector a `repeated double` of
//! exactly 3 values.
//!
//! A message converts only as far as the JSON parser would: a missing
//! required message or a 3-vector of the wrong length is an error naming the
//! JSON path of the field, in the JSON parser's words. Everything else (NaN,
//! lengths against the robot, continuity, a candidate with neither
//! trajectory nor stop) passes through unchanged and is the verifier's
//! validation's to reject, so that gRPC and REST reject the same requests
//! with the same fields.

use super::proto::v1 as pb;
use super::robot_info::{
    ControllerInfo, JointInfo, RobotInfo, TableSource, TableSummary, VerifierInfo,
};
use crate::robot::{ControlLaw, StateUncertainty};
use crate::trajectory::{Piece, Trajectory};
use crate::verify::{
    BrakingConfig, Candidate, Human, LightCurtain, LinkSet, MeasuredState, Options, ReachableSet,
    Reason, TorqueBounds, ValidationError, Verdict, VerifyRequest, VerifyResponse,
};

/// Why a message does not convert: the JSON path of the field and what is
/// wrong (the request side answers it as `INVALID_ARGUMENT`).
pub type ConvertError = ValidationError;

// ---------------------------------------------------------------------------
// Field paths and the JSON parser's words
// ---------------------------------------------------------------------------

/// `prefix.field` (or `prefix` for an error about the whole value).
fn within(prefix: &str, e: ConvertError) -> ConvertError {
    let field = if e.field.is_empty() {
        prefix.to_string()
    } else if e.field.starts_with('[') {
        format!("{prefix}{}", e.field)
    } else {
        format!("{prefix}.{}", e.field)
    };
    ConvertError::new(field, e.message)
}

/// Converts every element, an error naming its index (`[i].field`).
fn each<M, T>(items: Vec<M>) -> Result<Vec<T>, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    items
        .into_iter()
        .enumerate()
        .map(|(i, m)| T::try_from(m).map_err(|e| within(&format!("[{i}]"), e)))
        .collect()
}

/// Converts a required message field (`field` names it when absent).
fn required<M, T>(field: &str, m: Option<M>) -> Result<T, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    let m = m.ok_or_else(|| ConvertError::new(field, format!("missing field `{field}`")))?;
    T::try_from(m).map_err(|e| within(field, e))
}

/// Converts an optional message field.
fn optional<M, T>(field: &str, m: Option<M>) -> Result<Option<T>, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    m.map(|m| T::try_from(m).map_err(|e| within(field, e)))
        .transpose()
}

/// A fixed 3-vector, refused in the JSON parser's words when it has another
/// length.
fn vec3(field: &str, v: Vec<f64>) -> Result<[f64; 3], ConvertError> {
    let len = v.len();
    <[f64; 3]>::try_from(v).map_err(|_| {
        ConvertError::new(
            field,
            format!("invalid length {len}, expected an array of length 3"),
        )
    })
}

/// A count that must fit the platform's `usize`.
fn to_usize(field: &str, x: u64) -> Result<usize, ConvertError> {
    usize::try_from(x).map_err(|_| ConvertError::new(field, format!("{x} does not fit in usize")))
}

/// A count as its message value (saturating: never reached by the counts the
/// service reports).
fn to_u64(x: usize) -> u64 {
    u64::try_from(x).unwrap_or(u64::MAX)
}

/// An optional joint vector as its message.
fn joint_vector(v: &Option<Vec<f64>>) -> Option<pb::JointVector> {
    v.as_ref().map(|values| pb::JointVector {
        values: values.clone(),
    })
}

/// An optional joint vector from its message.
fn joint_values(m: Option<pb::JointVector>) -> Option<Vec<f64>> {
    m.map(|pb::JointVector { values }| values)
}

// ---------------------------------------------------------------------------
// Trajectories and reasons
// ---------------------------------------------------------------------------

impl From<&Piece> for pb::Piece {
    fn from(p: &Piece) -> Self {
        let Piece { duration, coeffs } = p;
        pb::Piece {
            duration: *duration,
            coeffs: coeffs
                .iter()
                .map(|row| pb::Coefficients { c: row.clone() })
                .collect(),
        }
    }
}

impl TryFrom<pb::Piece> for Piece {
    type Error = ConvertError;
    /// Unchanged (not validated).
    fn try_from(m: pb::Piece) -> Result<Self, ConvertError> {
        let pb::Piece { duration, coeffs } = m;
        Ok(Piece::new(
            duration,
            coeffs.into_iter().map(|pb::Coefficients { c }| c).collect(),
        ))
    }
}

impl From<&Trajectory> for pb::Trajectory {
    fn from(t: &Trajectory) -> Self {
        let Trajectory { pieces } = t;
        pb::Trajectory {
            pieces: pieces.iter().map(pb::Piece::from).collect(),
        }
    }
}

impl TryFrom<pb::Trajectory> for Trajectory {
    type Error = ConvertError;
    /// Unchanged (not validated).
    fn try_from(m: pb::Trajectory) -> Result<Self, ConvertError> {
        let pb::Trajectory { pieces } = m;
        Ok(Trajectory::new(
            each(pieces).map_err(|e| within("pieces", e))?,
        ))
    }
}

impl From<Reason> for pb::Reason {
    fn from(r: Reason) -> Self {
        match r {
            Reason::Ok => pb::Reason::Ok,
            Reason::Collision => pb::Reason::Collision,
            Reason::JointLimit => pb::Reason::JointLimit,
            Reason::VelocityLimit => pb::Reason::VelocityLimit,
            Reason::TorqueLimit => pb::Reason::TorqueLimit,
            Reason::NoStop => pb::Reason::NoStop,
            Reason::SamplingLimit => pb::Reason::SamplingLimit,
        }
    }
}

impl TryFrom<pb::Reason> for Reason {
    type Error = ConvertError;
    /// `REASON_UNSPECIFIED` is refused (a verdict always has a reason).
    fn try_from(r: pb::Reason) -> Result<Self, ConvertError> {
        Ok(match r {
            pb::Reason::Unspecified => {
                return Err(ConvertError::new(
                    "",
                    "unknown reason 0 (REASON_UNSPECIFIED)",
                ));
            }
            pb::Reason::Ok => Reason::Ok,
            pb::Reason::Collision => Reason::Collision,
            pb::Reason::JointLimit => Reason::JointLimit,
            pb::Reason::VelocityLimit => Reason::VelocityLimit,
            pb::Reason::TorqueLimit => Reason::TorqueLimit,
            pb::Reason::NoStop => Reason::NoStop,
            pb::Reason::SamplingLimit => Reason::SamplingLimit,
        })
    }
}

/// A reason from its enum value on the wire (values this version does not
/// know are refused).
fn reason(value: i32) -> Result<Reason, ConvertError> {
    let r = pb::Reason::try_from(value)
        .map_err(|_| ConvertError::new("reason", format!("unknown reason {value}")))?;
    Reason::try_from(r).map_err(|e| within("reason", e))
}

// ---------------------------------------------------------------------------
// Request
// ---------------------------------------------------------------------------

impl From<&MeasuredState> for pb::MeasuredState {
    fn from(s: &MeasuredState) -> Self {
        let MeasuredState { q, qd, integral } = s;
        pb::MeasuredState {
            q: q.clone(),
            qd: qd.clone(),
            integral: joint_vector(integral),
        }
    }
}

impl TryFrom<pb::MeasuredState> for MeasuredState {
    type Error = ConvertError;
    fn try_from(m: pb::MeasuredState) -> Result<Self, ConvertError> {
        let pb::MeasuredState { q, qd, integral } = m;
        Ok(MeasuredState {
            q,
            qd,
            integral: joint_values(integral),
        })
    }
}

impl From<&StateUncertainty> for pb::StateUncertainty {
    fn from(u: &StateUncertainty) -> Self {
        let StateUncertainty { q, qd } = u;
        pb::StateUncertainty {
            q: q.clone(),
            qd: qd.clone(),
        }
    }
}

impl TryFrom<pb::StateUncertainty> for StateUncertainty {
    type Error = ConvertError;
    fn try_from(m: pb::StateUncertainty) -> Result<Self, ConvertError> {
        let pb::StateUncertainty { q, qd } = m;
        Ok(StateUncertainty { q, qd })
    }
}

impl From<&Candidate> for pb::Candidate {
    fn from(c: &Candidate) -> Self {
        let Candidate {
            name,
            trajectory,
            stop,
        } = c;
        pb::Candidate {
            name: name.clone(),
            trajectory: trajectory.as_ref().map(pb::Trajectory::from),
            stop: *stop,
        }
    }
}

impl TryFrom<pb::Candidate> for Candidate {
    type Error = ConvertError;
    /// A candidate with neither trajectory nor stop passes (validation names it).
    fn try_from(m: pb::Candidate) -> Result<Self, ConvertError> {
        let pb::Candidate {
            name,
            trajectory,
            stop,
        } = m;
        Ok(Candidate {
            name,
            trajectory: optional("trajectory", trajectory)?,
            stop,
        })
    }
}

impl From<&LightCurtain> for pb::LightCurtain {
    fn from(c: &LightCurtain) -> Self {
        let LightCurtain {
            normal,
            offset,
            since_interrupted,
        } = c;
        pb::LightCurtain {
            normal: normal.to_vec(),
            offset: *offset,
            since_interrupted: *since_interrupted,
        }
    }
}

impl TryFrom<pb::LightCurtain> for LightCurtain {
    type Error = ConvertError;
    fn try_from(m: pb::LightCurtain) -> Result<Self, ConvertError> {
        let pb::LightCurtain {
            normal,
            offset,
            since_interrupted,
        } = m;
        Ok(LightCurtain {
            normal: vec3("normal", normal)?,
            offset,
            since_interrupted,
        })
    }
}

impl From<&Human> for pb::Human {
    fn from(h: &Human) -> Self {
        let Human {
            light_curtains,
            v_max,
            response_time,
        } = h;
        pb::Human {
            light_curtains: light_curtains.iter().map(pb::LightCurtain::from).collect(),
            v_max: *v_max,
            response_time: *response_time,
        }
    }
}

impl TryFrom<pb::Human> for Human {
    type Error = ConvertError;
    fn try_from(m: pb::Human) -> Result<Self, ConvertError> {
        let pb::Human {
            light_curtains,
            v_max,
            response_time,
        } = m;
        Ok(Human {
            light_curtains: each(light_curtains).map_err(|e| within("light_curtains", e))?,
            v_max,
            response_time,
        })
    }
}

impl From<&Options> for pb::Options {
    fn from(o: &Options) -> Self {
        let Options { include_sets } = o;
        pb::Options {
            include_sets: *include_sets,
        }
    }
}

impl TryFrom<pb::Options> for Options {
    type Error = ConvertError;
    fn try_from(m: pb::Options) -> Result<Self, ConvertError> {
        let pb::Options { include_sets } = m;
        Ok(Options { include_sets })
    }
}

impl From<&VerifyRequest> for pb::VerifyRequest {
    /// Every optional part is present in the message exactly when it is in
    /// the request.
    fn from(r: &VerifyRequest) -> Self {
        let VerifyRequest {
            state,
            state_uncertainty,
            committed,
            candidates,
            human,
            options,
        } = r;
        pb::VerifyRequest {
            state: Some(state.into()),
            state_uncertainty: state_uncertainty.as_ref().map(pb::StateUncertainty::from),
            committed: Some(committed.into()),
            candidates: candidates.iter().map(pb::Candidate::from).collect(),
            human: Some(human.into()),
            options: Some(options.into()),
        }
    }
}

impl TryFrom<pb::VerifyRequest> for VerifyRequest {
    type Error = ConvertError;
    /// `state`, `committed` and `human` are required (``missing field
    /// `human` ``); absent options are the defaults.
    fn try_from(m: pb::VerifyRequest) -> Result<Self, ConvertError> {
        let pb::VerifyRequest {
            state,
            state_uncertainty,
            committed,
            candidates,
            human,
            options,
        } = m;
        Ok(VerifyRequest {
            state: required("state", state)?,
            state_uncertainty: optional("state_uncertainty", state_uncertainty)?,
            committed: required("committed", committed)?,
            candidates: each(candidates).map_err(|e| within("candidates", e))?,
            human: required("human", human)?,
            options: optional("options", options)?.unwrap_or_default(),
        })
    }
}

// ---------------------------------------------------------------------------
// Response
// ---------------------------------------------------------------------------

impl From<&TorqueBounds> for pb::TorqueBounds {
    fn from(t: &TorqueBounds) -> Self {
        let TorqueBounds { lo, hi } = t;
        pb::TorqueBounds {
            lo: lo.clone(),
            hi: hi.clone(),
        }
    }
}

impl TryFrom<pb::TorqueBounds> for TorqueBounds {
    type Error = ConvertError;
    fn try_from(m: pb::TorqueBounds) -> Result<Self, ConvertError> {
        let pb::TorqueBounds { lo, hi } = m;
        Ok(TorqueBounds { lo, hi })
    }
}

impl From<&LinkSet> for pb::LinkSet {
    fn from(l: &LinkSet) -> Self {
        let LinkSet {
            link,
            center,
            generators,
        } = l;
        pb::LinkSet {
            link: u32::try_from(*link).unwrap_or(u32::MAX),
            center: center.to_vec(),
            generators: generators
                .iter()
                .map(|&[x, y, z]| pb::Vector3 { x, y, z })
                .collect(),
        }
    }
}

impl TryFrom<pb::LinkSet> for LinkSet {
    type Error = ConvertError;
    fn try_from(m: pb::LinkSet) -> Result<Self, ConvertError> {
        let pb::LinkSet {
            center,
            generators,
            link,
        } = m;
        Ok(LinkSet {
            link: to_usize("link", u64::from(link))?,
            center: vec3("center", center)?,
            generators: generators
                .into_iter()
                .map(|pb::Vector3 { x, y, z }| [x, y, z])
                .collect(),
        })
    }
}

impl From<&ReachableSet> for pb::ReachableSet {
    fn from(s: &ReachableSet) -> Self {
        let ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo,
            tau_hi,
            nu_lo,
            nu_hi,
            links,
        } = s;
        pb::ReachableSet {
            t0: *t0,
            t1: *t1,
            q_lo: q_lo.clone(),
            q_hi: q_hi.clone(),
            qd_lo: qd_lo.clone(),
            qd_hi: qd_hi.clone(),
            tau_lo: joint_vector(tau_lo),
            tau_hi: joint_vector(tau_hi),
            nu_lo: nu_lo.clone(),
            nu_hi: nu_hi.clone(),
            links: links.iter().map(pb::LinkSet::from).collect(),
        }
    }
}

impl TryFrom<pb::ReachableSet> for ReachableSet {
    type Error = ConvertError;
    fn try_from(m: pb::ReachableSet) -> Result<Self, ConvertError> {
        let pb::ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo,
            tau_hi,
            nu_lo,
            nu_hi,
            links,
        } = m;
        Ok(ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo: joint_values(tau_lo),
            tau_hi: joint_values(tau_hi),
            nu_lo,
            nu_hi,
            links: each(links).map_err(|e| within("links", e))?,
        })
    }
}

impl From<&Verdict> for pb::Verdict {
    /// `sets: None` (not requested) is an empty `sets` list.
    fn from(v: &Verdict) -> Self {
        let Verdict {
            name,
            safe,
            reason,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds,
            stop,
            sets,
        } = v;
        pb::Verdict {
            name: name.clone(),
            safe: *safe,
            reason: pb::Reason::from(*reason) as i32,
            violation_time: *violation_time,
            braking_time: *braking_time,
            stationary_time: *stationary_time,
            clearance: *clearance,
            torque_bounds: torque_bounds.as_ref().map(pb::TorqueBounds::from),
            stop: stop.as_ref().map(pb::Trajectory::from),
            sets: sets
                .as_deref()
                .unwrap_or_default()
                .iter()
                .map(pb::ReachableSet::from)
                .collect(),
        }
    }
}

impl TryFrom<pb::Verdict> for Verdict {
    type Error = ConvertError;
    /// An empty `sets` list is `None` (the verifier returns at least one set
    /// per verdict when sets are requested).
    fn try_from(m: pb::Verdict) -> Result<Self, ConvertError> {
        let pb::Verdict {
            name,
            safe,
            reason: value,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds,
            stop,
            sets,
        } = m;
        Ok(Verdict {
            name,
            safe,
            reason: reason(value)?,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds: optional("torque_bounds", torque_bounds)?,
            stop: optional("stop", stop)?,
            sets: if sets.is_empty() {
                None
            } else {
                Some(each(sets).map_err(|e| within("sets", e))?)
            },
        })
    }
}

impl From<&VerifyResponse> for pb::VerifyResponse {
    fn from(r: &VerifyResponse) -> Self {
        let VerifyResponse {
            selected,
            verdicts,
            compute_us,
        } = r;
        pb::VerifyResponse {
            // at most `max_candidates` verdicts: always fits
            selected: selected.map(|s| u32::try_from(s).unwrap_or(u32::MAX)),
            verdicts: verdicts.iter().map(pb::Verdict::from).collect(),
            compute_us: *compute_us,
        }
    }
}

impl TryFrom<pb::VerifyResponse> for VerifyResponse {
    type Error = ConvertError;
    /// Errors name the field (`verdicts[0].reason: unknown reason 0`); a
    /// `selected` beyond the verdicts is refused.
    fn try_from(m: pb::VerifyResponse) -> Result<Self, ConvertError> {
        let pb::VerifyResponse {
            selected,
            verdicts,
            compute_us,
        } = m;
        let verdicts: Vec<Verdict> = each(verdicts).map_err(|e| within("verdicts", e))?;
        let selected = selected
            .map(|s| to_usize("selected", u64::from(s)))
            .transpose()?;
        if let Some(s) = selected
            && s >= verdicts.len()
        {
            return Err(ConvertError::new(
                "selected",
                format!("{s} out of range for {} verdicts", verdicts.len()),
            ));
        }
        Ok(VerifyResponse {
            selected,
            verdicts,
            compute_us,
        })
    }
}

// ---------------------------------------------------------------------------
// Robot information
// ---------------------------------------------------------------------------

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
        } = c;
        pb::ControllerInfo {
            law: law_name(*law).to_string(),
            kp: kp.clone(),
            kv: kv.clone(),
            ki: ki.clone(),
            model_error: model_error.clone(),
            sample_time: *sample_time,
            measurement_error: Some(measurement_error.into()),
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use prost::Message;

    use super::*;
    use crate::robot::RobotModel;
    use crate::verify::{Verifier, VerifierConfig, VerifyError, parse_request};

    const EXAMPLE: &str = include_str!("../../config/requests/example.json");

    fn example() -> VerifyRequest {
        parse_request(EXAMPLE.as_bytes()).expect("the example parses")
    }

    /// Through the message and its binary encoding and back.
    fn through_proto(r: &VerifyRequest) -> Result<VerifyRequest, ValidationError> {
        let bytes = pb::VerifyRequest::from(r).encode_to_vec();
        VerifyRequest::try_from(pb::VerifyRequest::decode(bytes.as_slice()).unwrap())
    }

    /// The field the REST parser names for the example edited by `edit`.
    fn json_error_field(
        edit: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>) -> Option<serde_json::Value>,
    ) -> String {
        let mut j: serde_json::Value = serde_json::from_str(EXAMPLE).unwrap();
        edit(j.as_object_mut().unwrap());
        parse_request(j.to_string().as_bytes()).unwrap_err().field
    }

    /// A verifier over a coarse cell table (quick to build), torques by
    /// interval RNEA.
    fn verifier() -> Verifier {
        let model = Arc::new(RobotModel::puma560());
        let spec = crate::cells::GridSpec::parse("9x9x3x3", &model).expect("a grid");
        let table =
            crate::cells::CellTable::build(&model, &spec, |_, _| {}).expect("the grid builds");
        Verifier::with_table(model, Arc::new(table), true, VerifierConfig::default())
            .expect("a valid verifier")
    }

    #[test]
    fn example_request_round_trips() {
        let r = example();
        assert_eq!(through_proto(&r).unwrap(), r);
    }

    #[test]
    fn optional_parts_round_trip() {
        let mut r = example();
        r.state.integral = Some(vec![0.0, 1e-3, -2e-3, 0.0, 0.0, 5.0]);
        r.state_uncertainty = Some(StateUncertainty {
            q: vec![1e-4; 6],
            qd: vec![1e-3; 6],
        });
        r.human.v_max = None;
        r.options.include_sets = true;
        assert_eq!(through_proto(&r).unwrap(), r);
        // an empty integral is not an absent one
        r.state.integral = Some(vec![]);
        r.human = Human {
            light_curtains: vec![],
            v_max: None,
            response_time: None,
        };
        assert_eq!(through_proto(&r).unwrap(), r);
    }

    #[test]
    fn nan_passes_through() {
        let mut r = example();
        r.state.q[2] = f64::NAN;
        let back = through_proto(&r).unwrap();
        assert!(back.state.q[2].is_nan());
        let err = verifier().verify(&back).unwrap_err();
        assert!(matches!(err, VerifyError::Invalid(_)), "{err:?}");
    }

    #[test]
    fn absent_options_are_defaults_and_absent_human_is_refused() {
        let mut m = pb::VerifyRequest::from(&example());
        m.options = None;
        let r = VerifyRequest::try_from(m.clone()).unwrap();
        assert_eq!(r.options, Options::default());
        m.human = None;
        let e = VerifyRequest::try_from(m).unwrap_err();
        assert_eq!(e.field, "human");
        assert!(e.message.contains("missing field `human`"), "{e}");
    }

    #[test]
    fn missing_state_is_named() {
        let mut m = pb::VerifyRequest::from(&example());
        m.state = None;
        let e = VerifyRequest::try_from(m).unwrap_err();
        assert_eq!(e.field, "state");
        assert_eq!(e.message, "missing field `state`");
        assert_eq!(e.field, json_error_field(|j| j.remove("state")));
    }

    #[test]
    fn missing_committed_is_named() {
        let mut m = pb::VerifyRequest::from(&example());
        m.committed = None;
        let e = VerifyRequest::try_from(m).unwrap_err();
        assert_eq!(e.field, "committed");
        assert_eq!(e.message, "missing field `committed`");
        assert_eq!(e.field, json_error_field(|j| j.remove("committed")));
    }

    #[test]
    fn bad_normal_length_is_named() {
        let mut m = pb::VerifyRequest::from(&example());
        let h = m.human.as_mut().unwrap();
        h.light_curtains.push(h.light_curtains[0].clone());
        h.light_curtains[1].normal = vec![1.0, 0.0];
        let e = VerifyRequest::try_from(m).unwrap_err();
        assert_eq!(e.field, "human.light_curtains[1].normal");
        assert!(e.message.contains("length 2"), "{}", e.message);
        let rest = json_error_field(|j| {
            let curtains = j["human"]["light_curtains"].as_array_mut().unwrap();
            curtains.push(curtains[0].clone());
            curtains[1]["normal"] = serde_json::json!([1.0, 0.0]);
            None
        });
        assert_eq!(e.field, rest);
    }

    #[test]
    fn candidate_without_trajectory_passes_to_validation() {
        let mut m = pb::VerifyRequest::from(&example());
        m.candidates[0].trajectory = None;
        m.candidates[0].stop = false;
        let r = VerifyRequest::try_from(m).unwrap();
        assert_eq!(r.candidates[0].trajectory, None);
        assert!(!r.candidates[0].stop);
        match verifier().verify(&r) {
            Err(VerifyError::Invalid(e)) => assert!(e.field.starts_with("candidates[0]"), "{e}"),
            other => panic!("expected a validation error, got {other:?}"),
        }
    }

    #[test]
    fn verifier_response_round_trips() {
        let v = verifier();
        for include_sets in [false, true] {
            let mut r = example();
            r.options.include_sets = include_sets;
            let resp = v.verify(&r).expect("the example verifies");
            assert_eq!(resp.verdicts.len(), 2);
            assert_eq!(resp.verdicts.iter().all(|v| v.sets.is_some()), include_sets);
            let bytes = pb::VerifyResponse::from(&resp).encode_to_vec();
            let m = pb::VerifyResponse::decode(bytes.as_slice()).unwrap();
            assert_eq!(m.selected.map(|s| s as usize), resp.selected);
            assert_eq!(VerifyResponse::try_from(m).unwrap(), resp);
        }
    }

    #[test]
    fn bad_reason_is_rejected() {
        let mut m = pb::VerifyResponse {
            selected: None,
            verdicts: vec![pb::Verdict::from(&Verdict {
                name: "x".into(),
                safe: false,
                reason: Reason::NoStop,
                violation_time: Some(4.0),
                braking_time: None,
                stationary_time: None,
                clearance: None,
                torque_bounds: None,
                stop: None,
                sets: None,
            })],
            compute_us: 1,
        };
        assert_eq!(m.verdicts[0].reason, pb::Reason::NoStop as i32);
        m.verdicts[0].reason = pb::Reason::Unspecified as i32;
        let e = VerifyResponse::try_from(m.clone()).unwrap_err();
        assert_eq!(e.field, "verdicts[0].reason", "{e}");
        m.verdicts[0].reason = 42;
        assert!(VerifyResponse::try_from(m).is_err());
    }

    #[test]
    fn reasons_map_both_ways() {
        for r in [
            Reason::Ok,
            Reason::Collision,
            Reason::JointLimit,
            Reason::VelocityLimit,
            Reason::TorqueLimit,
            Reason::NoStop,
            Reason::SamplingLimit,
        ] {
            let p = pb::Reason::from(r);
            assert_eq!(reason(p as i32), Ok(r));
            // the proto name is REASON_ + the JSON name in upper case
            let json = serde_json::to_value(r).unwrap();
            let name = format!("REASON_{}", json.as_str().unwrap().to_uppercase());
            assert_eq!(p.as_str_name(), name);
        }
        assert_eq!(reason(0).unwrap_err().field, "reason");
        assert!(reason(42).is_err());
    }

    #[test]
    fn robot_info_round_trips() {
        let model = RobotModel::puma560();
        let table = TableSummary {
            grid: "paper".into(),
            cells: 1234,
            memory_bytes: 56789,
            engine: "table".into(),
            source: TableSource::Built,
            build_seconds: Some(1.5),
            path: None,
        };
        let info = RobotInfo::new(&model, &VerifierConfig::default(), &[0.5; 6], Some(table));
        let bytes = pb::RobotInfo::from(&info).encode_to_vec();
        let m = pb::RobotInfo::decode(bytes.as_slice()).unwrap();
        assert_eq!(m.dof, 6);
        assert_eq!(RobotInfo::try_from(m).unwrap(), info);
    }
}
