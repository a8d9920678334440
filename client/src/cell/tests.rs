//! Unit tests of the cell controller's decisions: which candidate is chosen
//! (parallel and sequential), switch or keep on a safe, late or refused
//! answer, the stop accounting, and the watchdog.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use reachguard::robot::RobotModel;
use reachguard::trajectory::{JointState, PathState, Piece, Trajectory};
use reachguard::verify::{Human, Reason, Verdict, VerifyRequest, VerifyResponse};

use super::ask::{self, Decision, Verify, decide};
use super::control::{Controller, CyclePlan};
use super::physics::Measured;
use super::report::TrajectoryReport;
use super::spec::{CellSetup, TrajectorySpec};
use super::trajectory::Inputs;
use super::watchdog::{Brakes, WATCHDOG_CYCLES, Watchdog};
use crate::link::Answer;
use crate::planner::Proposal;
use crate::scenario::{CandidateKind, Order, RunSettings, Scenario};

/// A service that answers from a script and remembers what it was asked:
/// the candidates' names and the budget of every request.
struct Scripted {
    answers: Vec<Answer>,
    asked: Vec<(Vec<String>, Duration)>,
}

impl Scripted {
    fn new(answers: Vec<Answer>) -> Self {
        Scripted {
            answers,
            asked: Vec::new(),
        }
    }
}

impl Verify for Scripted {
    fn verify(&mut self, request: &VerifyRequest, budget: Duration) -> Answer {
        let names = request.candidates.iter().map(|c| c.name.clone()).collect();
        self.asked.push((names, budget));
        assert!(!self.answers.is_empty(), "asked more often than scripted");
        self.answers.remove(0)
    }
}

const Q: [f64; 6] = [0.1, -0.4, 0.3, 0.0, 0.5, 0.0];

fn still(duration: f64) -> Trajectory {
    Trajectory::single(Piece::constant(duration, &Q).unwrap())
}

fn moving() -> JointState {
    JointState::new(Q.to_vec(), vec![0.2; 6], vec![0.0; 6])
}

fn verdict(name: &str, safe: bool, reason: Reason, stop: Option<Trajectory>) -> Verdict {
    Verdict {
        name: name.into(),
        safe,
        reason,
        violation_time: None,
        braking_time: None,
        stationary_time: None,
        clearance: safe.then_some(0.25),
        torque_bounds: None,
        stop,
        sets: None,
    }
}

fn verdicts(verdicts: Vec<Verdict>, round_trip_ms: u64) -> Answer {
    let selected = verdicts.iter().position(|v| v.safe);
    Answer::Verdicts {
        response: VerifyResponse {
            selected,
            verdicts,
            compute_us: 700,
        },
        round_trip: Duration::from_millis(round_trip_ms),
    }
}

fn proposal(name: &str, kind: CandidateKind, end: f64) -> Proposal {
    Proposal {
        name: name.into(),
        kind,
        trajectory: Some(still(0.1)),
        end: Some(PathState::nominal(end)),
    }
}

fn stop() -> Proposal {
    Proposal {
        name: "stop".into(),
        kind: CandidateKind::Stop,
        trajectory: None,
        end: None,
    }
}

/// follow, reduce 0.5, stop.
fn proposals() -> Vec<Proposal> {
    vec![
        proposal("follow", CandidateKind::Follow, 0.3),
        proposal("reduce 0.5", CandidateKind::Reduce { factor: 0.5 }, 0.25),
        stop(),
    ]
}

fn plan(end: JointState, proposals: Vec<Proposal>) -> CyclePlan {
    CyclePlan {
        committed: still(0.1),
        end,
        measured: Measured {
            state: (Q.to_vec(), vec![0.0; 6]),
            integral: None,
            sample_phase: None,
        },
        human: Human {
            light_curtains: Vec::new(),
            v_max: None,
            response_time: None,
        },
        since: vec![Some(0.5)],
        braking: false,
        proposals,
    }
}

fn make(plan: &CyclePlan) -> impl Fn(&[&Proposal]) -> VerifyRequest + '_ {
    |asked: &[&Proposal]| ask::request(&plan.measured, &plan.committed, asked, &plan.human)
}

const BUDGET: Duration = Duration::from_millis(100);

#[test]
fn in_parallel_the_selected_proposal_is_chosen_and_the_first_refusal_is_the_cause() {
    let plan = plan(moving(), proposals());
    let mut service = Scripted::new(vec![verdicts(
        vec![
            verdict("follow", false, Reason::Collision, None),
            verdict("reduce 0.5", true, Reason::Ok, Some(still(0.5))),
            verdict("stop", true, Reason::Ok, Some(still(0.6))),
        ],
        4,
    )]);
    let d = decide(
        &mut service,
        Order::Parallel,
        BUDGET,
        &make(&plan),
        &plan.proposals,
    );
    assert_eq!(service.asked.len(), 1, "one request");
    assert_eq!(service.asked[0].0, ["follow", "reduce 0.5", "stop"]);
    let (i, v) = d.chosen.expect("reduce is safe");
    assert_eq!((i, v.name.as_str()), (1, "reduce 0.5"));
    assert_eq!(d.first_cause.as_deref(), Some("collision"));
    assert_eq!(d.refused, [("follow".to_string(), "collision".to_string())]);
    assert_eq!((d.service_us, d.round_trip_us), (700, 4000));
    assert!(!d.late && d.error.is_none());
}

#[test]
fn in_sequence_one_is_asked_at_a_time_until_one_is_safe_within_what_is_left() {
    let plan = plan(moving(), proposals());
    let mut service = Scripted::new(vec![
        verdicts(
            vec![verdict("follow", false, Reason::TorqueLimit, None)],
            30,
        ),
        verdicts(
            vec![verdict("reduce 0.5", true, Reason::Ok, Some(still(0.5)))],
            20,
        ),
    ]);
    let d = decide(
        &mut service,
        Order::Sequential,
        BUDGET,
        &make(&plan),
        &plan.proposals,
    );
    let names: Vec<&[String]> = service.asked.iter().map(|(n, _)| n.as_slice()).collect();
    assert_eq!(names, [["follow"], ["reduce 0.5"]], "the stop is not asked");
    assert_eq!(service.asked[0].1, BUDGET);
    assert_eq!(service.asked[1].1, BUDGET - Duration::from_millis(30));
    // the chosen index is the proposal's, not the request's
    assert_eq!(d.chosen.map(|(i, _)| i), Some(1));
    assert_eq!(d.first_cause.as_deref(), Some("torque_limit"));
    assert_eq!((d.service_us, d.round_trip_us), (1400, 50_000));
}

#[test]
fn a_late_answer_chooses_nothing_and_stops_asking() {
    let plan = plan(moving(), proposals());
    let mut service = Scripted::new(vec![Answer::Late]);
    let d = decide(
        &mut service,
        Order::Sequential,
        BUDGET,
        &make(&plan),
        &plan.proposals,
    );
    assert_eq!(service.asked.len(), 1);
    assert!(d.chosen.is_none() && d.late);
    assert_eq!(d.first_cause.as_deref(), Some("late"));
    assert_eq!(d.round_trip_us, 100_000, "the whole budget waited");
}

#[test]
fn a_late_answer_after_a_refusal_keeps_the_refusal_as_the_cause() {
    let plan = plan(moving(), proposals());
    let mut service = Scripted::new(vec![
        verdicts(vec![verdict("follow", false, Reason::Collision, None)], 60),
        Answer::Late,
    ]);
    let d = decide(
        &mut service,
        Order::Sequential,
        BUDGET,
        &make(&plan),
        &plan.proposals,
    );
    assert!(d.chosen.is_none() && d.late);
    assert_eq!(d.first_cause.as_deref(), Some("collision"));
    assert_eq!(d.round_trip_us, 60_000 + 40_000);
}

#[test]
fn error_answers_choose_nothing_and_are_counted_by_code() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    for (answer, error, cause, code) in [
        (
            Answer::Refused {
                code: "INVALID_ARGUMENT".into(),
                message: "state.q: 7 values".into(),
            },
            "INVALID_ARGUMENT: state.q: 7 values",
            "error",
            "INVALID_ARGUMENT",
        ),
        (
            Answer::Down {
                message: "connection refused".into(),
            },
            "down: connection refused",
            "down",
            "down",
        ),
    ] {
        let plan = plan(moving(), proposals());
        let mut service = Scripted::new(vec![answer]);
        let mut report = TrajectoryReport::default();
        let d = ask::ask(inputs, 0.3, &plan, &mut service, &mut report);
        assert!(d.chosen.is_none() && !d.late);
        assert_eq!(d.error.as_deref(), Some(error));
        assert_eq!(d.first_cause.as_deref(), Some(cause));
        assert_eq!(report.errors, BTreeMap::from([(code.to_string(), 1)]));
        assert_eq!(
            (report.cycles, report.late, report.service_us.len()),
            (1, 0, 1)
        );
    }
}

#[test]
fn ask_tallies_refusals_and_late_answers_and_asks_nothing_while_braking() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    let mut report = TrajectoryReport::default();
    let refused = plan(moving(), proposals());
    let mut service = Scripted::new(vec![verdicts(
        vec![
            verdict("follow", false, Reason::Collision, None),
            verdict("reduce 0.5", false, Reason::Collision, None),
            verdict("stop", true, Reason::Ok, Some(still(0.6))),
        ],
        4,
    )]);
    ask::ask(inputs, 0.3, &refused, &mut service, &mut report);
    let mut late = Scripted::new(vec![Answer::Late]);
    ask::ask(inputs, 0.6, &refused, &mut late, &mut report);
    let mut braking = plan(moving(), Vec::new());
    braking.braking = true;
    let mut silent = Scripted::new(Vec::new());
    let d = ask::ask(inputs, 0.9, &braking, &mut silent, &mut report);
    assert!(silent.asked.is_empty() && d.chosen.is_none());
    assert_eq!((report.cycles, report.braking, report.late), (3, 1, 1));
    assert_eq!(
        report.refused,
        BTreeMap::from([
            ("follow: collision".to_string(), 1),
            ("reduce 0.5: collision".to_string(), 1)
        ])
    );
    assert_eq!(report.service_us.len(), 2, "only cycles that asked");
}

/// A scenario, its first run (asking in parallel) and its first
/// trajectory: what a controller is given.
struct Setting {
    scenario: Scenario,
    run: RunSettings,
    spec: TrajectorySpec,
}

impl Setting {
    fn paper() -> Self {
        let scenario = Scenario::paper();
        let run = RunSettings {
            order: Order::Parallel,
            ..scenario.run[0].clone()
        };
        let spec = TrajectorySpec::all(&scenario).remove(0);
        Setting {
            scenario,
            run,
            spec,
        }
    }

    fn setup(&self) -> CellSetup<'_> {
        CellSetup {
            scenario: &self.scenario,
            run: &self.run,
            model: Arc::new(RobotModel::puma560()),
            stationary_speed: 1e-3,
            patience_factor: 3.0,
            patience_s: 5.0,
            trace: true,
        }
    }

    fn inputs<'s>(&'s self, setup: &'s CellSetup<'s>) -> Inputs<'s> {
        Inputs {
            setup,
            spec: &self.spec,
        }
    }
}

/// A controller on the master at `at` whose verified path is `still(2.0)`
/// from 0.
fn controller(inputs: Inputs<'_>, at: Option<PathState>) -> Controller {
    let mut c = Controller::new(inputs, still(2.0));
    c.at = at;
    c
}

/// The report after `cycles` major cycles.
fn after(cycles: usize) -> TrajectoryReport {
    TrajectoryReport {
        cycles,
        ..Default::default()
    }
}

fn chose(i: usize, v: Verdict, first_cause: &str) -> Decision {
    Decision {
        chosen: Some((i, v)),
        first_cause: Some(first_cause.into()),
        ..Default::default()
    }
}

#[test]
fn a_safe_candidate_is_switched_to_with_its_stop_at_the_next_cycle() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    let mut c = controller(inputs, Some(PathState::nominal(0.2)));
    let mut report = after(3);
    let d = chose(
        0,
        verdict("follow", true, Reason::Ok, Some(still(0.7))),
        "ok",
    );
    let plan = plan(moving(), proposals());
    let path = c.switch(true, (0.3, 0.4), plan, d, &mut report);
    let path = path.expect("switched");
    assert_eq!(path.pieces.len(), 2, "the candidate, then its stop");
    assert!((path.total_duration() - 0.8).abs() < 1e-12);
    assert_eq!(c.verified.start, 0.4);
    assert_eq!(c.at, Some(PathState::nominal(0.3)), "the candidate's end");
    assert_eq!((report.kept, report.stop_only), (0, 0));
    assert!(report.stops.is_empty() && report.held.is_empty());
    let record = &report.cycle_trace[0];
    assert_eq!(
        (record.chosen.as_str(), record.t, record.speed),
        ("follow", 0.3, 1.0)
    );
    assert_eq!(record.clearance, Some(0.25));
    assert_eq!(record.since_interrupted, Some(0.5));
}

#[test]
fn only_the_stop_safe_is_a_stop_counted_by_the_first_choice_refusal() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    for (end, stops, held) in [(moving(), 1, 0), (JointState::at_rest(&Q), 0, 1)] {
        let mut c = controller(inputs, Some(PathState::nominal(0.2)));
        let mut report = after(3);
        let d = chose(
            2,
            verdict("stop", true, Reason::Ok, Some(still(0.6))),
            "collision",
        );
        let path = c.switch(false, (0.3, 0.4), plan(end, proposals()), d, &mut report);
        assert_eq!(path.map(|p| p.pieces.len()), Some(1), "the stop alone");
        assert_eq!(c.at, None, "off the path");
        assert_eq!((report.stop_only, report.kept), (1, 0));
        let count = |m: &BTreeMap<String, usize>| m.get("collision").copied().unwrap_or(0);
        assert_eq!((count(&report.stops), count(&report.held)), (stops, held));
    }
}

#[test]
fn the_stop_of_the_first_cycle_or_off_the_path_is_not_a_stop_from_the_path() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    for (at, cycles) in [(Some(PathState::nominal(0.0)), 1), (None, 5)] {
        let mut c = controller(inputs, at);
        let mut report = after(cycles);
        let d = chose(
            2,
            verdict("stop", true, Reason::Ok, Some(still(0.6))),
            "collision",
        );
        let path = c.switch(
            false,
            (0.3, 0.4),
            plan(moving(), proposals()),
            d,
            &mut report,
        );
        assert!(path.is_some(), "the stop is still switched to");
        assert_eq!(report.stop_only, 0);
        assert!(report.stops.is_empty() && report.held.is_empty());
    }
}

#[test]
fn nothing_in_time_keeps_the_last_path_and_counts_a_stop_by_its_cause() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    for (cause, expected) in [(Some("late"), "late"), (None, "none safe")] {
        let mut c = controller(inputs, Some(PathState::nominal(0.2)));
        let mut report = after(3);
        let d = Decision {
            first_cause: cause.map(str::to_string),
            late: cause.is_some(),
            ..Default::default()
        };
        let path = c.switch(
            true,
            (0.3, 0.4),
            plan(moving(), proposals()),
            d,
            &mut report,
        );
        assert!(path.is_none(), "nothing new for the drive");
        assert_eq!(c.verified.start, 0.0, "the last verified path goes on");
        assert_eq!(c.at, None);
        assert_eq!(report.kept, 1);
        assert_eq!(report.stops, BTreeMap::from([(expected.to_string(), 1)]));
        assert_eq!(report.cycle_trace[0].chosen, "keep");
    }
}

#[test]
fn keeping_off_the_path_counts_a_kept_cycle_but_no_new_stop() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    let mut c = controller(inputs, None);
    let mut report = after(3);
    let d = Decision {
        first_cause: Some("down".into()),
        error: Some("down: gone".into()),
        ..Default::default()
    };
    let path = c.switch(
        false,
        (0.3, 0.4),
        plan(moving(), proposals()),
        d,
        &mut report,
    );
    assert!(path.is_none());
    assert_eq!(report.kept, 1);
    assert!(report.stops.is_empty() && report.held.is_empty());
}

#[test]
fn braking_switches_to_nothing_and_counts_nothing() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    let mut c = controller(inputs, None);
    let mut report = after(3);
    let mut braking = plan(moving(), Vec::new());
    braking.braking = true;
    let path = c.switch(true, (0.3, 0.4), braking, Decision::default(), &mut report);
    assert!(path.is_none());
    assert_eq!((report.kept, report.stop_only), (0, 0));
    assert_eq!(report.cycle_trace[0].chosen, "brake");
}

#[test]
fn a_safe_verdict_without_its_stop_is_not_switched_to() {
    let setting = Setting::paper();
    let setup = setting.setup();
    let inputs = setting.inputs(&setup);
    let mut c = controller(inputs, Some(PathState::nominal(0.2)));
    let mut report = after(3);
    let d = chose(0, verdict("follow", true, Reason::Ok, None), "ok");
    let path = c.switch(
        true,
        (0.3, 0.4),
        plan(moving(), proposals()),
        d,
        &mut report,
    );
    assert!(path.is_none());
    assert_eq!(c.verified.start, 0.0);
    assert_eq!((report.kept, c.at), (1, None));
    assert!(
        report.cycle_trace.is_empty(),
        "no record of a cycle without a switch"
    );
}

#[test]
fn the_watchdog_brakes_a_resting_robot_after_cycles_without_answers() {
    let mut w = Watchdog::default();
    for _ in 1..WATCHDOG_CYCLES {
        assert_eq!(w.after_cycle(true, true, false, true), Brakes::Keep);
    }
    assert_eq!(w.after_cycle(true, true, false, true), Brakes::Engage);
    // braked: no second category 1 stop; braking cycles that ask nothing
    // neither count nor release
    assert_eq!(w.after_cycle(true, true, true, true), Brakes::Keep);
    assert_eq!(w.after_cycle(false, false, true, true), Brakes::Keep);
    assert_eq!(w.unanswered, WATCHDOG_CYCLES + 1);
    // an answer releases them
    assert_eq!(w.after_cycle(true, false, true, true), Brakes::Release);
    assert_eq!(w.unanswered, 0);
}

#[test]
fn the_watchdog_lets_a_moving_robot_finish_its_stop() {
    let mut w = Watchdog::default();
    for _ in 0..2 * WATCHDOG_CYCLES {
        assert_eq!(w.after_cycle(true, true, false, false), Brakes::Keep);
    }
    assert_eq!(w.after_cycle(false, false, false, true), Brakes::Engage);
}
