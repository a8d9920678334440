//! Property tests of `reachguard::trajectory`.
//!
//! * Soundness: the interval ranges of a polynomial and of its derivatives
//!   contain dense samples of the *exact* real values. The samples are not
//!   evaluated in `f64` (that would test nothing about rounding): the
//!   coefficients of the derivative are formed exactly (TwoProduct) and the
//!   value is computed by Horner's scheme in double-double arithmetic (about
//!   106 bits), whose error is far below the outward-rounding margin of the
//!   ranges. Containment is then decided exactly on the double-double pair.
//! * Tightness: on 1–4 ms intervals of typical quintics the range width is the
//!   sampled width plus a tiny excess.
//! * Planning: quintic boundary conditions, piece boundaries, reduce/restore
//!   joins and landing on the master, the stop's profile, validation fields.

use proptest::prelude::*;
use reachguard::interval::Interval;
use reachguard::trajectory::{
    BrakingGrid, ContinuityTolerance, JointState, PathState, Polynomial, Trajectory,
    TrajectoryError, hermite_quintic, master_tail, path_profile, quintic_piece, reduce_speed,
    rest_to_rest, restore_speed, retime, stop_trajectory,
};

// ---------------------------------------------------------------- double-double

/// An unevaluated sum `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Clone, Copy, Debug)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn fast_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    /// The exact product of two doubles.
    fn prod(a: f64, b: f64) -> Dd {
        let p = a * b;
        Dd {
            hi: p,
            lo: a.mul_add(b, -p),
        }
    }
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let v = fast_two_sum(s, e + t);
        fast_two_sum(v.hi, v.lo + f)
    }
    fn mul_f64(self, x: f64) -> Dd {
        let p = Dd::prod(self.hi, x);
        fast_two_sum(p.hi, p.lo + self.lo * x)
    }
    fn finite(self) -> bool {
        self.hi.is_finite() && self.lo.is_finite()
    }
}

/// Whether the (nearly exact) real number `v` lies in `i`.
fn dd_inside(i: Interval, v: Dd) -> bool {
    if !v.finite() {
        // Overflow in the reference: only an unbounded range can be checked.
        return !i.is_bounded() || v.hi.is_nan();
    }
    let above = v.hi > i.lo() || (v.hi == i.lo() && v.lo >= 0.0);
    let below = v.hi < i.hi() || (v.hi == i.hi() && v.lo <= 0.0);
    above && below
}

fn falling(j: usize, k: usize) -> f64 {
    ((j + 1 - k)..=j).map(|x| x as f64).product()
}

/// The `order`-th derivative of `Σ c_j τ^j` at the double `tau`, in double-double.
fn dd_eval(c: &[f64], order: usize, tau: f64) -> Dd {
    let mut acc = Dd::from(0.0);
    for j in (order..c.len()).rev() {
        acc = acc.mul_f64(tau).add(Dd::prod(c[j], falling(j, order)));
    }
    acc
}

// ---------------------------------------------------------------- strategies

/// A coefficient from a mixture of scales, large and small.
fn coefficient() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        2 => (-8.0..8.0f64, any::<bool>()).prop_map(|(e, s)| if s { 10f64.powf(e) } else { -10f64.powf(e) }),
        1 => -1.0e6..1.0e6f64,
        1 => Just(0.0),
        1 => (-20i32..20).prop_map(|k| k as f64 * 0.1),
    ]
}

fn polynomial() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(coefficient(), 1..=8)
}

/// A time interval `[a, b]`: short (1 µs–4 ms), medium, long, or a point.
fn time_interval() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        (-2.0..5.0f64, 1e-6..4e-3f64).prop_map(|(a, w)| (a, a + w)),
        (0.0..1.0f64, 0.0..1.0f64).prop_map(|(a, w)| (a, a + w)),
        (-5.0..5.0f64, 0.0..10.0f64).prop_map(|(a, w)| (a, a + w)),
        (-3.0..3.0f64).prop_map(|a| (a, a)),
    ]
}

fn samples(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| {
        if i == n {
            b
        } else {
            let t = a + (b - a) * (i as f64 / n as f64);
            t.clamp(a, b)
        }
    })
}

/// A joint state typical of a PUMA 560 motion.
fn joint_state(n: usize) -> impl Strategy<Value = JointState> {
    (
        prop::collection::vec(-3.0..3.0f64, n),
        prop::collection::vec(-1.6..1.6f64, n),
        prop::collection::vec(-10.0..10.0f64, n),
    )
        .prop_map(|(q, qd, qdd)| JointState::new(q, qd, qdd))
}

/// A C² trajectory of `n` joints chaining Hermite quintics through random
/// states reachable at PUMA-like speeds (|Δq| ≤ 1.6 rad/s × duration + 0.01 rad).
fn chained_trajectory(n: usize) -> impl Strategy<Value = Trajectory> {
    (
        joint_state(n),
        prop::collection::vec((joint_state(n), 0.004..0.5f64), 1..5),
    )
        .prop_map(move |(first, rest)| {
            let mut prev = first;
            let mut pieces = Vec::new();
            for (mut next, d) in rest {
                for j in 0..n {
                    // Reuse next.q ∈ [-3, 3] as a mean velocity draw.
                    next.q[j] = prev.q[j] + (next.q[j] / 3.0 * 1.6) * d + 0.01 * next.qd[j] / 1.6;
                }
                pieces.push(quintic_piece(&prev, &next, d).unwrap());
                prev = next;
            }
            Trajectory::new(pieces)
        })
}

/// A PUMA-like master of 6 joints: a rest-to-rest quintic (a straight segment
/// in joint space), or a curved one through a via point off that segment.
fn master() -> impl Strategy<Value = Trajectory> {
    (
        prop::collection::vec(-2.0..2.0f64, 6),
        prop::collection::vec(-2.5..2.5f64, 6),
        prop::collection::vec(-0.4..0.4f64, 6),
        3.0..5.0f64,
        any::<bool>(),
    )
        .prop_map(|(q0, dq, bend, t, curved)| {
            let q1: Vec<f64> = q0.iter().zip(&dq).map(|(a, d)| a + d).collect();
            if curved {
                let via: Vec<f64> = (0..6).map(|j| q0[j] + 0.5 * dq[j] + bend[j]).collect();
                let v: Vec<f64> = (0..6).map(|j| 1.2 * dq[j] / t).collect();
                curved_master(&q0, &via, &v, &q1, t / 2.0, t / 2.0)
            } else {
                rest_to_rest(&q0, &q1, t).unwrap()
            }
        })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

// ---------------------------------------------------------------- properties

proptest! {
    #![proptest_config(ProptestConfig::with_cases(384))]

    /// Soundness: every range contains the exact values at dense samples
    /// (including both endpoints), for position, velocity, acceleration, jerk.
    #[test]
    fn polynomial_ranges_contain_exact_samples(c in polynomial(), (a, b) in time_interval()) {
        let p = Polynomial::new(&c).unwrap();
        for order in 0..4 {
            let r = p.derivative_range(order, a, b);
            for tau in samples(a, b, 64) {
                let v = dd_eval(&c, order, tau);
                prop_assert!(dd_inside(r, v),
                    "order {order}: p({tau:e}) = {:e} + {:e} outside {r:?} (c = {c:?})", v.hi, v.lo);
            }
            // The interval-argument form agrees.
            let ri = p.eval_derivative_interval(order, Interval::hull_of(a, b));
            prop_assert_eq!(ri, r);
        }
    }

    /// A point interval encloses the exact value tightly (a few ulps of the terms).
    #[test]
    fn point_ranges_are_tight(c in polynomial(), tau in -2.0..2.0f64) {
        let p = Polynomial::new(&c).unwrap();
        let r = p.eval_interval(Interval::point(tau));
        let v = dd_eval(&c, 0, tau);
        prop_assert!(dd_inside(r, v));
        let scale: f64 = c.iter().enumerate().map(|(k, ck)| ck.abs() * tau.abs().powi(k as i32)).sum();
        // (bounds near zero are rounded out to ±TINY, never to a subnormal)
        prop_assert!(r.width() <= 1e-13 * scale + 2.0 * reachguard::interval::TINY, "{r:?} vs scale {scale}");
    }

    /// Tightness: on a 1–4 ms interval of a typical quintic, every range is the
    /// sampled range plus the sampling error plus at most 1e-12 (absolute) +
    /// 1e-12 (relative): only rounding.
    #[test]
    fn ranges_are_tight_on_short_intervals(
        q0 in -2.0..2.0f64, dq in -2.5..2.5f64, t in 1.0..4.0f64,
        at in 0.0..1.0f64, w in 1e-3..4e-3f64,
        start in joint_state(1), end in joint_state(1), general in any::<bool>(),
    ) {
        let p = if general {
            hermite_quintic([start.q[0], start.qd[0], start.qdd[0]], [end.q[0], end.qd[0], end.qdd[0]], t).unwrap()
        } else {
            hermite_quintic([q0, 0.0, 0.0], [q0 + dq, 0.0, 0.0], t).unwrap()
        };
        let a = at * (t - w);
        let b = a + w;
        let c = p.coeffs().to_vec();
        for order in 0..3 {
            let r = p.derivative_range(order, a, b);
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for tau in samples(a, b, 2000) {
                // the exact value (double-double): the range may be tighter
                // than a float evaluation's own rounding, never than this
                let v = dd_eval(&c, order, tau);
                prop_assert!(dd_inside(r, v), "order {order}: p({tau:e}) = {:e} outside {r:?}", v.hi);
                lo = lo.min(v.hi);
                hi = hi.max(v.hi);
            }
            let sampled = hi - lo;
            // The samples miss an interior extreme by at most M·(spacing/2)²/2
            // per side, M = max |p^(order+2)|; beyond that, allow only rounding.
            let spacing = (b - a) / 2000.0;
            let m = p.derivative_range(order + 2, a, b).mag();
            let sampling = m * spacing * spacing / 4.0;
            let excess = r.width() - sampled;
            prop_assert!(excess <= sampling + 1e-12 + 1e-12 * r.mag(),
                "order {order}: width {:e} vs sampled {sampled:e} (excess {excess:e}, sampling {sampling:e})", r.width());
        }
    }

    /// The Hermite quintic meets its six boundary conditions to 1e-12.
    #[test]
    fn quintic_boundary_conditions(s in joint_state(1), e in joint_state(1), t in 0.004..5.0f64) {
        let (s, e) = ([s.q[0], s.qd[0], s.qdd[0]], [e.q[0], e.qd[0], e.qdd[0]]);
        let p = hermite_quintic(s, e, t).unwrap();
        prop_assert!(p.degree() <= 5);
        // Scale of the terms summed at τ = T, so the tolerance is relative to them.
        let terms = |k: usize| -> f64 {
            p.coeffs().iter().enumerate().skip(k)
                .map(|(j, c)| c.abs() * falling(j, k) * t.powi((j - k) as i32)).sum::<f64>()
        };
        prop_assert!(close(p.eval(0.0), s[0], 1e-12));
        prop_assert!(close(p.velocity(0.0), s[1], 1e-12));
        prop_assert!(close(p.acceleration(0.0), s[2], 1e-12));
        for (k, want) in e.iter().enumerate() {
            let got = p.eval_derivative(k, t);
            prop_assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()).max(terms(k) * 1e-3),
                "derivative {k}: {got} vs {want} (T = {t})");
        }
        // Rest-to-rest.
        let r = hermite_quintic([s[0], 0.0, 0.0], [e[0], 0.0, 0.0], t).unwrap();
        prop_assert!(close(r.eval(t), e[0], 1e-12));
        prop_assert!(r.velocity(t).abs() <= 1e-12 * (1.0 + (e[0] - s[0]).abs() / t));
        prop_assert!(r.acceleration(t).abs() <= 1e-12 * (1.0 + (e[0] - s[0]).abs() / (t * t)));
    }

    /// Piece boundaries: evaluation just before and at a join agree (the
    /// chained trajectory is C²), the end state is the last piece's end, and
    /// ranges over windows spanning joins contain exact samples of every piece.
    #[test]
    fn piecewise_boundaries_and_ranges(traj in chained_trajectory(3), u in 0.0..1.0f64, w in 0.0..0.3f64) {
        prop_assert!(traj.validate(3).is_ok());
        prop_assert!(traj.check_internal_continuity(&ContinuityTolerance::uniform(1e-9)).is_ok());
        let mut start = 0.0;
        for piece in &traj.pieces[..traj.pieces.len() - 1] {
            let before = piece.state_at(piece.duration);
            let at = traj.state_at(start + piece.duration).unwrap();
            for j in 0..3 {
                prop_assert!(close(before.q[j], at.q[j], 1e-9));
                prop_assert!(close(before.qd[j], at.qd[j], 1e-9));
                prop_assert!(close(before.qdd[j], at.qdd[j], 1e-8));
            }
            start += piece.duration;
        }
        prop_assert_eq!(traj.end_state().unwrap(), traj.pieces.last().unwrap().state_at(traj.pieces.last().unwrap().duration));

        let total = traj.total_duration();
        let ta = u * total;
        let tb = (ta + w).min(total);
        let r = traj.ranges(ta, tb).unwrap();
        // Exact starts in double-double (sums of a few doubles).
        let mut s = Dd::from(0.0);
        for piece in &traj.pieces {
            let s_f = s.hi + s.lo;
            let lo = (ta - s_f).max(0.0);
            let hi = (tb - s_f).min(piece.duration);
            if lo <= hi {
                // Keep a relative margin so that S + τ ∈ [ta, tb] exactly.
                let margin = 1e-13 * (1.0 + total);
                let (lo, hi) = if hi - lo > 2.0 * margin { (lo + margin, hi - margin) } else { ((lo + hi) / 2.0, (lo + hi) / 2.0) };
                for tau in samples(lo, hi, 32) {
                    for j in 0..3 {
                        let c = &piece.coeffs[j];
                        prop_assert!(dd_inside(r.q[j], dd_eval(c, 0, tau)));
                        prop_assert!(dd_inside(r.qd[j], dd_eval(c, 1, tau)));
                        prop_assert!(dd_inside(r.qdd[j], dd_eval(c, 2, tau)));
                    }
                }
            }
            s = s.add(Dd::from(piece.duration));
        }
    }

    /// Reduce / restore speed: C² with the current desired state at the start,
    /// on the master path at s1 with velocity q_m'σ1 and acceleration
    /// q_m''σ1² + q_m'σ̇1 at the end, degree ≤ 7, tiny deviation from the path,
    /// and the tail at σ1 continues C².
    #[test]
    fn retiming_joins_and_lands(
        m in master(), u in 0.0..1.0f64, sigma0 in 0.3..1.0f64, sigma1 in 0.3..1.0f64,
        accel0 in -1.0..1.0f64, delta in prop_oneof![Just(0.08), Just(0.1)],
        segments in prop_oneof![Just(1usize), Just(2), Just(4)],
    ) {
        let total = m.total_duration();
        let from = PathState { s: u * (total - 0.2), speed: sigma0, accel: accel0 };
        let r = retime(&m, from, sigma1, 0.0, delta, segments).unwrap();
        prop_assert_eq!(r.trajectory.pieces.len(), segments);
        prop_assert!(r.trajectory.check_internal_continuity(&ContinuityTolerance::default()).is_ok());
        prop_assert!(r.trajectory.validate(6).is_ok());
        prop_assert!(r.trajectory.pieces[0].coeffs.iter().all(|row| row.len() <= 8));
        let want0 = from.joint_state(&m).unwrap();
        let got0 = r.trajectory.start_state().unwrap();
        let want1 = r.end.joint_state(&m).unwrap();
        let got1 = r.trajectory.end_state().unwrap();
        let mq = m.state_at(r.end.s).unwrap();
        for j in 0..6 {
            prop_assert!(close(got0.q[j], want0.q[j], 1e-12));
            prop_assert!(close(got0.qd[j], want0.qd[j], 1e-12));
            prop_assert!(close(got0.qdd[j], want0.qdd[j], 1e-12));
            prop_assert!(close(got1.q[j], mq.q[j], 1e-12));
            prop_assert!(close(got1.qd[j], mq.qd[j] * sigma1, 1e-11));
            prop_assert!(close(got1.qdd[j], want1.qdd[j], 1e-9));
            prop_assert!(close(want1.qdd[j], mq.qdd[j] * sigma1 * sigma1, 1e-12));
        }
        let dev = path_deviation(&m, &r.trajectory, from, sigma1, delta);
        prop_assert!(dev < 2e-4 / (segments as f64).powi(4), "deviation {dev:e} with {segments} segment(s)");
        if r.end.s < total - 1e-6 {
            let tail = master_tail(&m, r.end.s, sigma1).unwrap();
            prop_assert!(r.trajectory.check_continuity(&tail, &ContinuityTolerance::default()).is_ok());
        }
    }

    /// The stop: velocity direction kept, zero velocity at t_b, constant
    /// deceleration −qd0/t_b (sound acceleration range a near-point, jerk 0),
    /// stationary afterwards (velocity and acceleration ranges exactly 0).
    #[test]
    fn stop_profile(s in joint_state(6), tb in 0.01..1.0f64, dwell in 0.004..0.5f64) {
        let stop = stop_trajectory(&s.q, &s.qd, tb, dwell).unwrap();
        prop_assert!(stop.validate(6).is_ok());
        let moving = s.qd.iter().any(|&v| v != 0.0);
        prop_assert_eq!(stop.stationary_from(), Some(if moving { tb } else { 0.0 }));
        let r = stop.ranges(0.0, tb).unwrap();
        // On the braking piece alone (a range up to t_b also holds the join,
        // where the dwell piece's zero acceleration begins).
        let braking_qdd = stop.pieces[0].derivative_ranges(2, 0.0, tb);
        let jerk = stop.pieces[0].derivative_ranges(3, 0.0, tb);
        for j in 0..6 {
            let v0 = s.qd[j];
            // Direction kept: the velocity range over the braking stays on v0's side.
            prop_assert!(r.qd[j].contains(v0) && r.qd[j].contains(0.0));
            if v0 > 0.0 { prop_assert!(r.qd[j].lo() >= -1e-15 * v0.abs()); }
            if v0 < 0.0 { prop_assert!(r.qd[j].hi() <= 1e-15 * v0.abs()); }
            let dec = -v0 / tb;
            prop_assert!(close(braking_qdd[j].mid(), dec, 1e-15), "{:?} vs {dec}", braking_qdd[j]);
            prop_assert!(braking_qdd[j].width() <= 1e-15 * (1.0 + dec.abs()));
            prop_assert!(r.qdd[j].contains(braking_qdd[j].mid()) && r.qdd[j].contains(0.0));
            prop_assert_eq!(jerk[j], Interval::ZERO);
        }
        for k in 0..=50 {
            let t = tb * k as f64 / 50.0;
            let qd = stop.velocity_at(t).unwrap();
            for (&v, &v0) in qd.iter().zip(&s.qd) {
                prop_assert!(v * v0 >= -1e-30, "direction at t = {t}");
                prop_assert!(close(v, v0 * (1.0 - t / tb), 1e-13));
            }
        }
        let end = stop.pieces[0].state_at(tb);
        for j in 0..6 {
            prop_assert!(end.qd[j].abs() <= 1e-15 * (1.0 + s.qd[j].abs()));
        }
        let after = stop.ranges(tb, tb + dwell).unwrap();
        let still = stop.ranges(tb + 1e-9, stop.total_duration()).unwrap();
        for j in 0..6 {
            prop_assert_eq!(still.qd[j], Interval::ZERO);
            prop_assert_eq!(still.qdd[j], Interval::ZERO);
            prop_assert!(still.q[j].is_point());
            prop_assert!(after.q[j].contains(s.q[j] + s.qd[j] * tb / 2.0) || close(after.q[j].mid(), s.q[j] + s.qd[j] * tb / 2.0, 1e-15));
        }
    }

    /// Validation names the right field for each kind of bad input.
    #[test]
    fn validation_names_the_field(
        traj in chained_trajectory(3), i in 0usize..8, j in 0usize..3, k in 0usize..6, kind in 0u8..7,
    ) {
        let i = i % traj.pieces.len();
        let mut bad = traj.clone();
        let (field, check): (String, fn(&TrajectoryError) -> bool) = match kind {
            0 => { bad.pieces[i].duration = 0.0; (format!("pieces[{i}].duration"), |e| matches!(e, TrajectoryError::InvalidDuration { .. })) }
            1 => { bad.pieces[i].duration = f64::NAN; (format!("pieces[{i}].duration"), |e| matches!(e, TrajectoryError::InvalidDuration { .. })) }
            2 => { bad.pieces[i].coeffs[j][k] = f64::INFINITY; (format!("pieces[{i}].coeffs[{j}][{k}]"), |e| matches!(e, TrajectoryError::NonFinite { .. })) }
            3 => { bad.pieces[i].coeffs.pop(); (format!("pieces[{i}].coeffs"), |e| matches!(e, TrajectoryError::WrongLength { expected: 3, found: 2, .. })) }
            4 => { bad.pieces[i].coeffs[j].resize(9 + k, 0.5); (format!("pieces[{i}].coeffs[{j}]"), |e| matches!(e, TrajectoryError::DegreeTooHigh { .. })) }
            5 => { bad.pieces[i].coeffs[j].clear(); (format!("pieces[{i}].coeffs[{j}]"), |e| matches!(e, TrajectoryError::EmptyPolynomial { .. })) }
            _ => { bad.pieces.clear(); ("pieces".to_string(), |e| matches!(e, TrajectoryError::NoPieces { .. })) }
        };
        let e = bad.validate(3).unwrap_err();
        prop_assert_eq!(e.field(), field.as_str());
        prop_assert!(check(&e), "{e:?}");
        let p = e.prefixed("candidates[1].trajectory");
        prop_assert_eq!(p.field(), format!("candidates[1].trajectory.{field}"));
        // And through JSON (NaN cannot travel in JSON; the rest can).
        if kind != 1 && kind != 2 {
            let back: Trajectory = serde_json::from_str(&serde_json::to_string(&bad).unwrap()).unwrap();
            let e = back.validate(3).unwrap_err();
            prop_assert_eq!(e.field(), field.as_str());
        }
    }
}

/// Max over the cycle of the Euclidean joint-space distance `|q(t) − q_m(s(t))|`
/// (rad), `s(t)` the smooth path-speed profile the cycle approximates: an
/// upper bound of the cycle's distance from the master's spatial path.
fn path_deviation(
    m: &Trajectory,
    cycle: &Trajectory,
    from: PathState,
    sigma1: f64,
    delta: f64,
) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 0..=200 {
        let t = delta * k as f64 / 200.0;
        let s = path_profile(from, sigma1, 0.0, delta, t)
            .s
            .clamp(0.0, m.total_duration());
        let a = cycle.position_at(t.min(cycle.total_duration())).unwrap();
        let b = m.position_at(s).unwrap();
        let d = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(d);
    }
    worst
}

/// Euclidean joint-space distance (rad) of a point from the master path near
/// `s_guess` (s): a grid over ±50 ms, then golden-section search.
fn distance_to_path(m: &Trajectory, q: &[f64], s_guess: f64) -> f64 {
    let end = m.total_duration();
    let dist = |s: f64| -> f64 {
        let p = m.position_at(s.clamp(0.0, end)).unwrap();
        p.iter()
            .zip(q)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    let step = 2.5e-3;
    let mut best = s_guess;
    for i in -20..=20 {
        let s = (s_guess + i as f64 * step).clamp(0.0, end);
        if dist(s) < dist(best) {
            best = s;
        }
    }
    let (mut a, mut b) = ((best - step).max(0.0), (best + step).min(end));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if dist(c) < dist(d) { b = d } else { a = c }
    }
    dist(0.5 * (a + b)).min(dist(best))
}

/// A curved master: from rest at `q0` through `via` (velocity `v_via`, zero
/// acceleration) to rest at `q1`, two Hermite quintics of `t1` and `t2` s.
fn curved_master(
    q0: &[f64],
    via: &[f64],
    v_via: &[f64],
    q1: &[f64],
    t1: f64,
    t2: f64,
) -> Trajectory {
    let n = q0.len();
    let mid = JointState::new(via.to_vec(), v_via.to_vec(), vec![0.0; n]);
    Trajectory::new(vec![
        quintic_piece(&JointState::at_rest(q0), &mid, t1).unwrap(),
        quintic_piece(&mid, &JointState::at_rest(q1), t2).unwrap(),
    ])
}

/// Typical PUMA 560 masters, all within the ±π/2 rad/s velocity limit: the
/// paper's synchronised rest-to-rest quintics (straight segments in joint
/// space) and curved two-piece masters through a via point off that segment.
fn typical_masters() -> Vec<(&'static str, Trajectory)> {
    let starts = [
        [0.0, -0.5, 0.3, 0.0, 1.0, -1.0],
        [1.0, 0.2, -1.0, 0.5, -0.5, 0.0],
    ];
    let moves: [[f64; 6]; 2] = [
        [1.5, 1.2, -1.5, 2.0, -1.5, 2.0],
        [-2.5, 0.8, 1.0, -1.0, 1.2, -2.4],
    ];
    let bends: [[f64; 6]; 2] = [
        [0.4, -0.3, 0.3, -0.5, 0.4, 0.3],
        [-0.3, 0.5, -0.4, 0.3, -0.2, 0.5],
    ];
    let limit = std::f64::consts::FRAC_PI_2;
    let mut out = Vec::new();
    for q0 in starts {
        for dq in moves {
            let q1: Vec<f64> = q0.iter().zip(dq).map(|(a, d)| a + d).collect();
            for t in [2.0, 3.0, 4.0] {
                let peak = 1.875 * dq.iter().fold(0.0f64, |a, d| a.max(d.abs())) / t;
                if peak <= limit {
                    out.push(("straight", rest_to_rest(&q0, &q1, t).unwrap()));
                }
                for bend in bends {
                    let via: Vec<f64> = (0..6).map(|j| q0[j] + 0.5 * dq[j] + bend[j]).collect();
                    let v: Vec<f64> = (0..6).map(|j| 1.2 * dq[j] / t).collect();
                    let m = curved_master(&q0, &via, &v, &q1, t / 2.0, t / 2.0);
                    let fast = (0..=400).any(|k| {
                        let qd = m.velocity_at(t * k as f64 / 400.0).unwrap();
                        qd.iter().any(|v| v.abs() > limit)
                    });
                    if !fast {
                        out.push(("curved", m));
                    }
                }
            }
        }
    }
    out
}

/// The measured deviation of reduce / restore cycles from the master's spatial
/// path on typical PUMA 560 motions (major cycles of 80 and 100 ms, reduce 1 →
/// 0.5 and restore 0.5 → 1 from 8 points along each master), for 1, 2 and 4
/// segments per cycle; Euclidean joint-space distances. Printed with
/// `--nocapture`; the asserted bounds are a few times the measured values.
#[test]
fn path_deviation_is_tiny() {
    let masters = typical_masters();
    assert!(masters.iter().filter(|m| m.0 == "curved").count() >= 8);
    for kind in ["straight", "curved"] {
        for (segments, profile_bound, path_bound) in
            [(1usize, 2e-4, 1e-4), (2, 1e-5, 1e-5), (4, 2e-7, 1e-7)]
        {
            let mut worst_profile: f64 = 0.0;
            let mut worst_path: f64 = 0.0;
            for (_, m) in masters.iter().filter(|m| m.0 == kind) {
                let t = m.total_duration();
                for delta in [0.08, 0.1] {
                    for k in 0..8 {
                        let s0 = (t - 0.2) * k as f64 / 7.0;
                        let cases = [
                            (PathState::nominal(s0), 0.5),
                            (
                                PathState {
                                    s: s0,
                                    speed: 0.5,
                                    accel: 0.0,
                                },
                                1.0,
                            ),
                        ];
                        for (from, sigma1) in cases {
                            let r = retime(m, from, sigma1, 0.0, delta, segments).unwrap();
                            assert_eq!(r.trajectory.pieces.len(), segments);
                            if segments == 1 {
                                let one = if sigma1 < 1.0 {
                                    reduce_speed(m, from, sigma1, delta).unwrap()
                                } else {
                                    restore_speed(m, from, delta).unwrap()
                                };
                                assert_eq!(one, r);
                            }
                            worst_profile = worst_profile.max(path_deviation(
                                m,
                                &r.trajectory,
                                from,
                                sigma1,
                                delta,
                            ));
                            for i in 0..=16 {
                                let tt =
                                    (delta * i as f64 / 16.0).min(r.trajectory.total_duration());
                                let q = r.trajectory.position_at(tt).unwrap();
                                let guess = path_profile(from, sigma1, 0.0, delta, tt).s;
                                worst_path = worst_path.max(distance_to_path(m, &q, guess));
                            }
                        }
                    }
                }
            }
            println!(
                "{kind} masters, {segments} segment(s) per cycle: max |q − q_m(s(t))| = \
                 {worst_profile:.2e} rad, max distance to the spatial path = {worst_path:.2e} rad"
            );
            assert!(
                worst_path <= worst_profile * 1.0001 + 1e-12,
                "{worst_path:e} vs {worst_profile:e}"
            );
            assert!(
                worst_profile < profile_bound,
                "{kind} {segments}: {worst_profile:e}"
            );
            assert!(worst_path < path_bound, "{kind} {segments}: {worst_path:e}");
        }
    }
}

/// The braking grid of paper Fig. 4 and a stop built from each of its times.
#[test]
fn braking_grid_feeds_stops() {
    let g = BrakingGrid::new(0.024, 0.040, 0.004).unwrap();
    let q0 = [0.0, 0.5, -0.5, 0.0, 0.0, 0.0];
    let qd0 = [0.2, -0.4, 0.3, 0.0, 0.1, -0.1];
    let times = g.feasible_times(&qd0, Some(&[12.0; 6])).unwrap();
    // |qd| ≤ 0.4 rad/s at 12 rad/s² needs t_b ≥ 0.0333 s: 0.036 and 0.040 remain.
    assert_eq!(times.len(), 2);
    for tb in times {
        assert!(tb >= 0.4 / 12.0);
        let s = stop_trajectory(&q0, &qd0, tb, 0.1).unwrap();
        let r = s.ranges(0.0, tb).unwrap();
        for j in 0..6 {
            assert!(r.qdd[j].mag() <= 12.0 + 1e-12);
        }
    }
}
