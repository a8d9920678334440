//! The verifier: Def. 3 of the paper over every time interval from `t_k` until
//! the robot is stationary, for every candidate with its planned stop.
//!
//! Per request: the initial error box of every joint (measured state ± its
//! uncertainty against the committed trajectory's start). Per candidate (in
//! parallel on rayon): the desired trajectory `committed ++ candidate`, then a
//! category-2 stop from its end; the longest braking time on the grid that
//! stops in time (no collision, joint and velocity limits kept, stationary
//! within the horizon) is searched as in the paper's Fig. 4, then the demanded
//! torques are checked for it. Per time interval `[t_j, t_j+1]`:
//! * joint boxes `q ⊆ q_des([t]) ⊖ E_e`, `q̇ ⊆ q̇_des([t]) ⊖ E_ė` and the
//!   computed-torque input `ν ⊆ q̈_des([t]) ⊕ (Kp e + Kv ė + Ki ∫e)([t])`, from the
//!   precomputed error-dynamics sets ([`crate::reach::ErrorReach`]);
//! * stationary when `q̈_des = 0` on the interval and `|q̇| ≤ V_stationary`;
//! * otherwise: joint limits, velocity limits, the clearance to the human
//!   (light curtains, eq. 7) of the link enclosures (eq. 6), and torques.
//!
//! Any doubt is a failure: the verifier never answers *safe* without a proof.
//! Results do not depend on the number of threads.

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use rayon::prelude::*;

use super::config::VerifierConfig;
use super::validate::{CandidatePlan, Validated, ValidationError, validate};
use super::wire::{Reason, SetOut, TorqueBoundsOut, Verdict, VerifyRequest, VerifyResponse};
use crate::cells::{CellError, CellTable, TorqueEngine, w_bound};
use crate::interval::Interval;
use crate::reach::{
    CartesianModel, ErrorInterval, ErrorReach, InitialError, Linearization, ReachError,
};
use crate::robot::{Data, RobotModel};
use crate::trajectory::{
    BrakingGrid, Piece, Timeline, Trajectory, TrajectoryError, stop_trajectory,
};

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

/// The result of checking one time interval.
struct IntervalOutcome {
    violation: Option<Reason>,
    clearance: f64,
    torque: Option<Vec<Interval>>,
    set: Option<SetOut>,
}

/// What a run over a range of intervals found.
#[derive(Clone, Debug)]
struct Run {
    /// First violation and the start time of its interval.
    violation: Option<(Reason, f64)>,
    stationary_time: Option<f64>,
    clearance: f64,
    torque: Option<Vec<Interval>>,
    sets: Vec<SetOut>,
}

impl Run {
    fn new() -> Self {
        Run {
            violation: None,
            stationary_time: None,
            clearance: f64::INFINITY,
            torque: None,
            sets: Vec::new(),
        }
    }

    fn add_torque(&mut self, t: Vec<Interval>) {
        self.torque = Some(match self.torque.take() {
            None => t,
            Some(h) => h.iter().zip(&t).map(|(a, b)| a.hull(*b)).collect(),
        });
    }

    fn merge(&mut self, later: Run) {
        if self.violation.is_none() {
            self.violation = later.violation;
        }
        self.stationary_time = later.stationary_time;
        self.clearance = self.clearance.min(later.clearance);
        if let Some(t) = later.torque {
            self.add_torque(t);
        }
        self.sets.extend(later.sets);
    }
}

/// Intervals whose error bounds are computed together.
const ERROR_CHUNK: usize = 32;

/// Per-request context shared by the candidates.
struct Request {
    v: Validated,
    init: Vec<InitialError>,
    /// Error bounds per chunk of [`ERROR_CHUNK`] intervals (`[chunk][joint][i]`),
    /// computed once on first use.
    errors: Vec<OnceLock<Vec<Vec<ErrorInterval>>>>,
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

/// What a span check needs besides the span.
struct SpanCtx<'a> {
    r: &'a Request,
    timeline: &'a Timeline<'a>,
    t_still: f64,
    slack: &'a [[f64; 3]],
    want: Want,
}

/// Which checks a run performs.
#[derive(Clone, Copy)]
struct Want {
    torque: bool,
    sets: bool,
}

impl Verifier {
    /// Builds a verifier for `model` with disturbance bounds `w` (rad/s² per
    /// joint, `W = H⁻¹(Q_limits)·τ_ME`, from the cell table), a torque engine
    /// and settings.
    pub fn new(
        model: Arc<RobotModel>,
        w: &[f64],
        torque: TorqueEngine,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        let bad = |field: &str, message: String| VerifierSetupError::Config {
            field: field.to_string(),
            message,
        };
        let c = &config;
        if !(c.time_step.is_finite() && c.time_step > 0.0 && c.time_step <= 0.1) {
            return Err(bad(
                "time_step",
                format!("must be in (0, 0.1] s, got {}", c.time_step),
            ));
        }
        if !(c.max_horizon.is_finite() && c.max_horizon > c.time_step && c.max_horizon <= 60.0) {
            return Err(bad(
                "max_horizon",
                format!("must be in (time_step, 60] s, got {}", c.max_horizon),
            ));
        }
        if !(c.stationary_speed.is_finite() && c.stationary_speed > 0.0) {
            return Err(bad(
                "stationary_speed",
                format!("must be positive, got {}", c.stationary_speed),
            ));
        }
        if c.max_candidates == 0 {
            return Err(bad("max_candidates", "must be at least 1".into()));
        }
        let grid = BrakingGrid::new(c.braking.t_min, c.braking.t_max, c.braking.step)
            .map_err(|e| bad(&format!("braking.{}", e.field()), e.message()))?;
        let steps = (c.max_horizon / c.time_step).ceil() as usize + 1;
        let ctl = &model.controller;
        let reach = ErrorReach::new(&ctl.kp, &ctl.kv, &ctl.ki, w, c.time_step, steps)?;
        Ok(Verifier {
            geometry: CartesianModel::new(&model),
            model,
            braking: grid.times(),
            config,
            reach,
            torque,
        })
    }

    /// A verifier whose disturbance bound `W = H⁻¹(Q_limits)·τ_ME` comes from
    /// the cell table's `H⁻¹` enclosures, bounding torques with the table
    /// (`direct = false`) or by interval RNEA over the box (`direct = true`).
    pub fn with_table(
        model: Arc<RobotModel>,
        table: Arc<CellTable>,
        direct: bool,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        let w = w_bound(&table, &model)?;
        let engine = if direct {
            TorqueEngine::Direct
        } else {
            TorqueEngine::table(table, &model)?
        };
        Verifier::new(model, &w, engine, config)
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

    /// The disturbance bound `W` per joint, rad/s².
    pub fn disturbance(&self) -> Vec<f64> {
        self.reach.joints.iter().map(|j| j.w).collect()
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
        let init = (0..n)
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
        let request = Request {
            errors: (0..self.reach.steps.div_ceil(ERROR_CHUNK))
                .map(|_| OnceLock::new())
                .collect(),
            v,
            init,
            deadline,
            started,
        };
        request.check_deadline()?;
        let verdicts = request
            .v
            .candidates
            .par_iter()
            .map(|(name, plan)| self.candidate(&request, name, plan))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VerifyResponse {
            selected: verdicts.iter().position(|v| v.safe),
            verdicts,
            compute_us: started.elapsed().as_micros() as u64,
        })
    }

    /// The error bounds of joint `j` over interval `k`.
    fn error(&self, r: &Request, j: usize, k: usize) -> ErrorInterval {
        let chunk = r.errors[k / ERROR_CHUNK].get_or_init(|| {
            let first = (k / ERROR_CHUNK) * ERROR_CHUNK;
            let count = ERROR_CHUNK.min(self.reach.steps - first);
            self.reach
                .joints
                .iter()
                .zip(&r.init)
                .map(|(jr, x0)| {
                    let mut v = vec![
                        ErrorInterval {
                            e: Interval::ZERO,
                            ed: Interval::ZERO,
                            feedback: Interval::ZERO,
                        };
                        count
                    ];
                    jr.intervals(x0, first, &mut v);
                    v
                })
                .collect()
        });
        chunk[j][k % ERROR_CHUNK]
    }

    /// Start and end (s) of interval `k`, enclosing the exact `[kδ, (k+1)δ]`.
    fn interval_times(&self, k: usize) -> (f64, f64) {
        let dt = Interval::point(self.config.time_step);
        (
            (dt * Interval::point(k as f64)).lo().max(0.0),
            (dt * Interval::point((k + 1) as f64)).hi(),
        )
    }

    /// Checks the `count` intervals from `k` of the desired trajectory `traj`
    /// as one span (the hull of their boxes: sound for each of them, looser),
    /// stationary in its desired motion from `t_still` (s) on. Stationarity is
    /// only decided for single intervals.
    #[allow(clippy::too_many_arguments)]
    fn check_span(
        &self,
        r: &Request,
        data: &mut Data<Interval>,
        timeline: &Timeline<'_>,
        t_still: f64,
        slack: &[[f64; 3]],
        k: usize,
        count: usize,
        want: Want,
    ) -> Result<IntervalOutcome, VerifyError> {
        r.check_deadline()?;
        let n = self.model.dof();
        let (t0, _) = self.interval_times(k);
        let (_, t1) = self.interval_times(k + count - 1);
        // one box per trajectory piece active in the interval: positions and
        // velocities are continuous (their hull is kept), the acceleration —
        // hence ν — may jump at a join (a stop), so ν stays per piece
        let pieces = timeline.piece_ranges(t0, t1);
        let errs: Vec<ErrorInterval> = (0..n)
            .map(|j| {
                let mut h = self.error(r, j, k);
                for kk in k + 1..k + count {
                    let e = self.error(r, j, kk);
                    h.e = h.e.hull(e.e);
                    h.ed = h.ed.hull(e.ed);
                    h.feedback = h.feedback.hull(e.feedback);
                }
                h
            })
            .collect();
        let mut q = vec![Interval::ZERO; n];
        let mut qd = vec![Interval::ZERO; n];
        let mut nus: Vec<Vec<Interval>> = Vec::with_capacity(pieces.len());
        for (p, des) in pieces.iter().enumerate() {
            let mut nu = Vec::with_capacity(n);
            for j in 0..n {
                let e = errs[j].e.inflate(slack[j][0]);
                let ed = errs[j].ed.inflate(slack[j][1]);
                let fb = errs[j].feedback.inflate(slack[j][2]);
                let (qj, qdj) = (des.q[j] - e, des.qd[j] - ed);
                if p == 0 {
                    q[j] = qj;
                    qd[j] = qdj;
                } else {
                    q[j] = q[j].hull(qj);
                    qd[j] = qd[j].hull(qdj);
                }
                nu.push(des.qdd[j] + fb);
            }
            nus.push(nu);
        }
        let nu: Vec<Interval> = (0..n)
            .map(|j| {
                nus.iter()
                    .map(|v| v[j])
                    .reduce(Interval::hull)
                    .expect("a piece")
            })
            .collect();
        let v_stat = self.config.stationary_speed;
        let mut out = IntervalOutcome {
            violation: None,
            clearance: f64::INFINITY,
            torque: None,
            set: None,
        };
        debug_assert!(
            !(count == 1 && t0 >= t_still && qd.iter().all(|v| v.mag() <= v_stat)),
            "stationary intervals are cut off by run()"
        );
        let limits = self.model.links.iter().map(|l| &l.limits);
        let joint_ok = q
            .iter()
            .zip(limits.clone())
            .all(|(x, l)| l.q_min <= x.lo() && x.hi() <= l.q_max);
        let speed_ok = qd
            .iter()
            .zip(limits.clone())
            .all(|(v, l)| v.mag() <= l.qd_max);
        // the link sets are only needed against a human or for the output
        let lin = (want.sets || !r.v.human.curtains.is_empty())
            .then(|| Linearization::new(&self.model, &self.geometry, data, &q));
        if let Some(lin) = &lin {
            out.clearance =
                r.v.human
                    .clearance(t1, |dir, norm| lin.max_support(dir, norm));
        }
        if want.sets {
            out.set = Some(SetOut {
                t0,
                t1,
                q_lo: q.iter().map(|x| x.lo()).collect(),
                q_hi: q.iter().map(|x| x.hi()).collect(),
                qd_lo: qd.iter().map(|x| x.lo()).collect(),
                qd_hi: qd.iter().map(|x| x.hi()).collect(),
                tau_lo: None,
                tau_hi: None,
                nu_lo: nu.iter().map(|x| x.lo()).collect(),
                nu_hi: nu.iter().map(|x| x.hi()).collect(),
                links: lin
                    .as_ref()
                    .expect("built for sets")
                    .enclosures()
                    .iter()
                    .map(|e| {
                        e.zonotope()
                            .map(|z| (&z).into())
                            .map_err(|e| VerifyError::Internal(format!("link set: {e}")))
                    })
                    .collect::<Result<_, _>>()?,
            });
        }
        out.violation = if !joint_ok {
            Some(Reason::JointLimit)
        } else if !speed_ok {
            Some(Reason::VelocityLimit)
        } else if out.clearance <= 0.0 {
            Some(Reason::Collision)
        } else {
            None
        };
        // a failing span of several intervals is bisected and its outcome
        // dropped (check_tree): its torques are not needed
        if want.torque && joint_ok && (count == 1 || out.violation.is_none()) {
            let tau = nus
                .iter()
                .map(|nu| self.torque.torque_bounds(&self.model, data, &q, &qd, nu))
                .reduce(|a, b| {
                    let (a, b) = (a?, b?);
                    Ok(a.iter().zip(&b).map(|(x, y)| x.hull(*y)).collect())
                })
                .expect("a piece");
            match tau {
                Ok(tau) => {
                    let within = tau.iter().zip(limits).all(|(t, l)| t.mag() <= l.tau_max);
                    if !within && out.violation.is_none() {
                        out.violation = Some(Reason::TorqueLimit);
                    }
                    if let Some(set) = out.set.as_mut() {
                        set.tau_lo = Some(tau.iter().map(|x| x.lo()).collect());
                        set.tau_hi = Some(tau.iter().map(|x| x.hi()).collect());
                    }
                    out.torque = Some(tau);
                }
                Err(_) if out.violation.is_none() => out.violation = Some(Reason::JointLimit),
                Err(_) => {}
            }
        }
        Ok(out)
    }

    /// Whether the robot is provably stationary over interval `k`: the desired
    /// motion is still (`t_k ≥ t_still`) and every joint speed is within
    /// `V_stationary` (only the velocity boxes are needed).
    fn stationary_at(
        &self,
        r: &Request,
        timeline: &Timeline<'_>,
        t_still: f64,
        slack: &[[f64; 3]],
        k: usize,
    ) -> bool {
        let (t0, t1) = self.interval_times(k);
        if t0 < t_still {
            return false;
        }
        let v_stat = self.config.stationary_speed;
        timeline.piece_ranges(t0, t1).iter().all(|des| {
            (0..self.model.dof()).all(|j| {
                let ed = self.error(r, j, k).ed.inflate(slack[j][1]);
                (des.qd[j] - ed).mag() <= v_stat
            })
        })
    }

    /// Checks intervals `from..to`, or up to the first stationary interval,
    /// and accumulates. Spans of [`VerifierConfig::window`] intervals are
    /// checked as one box first and bisected only where that fails, down to
    /// single intervals (so no verdict rests on a coarse check failing, and a
    /// violation is located at its first interval). With `want.sets` every
    /// interval is checked on its own.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        r: &Request,
        data: &mut Data<Interval>,
        traj: &Trajectory,
        slack: &[[f64; 3]],
        t_still: f64,
        from: usize,
        to: usize,
        want: Want,
    ) -> Result<Run, VerifyError> {
        let timeline = Timeline::new(traj)?;
        let mut run = Run::new();
        // Def. 3 binds only until stationary: find the first stationary interval
        let dt = self.config.time_step;
        let k_still = if t_still.is_finite() {
            ((t_still / dt).floor().max(0.0) as usize).max(from)
        } else {
            to
        };
        let end = (k_still..to)
            .find(|&k| self.stationary_at(r, &timeline, t_still, slack, k))
            .unwrap_or(to);
        let window = if want.sets {
            1
        } else {
            self.config.window.max(1)
        };
        let ctx = SpanCtx {
            r,
            timeline: &timeline,
            t_still,
            slack,
            want,
        };
        let mut k = from;
        while k < end {
            let w = window.min(end - k);
            if !self.check_tree(&ctx, data, k, w, &mut run)? {
                return Ok(run);
            }
            k += w;
        }
        if end < to {
            run.stationary_time = Some(self.interval_times(end).0);
        }
        Ok(run)
    }

    /// Checks `count` intervals from `k` as one span, bisecting on failure;
    /// `false` once a violation is recorded in `run`.
    fn check_tree(
        &self,
        c: &SpanCtx<'_>,
        data: &mut Data<Interval>,
        k: usize,
        count: usize,
        run: &mut Run,
    ) -> Result<bool, VerifyError> {
        let o = self.check_span(c.r, data, c.timeline, c.t_still, c.slack, k, count, c.want)?;
        if o.violation.is_none() || count == 1 {
            run.clearance = run.clearance.min(o.clearance);
            if let Some(t) = o.torque {
                run.add_torque(t);
            }
            if let Some(s) = o.set {
                run.sets.push(s);
            }
            if let Some(reason) = o.violation {
                run.violation = Some((reason, self.interval_times(k).0));
                return Ok(false);
            }
            return Ok(true);
        }
        let left = count / 2;
        Ok(self.check_tree(c, data, k, left, run)?
            && self.check_tree(c, data, k + left, count - left, run)?)
    }

    /// Adds `|Δq| + |Δq̇|` per joint at the joins of `pieces` to `jumps`: the
    /// jumps of the desired position and velocity (within the continuity
    /// tolerance) that [`Verifier::join_slack`] turns into error-set inflation.
    fn add_join_jumps(&self, pieces: &[Piece], jumps: &mut [Interval]) {
        for w in pieces.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            for (j, acc) in jumps.iter_mut().enumerate() {
                let (Some(pa), Some(pb)) = (a.polynomial(j), b.polynomial(j)) else {
                    continue;
                };
                let t = Interval::point(a.duration);
                for order in 0..2 {
                    let end = pa.eval_derivative_interval(order, t);
                    let start = pb.eval_derivative_interval(order, Interval::ZERO);
                    *acc += Interval::point((end - start).mag());
                }
            }
        }
    }

    /// The join jumps of a whole trajectory (see [`Verifier::add_join_jumps`]).
    fn join_jumps(&self, traj: &Trajectory) -> Vec<Interval> {
        let mut jumps = vec![Interval::ZERO; self.model.dof()];
        self.add_join_jumps(&traj.pieces, &mut jumps);
        jumps
    }

    /// Error-set inflation per joint and direction (`e`, `ė`, feedback) that
    /// encloses the join jumps `jumps` (per joint, `Σ|Δq| + |Δq̇|`): a jump `Δ`
    /// of the error state moves a later bound by at most `jump_gain · Σ|Δ|`.
    fn join_slack(&self, jumps: &[Interval]) -> Vec<[f64; 3]> {
        self.reach
            .joints
            .iter()
            .zip(jumps)
            .map(|(jr, d)| {
                let d = d.hi();
                if d == 0.0 {
                    [0.0; 3]
                } else {
                    jr.jump_gain
                        .map(|g| (Interval::point(g) * Interval::point(d)).hi())
                }
            })
            .collect()
    }

    /// The outcome of stopping with braking time `t_b` after `prefix`, whose
    /// join jumps are `prefix_jumps`.
    #[allow(clippy::too_many_arguments)]
    fn stop_run(
        &self,
        r: &Request,
        data: &mut Data<Interval>,
        prefix: &Trajectory,
        prefix_jumps: &[Interval],
        k_from: usize,
        t_b: f64,
        want: Want,
    ) -> Result<(Run, Trajectory), VerifyError> {
        let end = prefix.end_state()?;
        let t_s = prefix.total_duration();
        let horizon = self.reach.steps as f64 * self.config.time_step;
        let dwell = (horizon - t_s - t_b).max(0.0) + 2.0 * self.config.time_step;
        let stop = stop_trajectory(&end.q, &end.qd, t_b, dwell)?;
        let mut full = prefix.clone();
        full.append(&stop);
        // the prefix's joins, the join to the stop, the stop's own joins
        let mut jumps = prefix_jumps.to_vec();
        let seam = prefix.pieces.len() - 1;
        self.add_join_jumps(&full.pieces[seam..], &mut jumps);
        let slack = self.join_slack(&jumps);
        // the desired motion is still from the end of the braking piece on
        let braking_end = full.pieces[..full.pieces.len() - 1]
            .iter()
            .map(|p| Interval::point(p.duration))
            .sum::<Interval>()
            .hi();
        let mut run = self.run(
            r,
            data,
            &full,
            &slack,
            braking_end,
            k_from,
            self.reach.steps,
            want,
        )?;
        if run.violation.is_none() && run.stationary_time.is_none() {
            let t = self.interval_times(self.reach.steps - 1).0;
            run.violation = Some((Reason::NoStop, t));
        }
        Ok((run, stop))
    }

    fn candidate(
        &self,
        r: &Request,
        name: &str,
        plan: &CandidatePlan,
    ) -> Result<Verdict, VerifyError> {
        let mut data = Data::<Interval>::new(&self.model);
        let prefix = match plan {
            CandidatePlan::Move(t) => r.v.committed.clone().then(t.clone()),
            CandidatePlan::Stop => r.v.committed.clone(),
        };
        let t_s = prefix.total_duration();
        // intervals entirely before the stop starts
        let k_prefix = ((t_s / self.config.time_step) * (1.0 - 1e-12)).floor() as usize;
        let want_all = Want {
            torque: true,
            sets: r.v.include_sets,
        };
        let far = f64::INFINITY; // the prefix's desired motion is never "still" for Def. 3
        let jumps = self.join_jumps(&prefix);
        let slack = self.join_slack(&jumps);
        let mut head = self.run(r, &mut data, &prefix, &slack, far, 0, k_prefix, want_all)?;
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
                clearance: run.clearance.is_finite().then_some(run.clearance),
                torque_bounds: run.torque.as_ref().map(|t| TorqueBoundsOut {
                    lo: t.iter().map(|x| x.lo()).collect(),
                    hi: t.iter().map(|x| x.hi()).collect(),
                }),
                stop,
                sets: r.v.include_sets.then_some(run.sets),
            }
        };
        if head.violation.is_some() || head.stationary_time.is_some() {
            // (the prefix cannot be stationary: t_still = inf)
            return Ok(verdict(head, None, None));
        }
        // Braking search (Fig. 4): the longest braking time that stops in time.
        let quick = Want {
            torque: false,
            sets: false,
        };
        let grid = &self.braking;
        let stops_in_time =
            |t_b: f64, data: &mut Data<Interval>| -> Result<(Run, Trajectory), VerifyError> {
                self.stop_run(r, data, &prefix, &jumps, k_prefix, t_b, quick)
            };
        let last = grid.len() - 1;
        // The longest braking time usually stops in time: check it with the
        // torques right away, which is then the final pass.
        let (full, stop) = self.stop_run(
            r, &mut data, &prefix, &jumps, k_prefix, grid[last], want_all,
        )?;
        // torques failed first: does it stop in time at all? (t_fail: when
        // the longest stop fails to stop in time)
        let t_fail = match full.violation {
            None => {
                head.merge(full);
                return Ok(verdict(head, Some(grid[last]), Some(stop)));
            }
            Some((Reason::TorqueLimit, _)) => stops_in_time(grid[last], &mut data)?
                .0
                .violation
                .map(|(_, t)| t),
            Some((_, t)) => Some(t),
        };
        let in_time = t_fail.is_none();
        if in_time {
            // the longest stops in time but its torques exceed the limits;
            // shorter stops brake harder (Fig. 4): unsafe
            head.merge(full);
            return Ok(verdict(head, Some(grid[last]), Some(stop)));
        }
        // Search below the longest. A stop that fails at time t_f suggests the
        // robot must be still before t_f, so the first probe is the longest
        // braking time ending before it; after a success the search gallops
        // upwards (+1, +2, +4 grid steps) and bisects once it has a failure
        // above — the best braking time is usually the first guess or the
        // next. (The
        // search only picks the candidate; the chosen stop is verified in full
        // below, so monotonicity in the braking time is a heuristic for speed,
        // not an assumption of soundness.)
        let t_s = prefix.total_duration();
        let mut t_fail = t_fail.unwrap_or(f64::INFINITY);
        let mut lo: Option<usize> = None;
        let mut hi = last;
        let mut failed: Option<(Run, Trajectory, f64)> = None;
        let mut gallop = 1;
        let mut bisecting = false;
        loop {
            let floor = lo.map_or(0, |l| l + 1);
            if floor >= hi {
                break;
            }
            let probe = match lo {
                None => grid[..hi]
                    .iter()
                    .rposition(|&tb| t_s + tb < t_fail)
                    .unwrap_or(0),
                Some(l) if !bisecting => l + gallop,
                Some(l) => (l + hi) / 2,
            }
            .clamp(floor, hi - 1);
            let (run, stop) = stops_in_time(grid[probe], &mut data)?;
            match run.violation {
                None => {
                    // +1 after the first success, then +2, +4, …
                    if lo.is_some() {
                        gallop *= 2;
                    }
                    lo = Some(probe);
                }
                Some((_, t)) => {
                    hi = probe;
                    t_fail = t;
                    failed = Some((run, stop, grid[probe]));
                    bisecting = lo.is_some();
                }
            }
        }
        let Some(chosen) = lo else {
            // no braking time on the grid stops in time: report the shortest tried
            let (run, stop, t_b) = failed.expect("a probe below the longest");
            head.merge(run);
            return Ok(verdict(head, Some(t_b), Some(stop)));
        };
        let (tail, stop) = self.stop_run(
            r,
            &mut data,
            &prefix,
            &jumps,
            k_prefix,
            grid[chosen],
            want_all,
        )?;
        head.merge(tail);
        Ok(verdict(head, Some(grid[chosen]), Some(stop)))
    }
}
