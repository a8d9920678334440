//! Unit tests of [`Trajectory`](super::Trajectory): the JSON contract, point
//! values and ranges over several pieces, validation, slicing and scaling.

use super::*;
use crate::trajectory::ContinuityTolerance;
use crate::trajectory::fixtures::two_pieces;

#[test]
fn json_contract_round_trips() {
    let json = r#"{"pieces": [{"duration": 0.004, "coeffs": [[1.0, 2.0], [3.0]]}]}"#;
    let t: Trajectory = serde_json::from_str(json).unwrap();
    assert_eq!(t.pieces[0].duration, 0.004);
    assert_eq!(t.pieces[0].coeffs, vec![vec![1.0, 2.0], vec![3.0]]);
    let back: Trajectory = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
    assert_eq!(back, t);
    assert!(t.validate(2).is_ok());
}

#[test]
fn evaluation_across_pieces() {
    let t = two_pieces();
    assert_eq!(t.total_duration(), 0.75);
    assert!(t.duration_enclosure().unwrap().contains(0.75));
    assert_eq!(t.position_at(0.25).unwrap(), vec![0.0625, 0.75]);
    assert_eq!(t.velocity_at(0.6).unwrap()[0], 1.0 + 2.0 * (0.6 - 0.5));
    assert_eq!(t.acceleration_at(0.7).unwrap(), vec![2.0, 0.0]);
    assert_eq!(t.jerk_at(0.7).unwrap(), vec![0.0, 0.0]);
    // The boundary belongs to the later piece; both agree here.
    let s = t.state_at(0.5).unwrap();
    assert_eq!(s.q, vec![0.25, 0.5]);
    assert_eq!(s.qd, vec![1.0, -1.0]);
    let e = t.end_state().unwrap();
    assert_eq!(e.q, vec![0.25 + 0.25 + 0.0625, 0.25]);
    assert_eq!(e, t.state_at(0.75).unwrap());
    assert!(
        t.check_internal_continuity(&ContinuityTolerance::default())
            .is_ok()
    );
}

#[test]
fn time_outside_the_domain_is_an_error() {
    let t = two_pieces();
    assert_eq!(t.position_at(-0.1).unwrap_err().field(), "t");
    assert_eq!(t.position_at(0.76).unwrap_err().field(), "t");
    assert_eq!(t.position_at(f64::NAN).unwrap_err().field(), "t");
    assert_eq!(t.ranges(0.2, 0.1).unwrap_err().field(), "tb");
    assert_eq!(t.ranges(-1.0, 0.1).unwrap_err().field(), "ta");
    assert_eq!(t.ranges(0.0, 0.8).unwrap_err().field(), "tb");
    assert!(Trajectory::default().end_state().is_err());
    let bad = Trajectory::new(vec![Piece::new(f64::NAN, vec![vec![0.0]])]);
    assert_eq!(
        bad.position_at(0.0).unwrap_err().field(),
        "pieces[0].duration"
    );
}

#[test]
fn ranges_hull_over_pieces() {
    let t = two_pieces();
    // [0.4, 0.6]: q0 from 0.16 to 0.25 + 0.1 + 0.01 = 0.36.
    let r = t.ranges(0.4, 0.6).unwrap();
    assert!(r.q[0].contains(0.16) && r.q[0].contains(0.36));
    assert!(
        r.q[0].lo() > 0.16 - 1e-12 && r.q[0].hi() < 0.36 + 1e-12,
        "{:?}",
        r.q[0]
    );
    assert!(r.qd[0].contains(0.8) && r.qd[0].contains(1.2));
    assert!(r.qd[0].width() < 0.4 + 1e-12);
    assert!(r.qdd[0].contains(2.0) && r.qdd[0].width() < 1e-12);
    assert!(r.q[1].contains(0.4) && r.q[1].contains(0.6));
    // A point query at the join contains both sides' values.
    let r = t.ranges(0.5, 0.5).unwrap();
    assert!(r.q[0].contains(0.25) && r.q[0].width() < 1e-12);
    // Whole trajectory.
    let r = t.ranges(0.0, t.total_duration()).unwrap();
    assert!(r.q[0].contains(0.0) && r.q[0].contains(0.5625));
}

#[test]
fn validation_names_each_field() {
    let ok = two_pieces();
    assert!(ok.validate(2).is_ok());
    let field = |t: &Trajectory| t.validate(2).unwrap_err().field().to_string();

    assert_eq!(field(&Trajectory::default()), "pieces");
    let mut t = ok.clone();
    t.pieces[1].duration = 0.0;
    assert_eq!(field(&t), "pieces[1].duration");
    t.pieces[1].duration = -1.0;
    assert_eq!(field(&t), "pieces[1].duration");
    t.pieces[1].duration = f64::INFINITY;
    assert_eq!(field(&t), "pieces[1].duration");
    let mut t = ok.clone();
    t.pieces[1].coeffs.push(vec![0.0]);
    assert!(matches!(
        t.validate(2),
        Err(TrajectoryError::WrongLength {
            expected: 2,
            found: 3,
            ..
        })
    ));
    assert_eq!(field(&t), "pieces[1].coeffs");
    let mut t = ok.clone();
    t.pieces[0].coeffs[1] = vec![0.0; 9];
    assert!(matches!(
        t.validate(2),
        Err(TrajectoryError::DegreeTooHigh { found: 9, .. })
    ));
    assert_eq!(field(&t), "pieces[0].coeffs[1]");
    let mut t = ok.clone();
    t.pieces[0].coeffs[1] = vec![];
    assert_eq!(field(&t), "pieces[0].coeffs[1]");
    let mut t = ok.clone();
    t.pieces[1].coeffs[0][2] = f64::NAN;
    assert!(matches!(
        t.validate(2),
        Err(TrajectoryError::NonFinite { .. })
    ));
    assert_eq!(field(&t), "pieces[1].coeffs[0][2]");
    let mut t = ok.clone();
    t.pieces[1].coeffs[1] = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e300];
    t.pieces[1].duration = 100.0;
    assert!(matches!(
        t.validate(2),
        Err(TrajectoryError::Overflow { .. })
    ));
    assert_eq!(field(&t), "pieces[1].coeffs[1]");
    let t = Trajectory::new(vec![
        Piece::new(f64::MAX, vec![vec![0.0]]),
        Piece::new(f64::MAX, vec![vec![0.0]]),
    ]);
    assert_eq!(t.validate(1).unwrap_err().field(), "pieces");
    // And the prefix the service adds.
    let e = Trajectory::default()
        .validate(6)
        .unwrap_err()
        .prefixed("candidates[1].trajectory");
    assert_eq!(e.field(), "candidates[1].trajectory.pieces");
}

#[test]
fn unvalidated_rows_do_not_panic() {
    let t = Trajectory::new(vec![Piece::new(
        1.0,
        vec![vec![0.0; 9], vec![f64::NAN], vec![]],
    )]);
    let q = t.position_at(0.5).unwrap();
    assert!(q.iter().all(|v| v.is_nan()));
    let r = t.ranges(0.0, 1.0).unwrap();
    assert!(r.q.iter().all(|i| *i == Interval::ENTIRE));
}
#[test]
fn append_slice_scale_and_stationary() {
    let mut t = two_pieces();
    assert_eq!(t.stationary_from(), None);
    let end = t.end_state().unwrap();
    t.append(&Trajectory::single(Piece::constant(0.25, &end.q).unwrap()));
    assert_eq!(t.pieces.len(), 3);
    assert_eq!(t.stationary_from(), Some(0.75));
    assert_eq!(t.total_duration(), 1.0);

    let s = t.slice(0.3, 0.6).unwrap();
    assert_eq!(s.pieces.len(), 2);
    assert!((s.total_duration() - 0.3).abs() < 1e-15);
    for k in 0..=30 {
        let x = k as f64 * 0.01;
        let a = s.position_at(x.min(s.total_duration())).unwrap();
        let b = t.position_at(0.3 + x).unwrap();
        assert!(
            (a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14,
            "{x}"
        );
    }
    assert_eq!(t.slice(0.6, 0.3).unwrap_err().field(), "tb");

    let h = t.time_scaled(0.5).unwrap();
    assert_eq!(h.total_duration(), 2.0);
    let a = h.state_at(0.8).unwrap();
    let b = t.state_at(0.4).unwrap();
    assert!((a.q[0] - b.q[0]).abs() < 1e-15);
    assert!((a.qd[0] - 0.5 * b.qd[0]).abs() < 1e-15);
    assert!((a.qdd[0] - 0.25 * b.qdd[0]).abs() < 1e-15);
    assert_eq!(t.time_scaled(0.0).unwrap_err().field(), "sigma");
    let both = two_pieces().then(two_pieces());
    assert_eq!(both.pieces.len(), 4);
}
