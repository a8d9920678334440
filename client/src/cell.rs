//! One trajectory of the closed loop (paper Sec. II, Fig. 2–3): the true
//! plant and its drive, the simulated person and light curtain, and the cell
//! controller that, every major cycle `t_k`,
//!
//! 1. cuts the *committed* motion `[t_k, t_k + Δ]` from the last verified
//!    path and hands exactly those polynomials to the drive;
//! 2. takes the drive's measurement at the sample `t_k` as the request's
//!    state, and the latched curtain as the human;
//! 3. plans the candidates from the committed end (follow, restore, reduce,
//!    stop) and asks the service — in one parallel request or one after the
//!    other until one is safe;
//! 4. lets the plant run to `t_k + Δ` and switches there to the first
//!    verified candidate plus its planned stop — only if the answer arrived
//!    within `Δ` — else keeps the last verified path, which ends stationary.
//!
//! Everything the verifier assumes is what this loop does (`docs/design.md`
//! §7): samples every `T_s` from a measurement inside the drive's error
//! bound, held torque, a disturbance inside `τ_ME`, a person slower than
//! `v_max` who is seen by the curtain `t_r` late, a latch until the reset.
//! The monitor checks what matters against the *true* robot and person: the
//! distance between the robot's capsules and the person's body while the
//! robot moves, the joint, speed and demanded-torque limits.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use reachguard::robot::{Data, RobotModel, forward_kinematics};
use reachguard::sim::{Disturbance, DisturbanceSource, Drive, Plant, Rng, Sensor};
use reachguard::trajectory::{PathState, Piece, Trajectory, TrajectoryError};
use reachguard::verify::{
    Candidate, Human, LightCurtain, MeasuredState, Options, Reason, Verdict, VerifyRequest,
};
use serde::Serialize;

use crate::curtain::Curtain;
use crate::faults::FaultHook;
use crate::geometry::Capsule;
use crate::link::{Answer, Link};
use crate::person::{Script, body};
use crate::planner::{
    Master, Proposal, SpeedLimits, at_rest, candidates, quintic_peaks, replan_duration,
};
use crate::scenario::{Order, RunSettings, Scenario};

/// The shortest replanned master, s.
const REPLAN_MIN: f64 = 0.3;

/// Major cycles without an answer after which a robot at rest is braked and
/// its drive powered off (a category 1 stop).
pub const WATCHDOG_CYCLES: usize = 3;

/// One trajectory to drive.
#[derive(Clone, Debug)]
pub struct TrajectorySpec {
    /// Name for reports (`pair a→b`).
    pub name: String,
    /// Start, rad.
    pub start: Vec<f64>,
    /// Goal, rad.
    pub goal: Vec<f64>,
    /// The master's duration, s.
    pub duration: f64,
    /// The person.
    pub script: Script,
    /// Seed of the disturbance and noise.
    pub seed: u64,
}

impl TrajectorySpec {
    /// The scenario's trajectories: for each pair `a → b`, then `b → a`, with
    /// the pair's two person scripts; named `"{pair} a→b"` / `"{pair} b→a"`,
    /// seeded from the scenario's seed (the same in every run).
    pub fn all(s: &Scenario) -> Vec<TrajectorySpec> {
        let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<f64>>();
        let mut out = Vec::new();
        for (i, p) in s.pair.iter().enumerate() {
            let (a, b) = (rad(&p.a_deg), rad(&p.b_deg));
            for (dir, (from, to, label)) in [(a.clone(), b.clone(), "a→b"), (b, a, "b→a")]
                .into_iter()
                .enumerate()
            {
                let script = s.script(&p.scripts[dir]).expect("validated").clone();
                out.push(TrajectorySpec {
                    name: format!("{} {label}", p.name),
                    start: from,
                    goal: to,
                    duration: p.duration,
                    script,
                    seed: s.seed.wrapping_add((2 * i + dir) as u64),
                });
            }
        }
        out
    }
}

/// What the loop may use and must respect.
pub struct CellSetup<'a> {
    /// The scenario (plant, cell settings).
    pub scenario: &'a Scenario,
    /// The run (cycle, candidates, order).
    pub run: &'a RunSettings,
    /// The drive's (nominal) robot model: the robot file the service runs.
    pub model: Arc<RobotModel>,
    /// The verifier's stationary speed, rad/s (`verifier.stationary_speed`).
    pub stationary_speed: f64,
    /// The longest a trajectory may take before it counts as not completed,
    /// as a multiple of its nominal duration, plus `patience_s`.
    pub patience_factor: f64,
    /// See `patience_factor`, s.
    pub patience_s: f64,
    /// Keep a trace for plots.
    pub trace: bool,
}

/// One major cycle, for the report and the plots.
#[derive(Clone, Debug, Serialize)]
pub struct CycleRecord {
    /// `t_k`, s after the trajectory's start.
    pub t: f64,
    /// What the robot does from `t_k + Δ`: the chosen candidate's name,
    /// or `keep` (nothing verified: the last verified path goes on).
    pub chosen: String,
    /// The path speed of the chosen candidate's end (0 when off the path).
    pub speed: f64,
    /// Service time of the cycle's requests, µs.
    pub service_us: u64,
    /// Round trip of the cycle's requests, µs.
    pub round_trip_us: u64,
    /// The verdict's clearance of the chosen candidate, m.
    pub clearance: Option<f64>,
    /// Why the first choice was refused (its reason), when it was.
    pub first_refused: Option<String>,
    /// The latched curtain time sent, s.
    pub since_interrupted: Option<f64>,
}

/// One drive sample, for the plots.
#[derive(Clone, Debug, Serialize)]
pub struct SampleRecord {
    /// Time, s.
    pub t: f64,
    /// True joint positions, rad.
    pub q: Vec<f64>,
    /// Desired joint positions, rad.
    pub q_des: Vec<f64>,
    /// Least distance robot–person, m.
    pub distance: f64,
    /// The person's nearest depth along the first curtain's normal, m.
    pub person_depth: f64,
}

/// What one trajectory did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TrajectoryReport {
    /// Name.
    pub name: String,
    /// The person's script.
    pub script: String,
    /// Nominal duration, s.
    pub nominal: f64,
    /// Time to the goal, s (`None`: not completed).
    pub duration: Option<f64>,
    /// Major cycles run.
    pub cycles: usize,
    /// Cycles where only the stop was safe (and was chosen).
    pub stop_only: usize,
    /// Cycles where nothing was verified in time (the last path went on).
    pub kept: usize,
    /// Cycles spent braking on the verified stop (nothing asked).
    pub braking: usize,
    /// Answers that came too late.
    pub late: usize,
    /// Error answers and broken streams.
    pub errors: BTreeMap<String, usize>,
    /// Stops from motion by cause (the first choice's verdict reason, or
    /// `late` / `error` / `down`).
    pub stops: BTreeMap<String, usize>,
    /// Cycles at rest whose motion was refused, by cause.
    pub held: BTreeMap<String, usize>,
    /// Unsafe verdicts by candidate and reason (`follow: collision`).
    pub refused: BTreeMap<String, usize>,
    /// Contacts of the true robot and person while the robot moved.
    pub contacts_moving: usize,
    /// Least true distance robot–person while the robot moved, m.
    pub min_clearance_moving: f64,
    /// Plant steps where a joint was outside its position limits.
    pub joint_limit_violations: usize,
    /// Plant steps where a joint exceeded its speed limit.
    pub velocity_limit_violations: usize,
    /// Largest `|τ_j| / τ_limit,j` the drive demanded.
    pub max_torque_share: f64,
    /// Largest `|d_eq,j| / τ_ME,j` (1 or less: the verifier's model error
    /// assumption held; measured only with parametric error).
    pub max_model_error_share: f64,
    /// Service time per major step that asked, µs.
    pub service_us: Vec<u64>,
    /// Round trip per major step that asked, µs.
    pub round_trip_us: Vec<u64>,
    /// Curtain interruptions.
    pub interruptions: usize,
    /// Curtain resets.
    pub resets: usize,
    /// Master replans after stops.
    pub replans: usize,
    /// Faults injected, by kind.
    pub faults: BTreeMap<String, usize>,
    /// Category 1 stops (watchdog: no answers, robot at rest, power off).
    pub cat1_stops: usize,
    /// Time spent with the brakes engaged, s.
    pub braked_s: f64,
    /// Time some curtain's interruption was latched (reported, not yet
    /// reset), s: the robot must stop for it (ISO 10218-1), whatever the
    /// verifier proves.
    pub latched_s: f64,
    /// Per cycle (with `trace`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cycle_trace: Vec<CycleRecord>,
    /// Per drive sample (with `trace`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sample_trace: Vec<SampleRecord>,
    /// The closest call (with `trace`): the request of the cycle whose
    /// chosen verdict had the least clearance, to ask again for the sets.
    #[serde(skip)]
    pub closest: Option<ClosestCall>,
}

/// The request of the cycle with the least clearance.
#[derive(Clone, Debug)]
pub struct ClosestCall {
    /// `t_k`, s after the trajectory's start.
    pub t: f64,
    /// The chosen verdict's clearance, m.
    pub clearance: f64,
    /// The request as sent.
    pub request: VerifyRequest,
}

/// Why a trajectory could not be simulated (not a verdict: a broken set-up).
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The run's cycle is not a whole number of drive samples.
    #[error(
        "run {run}: cycle {cycle} s is not a whole number of the drive's sample time {sample} s"
    )]
    Cycle {
        /// Run name.
        run: String,
        /// Its cycle, s.
        cycle: f64,
        /// The drive's, s.
        sample: f64,
    },
    /// Planning failed.
    #[error("{0}")]
    Trajectory(#[from] TrajectoryError),
    /// The sensor does not fit the drive's error bound.
    #[error("{0}")]
    Sensor(#[from] reachguard::sim::SensorError),
    /// The plant's dynamics failed.
    #[error("the plant's dynamics: {0}")]
    Dynamics(#[from] reachguard::robot::DynamicsError),
}

/// What the service said about one cycle's candidates.
#[derive(Default)]
struct Decision {
    /// The chosen proposal and its verdict.
    chosen: Option<(usize, Verdict)>,
    /// The first choice's verdict reason (or the transport outcome).
    first_cause: Option<String>,
    service_us: u64,
    round_trip_us: u64,
    late: bool,
    error: Option<String>,
    /// `(candidate, reason)` of every verdict that was not safe.
    refused: Vec<(String, String)>,
}

fn request(
    state: &(Vec<f64>, Vec<f64>),
    integral: Option<Vec<f64>>,
    committed: &Trajectory,
    proposals: &[&Proposal],
    human: &Human,
) -> VerifyRequest {
    VerifyRequest {
        state: MeasuredState {
            q: state.0.clone(),
            qd: state.1.clone(),
            integral,
        },
        state_uncertainty: None,
        committed: committed.clone(),
        candidates: proposals
            .iter()
            .map(|p| Candidate {
                name: p.name.clone(),
                trajectory: p.trajectory.clone(),
                stop: p.trajectory.is_none(),
            })
            .collect(),
        human: human.clone(),
        options: Options {
            include_sets: false,
        },
    }
}

fn reason_name(r: Reason) -> String {
    serde_json::to_value(r)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{r:?}"))
}

/// Asks for the proposals in `order`, within `budget` in all.
fn decide(
    link: &mut Link,
    order: Order,
    budget: Duration,
    make: &dyn Fn(&[&Proposal]) -> VerifyRequest,
    proposals: &[Proposal],
) -> Decision {
    let mut d = Decision::default();
    let groups: Vec<Vec<usize>> = match order {
        Order::Parallel => vec![(0..proposals.len()).collect()],
        Order::Sequential => (0..proposals.len()).map(|i| vec![i]).collect(),
    };
    let mut left = budget;
    for group in groups {
        let asked: Vec<&Proposal> = group.iter().map(|&i| &proposals[i]).collect();
        let answer = link.verify(&make(&asked), left);
        match answer {
            Answer::Verdicts {
                response,
                round_trip,
            } => {
                d.service_us += response.compute_us;
                d.round_trip_us += round_trip.as_micros() as u64;
                if d.first_cause.is_none() {
                    d.first_cause = response.verdicts.first().map(|v| reason_name(v.reason));
                }
                left = left.saturating_sub(round_trip);
                for v in response.verdicts.iter().filter(|v| !v.safe) {
                    d.refused.push((v.name.clone(), reason_name(v.reason)));
                }
                if let Some(s) = response.selected {
                    let v = response
                        .verdicts
                        .into_iter()
                        .nth(s)
                        .expect("checked by the conversion");
                    d.chosen = Some((group[s], v));
                    return d;
                }
            }
            Answer::Late => {
                d.late = true;
                d.first_cause.get_or_insert_with(|| "late".into());
                d.round_trip_us += left.as_micros() as u64;
                return d;
            }
            Answer::Refused { code, message } => {
                d.error = Some(format!("{code}: {message}"));
                d.first_cause.get_or_insert_with(|| "error".into());
                return d;
            }
            Answer::Down { message } => {
                d.error = Some(format!("down: {message}"));
                d.first_cause.get_or_insert_with(|| "down".into());
                return d;
            }
        }
    }
    d
}

/// Cuts `[off, off + len]` from `path` (s), extending a path that ends
/// stationary with a still piece; returns the cut and the rest after it.
fn split(
    path: &Trajectory,
    off: f64,
    len: f64,
) -> Result<(Trajectory, Trajectory), TrajectoryError> {
    let total = path.total_duration();
    let mut p = path.clone();
    if off + len + 1.0 > total {
        let end = path.end_state()?;
        p = p.then(Trajectory::single(Piece::constant(
            off + len + 5.0 - total,
            &end.q,
        )?));
    }
    let total = p.total_duration();
    Ok((p.slice(off, off + len)?, p.slice(off + len, total)?))
}

/// The state of one trajectory's closed loop: the physical side (plant,
/// drive, disturbance, person, curtains), the cell controller's (verified
/// path, master, path state, watchdog) and the report it fills.
struct Cell<'s> {
    setup: &'s CellSetup<'s>,
    spec: &'s TrajectorySpec,
    /// Drive samples per major cycle.
    per_cycle: usize,
    /// Plant steps per drive sample, and their length (s).
    sub: usize,
    h: f64,
    noise_rng: Rng,
    dist_rng: Rng,
    dist: DisturbanceSource,
    nominal_data: Data<f64>,
    fk_data: Data<f64>,
    /// The last verified path and its absolute start (s).
    verified: Trajectory,
    verified_start: f64,
    drive: Drive,
    plant: Plant,
    curtains: Vec<Curtain>,
    /// The first curtain's normal (the person walks along it).
    normal: [f64; 3],
    /// The original master's fastest joint: peak speed and acceleration.
    peaks: (f64, f64),
    master: Option<Master>,
    /// Where the committed motion ends on the master (`None`: off it).
    at: Option<PathState>,
    speeds: SpeedLimits,
    in_contact: bool,
    unanswered: usize,
    brakes: bool,
    report: TrajectoryReport,
}

/// One major cycle's plan: the committed motion, the request's inputs and
/// the proposals.
struct CyclePlan {
    committed: Trajectory,
    end: reachguard::trajectory::JointState,
    measured: (Vec<f64>, Vec<f64>),
    integral: Option<Vec<f64>>,
    human: Human,
    since: Vec<Option<f64>>,
    /// Off the path and still braking: nothing is asked.
    braking: bool,
    proposals: Vec<Proposal>,
}

impl<'s> Cell<'s> {
    fn new(setup: &'s CellSetup<'s>, spec: &'s TrajectorySpec) -> Result<Self, CellError> {
        let model = &setup.model;
        let scenario = setup.scenario;
        let run = setup.run;
        let n = model.dof();
        let ctl = &model.controller;
        let ts = ctl.sample_time;
        let per_cycle = (run.cycle / ts).round() as usize;
        if per_cycle == 0 || (per_cycle as f64 * ts - run.cycle).abs() > 1e-9 {
            return Err(CellError::Cycle {
                run: run.name.clone(),
                cycle: run.cycle,
                sample: ts,
            });
        }
        let sub = ((ts / scenario.plant.step).round() as usize).max(1);
        let mut rng = Rng::new(spec.seed);
        let noise_rng = rng.fork();
        let mut dist_rng = rng.fork();
        let plant_model = if scenario.plant.parametric_error > 0.0 {
            Arc::new(reachguard::sim::perturbed(
                model,
                scenario.plant.parametric_error,
                &mut rng,
            ))
        } else {
            model.clone()
        };
        let sensor = Sensor::new(
            scenario.plant.noise,
            vec![scenario.plant.encoder_resolution; n],
            ctl.measurement_error.clone(),
        )?;
        let dist =
            DisturbanceSource::new(scenario.plant.disturbance, &ctl.model_error, &mut dist_rng);
        let verified = Trajectory::single(Piece::constant(2.0, &spec.start)?);
        let curtains = scenario
            .cell
            .curtains
            .iter()
            .map(|c| {
                Curtain::new(
                    c.normal,
                    c.offset,
                    scenario.cell.response_time,
                    scenario.cell.reset_after,
                )
            })
            .collect();
        Ok(Cell {
            setup,
            spec,
            per_cycle,
            sub,
            h: ts / sub as f64,
            noise_rng,
            dist_rng,
            dist,
            nominal_data: Data::new(model),
            fk_data: Data::new(model),
            drive: Drive::new(model.clone(), sensor, verified.clone(), 0.0),
            verified,
            verified_start: 0.0,
            plant: Plant::new(plant_model, &spec.start, &vec![0.0; n]),
            curtains,
            normal: scenario.cell.curtains[0].normal,
            peaks: quintic_peaks(&spec.start, &spec.goal, spec.duration),
            master: None,
            at: None,
            speeds: SpeedLimits {
                min_speed: run.min_speed,
                restore_step: run.restore_step,
            },
            in_contact: false,
            unanswered: 0,
            brakes: false,
            report: TrajectoryReport {
                name: spec.name.clone(),
                script: spec.script.name.clone(),
                nominal: spec.duration,
                min_clearance_moving: f64::INFINITY,
                ..Default::default()
            },
        })
    }

    /// `t_k` of cycle `k`, s.
    fn cycle_start(&self, k: usize) -> f64 {
        (k * self.per_cycle) as f64 * self.setup.model.controller.sample_time
    }

    /// The monitor at time `t`: the person and the curtains, the true
    /// robot–person distance and contacts while moving, the limits. Returns
    /// the distance and the person's nearest depth along the curtain normal.
    fn observe(&mut self, t: f64) -> (f64, f64) {
        let model = &self.setup.model;
        let script = &self.spec.script;
        let person = body(&script.pose(t), script.lateral, self.normal);
        for c in self.curtains.iter_mut() {
            c.observe(t, &person);
        }
        let frames = forward_kinematics(model, &mut self.fk_data, &self.plant.q);
        let mut dmin = f64::INFINITY;
        for (k, link) in model.links.iter().enumerate() {
            for cap in &link.collision {
                let robot = Capsule {
                    a: frames[k].apply(cap.a),
                    b: frames[k].apply(cap.b),
                    radius: cap.radius,
                };
                for part in &person {
                    dmin = dmin.min(robot.distance(part));
                }
            }
        }
        let report = &mut self.report;
        let plant = &self.plant;
        let moving = !(at_rest(&self.drive.desired_state(t))
            && plant
                .qd
                .iter()
                .all(|v| v.abs() <= self.setup.stationary_speed));
        if moving {
            report.min_clearance_moving = report.min_clearance_moving.min(dmin);
            if dmin < 0.0 && !self.in_contact {
                report.contacts_moving += 1;
            }
            self.in_contact = dmin < 0.0;
        } else {
            self.in_contact = false;
        }
        for (j, l) in model.links.iter().enumerate() {
            if plant.q[j] < l.limits.q_min || plant.q[j] > l.limits.q_max {
                report.joint_limit_violations += 1;
            }
            if plant.qd[j].abs() > l.limits.qd_max {
                report.velocity_limit_violations += 1;
            }
        }
        let depth = person
            .iter()
            .map(|c| c.min_along(self.normal))
            .fold(f64::INFINITY, f64::min);
        (dmin, depth)
    }

    /// Steps 1–3 at `t_k`: the committed motion handed to the drive as sent,
    /// the sample at `t_k` as the request's state, the master (replanned at
    /// rest) and the proposals.
    fn plan(&mut self, t_k: f64) -> Result<CyclePlan, CellError> {
        let run = self.setup.run;
        let spec = self.spec;
        let (committed, rest) = split(&self.verified, t_k - self.verified_start, run.cycle)?;
        self.verified = committed.clone().then(rest);
        self.verified_start = t_k;
        self.drive.command(self.verified.clone(), t_k);
        let (q, qd) = (self.plant.q.clone(), self.plant.qd.clone());
        self.drive.sample(t_k, &q, &qd, &mut self.noise_rng);
        let measured = (
            self.drive.measured().0.to_vec(),
            self.drive.measured().1.to_vec(),
        );
        let integral = (self.setup.model.controller.law == reachguard::robot::ControlLaw::Pid)
            .then(|| self.drive.integral_used().to_vec());
        let end = committed.end_state()?;
        if self.at.is_none() && at_rest(&end) {
            let far = end
                .q
                .iter()
                .zip(&spec.goal)
                .any(|(a, b)| (a - b).abs() > 1e-9);
            // a master from here, unless the current one already starts here
            // (waiting at rest for the person to leave)
            let same = self.master.as_ref().is_some_and(|m| m.start == end.q);
            if far && !same {
                let duration = if self.master.is_none() {
                    spec.duration
                } else {
                    self.report.replans += 1;
                    let (v, a) = self.peaks;
                    replan_duration(&end.q, &spec.goal, v, a, REPLAN_MIN)
                };
                self.master = Some(Master::new(&end.q, &spec.goal, duration)?);
            }
            if far {
                self.at = Some(PathState::nominal(0.0));
            }
        }
        // off the path and still braking: the verified path already ends
        // stationary and stays proven, so there is nothing to ask (a fresh
        // stop every cycle would only brake ever more gently)
        let braking = self.at.is_none() && !at_rest(&end);
        let proposals = match (&self.master, braking) {
            (_, true) => Vec::new(),
            (Some(m), false) => candidates(m, self.at, &run.candidates, run.cycle, self.speeds)?,
            (None, false) => candidates(
                &Master::new(&end.q, &spec.goal, 1.0)?,
                None,
                &run.candidates,
                run.cycle,
                self.speeds,
            )?,
        };
        let since: Vec<Option<f64>> = self
            .curtains
            .iter()
            .map(|c| c.since_interrupted(t_k))
            .collect();
        let cell = &self.setup.scenario.cell;
        let human = Human {
            light_curtains: self
                .curtains
                .iter()
                .zip(&since)
                .map(|(c, s)| LightCurtain {
                    normal: c.normal,
                    offset: c.offset,
                    since_interrupted: *s,
                })
                .collect(),
            v_max: Some(cell.v_max),
            response_time: Some(cell.response_time),
        };
        Ok(CyclePlan {
            committed,
            end,
            measured,
            integral,
            human,
            since,
            braking,
            proposals,
        })
    }

    /// Step 3b: asks the service (or nothing while braking) and tallies the
    /// answer; the watchdog.
    fn ask(&mut self, t_k: f64, plan: &CyclePlan, link: &mut Link) -> Decision {
        let run = self.setup.run;
        let report = &mut self.report;
        report.cycles += 1;
        let proposals = &plan.proposals;
        let decision = if proposals.is_empty() {
            report.braking += 1;
            Decision::default()
        } else {
            let make = |asked: &[&Proposal]| {
                request(
                    &plan.measured,
                    plan.integral.clone(),
                    &plan.committed,
                    asked,
                    &plan.human,
                )
            };
            let budget = Duration::from_secs_f64(run.cycle);
            let d = decide(link, run.order, budget, &make, proposals);
            if self.setup.trace
                && let Some((_, v)) = &d.chosen
                && let Some(c) = v.clearance
                && report.closest.as_ref().is_none_or(|x| c < x.clearance)
                && proposals.len() > 1
            {
                let all: Vec<&Proposal> = proposals.iter().collect();
                report.closest = Some(ClosestCall {
                    t: t_k,
                    clearance: c,
                    request: make(&all),
                });
            }
            report.service_us.push(d.service_us);
            report.round_trip_us.push(d.round_trip_us);
            d
        };
        if decision.late {
            report.late += 1;
        }
        // the watchdog: a cell whose safety layer stops answering lets the
        // robot finish its verified stop, then removes drive power with the
        // brakes engaged (a category 1 stop); power returns with the answers
        let asked = !proposals.is_empty();
        if asked && (decision.late || decision.error.is_some()) {
            self.unanswered += 1;
        } else if asked {
            self.unanswered = 0;
            self.brakes = false;
        }
        if !self.brakes
            && self.unanswered >= WATCHDOG_CYCLES
            && at_rest(&plan.end)
            && self
                .plant
                .qd
                .iter()
                .all(|v| v.abs() <= self.setup.stationary_speed)
        {
            self.brakes = true;
            report.cat1_stops += 1;
        }
        for (name, reason) in &decision.refused {
            *report
                .refused
                .entry(format!("{name}: {reason}"))
                .or_default() += 1;
        }
        if let Some(e) = &decision.error {
            let code = e.split(':').next().unwrap_or("error").to_string();
            *report.errors.entry(code).or_default() += 1;
        }
        decision
    }

    /// Step 4: the plant runs from `t_k` through one major cycle under the
    /// drive. Returns `true` when the desired motion reached the goal (the
    /// trajectory is done; its duration is recorded).
    fn run_cycle(&mut self, t_k: f64) -> Result<bool, CellError> {
        let model = self.setup.model.clone();
        let ctl = &model.controller;
        let scenario = self.setup.scenario;
        let n = model.dof();
        let ts = ctl.sample_time;
        let mut d = vec![0.0; n];
        let mut applied = vec![0.0; n];
        for i in 0..self.per_cycle {
            let t_s = t_k + i as f64 * ts;
            if i > 0 {
                let (q, qd) = (self.plant.q.clone(), self.plant.qd.clone());
                self.drive.sample(t_s, &q, &qd, &mut self.noise_rng);
            }
            let desired = self.drive.desired_state(t_s);
            if self.master.is_some()
                && at_rest(&desired)
                && desired
                    .q
                    .iter()
                    .zip(&self.spec.goal)
                    .all(|(a, b)| (a - b).abs() <= 1e-9)
            {
                self.report.duration = Some(t_s);
                return Ok(true);
            }
            let tau = self.drive.torque().to_vec();
            for (j, l) in model.links.iter().enumerate() {
                self.report.max_torque_share = self
                    .report
                    .max_torque_share
                    .max(tau[j].abs() / l.limits.tau_max);
            }
            for step in 0..self.sub {
                let t = t_s + step as f64 * self.h;
                self.dist.advance(t, &mut self.dist_rng);
                let ed: Vec<f64> = (0..n).map(|j| desired.qd[j] - self.plant.qd[j]).collect();
                if scenario.plant.disturbance == Disturbance::AccelerationWorst {
                    let q_now = self.plant.q.clone();
                    let data = &mut self.nominal_data;
                    self.dist.value(
                        t,
                        || {
                            reachguard::robot::inertia_matrix(&model, data, &q_now)
                                .try_inverse()
                                .expect("SPD inertia")
                        },
                        &ed,
                        &mut d,
                    );
                } else {
                    self.dist.value(
                        t,
                        || unreachable!("only the acceleration kind asks"),
                        &ed,
                        &mut d,
                    );
                }
                if step == 0 && scenario.plant.parametric_error > 0.0 {
                    let eq = self.plant.equivalent_disturbance(
                        &model,
                        &mut self.nominal_data,
                        &tau,
                        &d,
                    )?;
                    for (e, bound) in eq.iter().zip(&ctl.model_error) {
                        self.report.max_model_error_share =
                            self.report.max_model_error_share.max(e.abs() / bound);
                    }
                }
                for j in 0..n {
                    applied[j] = tau[j] + d[j];
                }
                if self.brakes {
                    // power off, brakes holding: the arm does not move
                    self.plant.qd.iter_mut().for_each(|v| *v = 0.0);
                    self.report.braked_s += self.h;
                } else {
                    self.plant.step_held(self.h, &applied)?;
                }
                let (dmin, depth) = self.observe(t + self.h);
                if self.curtains.iter().any(Curtain::latched) {
                    self.report.latched_s += self.h;
                }
                if self.setup.trace && step + 1 == self.sub {
                    let q_des = self.drive.desired_state(t + self.h).q;
                    self.report.sample_trace.push(SampleRecord {
                        t: t + self.h,
                        q: self.plant.q.clone(),
                        q_des,
                        distance: dmin,
                        person_depth: depth,
                    });
                }
            }
        }
        Ok(false)
    }

    /// Step 5: the switch at `t_next = t_k + Δ` to the chosen candidate and
    /// its planned stop, or the last verified path goes on.
    fn switch(&mut self, t_k: f64, t_next: f64, plan: CyclePlan, decision: Decision) {
        let moving_on = !at_rest(&plan.end);
        let report = &mut self.report;
        let chosen_name;
        let mut clearance = None;
        match decision.chosen {
            Some((i, verdict)) => {
                let p = &plan.proposals[i];
                chosen_name = p.name.clone();
                clearance = verdict.clearance;
                match verdict.stop {
                    Some(stop) => {
                        self.verified = match &p.trajectory {
                            Some(t) => t.clone().then(stop),
                            None => stop,
                        };
                        self.verified_start = t_next;
                        self.drive.command(self.verified.clone(), t_next);
                        if p.trajectory.is_none() {
                            if self.at.is_some() && report.cycles > 1 {
                                report.stop_only += 1;
                                let cause = decision.first_cause.clone().unwrap_or_default();
                                let tally = if moving_on {
                                    &mut report.stops
                                } else {
                                    &mut report.held
                                };
                                *tally.entry(cause).or_default() += 1;
                            }
                            self.at = None;
                        } else {
                            self.at = p.end;
                        }
                    }
                    None => {
                        // a safe verdict always carries its stop; without
                        // one nothing is switched to
                        report.kept += 1;
                        self.at = None;
                        return;
                    }
                }
            }
            None if plan.braking => chosen_name = "brake".into(),
            None => {
                chosen_name = "keep".into();
                report.kept += 1;
                if self.at.is_some() {
                    let cause = decision
                        .first_cause
                        .clone()
                        .unwrap_or_else(|| "none safe".into());
                    let tally = if moving_on {
                        &mut report.stops
                    } else {
                        &mut report.held
                    };
                    *tally.entry(cause).or_default() += 1;
                }
                self.at = None;
            }
        }
        if self.setup.trace {
            let first = plan.proposals.first().map(|p| &p.name);
            report.cycle_trace.push(CycleRecord {
                t: t_k,
                chosen: chosen_name,
                speed: self.at.map_or(0.0, |p| p.speed),
                service_us: decision.service_us,
                round_trip_us: decision.round_trip_us,
                clearance,
                first_refused: decision
                    .refused
                    .first()
                    .filter(|(name, _)| Some(name) == first)
                    .map(|(_, r)| r.clone()),
                since_interrupted: plan.since.first().copied().flatten(),
            });
        }
    }

    fn finish(mut self) -> TrajectoryReport {
        self.report.interruptions = self.curtains.iter().map(|c| c.interruptions).sum();
        self.report.resets = self.curtains.iter().map(|c| c.resets).sum();
        self.report
    }
}

/// Drives one trajectory to its goal (or until it runs out of patience):
/// every major cycle plan, ask, run the plant, switch.
pub fn drive_trajectory(
    setup: &CellSetup<'_>,
    spec: &TrajectorySpec,
    link: &mut Link,
    faults: &mut dyn FaultHook,
) -> Result<TrajectoryReport, CellError> {
    let mut cell = Cell::new(setup, spec)?;
    cell.observe(0.0);
    let limit = spec.duration * setup.patience_factor + setup.patience_s + spec.script.end();
    for k in 0.. {
        let t_k = cell.cycle_start(k);
        if t_k > limit {
            break;
        }
        for e in faults.before_cycle(t_k, setup.run.cycle, link) {
            *cell.report.faults.entry(e.to_string()).or_default() += 1;
        }
        let plan = cell.plan(t_k)?;
        let decision = cell.ask(t_k, &plan, link);
        if cell.run_cycle(t_k)? {
            break;
        }
        cell.switch(t_k, cell.cycle_start(k + 1), plan, decision);
    }
    Ok(cell.finish())
}
