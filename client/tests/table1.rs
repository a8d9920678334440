//! A shortened Table I through the real service (started in-process on
//! 127.0.0.1:0, its cell table built in a temporary directory): the
//! simulator's closed loop must finish every trajectory without touching the
//! person while the robot moves, and a person who crosses the curtain must
//! really stop the robot.

use std::sync::Arc;
use std::time::Duration;

use reachguard::robot::RobotModel;
use reachguard_sim::cell::{CellSetup, TrajectoryReport, TrajectorySpec, drive_trajectory};
use reachguard_sim::faults::{Injector, NoFaults, parse_faults};
use reachguard_sim::link::Link;
use reachguard_sim::scenario::Scenario;
use reachguard_sim::service::{serve, wait_ready};

fn spec(s: &Scenario, pair: &str, reverse: bool) -> TrajectorySpec {
    let name = format!("{pair} {}", if reverse { "b→a" } else { "a→b" });
    TrajectorySpec::all(s)
        .into_iter()
        .find(|t| t.name == name)
        .expect("the trajectory is in the built-in scenario")
}

#[test]
fn a_short_table_one_completes_without_contact_and_a_crossing_person_stops_the_robot() {
    let dir = std::env::temp_dir().join(format!("reachguard-sim-table1-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("puma560.rgcells");
    let rt = tokio::runtime::Runtime::new().unwrap();
    let service = rt
        .block_on(serve(&[format!("table.path={}", table.display())]))
        .expect("the service starts");
    let info = rt
        .block_on(wait_ready(service.addr, Duration::from_secs(600)))
        .expect("the service gets ready");
    let scenario = Scenario::paper();
    let model = Arc::new(RobotModel::puma560());
    // nobody near; someone who walks in up to the robot; someone who reaches
    // through the curtain
    let specs = [
        spec(&scenario, "back-pick", false),
        spec(&scenario, "back-pick", true),
        spec(&scenario, "back-reach", false),
    ];
    assert_eq!(
        specs
            .iter()
            .map(|s| s.script.name.as_str())
            .collect::<Vec<_>>(),
        ["nobody", "enter", "reach"]
    );
    for run_name in ["A", "D"] {
        let run = scenario.run_named(run_name).unwrap();
        let setup = CellSetup {
            scenario: &scenario,
            run,
            model: model.clone(),
            stationary_speed: info.verifier.as_ref().unwrap().stationary_speed,
            patience_factor: 4.0,
            patience_s: 10.0,
            trace: true,
        };
        let mut link = Link::new(rt.handle().clone(), &service.addr.to_string()).unwrap();
        let reports: Vec<TrajectoryReport> = specs
            .iter()
            .map(|s| drive_trajectory(&setup, s, &mut link, &mut NoFaults).expect("the loop runs"))
            .collect();
        for r in &reports {
            let what = format!("run {run_name}, {}", r.name);
            assert_eq!(
                r.contacts_moving, 0,
                "{what}: touched the person while moving"
            );
            assert!(r.duration.is_some(), "{what}: not completed: {r:?}");
            assert!(r.errors.is_empty(), "{what}: errors {:?}", r.errors);
            assert_eq!(
                r.joint_limit_violations + r.velocity_limit_violations,
                0,
                "{what}: the true robot left its limits"
            );
            assert!(
                r.max_torque_share <= 1.0,
                "{what}: demanded torque beyond the limit"
            );
            assert!(r.min_clearance_moving > 0.0, "{what}");
        }
        let (nobody, enter, reach) = (&reports[0], &reports[1], &reports[2]);
        // nobody near: at most two major cycles lost (the first, still one
        // and rounding), no stop
        let lost = nobody.duration.unwrap() - nobody.nominal;
        assert!(
            lost <= 2.0 * run.cycle + 1e-9,
            "run {run_name}: nobody near, yet {lost} s lost"
        );
        assert!(
            nobody.stops.is_empty(),
            "run {run_name}: {:?}",
            nobody.stops
        );
        assert_eq!(nobody.latched_s, 0.0, "run {run_name}: nothing to latch");
        for r in [enter, reach] {
            let what = format!("run {run_name}, {}", r.name);
            assert!(
                r.interruptions >= 1 && r.resets >= 1,
                "{what}: the curtain saw nothing"
            );
            // latched from the report until the zone has been clear for
            // `reset_after`, and the robot could not finish inside it
            assert!(
                r.latched_s >= scenario.cell.reset_after && r.latched_s < r.duration.unwrap(),
                "{what}: latched {} s",
                r.latched_s
            );
            // the person crossed: the robot braked and waited, stationary,
            // until the zone was confirmed empty again
            assert!(!r.stops.is_empty(), "{what}: never stopped");
            let waited = r
                .cycle_trace
                .iter()
                .filter(|c| c.chosen == "keep" || c.chosen == "stop")
                .count();
            assert!(waited >= 5, "{what}: waited {waited} cycles only");
            assert!(
                r.duration.unwrap() > r.nominal + 1.0,
                "{what}: {} s for a {} s master despite the crossing",
                r.duration.unwrap(),
                r.nominal
            );
            // while the curtain was latched every safe verdict had a
            // non-negative clearance, and the robot never moved towards the
            // person with less than the capsules' margin
            assert!(
                r.cycle_trace
                    .iter()
                    .all(|c| c.clearance.is_none_or(|x| x >= 0.0))
            );
        }
        // the person who walked in came within 0.3 m of the robot's body:
        // the robot was stationary by then
        let closest = enter
            .sample_trace
            .iter()
            .map(|s| s.distance)
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest < 0.3,
            "run {run_name}: the person stayed {closest} m away"
        );
        assert!(enter.min_clearance_moving > closest, "run {run_name}");
    }
    drop(service);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `table1 --serve` with `args` fails, and its message says `why`.
fn refused(table: &std::path::Path, args: &[&str], why: &str) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_reachguard-sim"))
        .args(["table1", "--serve"])
        .args(args)
        .arg("--set")
        .arg(format!("table.path={}", table.display()))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} was accepted");
    assert!(stderr.contains(why), "{args:?}: {stderr}");
}

/// The binary end to end: `table1 --serve` on two trajectories of one run,
/// Markdown on stdout and the JSON report.
#[test]
fn the_table1_command_writes_its_report() {
    let dir = std::env::temp_dir().join(format!("reachguard-sim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("t1.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_reachguard-sim"))
        .args([
            "table1",
            "--serve",
            "--runs",
            "C",
            "--trajectories",
            "2",
            "--json",
        ])
        .arg(&json)
        .arg("--set")
        .arg(format!("table.path={}", dir.join("t.rgcells").display()))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("| **ours**: completed | 2 / 2 |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| **paper**: completed | 12 / 16 |"),
        "{stdout}"
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report[0]["name"], "C");
    assert_eq!(report[0]["trajectories"].as_array().unwrap().len(), 2);
    assert_eq!(report[0]["summary"]["contacts_moving"], 0);
    let table = dir.join("t.rgcells");
    refused(
        &table,
        &["--runs", "Z"],
        "--runs: the scenario has no run \"Z\"",
    );
    refused(
        &table,
        &["--person", "dancer"],
        "--person: no person script named \"dancer\"",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The service killed mid-motion and restarted, answers slowed past the
/// cycle, the stream dropped: the robot finishes its verified stop, is braked
/// and powered off while nothing answers (category 1), resumes when the
/// service is back, completes, and never touches the person.
#[test]
fn faults_stop_the_robot_on_its_verified_path_and_it_resumes() {
    let dir = std::env::temp_dir().join(format!("reachguard-sim-faults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let mut service = rt
        .block_on(serve(&[format!(
            "table.path={}",
            dir.join("t.rgcells").display()
        )]))
        .expect("the service starts");
    let info = rt
        .block_on(wait_ready(service.addr, Duration::from_secs(600)))
        .expect("the service gets ready");
    let scenario = Scenario::paper();
    let run = scenario.run_named("D").unwrap();
    let setup = CellSetup {
        scenario: &scenario,
        run,
        model: Arc::new(RobotModel::puma560()),
        stationary_speed: info.verifier.as_ref().unwrap().stationary_speed,
        patience_factor: 4.0,
        patience_s: 10.0,
        trace: true,
    };
    // slowed and dropped first, then killed and restarted: the restart takes
    // as long in simulated time as the service needs to get ready again
    let plan = parse_faults("slow@0.4:0.3,drop@1.0,kill@1.6,restart@2.0").unwrap();
    for spec in [
        spec(&scenario, "wrist-turn", false),
        spec(&scenario, "right-swing", true),
    ] {
        let mut link = Link::new(rt.handle().clone(), &service.addr.to_string()).unwrap();
        let mut faults = Injector::new(plan.clone(), Some(&mut service), rt.handle().clone());
        let r = drive_trajectory(&setup, &spec, &mut link, &mut faults).expect("the loop runs");
        let what = &r.name;
        assert_eq!(r.contacts_moving, 0, "{what}");
        assert!(r.duration.is_some(), "{what}: not completed");
        for kind in ["kill", "restart", "slow", "drop"] {
            assert_eq!(r.faults.get(kind), Some(&1), "{what}: {:?}", r.faults);
        }
        assert!(
            r.errors.get("down").is_some_and(|&n| n > 0),
            "{what}: {:?}",
            r.errors
        );
        assert!(r.late > 0, "{what}: the slowed answers were not late");
        assert!(
            r.cat1_stops >= 1 && r.braked_s > 0.0,
            "{what}: never braked"
        );
        assert_eq!(
            r.joint_limit_violations + r.velocity_limit_violations,
            0,
            "{what}"
        );
        // nothing answered while the service was dead: the robot stopped on
        // (or stayed on) the path it had, nothing new was switched to
        assert!(
            r.stops.contains_key("down") || r.held.contains_key("down"),
            "{what}: {:?} {:?}",
            r.stops,
            r.held
        );
        assert!(
            r.cycle_trace
                .iter()
                .filter(|c| c.t >= 1.6 && c.t < 2.0)
                .all(|c| c.chosen == "keep" || c.chosen == "brake"),
            "{what}: something was switched to while the service was dead"
        );
    }
    drop(service);
    let _ = std::fs::remove_dir_all(&dir);
}
