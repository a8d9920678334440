//! Unit tests of the joins: which joins are sample instants, which become
//! pulses, how the pulses beyond the largest fold into the slack, and the
//! motion bounds.

use super::{Joins, MAX_PULSES, motion_bounds, on_sample};
use crate::interval::Interval;
use crate::reach::{DIRECTIONS, ErrorReach};
use crate::robot::RobotModel;
use crate::trajectory::{Piece, Timeline, Trajectory};

#[test]
fn a_join_within_a_nanosecond_of_a_sample_is_on_it() {
    let ts = 0.004;
    // 0.1 is not a float multiple of 0.004: the rounding is absorbed
    for t in [0.0, ts, 0.1, 0.1 + 0.5e-9, 0.1 - 0.5e-9, 25.0 * ts] {
        assert!(on_sample(ts, Interval::point(t)), "{t}");
    }
    for t in [0.1 + 2e-9, 0.1 - 2e-9, 0.5 * ts, 0.1 + 0.5 * ts] {
        assert!(!on_sample(ts, Interval::point(t)), "{t}");
    }
    // an enclosure wider than the tolerance may hold a time off the sample
    assert!(!on_sample(
        ts,
        Interval::new(0.1 - 2e-9, 0.1 + 2e-9).unwrap()
    ));
    // a continuous law has every instant as a sample
    assert!(on_sample(0.0, Interval::point(0.1 + 0.5 * ts)));
}

/// Pieces of constant accelerations `acc[i]` (rad/s², every joint alike),
/// each lasting `duration` (s), joined continuously in position and
/// velocity.
fn accelerations(n: usize, duration: f64, acc: &[f64]) -> Timeline {
    let (mut q, mut qd) = (0.3, 0.1);
    let pieces = acc
        .iter()
        .map(|&a| {
            let piece = Piece::new(duration, vec![vec![q, qd, 0.5 * a]; n]);
            q += qd * duration + 0.5 * a * duration * duration;
            qd += a * duration;
            piece
        })
        .collect();
    Timeline::new(Trajectory::new(pieces)).expect("polynomial rows")
}

/// The PUMA 560's error systems over 100 intervals of 4 ms.
fn reach(model: &RobotModel) -> ErrorReach {
    let ctl = &model.controller;
    ErrorReach::new(&ctl.kp, &ctl.kv, &ctl.ki, 0.004, 100, ctl.sample_time).expect("valid gains")
}

/// An acceleration jump between samples is a pulse at least as large as the
/// jump; at a sample instant it is none.
#[test]
fn an_acceleration_jump_between_samples_is_a_pulse() {
    let model = RobotModel::puma560();
    let (n, ts) = (model.dof(), model.controller.sample_time);
    assert!(ts > 0.0, "the PUMA's drive samples");
    let mut off = Joins::default();
    off.add(&model, &accelerations(n, 2.37 * ts, &[1.0, -2.0]), 0);
    assert_eq!(off.pulses.len(), 1);
    let pulse = &off.pulses[0];
    assert!(pulse.t_lo <= 2.37 * ts && 2.37 * ts <= pulse.t_hi);
    assert!(pulse.amp.iter().all(|&a| a >= 3.0), "{:?}", pulse.amp);
    // position and velocity are continuous: jumps of rounding only
    assert!(off.jumps.iter().all(|d| d.hi() < 1e-12), "{:?}", off.jumps);
    let mut on = Joins::default();
    on.add(&model, &accelerations(n, 3.0 * ts, &[1.0, -2.0]), 0);
    assert!(on.pulses.is_empty());
    assert_eq!(on.jumps.len(), n);
    // joins from a later piece on only
    let mut later = Joins::default();
    later.add(&model, &accelerations(n, 2.37 * ts, &[1.0, -2.0, 4.0]), 1);
    assert_eq!(later.pulses.len(), 1);
    assert!(later.pulses[0].amp.iter().all(|&a| a >= 6.0));
}

/// The largest pulses are kept in time, largest first; the rest count with
/// their peak in the uniform slack.
#[test]
fn pulses_beyond_the_largest_fold_into_the_slack() {
    let model = RobotModel::puma560();
    let (n, ts) = (model.dof(), model.controller.sample_time);
    let reach = reach(&model);
    // joins between samples: jumps of 1, 2, …, 11 rad/s² (0, 1, −1, 2, −2, …)
    let acc: Vec<f64> = (0..12_i32)
        .map(|i| if i % 2 == 1 { (i + 1) / 2 } else { -(i / 2) } as f64)
        .collect();
    let mut joins = Joins::default();
    joins.add(&model, &accelerations(n, 2.37 * ts, &acc), 0);
    assert_eq!(joins.pulses.len(), 11);
    let (slack, kept) = joins.slack(&reach);
    assert_eq!(kept.len(), MAX_PULSES);
    let peak = |p: &super::Pulse| p.amp.iter().cloned().fold(0.0, f64::max);
    assert!(kept.windows(2).all(|w| peak(&w[0]) >= peak(&w[1])));
    let least_kept = peak(kept.last().expect("kept pulses"));
    assert!(least_kept >= 4.0, "the 8 largest of 1..=11 are 4..=11");
    for (j, jr) in reach.joints.iter().enumerate() {
        assert_eq!(slack[j].len(), DIRECTIONS);
        for (d, &s) in slack[j].iter().enumerate() {
            // the three folded pulses (about 1, 2 and 3 rad/s²) at their peak
            let folded = 6.0 * jr.pulse_peak(d);
            assert!(s >= folded, "joint {j}, direction {d}");
            assert!(s <= 1.01 * folded + 1e-9, "joint {j}, direction {d}");
        }
    }
    // without pulses or jumps there is no slack
    let (slack, kept) = Joins::default().slack(&reach);
    assert!(kept.is_empty());
    assert!(slack.iter().flatten().all(|&s| s == 0.0));
}

#[test]
fn motion_bounds_cover_the_pieces_from_the_first_asked() {
    let timeline = accelerations(2, 0.1, &[3.0, -1.0]);
    let all = motion_bounds(&timeline, 0, 2);
    let last = motion_bounds(&timeline, 1, 2);
    for j in 0..2 {
        assert!(all.qdd[j] >= 3.0 && last.qdd[j] >= 1.0 && last.qdd[j] < 3.0);
        // q̇ = 0.1 + 3 t on the first piece, 0.4 − t on the second
        assert!(all.qd[j] >= 0.4 && last.qd[j] >= 0.4);
        assert!(all.jerk[j] <= 1e-12);
    }
}
