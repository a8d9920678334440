//! The numbers of each column of Table I from its run's trajectories: the
//! average duration increase over the trajectories every run completed (the
//! paper's definition) and the other ways of it, the service time and round
//! trip per major step (mean, standard deviation, p99), and the counts the
//! paper did not report.

use std::collections::BTreeSet;

use super::report::{RunReport, Summary};
use crate::cell::TrajectoryReport;

/// Summarises the runs; `common` averages the duration increase over the
/// trajectories every run completed (the paper's definition).
pub fn summarise(runs: &mut [RunReport]) {
    let common = completed_by_every_run(runs);
    for r in runs.iter_mut() {
        r.summary = summary(&r.trajectories, &common);
    }
}

/// The names of the trajectories every run completed.
fn completed_by_every_run(runs: &[RunReport]) -> BTreeSet<String> {
    runs.iter()
        .map(|r| {
            r.trajectories
                .iter()
                .filter(|t| t.duration.is_some())
                .map(|t| t.name.clone())
                .collect::<BTreeSet<String>>()
        })
        .reduce(|a, b| a.intersection(&b).cloned().collect())
        .unwrap_or_default()
}

/// The summary of one run's trajectories; `common`: the names of those
/// every run completed.
fn summary(trajectories: &[TrajectoryReport], common: &BTreeSet<String>) -> Summary {
    let mut s = Summary {
        min_clearance_moving: f64::INFINITY,
        ..Default::default()
    };
    duration_increases(&mut s, trajectories, common);
    step_times(&mut s, trajectories);
    totals(&mut s, trajectories);
    s
}

/// A trajectory's duration increase over its nominal duration, % (`None`:
/// not completed).
fn increase_pct(t: &TrajectoryReport) -> Option<f64> {
    t.duration.map(|d| 100.0 * (d - t.nominal) / t.nominal)
}

/// The average of `v` (`None` when it is empty).
fn average(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The trajectories completed and attempted, and the average duration
/// increases, %: over the trajectories every run completed (`common`), over
/// this run's completed ones, split by whether someone crossed the
/// curtain, and over `common` less the time the curtain was latched.
fn duration_increases(
    s: &mut Summary,
    trajectories: &[TrajectoryReport],
    common: &BTreeSet<String>,
) {
    let all: Vec<f64> = trajectories.iter().filter_map(increase_pct).collect();
    let com: Vec<f64> = trajectories
        .iter()
        .filter(|t| common.contains(&t.name))
        .filter_map(increase_pct)
        .collect();
    let unlatched: Vec<f64> = trajectories
        .iter()
        .filter(|t| common.contains(&t.name))
        .filter_map(|t| {
            t.duration
                .map(|d| 100.0 * (d - t.latched_s - t.nominal) / t.nominal)
        })
        .collect();
    let split = |crossed: bool| -> Option<f64> {
        let v: Vec<f64> = trajectories
            .iter()
            .filter(|t| (t.interruptions > 0) == crossed)
            .filter_map(increase_pct)
            .collect();
        average(&v)
    };
    s.completed = all.len();
    s.attempted = trajectories.len();
    s.duration_increase_common_pct = average(&com);
    s.duration_increase_pct = average(&all);
    s.duration_increase_uncrossed_pct = split(false);
    s.duration_increase_crossed_pct = split(true);
    s.duration_increase_unlatched_pct = average(&unlatched);
}

/// The service time and the round trip per major step, ms: mean, standard
/// deviation, 99th percentile.
fn step_times(s: &mut Summary, trajectories: &[TrajectoryReport]) {
    let service: Vec<f64> = trajectories
        .iter()
        .flat_map(|t| t.service_us.iter().map(|&u| u as f64 / 1000.0))
        .collect();
    let rtt: Vec<f64> = trajectories
        .iter()
        .flat_map(|t| t.round_trip_us.iter().map(|&u| u as f64 / 1000.0))
        .collect();
    (s.service_mean_ms, s.service_std_ms) = mean_std(&service);
    s.service_p99_ms = p99(&service);
    (s.round_trip_mean_ms, s.round_trip_std_ms) = mean_std(&rtt);
    s.round_trip_p99_ms = p99(&rtt);
}

/// The counts added up over the trajectories (cycles, contacts, stops,
/// refusals, faults, errors, …), the least clearance and the peak torque
/// share, and the share of cycles where only the stop was safe.
fn totals(s: &mut Summary, trajectories: &[TrajectoryReport]) {
    let mut stop_only = 0;
    for t in trajectories {
        s.cycles += t.cycles;
        s.contacts_moving += t.contacts_moving;
        s.min_clearance_moving = s.min_clearance_moving.min(t.min_clearance_moving);
        for (k, v) in &t.stops {
            *s.stops.entry(k.clone()).or_default() += v;
        }
        for (k, v) in &t.faults {
            *s.faults.entry(k.clone()).or_default() += v;
        }
        s.cat1_stops += t.cat1_stops;
        for (k, v) in &t.refused {
            *s.refused.entry(k.clone()).or_default() += v;
        }
        for (k, v) in &t.errors {
            *s.errors.entry(k.clone()).or_default() += v;
        }
        stop_only += t.stop_only;
        s.kept += t.kept;
        s.late += t.late;
        s.limit_violations += t.joint_limit_violations + t.velocity_limit_violations;
        s.max_torque_share = s.max_torque_share.max(t.max_torque_share);
    }
    s.stop_only_pct = 100.0 * stop_only as f64 / s.cycles.max(1) as f64;
}

/// The mean and the sample standard deviation of `xs` (divided by n − 1;
/// both 0 when it is empty).
fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>()
        / xs.len().max(2).saturating_sub(1) as f64;
    (m, v.sqrt())
}

/// The 99th percentile of `xs`, nearest rank (0 when it is empty).
fn p99(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * 0.99).ceil() as usize).clamp(1, v.len()) - 1]
}
