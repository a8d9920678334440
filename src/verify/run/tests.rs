//! Unit tests of [`super::Run`] and [`super::first_failure`]: the folds of a
//! run, and the first failing interval of a span found by parts.

use super::{Run, first_failure};
use crate::verify::Reason;

/// A clearance that is not a number folds into the run as a collision.
#[test]
fn a_nan_clearance_is_a_collision() {
    let mut r = Run::new();
    r.add_clearance(0.3);
    r.add_clearance(f64::NAN);
    assert_eq!(r.clearance, f64::NEG_INFINITY);
    r.add_clearance(0.1);
    assert_eq!(r.clearance, f64::NEG_INFINITY);
}

/// The first failing interval and why ([`first_failure`]'s answer).
type Found = Option<(usize, Reason)>;

/// Spans over per-interval clearances `c` (m): a span fails by collision
/// when its least clearance, less `inflation` per interval beyond the
/// first (a coarse box is looser), is `≤ 0`. Returns what
/// [`first_failure`] found over the whole range and the spans it checked.
fn cover(c: &[f64], inflation: f64) -> (Found, Vec<(usize, usize)>) {
    let mut checked = Vec::new();
    let found = first_failure::<()>(0, c.len(), None, &mut |k, n| {
        checked.push((k, n));
        let least = c[k..k + n].iter().copied().fold(f64::INFINITY, f64::min);
        Ok((least - inflation * (n - 1) as f64 <= 0.0).then_some(Reason::Collision))
    })
    .unwrap();
    (found, checked)
}

/// Whatever the clearances, the interval found is the first that fails
/// alone, and the spans that passed cover every interval before it:
/// the proof the violation is the first.
#[test]
fn the_first_failure_is_the_first_interval_failing_alone() {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for case in 0..2000 {
        let n = 1 + (next() * 40.0) as usize;
        let c: Vec<f64> = (0..n).map(|_| next() * 1.2 - 0.1).collect();
        let inflation = [0.0, 0.001, 0.02][case % 3];
        let (found, checked) = cover(&c, inflation);
        let expected = c.iter().position(|&x| x <= 0.0);
        assert_eq!(found.map(|f| f.0), expected, "{c:?}");
        // the passing spans cover 0 .. expected (or everything)
        let upto = expected.unwrap_or(n);
        let mut covered = vec![false; n];
        for &(k, m) in &checked {
            let least = c[k..k + m].iter().copied().fold(f64::INFINITY, f64::min);
            if least - inflation * (m - 1) as f64 > 0.0 {
                covered[k..k + m].iter_mut().for_each(|x| *x = true);
            }
        }
        assert!(covered[..upto].iter().all(|&x| x), "{c:?} {checked:?}");
    }
}

/// Towards a curtain (the clearance falls steadily and the collision is
/// near the end of the window) the spans shrink towards it: one check per
/// halving, where checking each right half first takes two.
#[test]
fn an_approaching_collision_takes_one_check_per_halving() {
    for at in [17, 24, 28, 30, 31] {
        let c: Vec<f64> = (0..32)
            .map(|i| 0.01 * (at as f64 - i as f64) - 0.001)
            .collect();
        let (found, checked) = cover(&c, 0.0001);
        assert_eq!(found, Some((at, Reason::Collision)), "{checked:?}");
        assert!(checked.len() <= 7, "collision at {at}: {checked:?}");
    }
}

/// Other failures are bisected plainly: a right half is checked whole
/// first, so a failure the coarse box alone made costs three checks.
#[test]
fn other_failures_check_the_right_half_whole() {
    let mut checked = Vec::new();
    let found = first_failure::<()>(0, 32, None, &mut |k, n| {
        checked.push((k, n));
        Ok((n == 32).then_some(Reason::TorqueLimit))
    })
    .unwrap();
    assert_eq!(found, None);
    assert_eq!(checked, vec![(0, 32), (0, 16), (16, 16)]);
    // and a known failure splits the span without checking it
    checked.clear();
    let found = first_failure::<()>(0, 4, Some(Reason::Collision), &mut |k, n| {
        checked.push((k, n));
        Ok(None)
    })
    .unwrap();
    assert_eq!(found, None);
    assert_eq!(checked, vec![(0, 2), (2, 1), (3, 1)]);
}

#[test]
fn span_check_errors_propagate() {
    let r = first_failure(0, 8, None, &mut |_, n| {
        if n < 8 {
            Err("deadline")
        } else {
            Ok(Some(Reason::Collision))
        }
    });
    assert_eq!(r, Err("deadline"));
}

/// A later run folds in: its violation only when there is none yet, its
/// stationary time, the least clearance, the hull of the torques, its sets.
#[test]
fn merging_keeps_the_first_violation_and_folds_the_rest() {
    let torque = |lo: f64, hi: f64| vec![crate::interval::Interval::new(lo, hi).unwrap()];
    let mut head = Run::new();
    head.add_clearance(0.5);
    head.add_torque(torque(-1.0, 1.0));
    let mut tail = Run::failed(Reason::Collision, 0.2);
    tail.stationary_time = Some(1.0);
    tail.add_clearance(0.1);
    tail.add_torque(torque(-2.0, 0.5));
    head.merge(tail);
    assert_eq!(head.violation, Some((Reason::Collision, 0.2)));
    assert_eq!(head.stationary_time, Some(1.0));
    assert_eq!(head.clearance, 0.1);
    assert_eq!(head.torque, Some(torque(-2.0, 1.0)));
    // the first violation stays
    head.merge(Run::failed(Reason::TorqueLimit, 0.4));
    assert_eq!(head.violation, Some((Reason::Collision, 0.2)));
    assert_eq!(head.stationary_time, None);
}

/// A failure expected of a single interval is not taken on trust: the
/// interval is checked (no violation rests on a coarse check).
#[test]
fn a_known_failure_of_one_interval_is_checked() {
    let mut checked = Vec::new();
    let found = first_failure::<()>(5, 1, Some(Reason::Collision), &mut |k, n| {
        checked.push((k, n));
        Ok(None)
    })
    .unwrap();
    assert_eq!(found, None);
    assert_eq!(checked, vec![(5, 1)]);
}

/// Probes keep their spans only without sets; the full check wants torques.
#[test]
fn which_checks_each_run_wants() {
    use super::Want;
    let flags = |w: Want| (w.torque, w.sets, w.keep);
    for sets in [false, true] {
        assert_eq!(flags(Want::all(sets)), (true, sets, false));
        assert_eq!(flags(Want::probe(sets)), (false, false, !sets));
    }
    assert_eq!(flags(Want::KEEP), (false, false, true));
    assert_eq!(flags(Want::QUICK), (false, false, false));
}
