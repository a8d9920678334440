//! Scenario tests of the verifier with known answers (issue #3): far from the
//! curtain `follow` is safe; moving fast towards a close curtain `follow` is
//! unsafe by collision while `stop` is safe; a stop that needs more torque than
//! the motors have is `torque_limit`; a trajectory leaving the joint limits is
//! `joint_limit`; and bad requests are refused with the field named.

mod common;

use common::scenario::{curtain_x, master, request_along};
use reachguard::verify::{BrakingConfig, Reason, Verdict, Verifier, VerifierConfig, VerifyError};

fn verifier(config: VerifierConfig) -> Verifier {
    common::puma_verifier(config)
}

#[test]
fn far_from_the_curtain_follow_is_safe() {
    let v = verifier(VerifierConfig::default());
    // waist turns slowly with the arm pointing away from the curtain (−x)
    let a = [2.6, 0.2, -0.8, 0.0, 0.3, 0.0];
    let b = [2.9, 0.3, -0.9, 0.2, 0.4, 0.1];
    let m = master(&a, &b, 2.0);
    let req = request_along(&m, 0.5, 0.1, vec![curtain_x(2.5)], false);
    let resp = v.verify(&req).unwrap();
    let f = &resp.verdicts[0];
    assert!(f.safe, "{f:?}");
    assert_eq!(f.reason, Reason::Ok);
    assert_eq!(resp.selected, Some(0));
    let c = f.clearance.unwrap();
    assert!(c > 0.0 && c < 3.0, "clearance {c}");
    assert!(f.stationary_time.unwrap() > 0.2);
    assert!(f.braking_time.is_some() && f.stop.is_some());
    let tb = f.torque_bounds.as_ref().unwrap();
    for j in 0..6 {
        assert!(tb.lo[j] <= tb.hi[j]);
    }
    assert!(resp.verdicts[1].safe, "{:?}", resp.verdicts[1]);
}

#[test]
fn fast_towards_a_close_curtain_follow_collides_and_stop_is_safe() {
    let v = verifier(VerifierConfig::default());
    // arm stretched towards +x, waist swinging towards the curtain at 0.75 rad/s
    let a = [-1.4, 0.0, -1.4, 0.0, 0.0, 0.0];
    let b = [-0.2, 0.0, -1.4, 0.0, 0.0, 0.0];
    let m = master(&a, &b, 2.4);
    let req = request_along(&m, 1.1, 0.1, vec![curtain_x(1.2)], false);
    let resp = v.verify(&req).unwrap();
    let (follow, stop) = (&resp.verdicts[0], &resp.verdicts[1]);
    assert!(!follow.safe, "{follow:?}");
    assert_eq!(follow.reason, Reason::Collision, "{follow:?}");
    assert!(follow.violation_time.is_some());
    assert!(follow.clearance.unwrap() <= 0.0);
    assert!(stop.safe, "{stop:?}");
    assert_eq!(resp.selected, Some(1));
}

/// The shoulder swinging up fast, stopped with braking times from 0.02 s to
/// `t_max` (s): every stop brakes it at ~60 rad/s² or more, beyond its motor
/// torque. Checks that every candidate is `torque_limit`, unselected, with
/// shoulder torque bounds beyond 100 N·m, and returns the verdicts.
fn beyond_the_motor_torques(t_max: f64) -> Vec<Verdict> {
    let config = VerifierConfig {
        braking: BrakingConfig {
            t_min: 0.02,
            t_max,
            step: 0.02,
        },
        ..VerifierConfig::default()
    };
    let v = verifier(config);
    let a = [0.0, -0.3, -1.0, 0.0, 0.0, 0.0];
    let b = [0.0, 1.2, -1.0, 0.0, 0.0, 0.0];
    let m = master(&a, &b, 2.0);
    let req = request_along(&m, 0.8, 0.1, vec![], false);
    let resp = v.verify(&req).unwrap();
    for verdict in &resp.verdicts {
        assert!(!verdict.safe, "{verdict:?}");
        assert_eq!(verdict.reason, Reason::TorqueLimit, "{verdict:?}");
        let bounds = verdict.torque_bounds.as_ref().expect("torque bounds");
        assert!(
            bounds.hi[1] > 100.0 || bounds.lo[1] < -100.0,
            "shoulder torque {bounds:?}"
        );
    }
    assert_eq!(resp.selected, None);
    resp.verdicts
}

#[test]
fn a_stop_beyond_the_motor_torques_is_torque_limit() {
    // only very short braking times
    beyond_the_motor_torques(0.02);
}

/// The longest braking time stops in time but beyond the motor torques: its
/// torques, checked only once it is known to stop in time, make it the
/// reported stop, with its torque bounds and the time of the violation.
#[test]
fn a_stop_in_time_beyond_the_motor_torques_is_reported_with_its_torques() {
    for verdict in beyond_the_motor_torques(0.04) {
        assert_eq!(verdict.braking_time, Some(0.04), "{verdict:?}");
        let t = verdict.violation_time.expect("a violation time");
        // the stop starts at 0.1 s: in it, or in the interval that holds its start
        assert!(t >= 0.1 - 0.004 - 1e-9, "the violation is in the stop: {t}");
    }
}

#[test]
fn leaving_the_joint_limits_is_joint_limit() {
    let v = verifier(VerifierConfig::default());
    // wrist bend towards its +100° limit (1.745 rad) and beyond
    let a = [0.0, 0.3, -1.0, 0.0, 1.5, 0.0];
    let b = [0.0, 0.3, -1.0, 0.0, 1.9, 0.0];
    let m = master(&a, &b, 0.8);
    let req = request_along(&m, 0.35, 0.1, vec![], false);
    let resp = v.verify(&req).unwrap();
    let f = &resp.verdicts[0];
    assert!(!f.safe);
    assert_eq!(f.reason, Reason::JointLimit, "{f:?}");
    let t = f.violation_time.unwrap();
    assert!(t > 0.0 && t < 0.3, "violation at {t}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let v = verifier(VerifierConfig::default());
    let a = [-1.2, 0.0, -1.4, 0.0, 0.0, 0.0];
    let b = [0.0, 0.0, -1.4, 0.0, 0.0, 0.0];
    let m = master(&a, &b, 1.6);
    let req = request_along(&m, 0.55, 0.1, vec![curtain_x(1.6)], true);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut r = pool.install(|| v.verify(&req).unwrap());
        r.compute_us = 0;
        serde_json::to_string(&r).unwrap()
    };
    let one = run(1);
    // several times: the threads race for the shared homogeneous bounds
    for _ in 0..4 {
        assert_eq!(one, run(4));
    }
}

#[test]
fn sets_cover_the_checked_horizon() {
    let v = verifier(VerifierConfig::default());
    let a = [2.6, 0.2, -0.8, 0.0, 0.3, 0.0];
    let b = [2.9, 0.3, -0.9, 0.2, 0.4, 0.1];
    let m = master(&a, &b, 2.0);
    let req = request_along(&m, 0.5, 0.1, vec![curtain_x(2.5)], true);
    let resp = v.verify(&req).unwrap();
    let f = &resp.verdicts[0];
    let sets = f.sets.as_ref().unwrap();
    assert!(!sets.is_empty());
    assert!(sets[0].t0 == 0.0);
    for w in sets.windows(2) {
        assert!(
            w[1].t0 <= w[0].t1,
            "gap between {} and {}",
            w[0].t1,
            w[1].t0
        );
    }
    let last = sets.last().unwrap();
    assert!(last.t1 >= f.stationary_time.unwrap() - 1e-9);
    for s in sets {
        // one zonotope per capsule, in link order
        let capsules: usize = v.model().links.iter().map(|l| l.collision.len()).sum();
        assert_eq!(s.links.len(), capsules);
        assert!(s.links.windows(2).all(|w| w[0].link <= w[1].link));
        assert_eq!(s.links.last().unwrap().link, 5);
        for j in 0..6 {
            assert!(s.q_lo[j] <= s.q_hi[j] && s.qd_lo[j] <= s.qd_hi[j]);
        }
    }
}

#[test]
fn bad_requests_name_the_field() {
    let v = verifier(VerifierConfig::default());
    let m = master(&[0.0; 6], &[0.5; 6], 2.0);
    let base = request_along(&m, 0.5, 0.1, vec![curtain_x(2.0)], false);
    let field_of = |req: &reachguard::verify::VerifyRequest| match v.verify(req) {
        Err(VerifyError::Invalid(e)) => e.field,
        other => panic!("expected a validation error, got {other:?}"),
    };
    let mut r = base.clone();
    r.state.q[2] = f64::NAN;
    assert_eq!(field_of(&r), "state.q[2]");
    let mut r = base.clone();
    r.state.qd.pop();
    assert_eq!(field_of(&r), "state.qd");
    let mut r = base.clone();
    r.candidates.clear();
    assert_eq!(field_of(&r), "candidates");
    let mut r = base.clone();
    r.committed.pieces[0].duration = -0.1;
    assert_eq!(field_of(&r), "committed.pieces[0].duration");
    let mut r = base.clone();
    r.candidates[0].trajectory.as_mut().unwrap().pieces[0].coeffs[3][0] += 0.01;
    assert!(
        field_of(&r).starts_with("candidates[0].trajectory"),
        "{}",
        field_of(&r)
    );
    let mut r = base.clone();
    r.human.light_curtains[0].normal = [0.0, 0.0, 2.0];
    assert_eq!(field_of(&r), "human.light_curtains[0].normal");
    let mut r = base.clone();
    r.candidates[1].stop = false;
    assert_eq!(field_of(&r), "candidates[1]");
}

/// A braking grid of one time (`t_min = t_max`) whose only stop does not stop
/// in time: an unsafe verdict naming that braking time, not a panic (issue
/// #9, item 6).
#[test]
fn a_one_time_braking_grid_that_fails_answers() {
    let v = verifier(VerifierConfig {
        braking: BrakingConfig {
            t_min: 0.5,
            t_max: 0.5,
            step: 0.02,
        },
        ..VerifierConfig::default()
    });
    // as above: the waist swings towards a close curtain; a 0.5 s stop is too long
    let a = [-1.4, 0.0, -1.4, 0.0, 0.0, 0.0];
    let b = [-0.2, 0.0, -1.4, 0.0, 0.0, 0.0];
    let m = master(&a, &b, 2.4);
    let req = request_along(&m, 1.1, 0.1, vec![curtain_x(1.2)], false);
    let resp = v.verify(&req).unwrap();
    // follow collides before its stop; the stop candidate searches the grid
    assert!(!resp.verdicts[0].safe);
    let stop = &resp.verdicts[1];
    assert!(!stop.safe, "{stop:?}");
    assert_eq!(stop.braking_time, Some(0.5), "{stop:?}");
    assert!(stop.stop.is_some());
    assert_eq!(resp.selected, None);
}

/// The verifier's planned stops start and end on the drive's samples when
/// the major cycle is a whole number of minor cycles: no pulse widens their
/// sets. Off the sample grid the same motion is verified too (pulses), with
/// sets at least as wide.
#[test]
fn joins_between_samples_cost_a_little_width_not_soundness() {
    let v = verifier(VerifierConfig {
        braking: BrakingConfig {
            t_min: 0.1,
            t_max: 0.1,
            step: 0.02,
        },
        ..VerifierConfig::default()
    });
    let m = master(&[0.0; 6], &[0.5; 6], 2.0);
    let mut widths = Vec::new();
    for cycle in [0.1, 0.1013] {
        let mut req = request_along(&m, 0.8, cycle, vec![], true);
        req.candidates.truncate(1);
        let resp = v.verify(&req).unwrap();
        let d = &resp.verdicts[0];
        assert!(d.safe, "{cycle}: {d:?}");
        let sets = d.sets.as_ref().unwrap();
        // the interval right after the stop's start (2 cycles in)
        let s = sets.iter().find(|s| s.t0 >= 2.0 * cycle).unwrap();
        widths.push(s.qd_hi[1] - s.qd_lo[1]);
    }
    assert!(widths[1] > widths[0], "{widths:?}");
}
