//! Table I of the paper, reproduced: every run of the scenario over the same
//! 16 trajectories and people, aggregated as the paper reports it (average
//! increase in trajectory duration over the trajectories every run
//! completed, mean and standard deviation of the computation time per major
//! step, trajectories completed) and with what the paper did not measure
//! (contacts with the true person while moving, least true clearance, stops
//! by cause, share of cycles where only the stop was safe), as Markdown and
//! JSON.

use std::collections::{BTreeMap, BTreeSet};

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

fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>()
        / xs.len().max(2).saturating_sub(1) as f64;
    (m, v.sqrt())
}

fn p99(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * 0.99).ceil() as usize).clamp(1, v.len()) - 1]
}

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

fn pct(x: Option<f64>) -> String {
    x.map_or("—".into(), |v| format!("{v:.1} %"))
}

/// The Markdown table: the paper's numbers beside ours.
pub fn markdown(runs: &[RunReport], machine: &str) -> String {
    let mut table = Table::header(runs);
    table.run_rows();
    table.duration_rows();
    table.time_rows();
    table.completion_rows();
    table.safety_rows();
    table.fault_and_limit_rows();
    table.out.push_str(&format!("\n{machine}\n"));
    table.out
}

/// The Markdown table being written: a column per run.
struct Table<'a> {
    runs: &'a [RunReport],
    out: String,
}

impl<'a> Table<'a> {
    /// The header: a column per run, by name.
    fn header(runs: &'a [RunReport]) -> Table<'a> {
        let mut out = String::new();
        out.push_str("| | ");
        out.push_str(
            &runs
                .iter()
                .map(|r| r.name.clone())
                .collect::<Vec<_>>()
                .join(" | "),
        );
        out.push_str(" |\n|---|");
        out.push_str(&"---|".repeat(runs.len()));
        out.push('\n');
        Table { runs, out }
    }

    /// One row: its label, then `cell` of every run.
    fn row(&mut self, label: &str, cell: impl Fn(&RunReport) -> String) {
        self.out.push_str(&format!("| {label} | "));
        self.out
            .push_str(&self.runs.iter().map(cell).collect::<Vec<_>>().join(" | "));
        self.out.push_str(" |\n");
    }

    /// The major cycle and the candidates.
    fn run_rows(&mut self) {
        self.row("major cycle", |r| {
            format!("{} ms", (r.cycle * 1000.0).round())
        });
        self.row("candidates", |r| {
            format!(
                "{} ({})",
                r.candidates.len(),
                match r.order {
                    Order::Parallel => "parallel",
                    Order::Sequential => "sequential",
                }
            )
        });
    }

    /// The paper's duration increase, ours over the trajectories every run
    /// completed, this run's, split by crossing, less the latched time.
    fn duration_rows(&mut self) {
        self.row("**paper**: duration increase", |r| {
            r.paper.map_or("—".into(), |p| {
                format!("{:.1} %", p.duration_increase_pct)
            })
        });
        self.row(
            "**ours**: duration increase (trajectories all runs completed)",
            |r| pct(r.summary.duration_increase_common_pct),
        );
        self.row("ours: duration increase (this run's completed)", |r| {
            pct(r.summary.duration_increase_pct)
        });
        self.row("ours: … where nobody crossed the curtain", |r| {
            pct(r.summary.duration_increase_uncrossed_pct)
        });
        self.row(
            "ours: … where someone crossed it (stop, wait for the reset)",
            |r| pct(r.summary.duration_increase_crossed_pct),
        );
        self.row(
            "ours: duration increase less the time the curtain was latched (all runs completed)",
            |r| pct(r.summary.duration_increase_unlatched_pct),
        );
    }

    /// The paper's computation time per major step, our service time and
    /// round trip.
    fn time_rows(&mut self) {
        self.row("**paper**: computation per major step, mean ± sd", |r| {
            r.paper.map_or("—".into(), |p| {
                format!("{:.0} ± {:.0} ms", p.mean_ms, p.std_ms)
            })
        });
        self.row("**ours**: service time per major step, mean ± sd", |r| {
            format!(
                "{:.3} ± {:.3} ms",
                r.summary.service_mean_ms, r.summary.service_std_ms
            )
        });
        self.row("ours: round trip per major step, mean ± sd (p99)", |r| {
            format!(
                "{:.3} ± {:.3} ms ({:.2})",
                r.summary.round_trip_mean_ms,
                r.summary.round_trip_std_ms,
                r.summary.round_trip_p99_ms
            )
        });
    }

    /// The trajectories completed, the paper's and ours.
    fn completion_rows(&mut self) {
        self.row("**paper**: completed", |r| {
            r.paper
                .map_or("—".into(), |p| format!("{} / 16", p.completed))
        });
        self.row("**ours**: completed", |r| {
            format!("{} / {}", r.summary.completed, r.summary.attempted)
        });
    }

    /// What the paper did not measure: contacts, the least clearance, stops
    /// by cause, cycles where only the stop was safe or nothing was
    /// verified.
    fn safety_rows(&mut self) {
        self.row("contacts with the person while moving", |r| {
            r.summary.contacts_moving.to_string()
        });
        self.row("least true clearance while moving", |r| {
            if r.summary.min_clearance_moving.is_finite() {
                format!("{:.3} m", r.summary.min_clearance_moving)
            } else {
                "—".into()
            }
        });
        self.row("stops by cause", |r| {
            if r.summary.stops.is_empty() {
                "none".into()
            } else {
                r.summary
                    .stops
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        });
        self.row("cycles where only the stop was safe", |r| {
            format!("{:.1} %", r.summary.stop_only_pct)
        });
        self.row("cycles without a verified answer (late / error)", |r| {
            format!(
                "{} ({} late, {} error)",
                r.summary.kept,
                r.summary.late,
                r.summary.errors.values().sum::<usize>()
            )
        });
    }

    /// The faults injected (only if any run had some), the verify streams
    /// opened, the true robot's limit violations and peak torque.
    fn fault_and_limit_rows(&mut self) {
        if self.runs.iter().any(|r| !r.summary.faults.is_empty()) {
            self.row("faults injected; category 1 stops", |r| {
                let f: Vec<String> = r
                    .summary
                    .faults
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect();
                format!("{}; {}", f.join(", "), r.summary.cat1_stops)
            });
        }
        self.row(
            "verify streams opened (abandoned after a late answer)",
            |r| format!("{} ({})", r.link.streams_opened, r.link.abandoned),
        );
        self.row("true limit violations; peak torque / limit", |r| {
            format!(
                "{}; {:.2}",
                r.summary.limit_violations, r.summary.max_torque_share
            )
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(name: &str, nominal: f64, duration: Option<f64>, service: &[u64]) -> TrajectoryReport {
        TrajectoryReport {
            name: name.into(),
            nominal,
            duration,
            cycles: service.len(),
            service_us: service.to_vec(),
            round_trip_us: service.iter().map(|s| s + 100).collect(),
            min_clearance_moving: 0.5,
            ..Default::default()
        }
    }

    fn run(name: &str, trajectories: Vec<TrajectoryReport>) -> RunReport {
        RunReport {
            name: name.into(),
            description: String::new(),
            cycle: 0.1,
            candidates: vec!["follow".into(), "stop".into()],
            order: Order::Parallel,
            paper: None,
            trajectories,
            link: LinkStats::default(),
            summary: Summary::default(),
        }
    }

    #[test]
    fn the_common_average_uses_only_trajectories_every_run_completed() {
        let mut runs = vec![
            run(
                "A",
                vec![
                    traj("t1", 2.0, Some(3.0), &[1000, 3000]),
                    traj("t2", 1.0, None, &[2000]),
                ],
            ),
            run(
                "B",
                vec![
                    TrajectoryReport {
                        latched_s: 0.1,
                        ..traj("t1", 2.0, Some(2.2), &[500])
                    },
                    traj("t2", 1.0, Some(1.5), &[500]),
                ],
            ),
        ];
        summarise(&mut runs);
        let a = &runs[0].summary;
        let b = &runs[1].summary;
        assert_eq!((a.completed, a.attempted), (1, 2));
        assert!((a.duration_increase_common_pct.unwrap() - 50.0).abs() < 1e-9);
        assert!((b.duration_increase_common_pct.unwrap() - 10.0).abs() < 1e-9);
        assert!((b.duration_increase_pct.unwrap() - 30.0).abs() < 1e-9);
        assert!((a.service_mean_ms - 2.0).abs() < 1e-12);
        // t1 of B was latched 0.1 s of its 2.2 s: 5 % of the 10 % remain
        assert!((b.duration_increase_unlatched_pct.unwrap() - 5.0).abs() < 1e-9);
        assert!((a.duration_increase_unlatched_pct.unwrap() - 50.0).abs() < 1e-9);
        assert!((a.service_std_ms - 1.0).abs() < 1e-12);
        let md = markdown(&runs, "machine");
        assert!(
            md.contains("| **ours**: completed | 1 / 2 | 2 / 2 |"),
            "{md}"
        );
        assert!(
            md.contains(
                "less the time the curtain was latched (all runs completed) | 50.0 % | 5.0 % |"
            ),
            "{md}"
        );
    }

    /// Two runs that reach every row and every branch of the table: one
    /// with the paper's column, stops, faults, errors and a crossing, one
    /// without the paper, faults or service times, with one trajectory not
    /// completed.
    fn every_row() -> Vec<RunReport> {
        let mut crossed = TrajectoryReport {
            interruptions: 1,
            stop_only: 1,
            kept: 2,
            late: 1,
            contacts_moving: 1,
            joint_limit_violations: 2,
            velocity_limit_violations: 1,
            max_torque_share: 0.875,
            cat1_stops: 1,
            latched_s: 0.5,
            min_clearance_moving: 0.125,
            ..traj("t1", 2.0, Some(3.0), &[1000, 3000, 2500])
        };
        crossed.stops.insert("late".into(), 1);
        crossed.stops.insert("collision".into(), 2);
        crossed.errors.insert("UNAVAILABLE".into(), 1);
        crossed.faults.insert("kill".into(), 1);
        crossed.faults.insert("slow".into(), 2);
        let mut a = run("A", vec![crossed, traj("t2", 1.0, Some(1.25), &[500, 700])]);
        a.order = Order::Sequential;
        a.cycle = 0.08;
        a.paper = Some(PaperColumn {
            duration_increase_pct: 12.34,
            mean_ms: 41.6,
            std_ms: 7.5,
            completed: 15,
        });
        a.link.streams_opened = 3;
        a.link.abandoned = 1;
        let mut b = run(
            "E",
            vec![
                TrajectoryReport {
                    min_clearance_moving: f64::INFINITY,
                    ..traj("t1", 2.0, Some(2.5), &[])
                },
                TrajectoryReport {
                    min_clearance_moving: f64::INFINITY,
                    ..traj("t2", 1.0, None, &[])
                },
            ],
        );
        b.candidates.push("reduce 0.5".into());
        b.link.streams_opened = 1;
        let mut runs = vec![a, b];
        summarise(&mut runs);
        runs
    }

    #[test]
    fn the_table_has_every_row_in_its_order_and_format() {
        let md = markdown(&every_row(), "Machine: test.");
        let expected = "\
| | A | E |
|---|---|---|
| major cycle | 80 ms | 100 ms |
| candidates | 2 (sequential) | 3 (parallel) |
| **paper**: duration increase | 12.3 % | — |
| **ours**: duration increase (trajectories all runs completed) | 50.0 % | 25.0 % |
| ours: duration increase (this run's completed) | 37.5 % | 25.0 % |
| ours: … where nobody crossed the curtain | 25.0 % | 25.0 % |
| ours: … where someone crossed it (stop, wait for the reset) | 50.0 % | — |
| ours: duration increase less the time the curtain was latched (all runs completed) | 25.0 % | 25.0 % |
| **paper**: computation per major step, mean ± sd | 42 ± 8 ms | — |
| **ours**: service time per major step, mean ± sd | 1.540 ± 1.133 ms | 0.000 ± 0.000 ms |
| ours: round trip per major step, mean ± sd (p99) | 1.640 ± 1.133 ms (3.10) | 0.000 ± 0.000 ms (0.00) |
| **paper**: completed | 15 / 16 | — |
| **ours**: completed | 2 / 2 | 1 / 2 |
| contacts with the person while moving | 1 | 0 |
| least true clearance while moving | 0.125 m | — |
| stops by cause | collision 2, late 1 | none |
| cycles where only the stop was safe | 20.0 % | 0.0 % |
| cycles without a verified answer (late / error) | 2 (1 late, 1 error) | 0 (0 late, 0 error) |
| faults injected; category 1 stops | kill 1, slow 2; 1 | ; 0 |
| verify streams opened (abandoned after a late answer) | 3 (1) | 1 (0) |
| true limit violations; peak torque / limit | 3; 0.88 | 0; 0.00 |

Machine: test.
";
        assert_eq!(md, expected, "\n{md}");
    }
}
