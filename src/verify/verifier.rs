//! The verifier: Def. 3 of the paper over every time interval from `t_k` until
//! the robot is stationary, for every candidate with its planned stop.
//!
//! Per request: the initial error box of every joint (measured state ± its
//! uncertainty against the committed trajectory's start) and its homogeneous
//! error bounds (cached, shared by the candidates). Per candidate (in
//! parallel on rayon): the desired trajectory `committed ++ candidate`, then a
//! category-2 stop from its end; the longest braking time on the grid that
//! stops in time (no collision, joint and velocity limits kept, stationary
//! within the horizon) is searched as in the paper's Fig. 4
//! ([`search_braking`]), then the demanded torques are checked for it.
//!
//! The disturbance bound `W` of the error dynamics is computed per candidate
//! for the loop as it really runs ([`SampledControl`]): one bound for the
//! candidate's own motion, a second, larger one from the stop on. A join of
//! the desired trajectory between two samples adds a pulse (the drive keeps
//! the old piece until its next sample; a sample *at* a join takes the new
//! piece), and position and velocity jumps within the continuity tolerance a
//! uniform slack. Per time interval `[t_j, t_j+1]`:
//! * joint boxes `q ⊆ q_des([t]) ⊖ E_e`, `q̇ ⊆ q̇_des([t]) ⊖ E_ė` (the true state);
//! * stationary when `q̈_des = 0` on the interval and `|q̇| ≤ V_stationary`;
//! * otherwise: joint limits, velocity limits (strict), the clearance to the
//!   human (light curtains, eq. 7) of the link enclosures (eq. 6), and the
//!   demanded torques — the torque the drive holds during the interval was
//!   computed at a sample up to `T_s` earlier, from the measured state, so
//!   the boxes reach back one sample time and are widened by the noise.
//!
//! Any doubt is a failure: the verifier never answers *safe* without a proof.
//! Results do not depend on the number of threads.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use rayon::prelude::*;

use super::config::VerifierConfig;
use super::disturbance::DynamicsBounds;
use super::validate::{CandidatePlan, Validated, ValidationError, validate};
use super::wire::{
    LinkSet, ReachableSet, Reason, TorqueBounds, Verdict, VerifyRequest, VerifyResponse,
};
use crate::cells::{CellError, CellTable, TorqueEngine};
use crate::interval::Interval;
use crate::reach::{
    CartesianModel, DIRECTIONS, ErrorEnvelope, ErrorInterval, ErrorReach, HOM_BLOCK, InitialError,
    InputPhases, Linearization, LinearizationBuffers, MotionBounds, ReachError, SampledControl,
};
use crate::robot::{Data, MAX_DOF, RobotModel};
use crate::trajectory::{BrakingGrid, Timeline, Trajectory, TrajectoryError, stop_trajectory};

/// Why a request produced no verdicts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// The request breaks the contract.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The deadline passed before every verdict was computed (no partial
    /// verdict is returned).
    #[error("deadline exceeded after {elapsed_us} µs")]
    DeadlineExceeded {
        /// Time spent when the computation gave up, µs.
        elapsed_us: u64,
    },
    /// Something the verifier could not compute (never a partial verdict).
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<TrajectoryError> for VerifyError {
    fn from(e: TrajectoryError) -> Self {
        VerifyError::Internal(format!("trajectory: {e}"))
    }
}

/// Why a verifier could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifierSetupError {
    /// A setting is out of range.
    #[error("{field}: {message}")]
    Config {
        /// The setting.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The reachable-set tables could not be built.
    #[error(transparent)]
    Reach(#[from] ReachError),
    /// The cell table does not fit the robot.
    #[error(transparent)]
    Cells(#[from] CellError),
}

/// The immutable verifier: model, precomputed tables and settings, shared by
/// every request (`Arc`).
pub struct Verifier {
    model: Arc<RobotModel>,
    config: VerifierConfig,
    geometry: CartesianModel,
    reach: ErrorReach,
    sampled: SampledControl,
    torque: TorqueEngine,
    braking: Vec<f64>,
}

impl std::fmt::Debug for Verifier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Verifier")
            .field("robot", &self.model.name)
            .field("config", &self.config)
            .field("torque", &self.torque)
            .finish()
    }
}

/// The result of checking one span of intervals.
struct SpanOutcome {
    violation: Option<Reason>,
    clearance: f64,
    torque: Option<Vec<Interval>>,
    set: Option<ReachableSet>,
    /// The span and its error bounds, kept for a torque check later
    /// ([`Want::keep`]).
    kept: Option<Kept>,
}

/// A span that passed a check without torques, with what its torque check
/// needs ([`CandidateCheck::kept_torques`]).
struct Kept {
    span: Span,
    /// Per joint (`dof` entries).
    parts: Vec<ErrorParts>,
    errs: Vec<ErrorInterval>,
}

/// A span of intervals under check: `k .. k + count`, over `[t0, t1]` (s,
/// enclosing the exact times).
#[derive(Clone, Copy, Debug)]
struct Span {
    k: usize,
    count: usize,
    t0: f64,
    t1: f64,
}

/// What the drive may hold during a span (see `CandidateCheck::held_inputs`).
struct HeldInputs {
    /// The measured positions: the true state over `[t0 − T_s, t1]` widened
    /// by the measurement noise, hulled over the pieces.
    q: Vec<Interval>,
    /// The measured velocities, likewise.
    qd: Vec<Interval>,
    /// `ν` per joint, one vector per piece active in `[t0 − T_s, t1]` (at
    /// least one).
    nu: Vec<Vec<Interval>>,
}

impl HeldInputs {
    /// The hull of `ν` over the pieces, per joint (`n` joints).
    fn nu_hull(&self, n: usize) -> Vec<Interval> {
        (0..n)
            .map(|j| {
                self.nu
                    .iter()
                    .map(|v| v[j])
                    .reduce(Interval::hull)
                    .expect("a piece")
            })
            .collect()
    }
}

/// The torque check of a span's held inputs.
struct TorqueCheck {
    /// The hull of the demanded torques over every piece; `None` when the
    /// measured state leaves the table's joint range.
    tau: Option<Vec<Interval>>,
    /// [`Reason::TorqueLimit`] when `tau` exceeds the limits,
    /// [`Reason::JointLimit`] when the measured state leaves the table's
    /// joint range (the robot is at its joint limit within the noise).
    violation: Option<Reason>,
}

/// The collision check on a span's clearance: `≤ 0` is a collision, and so
/// is a clearance that is not a number (never "far").
fn collision(clearance: f64) -> Option<Reason> {
    (clearance.is_nan() || clearance <= 0.0).then_some(Reason::Collision)
}

/// What a run over a range of intervals found.
struct Run {
    /// First violation and the start time of its interval.
    violation: Option<(Reason, f64)>,
    stationary_time: Option<f64>,
    clearance: f64,
    torque: Option<Vec<Interval>>,
    sets: Vec<ReachableSet>,
    /// The spans that passed, in time order, when kept ([`Want::keep`]).
    kept: Vec<Kept>,
}

impl Run {
    fn new() -> Self {
        Run {
            violation: None,
            stationary_time: None,
            clearance: f64::INFINITY,
            torque: None,
            sets: Vec::new(),
            kept: Vec::new(),
        }
    }

    /// A run that failed before checking anything.
    fn failed(reason: Reason, t: f64) -> Self {
        Run {
            violation: Some((reason, t)),
            ..Run::new()
        }
    }

    fn add_torque(&mut self, t: Vec<Interval>) {
        self.torque = Some(match self.torque.take() {
            None => t,
            Some(h) => h.iter().zip(&t).map(|(a, b)| a.hull(*b)).collect(),
        });
    }

    /// Folds in a span's clearance (NaN-safe: an undefined margin is a
    /// collision, never "no collision").
    fn add_clearance(&mut self, c: f64) {
        self.clearance = if c.is_nan() {
            f64::NEG_INFINITY
        } else {
            self.clearance.min(c)
        };
    }

    fn merge(&mut self, later: Run) {
        if self.violation.is_none() {
            self.violation = later.violation;
        }
        self.stationary_time = later.stationary_time;
        self.add_clearance(later.clearance);
        if let Some(t) = later.torque {
            self.add_torque(t);
        }
        self.sets.extend(later.sets);
    }
}

/// Intervals whose error bounds are computed together.
const ERROR_CHUNK: usize = 32;

/// Pulses tracked in time per trajectory; smaller ones become uniform slack.
const MAX_PULSES: usize = 8;

/// How close a join must be to a sample instant to be one, s (the drive
/// counts whole minor cycles; this only absorbs the rounding of summed
/// durations).
pub const JOIN_ON_SAMPLE: f64 = 1e-9;

/// Per-request context shared by the candidates.
struct Request {
    v: Validated,
    init: Vec<InitialError>,
    /// Homogeneous error bounds per chunk of [`ERROR_CHUNK`] intervals and
    /// joint (index `chunk · dof + joint`), computed on first use.
    hom: Vec<HomSlot>,
    /// Homogeneous error bounds per block of [`HOM_BLOCK`] intervals and
    /// joint (index `block · dof + joint`), computed on first use.
    blocks: Vec<OnceLock<ErrorInterval>>,
    /// The homogeneous bound over the whole horizon per joint and direction.
    state_bound: Vec<[f64; DIRECTIONS]>,
    /// When the computation gives up.
    deadline: Option<Instant>,
    started: Instant,
}

impl Request {
    /// Fails once the deadline has passed (checked once per span).
    fn check_deadline(&self) -> Result<(), VerifyError> {
        match self.deadline {
            Some(d) if Instant::now() >= d => Err(VerifyError::DeadlineExceeded {
                elapsed_us: self.started.elapsed().as_micros() as u64,
            }),
            _ => Ok(()),
        }
    }
}

/// One joint's homogeneous bounds over one chunk of intervals, computed once
/// ([`Verifier::hom_chunk`]).
#[derive(Default)]
struct HomSlot {
    /// Some thread has started computing them.
    claimed: AtomicBool,
    bounds: OnceLock<Vec<ErrorInterval>>,
}

/// A jump of the desired trajectory at a join that a sample may see late:
/// an input of at most `amp[j]` (rad/s²) on `[t, t + T_s]`, `t ∈ [t_lo, t_hi]`.
#[derive(Clone, Debug)]
struct Pulse {
    t_lo: f64,
    t_hi: f64,
    amp: Vec<f64>,
}

/// The joins of a trajectory: uniform slack (position and velocity jumps)
/// and pulses.
#[derive(Clone, Debug, Default)]
struct Joins {
    /// `Σ |Δq| + |Δq̇|` per joint.
    jumps: Vec<Interval>,
    pulses: Vec<Pulse>,
}

/// A planned stop after a candidate's prefix and the bounds its check needs
/// ([`CandidateCheck::plan_stop`]): the fields of its [`Track`].
struct StopPlan {
    /// The prefix followed by the stop, parsed.
    full: Timeline,
    /// The stop alone.
    stop: Trajectory,
    slack: Vec<[f64; DIRECTIONS]>,
    pulses: Vec<Pulse>,
    phases: Vec<InputPhases>,
    nu_noise: Vec<f64>,
    t_still: f64,
}

/// The outcome of the stop with the longest braking time
/// ([`CandidateCheck::longest_stop`]).
enum Longest {
    /// It stops in time: its check in full (with a violation when its
    /// torques exceed the limits) and the stop.
    Final(Run, Trajectory),
    /// It does not stop in time: the start of its first violating
    /// interval, s.
    Fails(f64),
}

impl Longest {
    /// The failure of a run that has a violation.
    fn fails(run: &Run) -> Longest {
        Longest::Fails(run.violation.expect("a failed run").1)
    }
}

/// The track of a planned stop.
fn stop_track(plan: &StopPlan) -> Track<'_> {
    Track {
        timeline: &plan.full,
        slack: &plan.slack,
        pulses: &plan.pulses,
        phases: &plan.phases,
        nu_noise: &plan.nu_noise,
        t_still: plan.t_still,
    }
}

/// A desired trajectory under check with everything its error bounds need.
struct Track<'t> {
    timeline: &'t Timeline,
    /// Uniform inflation per joint and direction.
    slack: &'t [[f64; DIRECTIONS]],
    pulses: &'t [Pulse],
    /// The disturbance bound per joint.
    phases: &'t [InputPhases],
    /// Extra width of the held `ν` (noise, integrator drift) per joint.
    nu_noise: &'t [f64],
    /// The desired motion is still from here on (s; `inf`: never).
    t_still: f64,
}

/// Which checks a run performs.
#[derive(Clone, Copy)]
struct Want {
    torque: bool,
    sets: bool,
    /// Keep the spans that pass, with their error bounds, so that their
    /// torques can be checked once the run is known to stop in time
    /// ([`CandidateCheck::kept_torques`]); only without `torque` and `sets`.
    keep: bool,
}

/// The outcome of a braking probe: `None` when the stop is safe in time
/// (no violation, stationary within the horizon), else the start time of the
/// first violating interval.
type ProbeOutcome = Option<f64>;

/// The first interval of `k .. k + count` that fails alone, and why, or
/// `None` when spans that pass cover them all. `check(k, n)` checks the `n`
/// intervals from `k` as one span (`None`: it passes). A span that fails is
/// bisected down to single intervals, so no violation rests on a coarse
/// check; `known` is a failure already expected of the whole span, which is
/// then split without being checked.
///
/// A collision over a span whose left half passes lies in its right half:
/// near a curtain the clearance shrinks towards the end of the span, so the
/// right half would fail as a whole too. It is split without that check, and
/// so on down, which covers the span by parts that shrink geometrically
/// towards the collision (`n/2, n/4, …, 1, 1`), one check each, where
/// checking every right half first takes two. Other failures (limits,
/// torques) are bisected plainly. Which spans are checked changes only the
/// cost and the margins, never soundness: every interval is covered by a
/// span that passed or is the violation found alone.
pub(crate) fn first_failure<E>(
    k: usize,
    count: usize,
    known: Option<Reason>,
    check: &mut impl FnMut(usize, usize) -> Result<Option<Reason>, E>,
) -> Result<Option<(usize, Reason)>, E> {
    let failure = match known {
        Some(reason) if count > 1 => reason,
        _ => match check(k, count)? {
            None => return Ok(None),
            Some(reason) if count == 1 => return Ok(Some((k, reason))),
            Some(reason) => reason,
        },
    };
    let left = count / 2;
    if let Some(found) = first_failure(k, left, None, check)? {
        return Ok(Some(found));
    }
    let right_known = (failure == Reason::Collision).then_some(failure);
    first_failure(k + left, count - left, right_known, check)
}

/// The braking search of the paper's Fig. 4 below the longest braking time:
/// the index of the longest time on `times` (ascending) whose stop is safe
/// in time, or `None`. `t_s` is when the stop starts, `t_fail` when the
/// stop with the longest time fails (so the longest has been probed already),
/// and `probe(i)` checks `times[i]`.
///
/// A stop that fails at `t_f` suggests the robot must be still before `t_f`,
/// so the first probe is the longest braking time ending before it (when a
/// failure says nothing — it came no earlier than the failed stop's own end
/// — the search bisects instead); after a success it gallops upwards (+1, +2, +4
/// grid steps) and bisects once it has a failure above. The best braking time
/// is usually the first guess or the next. Monotonicity in the braking time is a heuristic for
/// speed, not an assumption of soundness: the chosen stop is verified in full
/// by the caller.
pub(crate) fn search_braking<E>(
    times: &[f64],
    t_s: f64,
    t_fail: f64,
    mut probe: impl FnMut(usize) -> Result<ProbeOutcome, E>,
) -> Result<Option<usize>, E> {
    let Some(last) = times.len().checked_sub(1) else {
        return Ok(None);
    };
    let mut t_fail = t_fail;
    let mut lo: Option<usize> = None;
    let mut hi = last;
    let mut gallop = 1;
    let mut bisecting = false;
    loop {
        let floor = lo.map_or(0, |l| l + 1);
        if floor >= hi {
            break;
        }
        let guess = match lo {
            None if t_fail >= t_s + times[hi] => (floor + hi) / 2,
            None => times[..hi]
                .iter()
                .rposition(|&tb| t_s + tb < t_fail)
                .unwrap_or(0),
            Some(l) if !bisecting => l + gallop,
            Some(l) => (l + hi) / 2,
        };
        let i = guess.clamp(floor, hi - 1);
        match probe(i)? {
            None => {
                // +1 after the first success, then +2, +4, …
                if lo.is_some() {
                    gallop *= 2;
                }
                lo = Some(i);
            }
            Some(t) => {
                hi = i;
                t_fail = t;
                bisecting = lo.is_some();
            }
        }
    }
    Ok(lo)
}

impl Verifier {
    /// Builds a verifier for `model` with the bounds of `H⁻¹` over the joint
    /// limits (`W = H⁻¹(Q_limits)·τ_ME` and `|H⁻¹|`, from the cell table or the
    /// rotor bound), a torque engine and settings.
    pub fn new(
        model: Arc<RobotModel>,
        inertia: &DynamicsBounds,
        torque: TorqueEngine,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        config
            .check_for(&model)
            .map_err(|e| VerifierSetupError::Config {
                field: e.field,
                message: e.message,
            })?;
        let c = &config;
        let bad = |field: &str, message: String| VerifierSetupError::Config {
            field: field.to_string(),
            message,
        };
        let n = model.dof();
        if inertia.w.len() != n || inertia.abs.len() != n * n {
            return Err(bad(
                "inertia",
                format!(
                    "bounds for {} joints given, the robot has {n}",
                    inertia.w.len()
                ),
            ));
        }
        let grid = BrakingGrid::new(c.braking.t_min, c.braking.t_max, c.braking.step)
            .map_err(|e| bad(&format!("braking.{}", e.field()), e.message()))?;
        let steps = (c.max_horizon / c.time_step).ceil() as usize + 1;
        let ctl = &model.controller;
        let reach = ErrorReach::new(
            &ctl.kp,
            &ctl.kv,
            &ctl.ki,
            c.time_step,
            steps,
            ctl.sample_time,
        )?;
        let sampled = SampledControl::new(
            &model,
            inertia.w.clone(),
            inertia.abs.clone(),
            inertia.slopes.as_ref(),
            steps as f64 * c.time_step,
            c.continuity_tolerance,
        );
        Ok(Verifier {
            geometry: CartesianModel::new(&model),
            model,
            braking: grid.times(),
            config,
            reach,
            sampled,
            torque,
        })
    }

    /// A verifier whose bounds of `H⁻¹` come from the cell table's
    /// enclosures, bounding torques with the table (`direct = false`) or by
    /// interval RNEA over the box (`direct = true`).
    pub fn with_table(
        model: Arc<RobotModel>,
        table: Arc<CellTable>,
        direct: bool,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        let inertia = DynamicsBounds::from_table(&table, &model)?;
        let engine = if direct {
            TorqueEngine::Direct
        } else {
            TorqueEngine::table(table, &model)?
        };
        Verifier::new(model, &inertia, engine, config)
    }

    /// The torque engine.
    pub fn torque_engine(&self) -> &TorqueEngine {
        &self.torque
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &VerifierConfig {
        &self.config
    }

    /// The paper's disturbance bound `W = H⁻¹(Q_limits)·τ_ME` per joint,
    /// rad/s² (each request's bound adds the sampled-data deviations).
    pub fn disturbance(&self) -> Vec<f64> {
        self.sampled.model_error_bound()
    }

    /// The sampled-data controller model.
    pub fn sampled_control(&self) -> &SampledControl {
        &self.sampled
    }

    /// Verifies every candidate of `req`.
    pub fn verify(&self, req: &VerifyRequest) -> Result<VerifyResponse, VerifyError> {
        self.verify_until(req, None)
    }

    /// Verifies every candidate of `req`, giving up with
    /// [`VerifyError::DeadlineExceeded`] once `deadline` has passed (checked
    /// between spans of intervals, so the overrun is a span's work, tens of
    /// µs). Never returns a partial verdict.
    pub fn verify_until(
        &self,
        req: &VerifyRequest,
        deadline: Option<Instant>,
    ) -> Result<VerifyResponse, VerifyError> {
        let started = Instant::now();
        let v = validate(req, &self.model, &self.config)?;
        let n = self.model.dof();
        let c0 = &v.committed.pieces[0];
        let init: Vec<InitialError> = (0..n)
            .map(|j| {
                let row = &c0.coeffs[j];
                let qd_des = row.get(1).copied().unwrap_or(0.0);
                InitialError {
                    center: [
                        Interval::point(v.integral[j]),
                        Interval::point(row[0]) - Interval::point(v.q[j]),
                        Interval::point(qd_des) - Interval::point(v.qd[j]),
                    ],
                    radius: [0.0, v.uq[j], v.uqd[j]],
                }
            })
            .collect();
        let state_bound = self
            .reach
            .joints
            .iter()
            .zip(&init)
            .map(|(jr, x0)| jr.state_bound(x0))
            .collect();
        let request = Request {
            hom: (0..self.reach.steps.div_ceil(ERROR_CHUNK) * n)
                .map(|_| HomSlot::default())
                .collect(),
            blocks: (0..self.reach.steps.div_ceil(HOM_BLOCK) * n)
                .map(|_| OnceLock::new())
                .collect(),
            v,
            init,
            state_bound,
            deadline,
            started,
        };
        request.check_deadline()?;
        let verdicts = request
            .v
            .candidates
            .par_iter()
            .map(|(name, plan)| CandidateCheck::new(self, &request).verdict(name, plan))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VerifyResponse {
            selected: verdicts.iter().position(|v| v.safe),
            verdicts,
            compute_us: started.elapsed().as_micros() as u64,
        })
    }

    /// Joint `j`'s homogeneous bounds over interval `k`: from its chunk when
    /// that is cached, otherwise computed for `k` alone (not cached).
    fn hom_single(&self, r: &Request, j: usize, k: usize) -> ErrorInterval {
        let n = self.model.dof();
        let c = k / ERROR_CHUNK;
        if let Some(v) = r.hom[c * n + j].bounds.get() {
            return v[k % ERROR_CHUNK];
        }
        let mut one = [ErrorInterval::ZERO];
        self.reach.joints[j].homogeneous(&r.init[j], k, &mut one);
        one[0]
    }

    /// Joint `j`'s homogeneous bounds over block `b` of [`HOM_BLOCK`]
    /// intervals, computed on first use (cheap: a racing thread computes the
    /// same value).
    fn hom_block(&self, r: &Request, j: usize, b: usize) -> ErrorInterval {
        let n = self.model.dof();
        *r.blocks[b * n + j].get_or_init(|| self.reach.joints[j].homogeneous_block(&r.init[j], b))
    }

    /// Joint `j`'s homogeneous bounds over chunk `c` (intervals
    /// `c·ERROR_CHUNK ..`).
    fn hom_joint(&self, r: &Request, c: usize, j: usize) -> Vec<ErrorInterval> {
        let first = c * ERROR_CHUNK;
        let count = ERROR_CHUNK.min(self.reach.steps - first);
        let mut v = vec![ErrorInterval::ZERO; count];
        self.reach.joints[j].homogeneous(&r.init[j], first, &mut v);
        v
    }

    /// Joint `j`'s homogeneous bounds over chunk `c`, computed on first use.
    /// Nobody waits for another thread's computation: a thread that finds
    /// the slot claimed computes the chunk's unclaimed joints (those it
    /// needs next) and then, if the slot is still empty, the slot itself (the
    /// same values: the computation is deterministic; the first to publish
    /// wins).
    fn hom_chunk<'r>(&self, r: &'r Request, c: usize, j: usize) -> &'r [ErrorInterval] {
        let n = self.model.dof();
        let slot = &r.hom[c * n + j];
        if let Some(v) = slot.bounds.get() {
            return v;
        }
        if slot.claimed.swap(true, Ordering::AcqRel) {
            for other in j + 1..n {
                let s = &r.hom[c * n + other];
                if !s.claimed.swap(true, Ordering::AcqRel) {
                    let v = self.hom_joint(r, c, other);
                    s.bounds.get_or_init(|| v);
                }
            }
            if let Some(v) = slot.bounds.get() {
                return v;
            }
        }
        let v = self.hom_joint(r, c, j);
        slot.bounds.get_or_init(|| v)
    }

    /// Start and end (s) of interval `k`, enclosing the exact `[kδ, (k+1)δ]`.
    fn interval_times(&self, k: usize) -> (f64, f64) {
        let dt = Interval::point(self.config.time_step);
        (
            (dt * Interval::point(k as f64)).lo().max(0.0),
            (dt * Interval::point((k + 1) as f64)).hi(),
        )
    }

    /// The span of the `count` intervals from `k`: from the start of the
    /// first to the end of the last.
    fn span(&self, k: usize, count: usize) -> Span {
        let (t0, _) = self.interval_times(k);
        let (_, t1) = self.interval_times(k + count - 1);
        Span { k, count, t0, t1 }
    }

    /// The first interval whose start may lie after `t` (s): intervals before
    /// it end by `t`.
    fn first_interval_after(&self, t: f64) -> usize {
        ((t / self.config.time_step) * (1.0 - 1e-12))
            .floor()
            .max(0.0) as usize
    }

    /// Whether a join at a time in `t` (s, an enclosure) is a sample instant
    /// of the drive: within [`JOIN_ON_SAMPLE`] of `i·T_s`. The drive then
    /// switches to the new piece at that sample (the contract), so no late
    /// sample sees the old one. Always true for a continuous law.
    fn on_sample(&self, t: Interval) -> bool {
        let ts = self.model.controller.sample_time;
        if ts == 0.0 {
            return true;
        }
        let i = (t.mid() / ts).round();
        let s = Interval::point(i) * Interval::point(ts);
        (s.hi() - t.lo()).abs() <= JOIN_ON_SAMPLE && (t.hi() - s.lo()).abs() <= JOIN_ON_SAMPLE
    }

    /// The joins of the pieces of `timeline` from piece `from` on
    /// (consecutive pairs) into `out`.
    #[allow(clippy::needless_range_loop)] // per joint, as in the formula
    fn add_joins(&self, timeline: &Timeline, from: usize, out: &mut Joins) {
        let n = self.model.dof();
        if out.jumps.is_empty() {
            out.jumps = vec![Interval::ZERO; n];
        }
        let ctl = &self.model.controller;
        let pieces = &timeline.trajectory().pieces;
        let mut t = timeline.start(from);
        for i in from..pieces.len().saturating_sub(1) {
            let duration = pieces[i].duration;
            t += Interval::point(duration);
            let tau = Interval::point(duration);
            let (a, b) = (timeline.polynomials(i), timeline.polynomials(i + 1));
            let mut amp = vec![0.0; n];
            for j in 0..n {
                let (pa, pb) = (&a[j], &b[j]);
                let jump = |order: usize| {
                    (pa.eval_derivative_interval(order, tau)
                        - pb.eval_derivative_interval(order, Interval::ZERO))
                    .mag()
                };
                let (dq, dqd, dqdd) = (jump(0), jump(1), jump(2));
                out.jumps[j] += Interval::point(dq) + Interval::point(dqd);
                // the old piece's q̈_des, and its q_des, q̇_des in the
                // sample's feedback, until the next sample
                amp[j] = (Interval::point(dqdd)
                    + Interval::point(ctl.kp[j]) * Interval::point(dq)
                    + Interval::point(ctl.kv[j]) * Interval::point(dqd))
                .hi();
            }
            if !self.on_sample(t) {
                out.pulses.push(Pulse {
                    t_lo: t.lo(),
                    t_hi: t.hi(),
                    amp,
                });
            }
        }
    }

    /// The uniform slack per joint and direction of `joins`: a jump `Δ` of the
    /// error state moves a later bound by at most `jump_gain · Σ|Δ|`; pulses
    /// beyond the [`MAX_PULSES`] largest count with their peak throughout.
    /// Returns the slack and the pulses kept.
    fn slack(&self, joins: &Joins) -> (Vec<[f64; DIRECTIONS]>, Vec<Pulse>) {
        let mut pulses = joins.pulses.clone();
        pulses.sort_by(|a, b| {
            let m = |p: &Pulse| p.amp.iter().cloned().fold(0.0, f64::max);
            m(b).total_cmp(&m(a))
        });
        let folded = pulses.split_off(pulses.len().min(MAX_PULSES));
        let slack = self
            .reach
            .joints
            .iter()
            .enumerate()
            .map(|(j, jr)| {
                let d = joins.jumps.get(j).map_or(0.0, |x| x.hi());
                std::array::from_fn(|dir| {
                    let mut s = Interval::ZERO;
                    if d != 0.0 {
                        s += Interval::point(jr.jump_gain[dir]) * Interval::point(d);
                    }
                    for p in &folded {
                        s += Interval::point(p.amp[j]) * Interval::point(jr.pulse_peak(dir));
                    }
                    s.hi()
                })
            })
            .collect();
        (slack, pulses)
    }

    /// The error envelopes per joint for the a priori bounds of a phase.
    fn envelopes(
        &self,
        r: &Request,
        slack: &[[f64; DIRECTIONS]],
        pulses: &[Pulse],
    ) -> Vec<ErrorEnvelope> {
        self.reach
            .joints
            .iter()
            .enumerate()
            .map(|(j, jr)| ErrorEnvelope {
                base: std::array::from_fn(|d| {
                    let mut b = Interval::point(r.state_bound[j][d]) + Interval::point(slack[j][d]);
                    for p in pulses {
                        b += Interval::point(p.amp[j]) * Interval::point(jr.pulse_peak(d));
                    }
                    b.hi()
                }),
                slope: jr.input_gain,
            })
            .collect()
    }

    /// Bounds of the desired motion of `pieces` (speed, acceleration, jerk).
    fn motion(&self, timeline: &Timeline, from: usize) -> MotionBounds {
        let n = self.model.dof();
        let mut m = MotionBounds::zero(n);
        for (i, p) in timeline.trajectory().pieces.iter().enumerate().skip(from) {
            for (order, out) in [(1, &mut m.qd), (2, &mut m.qdd), (3, &mut m.jerk)] {
                for (o, poly) in out.iter_mut().zip(timeline.polynomials(i)) {
                    *o = o.max(poly.derivative_range(order, 0.0, p.duration).mag());
                }
            }
        }
        m
    }
}

/// A candidate's checks: the verifier, the request and this computation's
/// scratch data.
struct CandidateCheck<'a> {
    ver: &'a Verifier,
    r: &'a Request,
    data: Data<Interval>,
    /// The link sets' storage, reused from span to span.
    lin: LinearizationBuffers,
}

/// The parts of one joint's error bounds over a span that do not depend on
/// where it starts ([`CandidateCheck::error_parts`]).
#[derive(Clone, Copy)]
struct ErrorParts {
    /// The hull of the homogeneous bounds.
    hom: ErrorInterval,
    /// The input part plus the uniform slack, per direction.
    input: [Interval; DIRECTIONS],
}

impl ErrorParts {
    const ZERO: ErrorParts = ErrorParts {
        hom: ErrorInterval::ZERO,
        input: [Interval::ZERO; DIRECTIONS],
    };
}

/// The error bounds of every joint over one span and their parts
/// ([`CandidateCheck::span_errors`]): the first `n` entries.
struct SpanErrors {
    errs: [ErrorInterval; MAX_DOF],
    parts: [ErrorParts; MAX_DOF],
    n: usize,
}

/// The first phase of a candidate: its own motion (committed + candidate).
struct Prefix {
    /// `committed ++ candidate` (or the committed alone), parsed.
    timeline: Timeline,
    joins: Joins,
    motion: MotionBounds,
    /// `W` per joint over the prefix.
    w: Vec<f64>,
    nu_noise: Vec<f64>,
    /// First interval not entirely before the stop.
    k_stop: usize,
}

impl<'a> CandidateCheck<'a> {
    /// The checks of a candidate of `r`, with their own scratch data.
    fn new(ver: &'a Verifier, r: &'a Request) -> Self {
        CandidateCheck {
            ver,
            r,
            data: Data::new(&ver.model),
            lin: LinearizationBuffers::default(),
        }
    }

    /// The parts of joint `j`'s error bounds over the span `k .. k + count`
    /// that do not depend on where the span starts: the hull of the
    /// homogeneous bounds, and the input part (which grows with `k`: the last
    /// interval's bounds the span) plus the uniform slack.
    fn error_parts(&self, track: &Track<'_>, j: usize, k: usize, count: usize) -> ErrorParts {
        ErrorParts {
            hom: self.hom_hull(j, k, k + count),
            input: self.input_part(track, j, k + count - 1),
        }
    }

    /// The input part of joint `j`'s error bounds over a span ending with
    /// interval `last`, plus the uniform slack.
    fn input_part(&self, track: &Track<'_>, j: usize, last: usize) -> [Interval; DIRECTIONS] {
        let jr = &self.ver.reach.joints[j];
        std::array::from_fn(|d| {
            Interval::point(jr.input(last, d, &track.phases[j]))
                + Interval::point(track.slack[j][d])
        })
    }

    /// The error bounds of joint `j` over interval `k` alone (those of a
    /// span of one: [`CandidateCheck::error_parts`] finished), its
    /// homogeneous part from the chunk cache when that is filled and
    /// computed for this interval only otherwise (the same values).
    fn error_single(&self, track: &Track<'_>, j: usize, k: usize) -> ErrorInterval {
        let v = self.ver;
        let parts = ErrorParts {
            hom: v.hom_single(self.r, j, k),
            input: self.input_part(track, j, k),
        };
        let (t0, t1) = v.interval_times(k);
        self.finish_error(track, j, &parts, t0, t1)
    }

    /// Bounds holding [`CandidateCheck::error_single`] of joint `j` over
    /// interval `k`, from the homogeneous bound of its whole block (cheaper,
    /// looser).
    fn error_in_block(&self, track: &Track<'_>, j: usize, k: usize) -> ErrorInterval {
        let v = self.ver;
        let parts = ErrorParts {
            hom: v.hom_block(self.r, j, k / HOM_BLOCK),
            input: self.input_part(track, j, k),
        };
        let (t0, t1) = v.interval_times(k);
        self.finish_error(track, j, &parts, t0, t1)
    }

    /// A bound holding joint `j`'s homogeneous bounds over the intervals
    /// `from..to` (`from < to`). A single interval, and the intervals of the
    /// first chunk (where the fast mode of the error still decays), take the
    /// hull of the exact per-interval bounds; the rest of a longer span takes
    /// the block bounds of the blocks it touches (one pair of supports per
    /// block and direction; looser by the change within a block and by the
    /// intervals of those blocks outside the span).
    fn hom_hull(&self, j: usize, from: usize, to: usize) -> ErrorInterval {
        let v = self.ver;
        let split = if to - from > 1 {
            from.max(ERROR_CHUNK).min(to)
        } else {
            to
        };
        let mut h: Option<ErrorInterval> = None;
        let mut k = from;
        while k < split {
            // the rest of this chunk, read as one slice
            let (c, at) = (k / ERROR_CHUNK, k % ERROR_CHUNK);
            let upto = (split - c * ERROR_CHUNK).min(ERROR_CHUNK);
            for e in &v.hom_chunk(self.r, c, j)[at..upto] {
                h = Some(h.map_or(*e, |h| h.hull(e)));
            }
            k = (c + 1) * ERROR_CHUNK;
        }
        if split < to {
            for b in split / HOM_BLOCK..=(to - 1) / HOM_BLOCK {
                let e = v.hom_block(self.r, j, b);
                h = Some(h.map_or(e, |h| h.hull(&e)));
            }
        }
        h.expect("a span has at least one interval")
    }

    /// Joint `j`'s error bounds from `parts` over a span from `t0` to `t1`
    /// (s): the homogeneous hull inflated by the input part, the slack and
    /// the pulses of the joins before `t1` (each bounded from `t0` on).
    fn finish_error(
        &self,
        track: &Track<'_>,
        j: usize,
        parts: &ErrorParts,
        t0: f64,
        t1: f64,
    ) -> ErrorInterval {
        let jr = &self.ver.reach.joints[j];
        let by: [f64; DIRECTIONS] = std::array::from_fn(|d| {
            let mut s = parts.input[d];
            for p in track.pulses {
                if t1 < p.t_lo {
                    continue;
                }
                s += Interval::point(p.amp[j]) * Interval::point(jr.pulse(t0, p.t_hi, d));
            }
            s.hi()
        });
        parts.hom.inflate(by)
    }

    /// The error bounds of every joint over `span` (each
    /// [`CandidateCheck::error_parts`] finished) and their parts, for
    /// [`CandidateCheck::back_errors`].
    /// Per joint, the first `dof` entries (arrays on the stack: this runs for
    /// every span).
    fn span_errors(&self, track: &Track<'_>, span: &Span) -> SpanErrors {
        let v = self.ver;
        let n = v.model.dof();
        let last = span.k + span.count - 1;
        let (t0, t1) = (v.interval_times(span.k).0, v.interval_times(last).1);
        // element by element (a zero fill first would be a memset per span)
        let parts: [ErrorParts; MAX_DOF] = std::array::from_fn(|j| {
            if j < n {
                self.error_parts(track, j, span.k, span.count)
            } else {
                ErrorParts::ZERO
            }
        });
        let errs = std::array::from_fn(|j| {
            if j < n {
                self.finish_error(track, j, &parts[j], t0, t1)
            } else {
                ErrorInterval::ZERO
            }
        });
        SpanErrors { errs, parts, n }
    }

    /// The error bounds of every joint over the intervals
    /// `kb .. span.k + span.count` (`kb < span.k`) from the span's `parts`:
    /// bounds holding those of a span over them (the same last interval, so
    /// the same input part; the homogeneous part widened by the intervals
    /// before the span — for a longer span from the blocks of the whole
    /// range —, the pulses bounded from `kb` on).
    fn back_errors(
        &self,
        track: &Track<'_>,
        span: &Span,
        kb: usize,
        parts: &[ErrorParts],
    ) -> Vec<ErrorInterval> {
        let v = self.ver;
        let last = span.k + span.count - 1;
        let (tb, t1) = (v.interval_times(kb).0, v.interval_times(last).1);
        parts
            .iter()
            .enumerate()
            .map(|(j, p)| {
                // a longer span's bounds come from blocks: widen over the
                // whole range (blocks again); a single interval's stay exact
                let hom = if span.count > 1 {
                    self.hom_hull(j, kb, span.k + span.count)
                } else {
                    p.hom.hull(&self.hom_hull(j, kb, span.k))
                };
                let wide = ErrorParts {
                    hom,
                    input: p.input,
                };
                self.finish_error(track, j, &wide, tb, t1)
            })
            .collect()
    }

    /// Checks the `count` intervals from `k` of `track` as one span (the hull
    /// of their boxes: sound for each of them, looser), in the order of Def. 3:
    /// joint and velocity limits, the clearance to the human, the held
    /// torques; the sets when asked for. Stationarity is only decided for
    /// single intervals.
    fn check_span(
        &mut self,
        track: &Track<'_>,
        k: usize,
        count: usize,
        want: Want,
    ) -> Result<SpanOutcome, VerifyError> {
        self.r.check_deadline()?;
        let v = self.ver;
        let span = v.span(k, count);
        let se = self.span_errors(track, &span);
        let (errs, parts) = (&se.errs[..se.n], &se.parts[..se.n]);
        let (q_all, qd_all) = self.true_state(track, &span, errs);
        let (q, qd) = (&q_all[..se.n], &qd_all[..se.n]);
        let v_stat = v.config.stationary_speed;
        debug_assert!(
            !(count == 1 && span.t0 >= track.t_still && qd.iter().all(|x| x.mag() <= v_stat)),
            "stationary intervals are cut off by run()"
        );
        // the link sets are only needed against a human or for the output
        let lin = (want.sets || !self.r.v.human.curtains.is_empty()).then(|| self.link_sets(q));
        let clearance = lin
            .as_ref()
            .map_or(f64::INFINITY, |l| self.clearance(l, span.t1));
        let limit = self.limits(q, qd);
        let mut violation = limit.or_else(|| collision(clearance));
        // torques need the state inside the joint limits; a span with a
        // violation is bisected, and its torques are not needed
        let need_torque =
            want.torque && limit != Some(Reason::JointLimit) && (count == 1 || violation.is_none());
        let held = (need_torque || want.sets).then(|| {
            let kb = self.reach_back(&span);
            let back = (kb < span.k).then(|| self.back_errors(track, &span, kb, parts));
            self.held_inputs(track, &span, back.as_deref().unwrap_or(errs))
        });
        let mut torque = None;
        if let Some(held) = held.as_ref().filter(|_| need_torque) {
            let check = self.held_torque(held)?;
            violation = violation.or(check.violation);
            torque = check.tau;
        }
        let set = if want.sets {
            let held = held.as_ref().expect("computed for sets");
            let lin = lin.as_ref().expect("built for sets");
            Some(self.set_out(&span, (q, qd), torque.as_deref(), held, lin)?)
        } else {
            None
        };
        if let Some(l) = lin {
            self.lin = l.into_buffers();
        }
        let kept = (want.keep && violation.is_none()).then(|| Kept {
            span,
            parts: parts.to_vec(),
            errs: errs.to_vec(),
        });
        Ok(SpanOutcome {
            violation,
            clearance,
            torque,
            set,
            kept,
        })
    }

    /// The true state over `span`: `q ⊆ q_des([t]) ⊖ E_e`,
    /// `q̇ ⊆ q̇_des([t]) ⊖ E_ė` with the span's error bounds `errs`, one box per
    /// trajectory piece active in the span and their hull (positions and
    /// velocities are continuous, so the hull is sound over the joins); the
    /// first `dof` entries.
    fn true_state(
        &self,
        track: &Track<'_>,
        span: &Span,
        errs: &[ErrorInterval],
    ) -> ([Interval; MAX_DOF], [Interval; MAX_DOF]) {
        let n = self.ver.model.dof();
        let mut q = [Interval::ZERO; MAX_DOF];
        let mut qd = [Interval::ZERO; MAX_DOF];
        track
            .timeline
            .visit_piece_ranges(span.t0, span.t1, [true, true, false], |p, des| {
                for j in 0..n {
                    let (qj, qdj) = (des.q[j] - errs[j].e, des.qd[j] - errs[j].ed);
                    if p == 0 {
                        q[j] = qj;
                        qd[j] = qdj;
                    } else {
                        q[j] = q[j].hull(qj);
                        qd[j] = qd[j].hull(qdj);
                    }
                }
            });
        (q, qd)
    }

    /// The joint and velocity limits on the true-state boxes: the first one
    /// broken, joints first. Strict: the a priori argument (`W` over the
    /// joint limits, the bounds of `H⁻¹`) needs the state inside the open
    /// limits.
    fn limits(&self, q: &[Interval], qd: &[Interval]) -> Option<Reason> {
        let limits = self.ver.model.links.iter().map(|l| &l.limits);
        let joint_ok = q
            .iter()
            .zip(limits.clone())
            .all(|(x, l)| l.q_min < x.lo() && x.hi() < l.q_max);
        let speed_ok = qd.iter().zip(limits).all(|(x, l)| x.mag() < l.qd_max);
        if !joint_ok {
            Some(Reason::JointLimit)
        } else if !speed_ok {
            Some(Reason::VelocityLimit)
        } else {
            None
        }
    }

    /// The link enclosures (eq. 6) over the joint box `q`: every point of
    /// every link for every configuration in `q`.
    fn link_sets(&mut self, q: &[Interval]) -> Linearization<'a> {
        let v = self.ver;
        Linearization::with_buffers(&v.model, &v.geometry, q, std::mem::take(&mut self.lin))
    }

    /// The clearance of the link sets `lin` to the human until `t1` (light
    /// curtains, eq. 7), m: a lower bound of the distance, `≤ 0` or NaN when
    /// they may touch.
    fn clearance(&self, lin: &Linearization<'_>, t1: f64) -> f64 {
        self.r
            .v
            .human
            .clearance(t1, |dir, norm| lin.max_support(dir, norm))
    }

    /// The first interval the held inputs of `span` reach back to: the
    /// torque applied in `[t0, t1]` was computed at a sample in
    /// `[t0 − T_s, t1]` (whole intervals).
    fn reach_back(&self, span: &Span) -> usize {
        let v = self.ver;
        let ts = v.model.controller.sample_time;
        let back = if ts > 0.0 {
            (ts / v.config.time_step).ceil() as usize
        } else {
            0
        };
        span.k.saturating_sub(back)
    }

    /// The inputs the drive may hold during `span`. The torque applied in
    /// `[t0, t1]` was computed at a sample in `[t0 − T_s, t1]` from the
    /// measured state and the desired acceleration then: the error bounds
    /// `werrs` reach back one sample time (over the intervals from
    /// [`CandidateCheck::reach_back`] to the span's end), the true state is
    /// widened by the measurement noise, and `ν = q̈_des + feedback` is
    /// widened by the noise's share of the feedback (and the integrator's
    /// drift), per trajectory piece active then.
    fn held_inputs(&self, track: &Track<'_>, span: &Span, werrs: &[ErrorInterval]) -> HeldInputs {
        let v = self.ver;
        let n = v.model.dof();
        let ctl = &v.model.controller;
        let ts = ctl.sample_time;
        let (tb, _) = v.interval_times(self.reach_back(span));
        let ta = if ts > 0.0 {
            (span.t0 - ts).max(tb).max(0.0)
        } else {
            span.t0
        };
        let mut qs = vec![Interval::ZERO; n];
        let mut qds = vec![Interval::ZERO; n];
        let mut nus: Vec<Vec<Interval>> = Vec::with_capacity(2);
        track
            .timeline
            .visit_piece_ranges(ta, span.t1, [true; 3], |p, des| {
                let mut nu = Vec::with_capacity(n);
                for j in 0..n {
                    let qj = (des.q[j] - werrs[j].e).inflate(ctl.measurement_error.q[j]);
                    let qdj = (des.qd[j] - werrs[j].ed).inflate(ctl.measurement_error.qd[j]);
                    if p == 0 {
                        qs[j] = qj;
                        qds[j] = qdj;
                    } else {
                        qs[j] = qs[j].hull(qj);
                        qds[j] = qds[j].hull(qdj);
                    }
                    nu.push(des.qdd[j] + werrs[j].feedback.inflate(track.nu_noise[j]));
                }
                nus.push(nu);
            });
        HeldInputs {
            q: qs,
            qd: qds,
            nu: nus,
        }
    }

    /// The demanded torques of the held inputs and their check: the torque
    /// engine's bounds over the measured-state box with each piece's `ν`,
    /// hulled, against the torque limits. A measured state outside the
    /// table's joint range is a [`Reason::JointLimit`] (the robot is at its
    /// joint limit within the noise; every piece is still evaluated); any
    /// other engine error — two sound engines that disagree — is a bug: an
    /// internal error, never a verdict.
    fn held_torque(&mut self, held: &HeldInputs) -> Result<TorqueCheck, VerifyError> {
        let v = self.ver;
        let mut tau: Option<Vec<Interval>> = None;
        let mut out_of_grid = false;
        for nu in &held.nu {
            match v
                .torque
                .torque_bounds(&v.model, &mut self.data, &held.q, &held.qd, nu)
            {
                Ok(t) => {
                    tau = Some(match tau {
                        None => t,
                        Some(h) => h.iter().zip(&t).map(|(a, b)| a.hull(*b)).collect(),
                    })
                }
                Err(CellError::OutOfGrid { .. }) => out_of_grid = true,
                Err(e) => return Err(VerifyError::Internal(format!("torque bounds: {e}"))),
            }
        }
        Ok(match (tau, out_of_grid) {
            (Some(tau), false) => TorqueCheck {
                violation: self.torque_limit(&tau),
                tau: Some(tau),
            },
            _ => TorqueCheck {
                tau: None,
                violation: Some(Reason::JointLimit),
            },
        })
    }

    /// The torque check of the spans `run` kept (a run without torques that
    /// stopped in time), in time order, folded into `run`: `true` when every
    /// one is within the limits. The spans are those a run with torques
    /// would have checked when no torque fails (the tree bisects only where
    /// a check fails), so a `true` gives that run's result exactly; on a
    /// `false` the caller checks the run again with torques, which locates
    /// the violation.
    fn kept_torques(&mut self, track: &Track<'_>, run: &mut Run) -> Result<bool, VerifyError> {
        for kept in std::mem::take(&mut run.kept) {
            self.r.check_deadline()?;
            let span = &kept.span;
            let kb = self.reach_back(span);
            let back = (kb < span.k).then(|| self.back_errors(track, span, kb, &kept.parts));
            let held = self.held_inputs(track, span, back.as_deref().unwrap_or(&kept.errs));
            let check = self.held_torque(&held)?;
            if check.violation.is_some() {
                return Ok(false);
            }
            if let Some(t) = check.tau {
                run.add_torque(t);
            }
        }
        Ok(true)
    }

    /// The torque limits on the demanded torques `tau`: `|τ| ≤ τ_max` per joint.
    fn torque_limit(&self, tau: &[Interval]) -> Option<Reason> {
        let within = tau
            .iter()
            .zip(&self.ver.model.links)
            .all(|(t, l)| t.mag() <= l.limits.tau_max);
        (!within).then_some(Reason::TorqueLimit)
    }

    /// The sets of `span` for the output: the true-state boxes `(q, q̇)`, the
    /// demanded torques (when checked), the hull of the held `ν` and one
    /// zonotope per capsule of the link sets `lin`, in link order.
    fn set_out(
        &self,
        span: &Span,
        (q, qd): (&[Interval], &[Interval]),
        torque: Option<&[Interval]>,
        held: &HeldInputs,
        lin: &Linearization<'_>,
    ) -> Result<ReachableSet, VerifyError> {
        let nu = held.nu_hull(self.ver.model.dof());
        Ok(ReachableSet {
            t0: span.t0,
            t1: span.t1,
            q_lo: q.iter().map(|x| x.lo()).collect(),
            q_hi: q.iter().map(|x| x.hi()).collect(),
            qd_lo: qd.iter().map(|x| x.lo()).collect(),
            qd_hi: qd.iter().map(|x| x.hi()).collect(),
            tau_lo: torque.map(|t| t.iter().map(|x| x.lo()).collect()),
            tau_hi: torque.map(|t| t.iter().map(|x| x.hi()).collect()),
            nu_lo: nu.iter().map(|x| x.lo()).collect(),
            nu_hi: nu.iter().map(|x| x.hi()).collect(),
            links: lin
                .enclosures()
                .iter()
                .enumerate()
                .flat_map(|(link, e)| e.capsules.iter().map(move |c| (link, c)))
                .map(|(link, c)| {
                    c.zonotope()
                        .map(|z| LinkSet::new(link, &z))
                        .map_err(|e| VerifyError::Internal(format!("link set: {e}")))
                })
                .collect::<Result<_, _>>()?,
        })
    }

    /// Whether the robot is provably stationary over interval `k`: the desired
    /// motion is still (`t_k ≥ t_still`) and every joint speed is within
    /// `V_stationary` (only the velocity boxes are needed).
    fn stationary_at(&self, track: &Track<'_>, k: usize) -> bool {
        let v = self.ver;
        let (t0, t1) = v.interval_times(k);
        if t0 < track.t_still {
            return false;
        }
        let v_stat = v.config.stationary_speed;
        let n = v.model.dof().min(MAX_DOF);
        // each joint's error bound only once it is needed (the first moving
        // joint decides), from its block's bound first and from the
        // interval's own only where that is not still: the same answer
        // (the block's bound holds the interval's), mostly without the
        // interval's chunk
        let mut loose: [Option<Interval>; MAX_DOF] = [None; MAX_DOF];
        let mut exact: [Option<Interval>; MAX_DOF] = [None; MAX_DOF];
        let mut still = true;
        track
            .timeline
            .visit_piece_ranges(t0, t1, [false, true, false], |_, des| {
                still = still
                    && des.qd.iter().take(n).enumerate().all(|(j, &qd)| {
                        let e =
                            *loose[j].get_or_insert_with(|| self.error_in_block(track, j, k).ed);
                        (qd - e).mag() <= v_stat || {
                            let e =
                                *exact[j].get_or_insert_with(|| self.error_single(track, j, k).ed);
                            (qd - e).mag() <= v_stat
                        }
                    });
            });
        still
    }

    /// Checks intervals `from..to`, or up to the first stationary interval,
    /// and accumulates. Spans of [`VerifierConfig::window`] intervals are
    /// checked as one box first and bisected only where that fails, down to
    /// single intervals (so no verdict rests on a coarse check failing, and a
    /// violation is located at its first interval). With `want.sets` every
    /// interval is checked on its own.
    fn run(
        &mut self,
        track: &Track<'_>,
        from: usize,
        to: usize,
        want: Want,
    ) -> Result<Run, VerifyError> {
        let v = self.ver;
        let mut run = Run::new();
        // Def. 3 binds only until stationary: find the first stationary interval
        let k_still = if track.t_still.is_finite() {
            ((track.t_still / v.config.time_step).floor().max(0.0) as usize).max(from)
        } else {
            to
        };
        let window = if want.sets { 1 } else { v.config.window.max(1) };
        // the first stationary interval, looked for only once a window could
        // reach it (a run that fails before never needs it; the windows are
        // the same either way: none before this one can contain it)
        let mut end: Option<usize> = None;
        let mut k = from;
        loop {
            let limit = end.unwrap_or(to);
            if k >= limit {
                break;
            }
            if end.is_none() && k + window > k_still {
                end = Some(
                    (k_still..to)
                        .find(|&k| self.stationary_at(track, k))
                        .unwrap_or(to),
                );
                continue;
            }
            let w = window.min(limit - k);
            if !self.check_tree(track, k, w, want, &mut run)? {
                return Ok(run);
            }
            k += w;
        }
        let end = end.unwrap_or(to);
        if end < to {
            run.stationary_time = Some(v.interval_times(end).0);
        }
        Ok(run)
    }

    /// Checks `count` intervals from `k` by spans ([`first_failure`]) and
    /// folds every span that decides into `run` (those that pass, and the
    /// violation found on a single interval); `false` once a violation is
    /// recorded.
    fn check_tree(
        &mut self,
        track: &Track<'_>,
        k: usize,
        count: usize,
        want: Want,
        run: &mut Run,
    ) -> Result<bool, VerifyError> {
        let mut check = |k: usize, count: usize| -> Result<Option<Reason>, VerifyError> {
            let o = self.check_span(track, k, count, want)?;
            if o.violation.is_none() || count == 1 {
                run.add_clearance(o.clearance);
                if let Some(t) = o.torque {
                    run.add_torque(t);
                }
                if let Some(s) = o.set {
                    run.sets.push(s);
                }
                if let Some(kept) = o.kept {
                    run.kept.push(kept);
                }
            }
            Ok(o.violation)
        };
        Ok(match first_failure(k, count, None, &mut check)? {
            None => true,
            Some((k, reason)) => {
                run.violation = Some((reason, self.ver.interval_times(k).0));
                false
            }
        })
    }

    /// The first phase of `plan`: its trajectory, joins, motion and `W`, or
    /// the violation that ends the candidate at once.
    fn prefix(&self, plan: &CandidatePlan) -> Result<Result<Prefix, Run>, VerifyError> {
        let v = self.ver;
        let traj = match plan {
            CandidatePlan::Move(t) => self.r.v.committed.clone().then(t.clone()),
            CandidatePlan::Stop => self.r.v.committed.clone(),
        };
        let timeline = Timeline::new(traj)?;
        let mut joins = Joins::default();
        v.add_joins(&timeline, 0, &mut joins);
        let motion = v.motion(&timeline, 0);
        let (slack, pulses) = v.slack(&joins);
        let env = v.envelopes(self.r, &slack, &pulses);
        let d = match v.sampled.disturbance(&motion, &env, None) {
            Ok(d) => d,
            Err(_) => return Ok(Err(Run::failed(Reason::SamplingLimit, 0.0))),
        };
        let k_stop = v.first_interval_after(timeline.trajectory().total_duration());
        Ok(Ok(Prefix {
            timeline,
            joins,
            motion,
            w: d.w,
            nu_noise: d.nu_noise,
            k_stop,
        }))
    }

    /// Checks the prefix up to the stop (the desired motion is never still).
    fn head(&mut self, p: &Prefix, want: Want) -> Result<Run, VerifyError> {
        let v = self.ver;
        let (slack, pulses) = v.slack(&p.joins);
        let phases: Vec<InputPhases> = p.w.iter().map(|&w| InputPhases::constant(w)).collect();
        let track = Track {
            timeline: &p.timeline,
            slack: &slack,
            pulses: &pulses,
            phases: &phases,
            nu_noise: &p.nu_noise,
            t_still: f64::INFINITY,
        };
        self.run(&track, 0, p.k_stop, want)
    }

    /// The outcome of stopping with braking time `t_b` after the prefix.
    fn stop_run(
        &mut self,
        p: &Prefix,
        t_b: f64,
        want: Want,
    ) -> Result<(Run, Trajectory), VerifyError> {
        Ok(match self.plan_stop(p, t_b)? {
            Ok(plan) => (self.check_stop(p, &plan, want)?, plan.stop),
            Err(failed) => failed,
        })
    }

    /// The stop with braking time `t_b` after the prefix and the bounds its
    /// check needs (`W` for the stop phase, joins, slack), or the run that
    /// fails at once (no `W` certified for the stop).
    fn plan_stop(
        &self,
        p: &Prefix,
        t_b: f64,
    ) -> Result<Result<StopPlan, (Run, Trajectory)>, VerifyError> {
        let v = self.ver;
        let traj = p.timeline.trajectory();
        let end = traj.end_state()?;
        let t_s = traj.total_duration();
        let horizon = v.reach.steps as f64 * v.config.time_step;
        let dwell = (horizon - t_s - t_b).max(0.0) + 2.0 * v.config.time_step;
        let stop = stop_trajectory(&end.q, &end.qd, t_b, dwell)?;
        let mut full = traj.clone();
        full.append(&stop);
        let full = Timeline::new(full)?;
        // the prefix's joins, the join to the stop, the stop's own joins
        let mut joins = p.joins.clone();
        let seam = traj.pieces.len() - 1;
        v.add_joins(&full, seam, &mut joins);
        let (slack, pulses) = v.slack(&joins);
        let env = v.envelopes(self.r, &slack, &pulses);
        let motion = p.motion.max(&v.motion(&full, seam + 1));
        let d = match v.sampled.disturbance(&motion, &env, Some(&p.w)) {
            Ok(d) => d,
            Err(_) => {
                let t = v.interval_times(p.k_stop).0;
                return Ok(Err((Run::failed(Reason::SamplingLimit, t), stop)));
            }
        };
        // the desired motion is still from the end of the braking piece on
        let t_still = full.start(full.trajectory().pieces.len() - 1).hi();
        let phases =
            p.w.iter()
                .zip(&d.w)
                .map(|(&before, &after)| InputPhases {
                    before,
                    after,
                    split: t_s,
                })
                .collect();
        let nu_noise = d
            .nu_noise
            .iter()
            .zip(&p.nu_noise)
            .map(|(a, b)| a.max(*b))
            .collect();
        Ok(Ok(StopPlan {
            full,
            stop,
            slack,
            pulses,
            phases,
            nu_noise,
            t_still,
        }))
    }

    /// Checks the planned stop `plan` from the end of the prefix on.
    fn check_stop(&mut self, p: &Prefix, plan: &StopPlan, want: Want) -> Result<Run, VerifyError> {
        let v = self.ver;
        let track = stop_track(plan);
        let mut run = self.run(&track, p.k_stop, v.reach.steps, want)?;
        if run.violation.is_none() && run.stationary_time.is_none() {
            let t = v.interval_times(v.reach.steps - 1).0;
            run.violation = Some((Reason::NoStop, t));
        }
        Ok(run)
    }

    /// The stop with the longest braking time `t_b`, which usually stops in
    /// time: [`Longest::Final`] when it does (its check in full, with
    /// `want`), else [`Longest::Fails`] with the start of its first
    /// violating interval. Without sets, its torques are checked only once
    /// it is known to stop in time: most stops that fail do so by collision,
    /// and their torques are never needed. The outcome is that of checking
    /// it with torques at once: the same spans when no torque fails, and a
    /// check in full when one does.
    fn longest_stop(&mut self, p: &Prefix, t_b: f64, want: Want) -> Result<Longest, VerifyError> {
        let plan = if want.sets {
            None
        } else {
            match self.plan_stop(p, t_b)? {
                Ok(plan) => Some(plan),
                Err((run, _)) => return Ok(Longest::fails(&run)),
            }
        };
        if let Some(plan) = &plan {
            let keep = Want {
                torque: false,
                sets: false,
                keep: true,
            };
            let mut run = self.check_stop(p, plan, keep)?;
            if run.violation.is_some() {
                return Ok(Longest::fails(&run));
            }
            if self.kept_torques(&stop_track(plan), &mut run)? {
                return Ok(Longest::Final(run, plan.stop.clone()));
            }
        }
        // with sets, or a torque failed: the check in full
        let (full, stop) = match plan {
            Some(plan) => (self.check_stop(p, &plan, want)?, plan.stop),
            None => self.stop_run(p, t_b, want)?,
        };
        Ok(match full.violation {
            None => Longest::Final(full, stop),
            // torques failed first: does it stop in time at all? (known when
            // the check without torques ran: it did)
            Some((Reason::TorqueLimit, _)) => {
                let quick = Want {
                    torque: false,
                    sets: false,
                    keep: false,
                };
                let late = match want.sets {
                    true => self.stop_run(p, t_b, quick)?.0.violation,
                    false => None,
                };
                match late {
                    None => Longest::Final(full, stop),
                    Some((_, t)) => Longest::Fails(t),
                }
            }
            Some(_) => Longest::fails(&full),
        })
    }

    /// The verdict on one candidate.
    fn verdict(mut self, name: &str, plan: &CandidatePlan) -> Result<Verdict, VerifyError> {
        let v = self.ver;
        let include_sets = self.r.v.include_sets;
        let verdict = |run: Run, t_b: Option<f64>, stop: Option<Trajectory>| {
            let (safe, reason, violation_time) = match run.violation {
                None => (true, Reason::Ok, None),
                Some((reason, t)) => (false, reason, Some(t)),
            };
            Verdict {
                name: name.to_string(),
                safe,
                reason,
                violation_time,
                braking_time: t_b,
                stationary_time: if safe { run.stationary_time } else { None },
                clearance: (!run.clearance.is_nan() && run.clearance != f64::INFINITY)
                    .then_some(run.clearance),
                torque_bounds: run.torque.as_ref().map(|t| TorqueBounds {
                    lo: t.iter().map(|x| x.lo()).collect(),
                    hi: t.iter().map(|x| x.hi()).collect(),
                }),
                stop,
                // absent when not asked for or when no interval was checked
                sets: (include_sets && !run.sets.is_empty()).then_some(run.sets),
            }
        };
        let want_all = Want {
            torque: true,
            sets: include_sets,
            keep: false,
        };
        // the probes keep their spans (without sets): the chosen one's
        // torques are then checked on them, not on the stop checked again
        let probe = Want {
            torque: false,
            sets: false,
            keep: !include_sets,
        };
        let p = match self.prefix(plan)? {
            Ok(p) => p,
            Err(run) => return Ok(verdict(run, None, None)),
        };
        let mut head = self.head(&p, want_all)?;
        if head.violation.is_some() {
            return Ok(verdict(head, None, None));
        }
        let grid = &v.braking;
        let last = grid.len() - 1;
        let t_fail = match self.longest_stop(&p, grid[last], want_all)? {
            Longest::Final(full, stop) => {
                // safe, or it stops in time but its torques exceed the
                // limits: shorter stops brake harder (Fig. 4), unsafe
                head.merge(full);
                return Ok(verdict(head, Some(grid[last]), Some(stop)));
            }
            Longest::Fails(t) => t,
        };
        let t_s = p.timeline.trajectory().total_duration();
        let mut failed: Option<(Run, Trajectory, f64)> = None;
        // the latest probe that stopped in time, planned and checked: usually
        // the chosen one
        let mut in_time: Option<(usize, StopPlan, Run)> = None;
        let chosen = search_braking(grid, t_s, t_fail, |i| {
            let plan = match self.plan_stop(&p, grid[i])? {
                Ok(plan) => plan,
                Err((run, stop)) => {
                    let t = run.violation.map(|(_, t)| t);
                    failed = Some((run, stop, grid[i]));
                    return Ok(t);
                }
            };
            let run = self.check_stop(&p, &plan, probe)?;
            Ok::<_, VerifyError>(match run.violation {
                None => {
                    in_time = Some((i, plan, run));
                    None
                }
                Some((_, t)) => {
                    failed = Some((run, plan.stop, grid[i]));
                    Some(t)
                }
            })
        })?;
        let Some(chosen) = chosen else {
            // no braking time on the grid stops in time: report the shortest
            // tried (the longest, in full, when the grid has one time)
            let (run, stop, t_b) = match failed {
                Some(f) => f,
                None => {
                    let (run, stop) = self.stop_run(&p, grid[last], want_all)?;
                    (run, stop, grid[last])
                }
            };
            head.merge(run);
            return Ok(verdict(head, Some(t_b), Some(stop)));
        };
        // the chosen stop in full: its plan kept from the probe, and the
        // torques of the probe's spans — the same result as checking it again
        // with torques (the same spans when no torque fails; checked again
        // in full when one does, or with sets)
        let (tail, stop) = match in_time {
            Some((i, plan, mut run)) if i == chosen => {
                if probe.keep && self.kept_torques(&stop_track(&plan), &mut run)? {
                    (run, plan.stop)
                } else {
                    (self.check_stop(&p, &plan, want_all)?, plan.stop)
                }
            }
            _ => self.stop_run(&p, grid[chosen], want_all)?,
        };
        head.merge(tail);
        Ok(verdict(head, Some(grid[chosen]), Some(stop)))
    }
}

#[cfg(test)]
mod tests {
    use super::{Run, first_failure, search_braking};
    use crate::verify::Reason;

    /// A clearance that is not a number folds into the run as a collision.
    #[test]
    fn a_nan_clearance_is_a_collision() {
        let mut r = Run::new();
        r.add_clearance(0.3);
        r.add_clearance(f64::NAN);
        assert_eq!(r.clearance, f64::NEG_INFINITY);
        r.add_clearance(0.1);
        assert_eq!(r.clearance, f64::NEG_INFINITY);
    }

    /// Runs the search over `n` braking times (0.02 s apart, the stop
    /// starting at 0.1 s) where the stops with times `≤ best` are safe and the
    /// others fail when the human set reaches the robot, just after the best
    /// stop would have ended (a monotone case; `best = None`: none is safe,
    /// failing at 0.1 s).
    fn search(n: usize, best: Option<usize>) -> (Option<usize>, Vec<usize>) {
        let times: Vec<f64> = (0..n).map(|i| 0.02 * (i + 1) as f64).collect();
        let fail_at = best.map_or(0.1, |b| 0.1 + times[b] + 0.01);
        let mut probed = Vec::new();
        let r = search_braking::<()>(&times, 0.1, fail_at, |i| {
            probed.push(i);
            Ok(if best.is_some_and(|b| i <= b) {
                None
            } else {
                Some(fail_at)
            })
        })
        .unwrap();
        (r, probed)
    }

    #[test]
    fn finds_the_longest_safe_time_in_monotone_cases() {
        for n in [2, 3, 5, 25] {
            for best in 0..n - 1 {
                let (r, probed) = search(n, Some(best));
                assert_eq!(r, Some(best), "n={n} best={best}");
                assert!(!probed.contains(&(n - 1)), "the longest is the caller's");
                // the failure time points at the best: found at once, confirmed above
                assert!(probed.len() <= 2, "n={n} best={best}: {probed:?}");
            }
        }
        // a failure time that says nothing (the end of the horizon) still
        // finds it, galloping and bisecting
        let times: Vec<f64> = (0..25).map(|i| 0.02 * (i + 1) as f64).collect();
        for best in 0..24 {
            let mut probes = 0;
            let r = search_braking::<()>(&times, 0.1, f64::INFINITY, |i| {
                probes += 1;
                Ok(if i <= best { None } else { Some(f64::INFINITY) })
            })
            .unwrap();
            assert_eq!(r, Some(best));
            assert!(probes <= 12, "best={best}: {probes} probes");
        }
    }

    #[test]
    fn no_safe_time_gives_none() {
        for n in [1, 2, 7] {
            let (r, probed) = search(n, None);
            assert_eq!(r, None);
            assert!(probed.len() < n.max(1), "{probed:?}");
        }
    }

    #[test]
    fn a_single_point_grid_probes_nothing() {
        let (r, probed) = search(1, Some(0));
        assert_eq!(r, None);
        assert!(probed.is_empty());
        assert_eq!(
            search_braking::<()>(&[], 0.0, 1.0, |_| Ok(None)).unwrap(),
            None
        );
    }

    #[test]
    fn errors_propagate() {
        let r = search_braking(&[0.1, 0.2, 0.3], 0.0, 0.2, |_| Err("stop"));
        assert_eq!(r, Err("stop"));
    }

    /// The first failing interval and why ([`first_failure`]'s answer).
    type Found = Option<(usize, Reason)>;

    /// Spans over per-interval clearances `c` (m): a span fails by collision
    /// when its least clearance, less `inflation` per interval beyond the
    /// first (a coarse box is looser), is `≤ 0`. Returns what
    /// [`first_failure`] found over the whole range and the spans it checked.
    fn cover(c: &[f64], inflation: f64) -> (Found, Vec<(usize, usize)>) {
        let mut checked = Vec::new();
        let found = first_failure::<()>(0, c.len(), None, &mut |k, n| {
            checked.push((k, n));
            let least = c[k..k + n].iter().copied().fold(f64::INFINITY, f64::min);
            Ok((least - inflation * (n - 1) as f64 <= 0.0).then_some(Reason::Collision))
        })
        .unwrap();
        (found, checked)
    }

    /// Whatever the clearances, the interval found is the first that fails
    /// alone, and the spans that passed cover every interval before it:
    /// the proof the violation is the first.
    #[test]
    fn the_first_failure_is_the_first_interval_failing_alone() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..2000 {
            let n = 1 + (next() * 40.0) as usize;
            let c: Vec<f64> = (0..n).map(|_| next() * 1.2 - 0.1).collect();
            let inflation = [0.0, 0.001, 0.02][case % 3];
            let (found, checked) = cover(&c, inflation);
            let expected = c.iter().position(|&x| x <= 0.0);
            assert_eq!(found.map(|f| f.0), expected, "{c:?}");
            // the passing spans cover 0 .. expected (or everything)
            let upto = expected.unwrap_or(n);
            let mut covered = vec![false; n];
            for &(k, m) in &checked {
                let least = c[k..k + m].iter().copied().fold(f64::INFINITY, f64::min);
                if least - inflation * (m - 1) as f64 > 0.0 {
                    covered[k..k + m].iter_mut().for_each(|x| *x = true);
                }
            }
            assert!(covered[..upto].iter().all(|&x| x), "{c:?} {checked:?}");
        }
    }

    /// Towards a curtain (the clearance falls steadily and the collision is
    /// near the end of the window) the spans shrink towards it: one check per
    /// halving, where checking each right half first takes two.
    #[test]
    fn an_approaching_collision_takes_one_check_per_halving() {
        for at in [17, 24, 28, 30, 31] {
            let c: Vec<f64> = (0..32)
                .map(|i| 0.01 * (at as f64 - i as f64) - 0.001)
                .collect();
            let (found, checked) = cover(&c, 0.0001);
            assert_eq!(found, Some((at, Reason::Collision)), "{checked:?}");
            assert!(checked.len() <= 7, "collision at {at}: {checked:?}");
        }
    }

    /// Other failures are bisected plainly: a right half is checked whole
    /// first, so a failure the coarse box alone made costs three checks.
    #[test]
    fn other_failures_check_the_right_half_whole() {
        let mut checked = Vec::new();
        let found = first_failure::<()>(0, 32, None, &mut |k, n| {
            checked.push((k, n));
            Ok((n == 32).then_some(Reason::TorqueLimit))
        })
        .unwrap();
        assert_eq!(found, None);
        assert_eq!(checked, vec![(0, 32), (0, 16), (16, 16)]);
        // and a known failure splits the span without checking it
        checked.clear();
        let found = first_failure::<()>(0, 4, Some(Reason::Collision), &mut |k, n| {
            checked.push((k, n));
            Ok(None)
        })
        .unwrap();
        assert_eq!(found, None);
        assert_eq!(checked, vec![(0, 2), (2, 1), (3, 1)]);
    }

    #[test]
    fn span_check_errors_propagate() {
        let r = first_failure(0, 8, None, &mut |_, n| {
            if n < 8 {
                Err("deadline")
            } else {
                Ok(Some(Reason::Collision))
            }
        });
        assert_eq!(r, Err("deadline"));
    }
}
