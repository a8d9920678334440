//! Validation of a verify request against the robot and the settings: every
//! field is checked and an error names its path (`candidates[1].trajectory.pieces[3].coeffs`);
//! the rules of `docs/contract.md`, step 1 of `docs/design.md` §4.

mod state;

use state::{integral, sample_phase, uncertainty};

use super::config::{FloorConfig, VerifierConfig};
use super::wire::{Human, VerifyRequest};
use crate::human::{LightCurtain, LightCurtains};
use crate::robot::RobotModel;
use crate::trajectory::{ContinuityTolerance, Trajectory, TrajectoryError};

/// A request that does not satisfy the contract.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ValidationError {
    /// Path of the offending field.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl ValidationError {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        ValidationError {
            field: field.into(),
            message: message.into(),
        }
    }

    fn from_trajectory(prefix: &str, e: TrajectoryError) -> Self {
        let e = e.prefixed(prefix);
        ValidationError::new(e.field(), e.message())
    }
}

/// A candidate after validation.
#[derive(Clone, Debug)]
pub(crate) enum CandidatePlan {
    /// Follow this trajectory for one cycle, then stop.
    Move(Trajectory),
    /// Stop from the end of `committed`.
    Stop,
}

/// A validated request.
#[derive(Clone, Debug)]
pub(crate) struct Validated {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub integral: Vec<f64>,
    pub uq: Vec<f64>,
    pub uqd: Vec<f64>,
    pub committed: Trajectory,
    pub candidates: Vec<(String, CandidatePlan)>,
    pub human: LightCurtains,
    pub include_sets: bool,
}

fn joint_vector(field: &str, v: &[f64], n: usize, nonneg: bool) -> Result<(), ValidationError> {
    if v.len() != n {
        return Err(ValidationError::new(
            field,
            format!("expected {n} values (one per joint), got {}", v.len()),
        ));
    }
    for (i, &x) in v.iter().enumerate() {
        if !x.is_finite() || (nonneg && x < 0.0) {
            let need = if nonneg { "finite and >= 0" } else { "finite" };
            return Err(ValidationError::new(
                format!("{field}[{i}]"),
                format!("must be {need}, got {x}"),
            ));
        }
    }
    Ok(())
}

/// What a join of desired trajectories must keep: position and velocity
/// within the continuity tolerance (any mismatch is enclosed in the error
/// sets); the acceleration may jump — a stop does, and a cell controller
/// that falls back to its last verified path sends one as `committed` — and
/// the verifier bounds the drive seeing the jump one sample late (a pulse).
fn joins(cfg: &VerifierConfig) -> ContinuityTolerance {
    ContinuityTolerance {
        position: cfg.continuity_tolerance,
        velocity: cfg.continuity_tolerance,
        acceleration: f64::INFINITY,
    }
}

fn trajectory(
    field: &str,
    t: &Trajectory,
    n: usize,
    cfg: &VerifierConfig,
) -> Result<(), ValidationError> {
    if t.pieces.len() > cfg.max_pieces {
        return Err(ValidationError::new(
            format!("{field}.pieces"),
            format!("at most {} pieces, got {}", cfg.max_pieces, t.pieces.len()),
        ));
    }
    t.validate(n)
        .map_err(|e| ValidationError::from_trajectory(field, e))?;
    for (i, p) in t.pieces.iter().enumerate() {
        if p.duration > cfg.max_horizon {
            return Err(ValidationError::new(
                format!("{field}.pieces[{i}].duration"),
                format!(
                    "must be at most the horizon {} s, got {}",
                    cfg.max_horizon, p.duration
                ),
            ));
        }
    }
    let tol = joins(cfg);
    t.check_internal_continuity(&tol)
        .map_err(|e| ValidationError::from_trajectory(field, e))
}

/// Checks `req` for `model` and `cfg`, in the order of its fields: the
/// state, its uncertainty, the committed trajectory, the candidates, the
/// human (the first offending field is the error).
pub(crate) fn validate(
    req: &VerifyRequest,
    model: &RobotModel,
    cfg: &VerifierConfig,
) -> Result<Validated, ValidationError> {
    let n = model.dof();
    joint_vector("state.q", &req.state.q, n, false)?;
    joint_vector("state.qd", &req.state.qd, n, false)?;
    let integral = integral(req.state.integral.as_ref(), model.controller.law, n)?;
    sample_phase(req.state.sample_phase, &model.controller)?;
    let (uq, uqd) = uncertainty(req.state_uncertainty.as_ref(), &model.state_uncertainty, n)?;
    let t_committed = committed(&req.committed, n, cfg)?;
    let candidates = candidates(req, n, cfg, t_committed)?;
    let human = human(&req.human, &cfg.floors)?;
    Ok(Validated {
        q: req.state.q.clone(),
        qd: req.state.qd.clone(),
        integral,
        uq,
        uqd,
        committed: req.committed.clone(),
        candidates,
        human,
        include_sets: req.options.include_sets,
    })
}

/// The committed trajectory checked (`n` joints): its duration, s, within the
/// horizon.
fn committed(t: &Trajectory, n: usize, cfg: &VerifierConfig) -> Result<f64, ValidationError> {
    trajectory("committed", t, n, cfg)?;
    let t_committed = t.total_duration();
    if t_committed > cfg.max_horizon {
        return Err(ValidationError::new(
            "committed",
            format!(
                "lasts {t_committed} s, longer than the horizon {} s",
                cfg.max_horizon
            ),
        ));
    }
    Ok(t_committed)
}

/// The candidates of `req` (`n` joints; the committed trajectory lasts
/// `t_committed`, s): at least one, at most `max_candidates`, each checked.
fn candidates(
    req: &VerifyRequest,
    n: usize,
    cfg: &VerifierConfig,
    t_committed: f64,
) -> Result<Vec<(String, CandidatePlan)>, ValidationError> {
    if req.candidates.is_empty() {
        return Err(ValidationError::new("candidates", "must not be empty"));
    }
    if req.candidates.len() > cfg.max_candidates {
        return Err(ValidationError::new(
            "candidates",
            format!(
                "at most {} candidates, got {}",
                cfg.max_candidates,
                req.candidates.len()
            ),
        ));
    }
    let mut candidates = Vec::with_capacity(req.candidates.len());
    for (i, c) in req.candidates.iter().enumerate() {
        let field = format!("candidates[{i}]");
        if c.name.trim().is_empty() {
            return Err(ValidationError::new(
                format!("{field}.name"),
                "must not be empty",
            ));
        }
        let plan = match (&c.trajectory, c.stop) {
            (Some(_), true) => {
                return Err(ValidationError::new(
                    field,
                    "give either a trajectory or stop: true, not both",
                ));
            }
            (None, false) => {
                return Err(ValidationError::new(
                    field,
                    "needs a trajectory or stop: true",
                ));
            }
            (None, true) => CandidatePlan::Stop,
            (Some(t), false) => {
                let tf = format!("{field}.trajectory");
                candidate_move(&tf, t, &req.committed, n, cfg, t_committed)?;
                CandidatePlan::Move(t.clone())
            }
        };
        candidates.push((c.name.clone(), plan));
    }
    Ok(candidates)
}

/// A candidate's trajectory `t` (field `tf`, `n` joints) checked: its own
/// shape, its continuity with `committed` (which lasts `t_committed`, s),
/// and both together within the horizon.
fn candidate_move(
    tf: &str,
    t: &Trajectory,
    committed: &Trajectory,
    n: usize,
    cfg: &VerifierConfig,
    t_committed: f64,
) -> Result<(), ValidationError> {
    trajectory(tf, t, n, cfg)?;
    committed
        .check_continuity(t, &joins(cfg))
        .map_err(|e| ValidationError::from_trajectory(tf, e))?;
    let total = t_committed + t.total_duration();
    if total > cfg.max_horizon {
        return Err(ValidationError::new(
            tf,
            format!(
                "committed and candidate last {total} s, longer than the horizon {} s",
                cfg.max_horizon
            ),
        ));
    }
    Ok(())
}

/// A human-model value `given` (field `field`) against the service's floor
/// `least` (`verifier.floors.<key>`, in `unit`): at least the floor, which
/// it defaults to.
fn at_least(
    field: &str,
    given: Option<f64>,
    least: f64,
    key: &str,
    unit: &str,
) -> Result<f64, ValidationError> {
    match given {
        None => Ok(least),
        Some(x) if x.is_finite() && x >= least => Ok(x),
        Some(x) if !x.is_finite() => Err(ValidationError::new(
            field,
            format!("must be finite, got {x}"),
        )),
        Some(x) => Err(ValidationError::new(
            field,
            format!(
                "must be at least the service's floor verifier.floors.{key} = {least} {unit}, got {x}"
            ),
        )),
    }
}

/// The human behind the request's light curtains, with its speed and
/// response time at least the service's `floors`, checked.
fn human(req: &Human, floors: &FloorConfig) -> Result<LightCurtains, ValidationError> {
    let human = LightCurtains {
        curtains: req
            .light_curtains
            .iter()
            .map(|c| LightCurtain {
                normal: c.normal,
                offset: c.offset,
                since_interrupted: c.since_interrupted.unwrap_or(0.0),
            })
            .collect(),
        v_max: at_least("human.v_max", req.v_max, floors.v_max, "v_max", "m/s")?,
        response_time: at_least(
            "human.response_time",
            req.response_time,
            floors.response_time,
            "response_time",
            "s",
        )?,
    };
    human
        .validate()
        .map_err(|e| ValidationError::new(format!("human.{}", e.field), e.message))?;
    Ok(human)
}
