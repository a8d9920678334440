//! A run's report as `table1` writes it (JSON): the run's settings, its
//! trajectories, what happened on its verify stream, and the numbers of its
//! column of Table I.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::cell::TrajectoryReport;
use crate::link::LinkStats;
use crate::scenario::{CandidateKind, Order, PaperColumn, RunSettings};

/// One run's trajectories and their summary.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// Run name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// Major cycle, s.
    pub cycle: f64,
    /// Candidate names in preference order.
    pub candidates: Vec<String>,
    /// `parallel` or `sequential`.
    pub order: Order,
    /// The paper's numbers, if any.
    pub paper: Option<PaperColumn>,
    /// Per trajectory.
    pub trajectories: Vec<TrajectoryReport>,
    /// What happened on the verify stream.
    pub link: LinkStats,
    /// The summary.
    pub summary: Summary,
}

/// The numbers of one column.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Summary {
    /// Trajectories completed.
    pub completed: usize,
    /// Trajectories attempted.
    pub attempted: usize,
    /// Average duration increase over the trajectories every run completed, %.
    pub duration_increase_common_pct: Option<f64>,
    /// Average duration increase over this run's completed trajectories, %.
    pub duration_increase_pct: Option<f64>,
    /// … over the completed trajectories nobody crossed the curtain in, %
    /// (what the verification itself costs).
    pub duration_increase_uncrossed_pct: Option<f64>,
    /// … over the completed trajectories with a crossing, %: the robot
    /// stops while someone is inside and waits for the reset.
    pub duration_increase_crossed_pct: Option<f64>,
    /// Average over the trajectories every run completed of the duration
    /// increase less the time the curtain was latched, %: what is left when
    /// the stops ISO 10218-1 demands while someone is inside are taken out
    /// (braking, waiting for a verified restart, slower candidates, the
    /// verifier's margins). Negative where the robot moved on while latched.
    pub duration_increase_unlatched_pct: Option<f64>,
    /// Mean service time per major step, ms.
    pub service_mean_ms: f64,
    /// Its standard deviation, ms.
    pub service_std_ms: f64,
    /// 99th percentile of the service time per major step, ms.
    pub service_p99_ms: f64,
    /// Mean round trip per major step, ms.
    pub round_trip_mean_ms: f64,
    /// Its standard deviation, ms.
    pub round_trip_std_ms: f64,
    /// 99th percentile of the round trip, ms.
    pub round_trip_p99_ms: f64,
    /// Major cycles.
    pub cycles: usize,
    /// Contacts with the true person while the robot moved.
    pub contacts_moving: usize,
    /// Least true distance to the person while moving, m.
    pub min_clearance_moving: f64,
    /// Stops from motion by cause.
    pub stops: BTreeMap<String, usize>,
    /// Unsafe verdicts by candidate and reason.
    pub refused: BTreeMap<String, usize>,
    /// Share of cycles where only the stop was safe, %.
    pub stop_only_pct: f64,
    /// Cycles where nothing was verified in time.
    pub kept: usize,
    /// Late answers.
    pub late: usize,
    /// Errors by code.
    pub errors: BTreeMap<String, usize>,
    /// Limit violations of the true robot (joint, speed), plant steps.
    pub limit_violations: usize,
    /// Largest demanded torque over its limit.
    pub max_torque_share: f64,
    /// Faults injected, by kind.
    pub faults: BTreeMap<String, usize>,
    /// Category 1 stops by the watchdog.
    pub cat1_stops: usize,
}

/// The candidate names of a run, as the report prints them.
pub fn candidate_names(run: &RunSettings) -> Vec<String> {
    run.candidates
        .iter()
        .map(|c| match c {
            CandidateKind::Follow => "follow".to_string(),
            CandidateKind::Restore => "restore".to_string(),
            CandidateKind::Reduce { factor } => format!("reduce {factor}"),
            CandidateKind::Stop => "stop".to_string(),
        })
        .collect()
}
