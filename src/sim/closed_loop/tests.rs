//! The closed loop's schedules: where steps end, when the drive samples,
//! what the observer sees, the brakes.

use std::sync::Arc;

use super::*;
use crate::robot::RobotModel;
use crate::sim::Sensor;
use crate::trajectory::rest_to_rest;

const A: [f64; 6] = [0.1, -0.5, 0.3, 0.2, -0.4, 0.6];
const B: [f64; 6] = [0.4, -0.2, 0.1, 0.5, -0.1, 0.2];

/// An exact drive of the PUMA 560 with `sample_time = ts` on `desired`,
/// undisturbed, from `A` moving at 0.05 rad/s per joint.
fn exact_loop(ts: f64, desired: Trajectory, schedule: Schedule) -> ClosedLoop {
    let mut model = RobotModel::puma560();
    model.controller.sample_time = ts;
    let model = Arc::new(model);
    let drive = Drive::new(model.clone(), Sensor::exact(6), desired, 0.0);
    let plant = Plant::new(model, &A, &[0.05; 6]);
    let randomness = Randomness::Shared(Rng::new(1));
    ClosedLoop::new(plant, drive, DisturbanceKind::Zero, randomness, schedule)
}

#[test]
fn a_clocked_run_samples_every_minor_cycle_and_holds_the_torque_between() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let (grid, end) = (5e-4, 0.0203);
    let mut lp = exact_loop(0.004, desired, Schedule::Clocked { grid, end });
    let mut seen: Vec<(f64, bool, Vec<f64>)> = Vec::new();
    lp.run(|lp, p| seen.push((p.t, p.closes_cycle, lp.torque().to_vec())))
        .unwrap();
    // the start, 8 grid steps per 4 ms sample, and the end off the grid
    assert_eq!(seen.len(), 1 + 40 + 1);
    assert_eq!(seen[0].0, 0.0);
    assert_eq!(seen.last().unwrap().0, end);
    for (i, (t, closes, tau)) in seen.iter().enumerate().skip(1) {
        let on_sample = i % 8 == 0;
        assert!((t - (i as f64 * grid).min(end)).abs() < 1e-12, "{i}: {t}");
        assert_eq!(*closes, on_sample || i == seen.len() - 1, "{i}: {t}");
        // a sample's torque is seen at its own time; in between it is held
        let (_, _, before) = &seen[i - 1];
        assert_eq!(tau == before, !on_sample, "{i}: {t}");
    }
}

#[test]
fn the_continuous_law_cuts_its_steps_at_the_joins() {
    let mid = [0.2, -0.4, 0.2, 0.3, -0.3, 0.5];
    let desired = rest_to_rest(&A, &mid, 0.0013)
        .unwrap()
        .then(rest_to_rest(&mid, &B, 0.002).unwrap());
    let (grid, end) = (5e-4, 0.003);
    let mut lp = exact_loop(0.0, desired, Schedule::Clocked { grid, end });
    let mut times = Vec::new();
    lp.run(|_, p| {
        assert!(p.closes_cycle, "the continuous law samples at every point");
        times.push(p.t);
    })
    .unwrap();
    assert!(times.contains(&0.0013), "{times:?}");
    assert!((times.last().unwrap() - end).abs() < 1e-12, "{times:?}");
    // the start, then 0.5, 1, the join, 1.5, 2, 2.5 and the end (3 ms)
    assert_eq!(times.len(), 1 + 7, "{times:?}");
}

#[test]
fn a_paced_cycle_is_its_substeps_and_the_brakes_hold_the_arm() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let mut lp = exact_loop(0.004, desired, Schedule::Paced { substeps: 8 });
    lp.sample(0.0);
    let mut seen = Vec::new();
    let reached = lp
        .step_minor(0.0, |_, p| seen.push((p.t, p.h, p.closes_cycle)))
        .unwrap();
    assert_eq!(seen.len(), 8);
    assert!(seen.iter().all(|&(_, h, _)| h == 0.0005));
    assert_eq!(seen.iter().filter(|s| s.2).count(), 1);
    assert_eq!((seen[7].0, seen[7].2), (reached, true));
    assert!((reached - 0.004).abs() < 1e-15);
    assert!(lp.plant().q.iter().zip(&A).any(|(q, a)| q != a), "it moved");
    lp.set_brakes(true);
    lp.sample(reached);
    let q = lp.plant().q.clone();
    lp.step_minor(reached, |lp, _| assert!(lp.braked()))
        .unwrap();
    assert_eq!(lp.plant().q, q, "held");
    assert!(lp.plant().qd.iter().all(|&v| v == 0.0));
}

#[test]
fn a_paced_loop_measures_the_equivalent_disturbance_at_each_cycle_start() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let mut lp =
        exact_loop(0.004, desired, Schedule::Paced { substeps: 4 }).measuring_model_error();
    lp.sample(0.0);
    let mut measured = Vec::new();
    lp.step_minor(0.0, |_, p| measured.push(p.equivalent_disturbance.clone()))
        .unwrap();
    assert!(measured[1..].iter().all(Option::is_none));
    // the plant is the drive's model and nothing disturbs it: d_eq = d = 0
    let eq = measured[0].as_ref().expect("at the first step");
    assert!(eq.iter().all(|e| e.abs() < 1e-9), "{eq:?}");
}

#[test]
fn a_drive_with_a_phase_samples_that_much_after_each_multiple_of_the_sample_time() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let (grid, end) = (5e-4, 0.0203);
    let timing = DriveTiming {
        phase: 0.001,
        delay: 0,
    };
    let mut lp = exact_loop(0.004, desired, Schedule::Clocked { grid, end }).with_timing(timing);
    let mut samples = Vec::new();
    lp.run(|_, p| {
        if p.closes_cycle {
            samples.push(p.t)
        }
    })
    .unwrap();
    // the torque held from 0, then samples at 3, 7, 11, 15, 19 ms, and the end
    let expected = [0.0, 0.003, 0.007, 0.011, 0.015, 0.019, end];
    assert_eq!(samples.len(), expected.len(), "{samples:?}");
    for (t, e) in samples.iter().zip(expected) {
        assert!((t - e).abs() < 1e-12, "{samples:?}");
    }
}

#[test]
fn a_delayed_drive_applies_each_torque_one_sample_late() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let (grid, end) = (5e-4, 0.0203);
    let timing = DriveTiming {
        phase: 0.0,
        delay: 1,
    };
    let mut lp = exact_loop(0.004, desired, Schedule::Clocked { grid, end }).with_timing(timing);
    // at every sample: (what the drive computed, what it applies)
    let mut at_samples: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    lp.run(|lp, p| {
        if p.closes_cycle && p.t < end - 1e-12 {
            at_samples.push((lp.drive().torque().to_vec(), lp.torque().to_vec()));
        }
    })
    .unwrap();
    assert_eq!(at_samples.len(), 6);
    // the first torque computed is held until the delay has passed
    assert_eq!(at_samples[0].1, at_samples[0].0);
    assert_eq!(at_samples[1].1, at_samples[0].0);
    for i in 2..at_samples.len() {
        assert_eq!(at_samples[i].1, at_samples[i - 1].0, "sample {i}");
        assert_ne!(at_samples[i].1, at_samples[i].0, "sample {i}");
    }
}

#[test]
#[should_panic(expected = "is not in [0, T_s")]
fn a_phase_of_a_whole_sample_time_is_refused() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let schedule = Schedule::Clocked {
        grid: 5e-4,
        end: 0.01,
    };
    let _ = exact_loop(0.004, desired, schedule).with_timing(DriveTiming {
        phase: 0.004,
        delay: 0,
    });
}

#[test]
fn the_loop_runs_the_drive_its_robot_file_states() {
    let desired = rest_to_rest(&A, &B, 0.5).unwrap();
    let schedule = Schedule::Clocked {
        grid: 5e-4,
        end: 0.01,
    };
    let lp = exact_loop(0.004, desired.clone(), schedule);
    assert_eq!(lp.timing(), DriveTiming::default());
    assert!(!lp.drive().estimates_velocity());
    let mut model = RobotModel::puma560();
    model.controller.delay = 1;
    model.controller.measurement.velocity = crate::robot::VelocityEstimate::BackwardDifference;
    let model = Arc::new(model);
    let drive = Drive::new(model.clone(), Sensor::exact(6), desired, 0.0);
    let plant = Plant::new(model, &A, &[0.05; 6]);
    let lp = ClosedLoop::new(
        plant,
        drive,
        DisturbanceKind::Zero,
        Randomness::Shared(Rng::new(1)),
        schedule,
    );
    assert_eq!(
        lp.timing(),
        DriveTiming {
            phase: 0.0,
            delay: 1
        }
    );
    assert!(lp.drive().estimates_velocity());
}
