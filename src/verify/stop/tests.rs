//! Unit tests of [`super::search_braking`], the braking search of Fig. 4
//! alone (the probes are stand-ins: which braking times are safe is given).

use super::search_braking;

/// Runs the search over `n` braking times (0.02 s apart, the stop
/// starting at 0.1 s) where the stops with times `≤ best` are safe and the
/// others fail when the human set reaches the robot, just after the best
/// stop would have ended (a monotone case; `best = None`: none is safe,
/// failing at 0.1 s).
fn search(n: usize, best: Option<usize>) -> (Option<usize>, Vec<usize>) {
    let times: Vec<f64> = (0..n).map(|i| 0.02 * (i + 1) as f64).collect();
    let fail_at = best.map_or(0.1, |b| 0.1 + times[b] + 0.01);
    let mut probed = Vec::new();
    let r = search_braking::<()>(&times, 0.1, fail_at, |i| {
        probed.push(i);
        Ok(if best.is_some_and(|b| i <= b) {
            None
        } else {
            Some(fail_at)
        })
    })
    .unwrap();
    (r, probed)
}

#[test]
fn finds_the_longest_safe_time_in_monotone_cases() {
    for n in [2, 3, 5, 25] {
        for best in 0..n - 1 {
            let (r, probed) = search(n, Some(best));
            assert_eq!(r, Some(best), "n={n} best={best}");
            assert!(!probed.contains(&(n - 1)), "the longest is the caller's");
            // the failure time points at the best: found at once, confirmed above
            assert!(probed.len() <= 2, "n={n} best={best}: {probed:?}");
        }
    }
    // a failure time that says nothing (the end of the horizon) still
    // finds it, galloping and bisecting
    let times: Vec<f64> = (0..25).map(|i| 0.02 * (i + 1) as f64).collect();
    for best in 0..24 {
        let mut probes = 0;
        let r = search_braking::<()>(&times, 0.1, f64::INFINITY, |i| {
            probes += 1;
            Ok(if i <= best { None } else { Some(f64::INFINITY) })
        })
        .unwrap();
        assert_eq!(r, Some(best));
        assert!(probes <= 12, "best={best}: {probes} probes");
    }
}

#[test]
fn no_safe_time_gives_none() {
    for n in [1, 2, 7] {
        let (r, probed) = search(n, None);
        assert_eq!(r, None);
        assert!(probed.len() < n.max(1), "{probed:?}");
    }
}

#[test]
fn a_single_point_grid_probes_nothing() {
    let (r, probed) = search(1, Some(0));
    assert_eq!(r, None);
    assert!(probed.is_empty());
    assert_eq!(
        search_braking::<()>(&[], 0.0, 1.0, |_| Ok(None)).unwrap(),
        None
    );
}

#[test]
fn errors_propagate() {
    let r = search_braking(&[0.1, 0.2, 0.3], 0.0, 0.2, |_| Err("stop"));
    assert_eq!(r, Err("stop"));
}

/// A failure time that says nothing: the search bisects, gallops upwards
/// after a success (+1, +2, +4) and bisects below the failure above.
#[test]
fn the_probe_order_bisects_then_gallops() {
    let times: Vec<f64> = (0..25).map(|i| 0.02 * (i + 1) as f64).collect();
    let mut probed = Vec::new();
    let r = search_braking::<()>(&times, 0.1, f64::INFINITY, |i| {
        probed.push(i);
        Ok(if i <= 20 { None } else { Some(f64::INFINITY) })
    })
    .unwrap();
    assert_eq!(r, Some(20));
    assert_eq!(probed, vec![12, 13, 15, 19, 23, 21, 20]);
}

/// Whatever stops are safe (monotone or not), the answer is a probed time
/// whose probe passed, never the longest (the caller's), and everything
/// above it that was probed failed.
#[test]
fn the_answer_is_a_probed_safe_time() {
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for _ in 0..500 {
        let n = 1 + (next() % 30) as usize;
        let times: Vec<f64> = (0..n).map(|i| 0.02 * (i + 1) as f64).collect();
        let safe: Vec<bool> = (0..n).map(|_| next() % 3 != 0).collect();
        let t_fail = [0.15, 0.4, f64::INFINITY][(next() % 3) as usize];
        let mut probed = Vec::new();
        let r = search_braking::<()>(&times, 0.1, t_fail, |i| {
            probed.push(i);
            Ok((!safe[i]).then_some(t_fail))
        })
        .unwrap();
        assert!(!probed.contains(&(n - 1)), "{safe:?}: {probed:?}");
        if let Some(i) = r {
            assert!(
                probed.contains(&i) && safe[i],
                "{safe:?}: {probed:?} -> {i}"
            );
            assert!(
                probed.iter().all(|&p| p <= i || !safe[p]),
                "{safe:?}: {probed:?}"
            );
        } else {
            assert!(probed.iter().all(|&p| !safe[p]), "{safe:?}: {probed:?}");
        }
    }
}
