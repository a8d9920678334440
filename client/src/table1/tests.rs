//! Tests of the summary and the table: the common average, the table's
//! every row in its order and format.

use super::*;
use crate::cell::TrajectoryReport;
use crate::link::LinkStats;
use crate::scenario::{Order, PaperColumn};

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
