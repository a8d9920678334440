//! Property tests: for random intervals and random members of them, the exact
//! result of every operation lies inside the interval result.
//!
//! "Exact" is checked without trusting the operation under test: error-free
//! transformations (TwoSum for `+`/`-`, FMA for `*`, the FMA remainder for `/`
//! and `sqrt`) give the exact real result as `p + e` with `p = fl(result)`, and
//! [`exact_inside`] decides `lo <= p + e <= hi` exactly. Values span huge, tiny,
//! negative and zero-straddling magnitudes.

use proptest::prelude::*;
use reachguard::interval::{Interval, IntervalMatrix, IntervalVector, TINY, round_down, round_up};

/// Whether the real number `p + e` (with `|e| <= ulp(p)/2`) lies in `[lo, hi]`.
fn exact_inside(i: Interval, p: f64, e: f64) -> bool {
    let above_lo = p > i.lo() || (p == i.lo() && e >= 0.0);
    let below_hi = p < i.hi() || (p == i.hi() && e <= 0.0);
    above_lo && below_hi
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// A finite f64 from a mixture of scales.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1.0e3..1.0e3f64,
        -4.0..4.0f64,
        (-300.0..300.0f64, any::<bool>()).prop_map(|(e, s)| {
            let v = 10f64.powf(e);
            if s { v } else { -v }
        }),
        (-20i32..20).prop_map(|k| k as f64),
        Just(0.0),
        Just(-0.0),
        (-1.0e-300..1.0e-300f64),
        (1.0e150..1.0e154f64),
    ]
}

fn interval() -> impl Strategy<Value = Interval> {
    prop_oneof![
        (value(), value()).prop_map(|(a, b)| Interval::hull_of(a, b)),
        value().prop_map(Interval::point),
        (value(), 0.0..1.0e-3f64).prop_map(|(c, r)| Interval::centered(c, r * (1.0 + c.abs()))),
    ]
}

/// An interval and a member of it.
fn member() -> impl Strategy<Value = (Interval, f64)> {
    (interval(), 0.0..=1.0f64, 0u8..4).prop_map(|(i, t, pick)| {
        let x = match pick {
            0 => i.lo(),
            1 => i.hi(),
            _ => {
                let x = i.lo() + t * (i.hi() - i.lo());
                if x.is_finite() {
                    x.clamp(i.lo(), i.hi())
                } else {
                    i.mid()
                }
            }
        };
        (i, x)
    })
}

/// A member of an interval that does not contain zero.
fn nonzero_member() -> impl Strategy<Value = (Interval, f64)> {
    member().prop_filter_map("divisor contains zero", |(i, x)| {
        if !i.contains_zero() {
            Some((i, x))
        } else if i.hi() > 0.0 {
            // keep the positive part, bounded away from zero
            let lo = (i.hi() * 0.5).max(f64::MIN_POSITIVE);
            Some((Interval::new(lo, i.hi()).unwrap(), x.clamp(lo, i.hi())))
        } else {
            None
        }
    })
}

/// Members whose products and sums neither overflow nor underflow (so the
/// compensated reference is exact enough).
fn moderate_member() -> impl Strategy<Value = (Interval, f64)> {
    (
        prop_oneof![-1.0e3..1.0e3f64, -1.0..1.0f64],
        0.0..1.0e2f64,
        0.0..=1.0f64,
    )
        .prop_map(|(c, w, t)| {
            let i = Interval::hull_of(c, c + w);
            (i, (i.lo() + t * (i.hi() - i.lo())).clamp(i.lo(), i.hi()))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, .. ProptestConfig::default() })]

    #[test]
    fn add_encloses((a, x) in member(), (b, y) in member()) {
        let (p, e) = two_sum(x, y);
        prop_assume!(p.is_finite());
        prop_assert!(exact_inside(a + b, p, e), "{a:?}+{b:?} ∌ {x}+{y}");
    }

    #[test]
    fn sub_encloses((a, x) in member(), (b, y) in member()) {
        let (p, e) = two_sum(x, -y);
        prop_assume!(p.is_finite());
        prop_assert!(exact_inside(a - b, p, e), "{a:?}-{b:?} ∌ {x}-{y}");
    }

    #[test]
    fn mul_encloses((a, x) in member(), (b, y) in member()) {
        let p = x * y;
        prop_assume!(p.is_finite() && (p == 0.0 || p.abs() > 1e-290));
        let e = x.mul_add(y, -p);
        prop_assert!(exact_inside(a * b, p, e), "{a:?}*{b:?} ∌ {x}*{y}");
    }

    #[test]
    fn mul_of_tiny_products_encloses_rounded_value((a, x) in member(), (b, y) in member()) {
        // Where FMA's remainder underflows, at least the rounded product must be inside.
        let p = x * y;
        prop_assume!(p.is_finite());
        prop_assert!((a * b).contains(p));
    }

    /// No rounded endpoint is a subnormal number (they cost a microcode
    /// assist per operation on Intel cores): near zero, bounds go out to `0`
    /// or `±TINY`.
    #[test]
    fn no_result_has_a_subnormal_endpoint((a, _x) in member(), (b, _y) in member()) {
        let mut results = vec![a + b, a - b, a * b, a.sqr(), a.abs().sqrt(), a.mul_point(b.mid())];
        if !b.contains_zero() {
            results.push(a / b);
        }
        for r in results {
            prop_assert!(!r.lo().is_subnormal() && !r.hi().is_subnormal(), "{r:?} from {a:?}, {b:?}");
        }
    }

    /// Where a product underflows, the bounds still cover the exact product
    /// (within one subnormal step of the rounded one) and its sign.
    #[test]
    fn underflowing_products_round_outward(
        (ex, sx, wx) in (-200.0..-145.0f64, any::<bool>(), 0.0..1.0f64),
        (ey, sy, wy) in (-200.0..-145.0f64, any::<bool>(), 0.0..1.0f64),
    ) {
        let tiny = |e: f64, s: bool| if s { 10f64.powf(e) } else { -(10f64.powf(e)) };
        let (x, y) = (tiny(ex, sx), tiny(ey, sy));
        let p = x * y;
        prop_assume!(p.abs() < 1e-290);
        // intervals with x (y) at one end
        let a = Interval::hull_of(x, x * (1.0 + wx));
        let b = Interval::hull_of(y, y * (1.0 - wy));
        let r = a * b;
        prop_assert!(r.lo() <= p.next_down() && r.hi() >= p.next_up(), "{r:?} ∌ {x}*{y}");
    }

    #[test]
    fn div_encloses((a, x) in member(), (b, y) in nonzero_member()) {
        let q = x / y;
        prop_assume!(q.is_finite() && (q == 0.0 || q.abs() > 1e-290));
        // x = q*y + r exactly; x/y = q + r/y, and sign(r/y) tells the side.
        let r = (-q).mul_add(y, x);
        let e = match r / y {
            e if e == 0.0 && r != 0.0 => r.signum() * y.signum() * f64::MIN_POSITIVE,
            e => e,
        };
        prop_assert!(exact_inside(a.checked_div(b).unwrap(), q, e), "{a:?}/{b:?} ∌ {x}/{y}");
        prop_assert!(exact_inside(a / b, q, e));
    }

    #[test]
    fn div_by_zero_straddling_is_entire_or_error((a, _x) in member(), lo in value(), hi in value()) {
        let b = Interval::new(-lo.abs(), hi.abs()).unwrap();
        prop_assert!(a.checked_div(b).is_err());
        prop_assert_eq!(a / b, Interval::ENTIRE);
    }

    #[test]
    fn sqr_encloses((a, x) in member()) {
        let p = x * x;
        prop_assume!(p.is_finite() && (p == 0.0 || p > 1e-290));
        let e = x.mul_add(x, -p);
        prop_assert!(exact_inside(a.sqr(), p, e));
        prop_assert!(a.sqr().lo() >= 0.0);
        // sqr is never wider than the product of the interval with itself
        prop_assert!((a * a).contains_interval(a.sqr()));
    }

    #[test]
    fn sqrt_encloses((a, x) in member().prop_map(|(i, x)| (i.abs(), x.abs()))) {
        let s = x.sqrt();
        let r = (-s).mul_add(s, x); // x - s², exact when s² does not underflow
        prop_assume!(s == 0.0 || s > 1e-150);
        let e = if r == 0.0 { 0.0 } else { r.signum() * f64::MIN_POSITIVE };
        prop_assert!(exact_inside(a.sqrt(), s, e), "sqrt {a:?} ∌ sqrt {x}");
    }

    #[test]
    fn sin_cos_enclose((a, x) in member()) {
        let s = a.sin();
        let c = a.cos();
        prop_assert!(s.contains(x.sin()), "sin {a:?} = {s:?} ∌ {}", x.sin());
        prop_assert!(c.contains(x.cos()), "cos {a:?} = {c:?} ∌ {}", x.cos());
        prop_assert!(s.lo() >= -1.0 && s.hi() <= 1.0 && c.lo() >= -1.0 && c.hi() <= 1.0);
    }

    #[test]
    fn sin_cos_include_interior_extrema(c in -50.0..50.0f64, w in 0.0..7.0f64) {
        let a = Interval::new(c, c + w).unwrap();
        let (s, co) = a.sin_cos();
        // dense sampling: every sample inside
        for i in 0..=200 {
            let x = (c + w * (i as f64 / 200.0)).clamp(a.lo(), a.hi());
            prop_assert!(s.contains(x.sin()) && co.contains(x.cos()));
        }
        // a maximiser of sin strictly inside ⇒ upper bound 1
        let k = ((c - std::f64::consts::FRAC_PI_2) / std::f64::consts::TAU).ceil();
        let xmax = std::f64::consts::FRAC_PI_2 + k * std::f64::consts::TAU;
        if xmax > c && xmax < c + w {
            prop_assert_eq!(s.hi(), 1.0);
        }
    }

    #[test]
    fn sin_is_tight_on_narrow_intervals(c in -10.0..10.0f64, w in 0.0..1.0e-6f64) {
        let a = Interval::new(c, c + w).unwrap();
        // derivative bound: width(sin [a]) <= w + margins
        prop_assert!(a.sin().width() <= w + 1.0e-14);
        prop_assert!(a.cos().width() <= w + 1.0e-14);
    }

    #[test]
    fn hull_and_intersection_are_exact_set_operations((a, x) in member(), (b, y) in member()) {
        let h = a.hull(b);
        prop_assert!(h.contains(x) && h.contains(y));
        prop_assert!(h.contains_interval(a) && h.contains_interval(b));
        match a.intersection(b) {
            Some(i) => {
                prop_assert!(a.contains_interval(i) && b.contains_interval(i));
                prop_assert!(i.lo() == a.lo().max(b.lo()) && i.hi() == a.hi().min(b.hi()));
            }
            None => prop_assert!(a.hi() < b.lo() || b.hi() < a.lo()),
        }
    }

    #[test]
    fn mid_rad_width_cover_the_interval((a, x) in member()) {
        prop_assume!(a.is_bounded() && a.hi() - a.lo() < f64::MAX);
        let (m, r) = a.mid_rad();
        prop_assert!(a.contains(m));
        prop_assert!(Interval::centered(m, r).contains_interval(a));
        prop_assert!((x - m).abs() <= r);
        prop_assert!(a.width() >= a.hi() - a.lo());
    }

    #[test]
    fn abs_encloses((a, x) in member()) {
        prop_assert!(a.abs().contains(x.abs()));
        prop_assert!(a.abs().lo() >= 0.0);
    }

    #[test]
    fn matrix_vector_product_encloses(
        entries in proptest::collection::vec(moderate_member(), 12),
        xs in proptest::collection::vec(moderate_member(), 4),
    ) {
        // 3×4 interval matrix times 4-vector: compare with the point product
        // computed in double-double (compensated) arithmetic.
        let m = IntervalMatrix::from_fn(3, 4, |i, j| entries[i * 4 + j].0);
        let v = IntervalVector::from_fn(4, |i, _| xs[i].0);
        let r = &m * &v;
        for i in 0..3 {
            // compensated dot product: sum of (p, e) pairs, tracked as hi + lo
            let (mut s, mut c) = (0.0f64, 0.0f64);
            for j in 0..4 {
                let (a, b) = (entries[i * 4 + j].1, xs[j].1);
                let p = a * b;
                let e = a.mul_add(b, -p);
                let (s2, e2) = two_sum(s, p);
                s = s2;
                c += e2 + e;
            }
            let (p, e) = two_sum(s, c);
            // the compensated sum is accurate to ~ulp²; accept a rounding of it
            prop_assert!(r[i].contains(p) || exact_inside(r[i], p, e), "row {i}: {:?} ∌ {p}", r[i]);
        }
    }
}

#[test]
fn constructor_rejects_bad_endpoints() {
    assert!(Interval::new(f64::NAN, 1.0).is_err());
    assert!(Interval::new(2.0, 1.0).is_err());
    assert!(Interval::new(f64::INFINITY, f64::INFINITY).is_err());
    assert!(Interval::new(f64::NEG_INFINITY, f64::INFINITY).is_ok());
    let e = Interval::new(2.0, 1.0).unwrap_err().to_string();
    assert!(e.contains("exceeds"), "{e}");
}

#[test]
fn bounds_near_zero_round_out_to_tiny() {
    // an exact zero is widened to ±TINY, not to ±5e-324
    let z = Interval::ZERO + Interval::ZERO;
    assert_eq!((z.lo(), z.hi()), (-TINY, TINY));
    assert_eq!((round_down(0.0), round_up(0.0)), (-TINY, TINY));
    // a positive tiny result: the lower bound goes to 0, not below
    assert_eq!(round_down(1e-160), 0.0);
    assert_eq!(round_up(1e-160), TINY);
    assert_eq!(round_up(-1e-160), 0.0);
    assert_eq!(round_down(-1e-160), -TINY);
    // the exact product 1e-400 underflows to 0: still inside, sign kept
    let p = Interval::point(1e-200) * Interval::point(1e-200);
    assert!(p.lo() <= 0.0 && p.hi() >= TINY, "{p:?}");
    let n = Interval::point(-1e-200) * Interval::point(1e-200);
    assert!(n.lo() <= -TINY && n.hi() >= 0.0, "{n:?}");
    // away from zero, one ulp as before
    assert_eq!(round_up(1.0), 1.0f64.next_up());
    assert_eq!(round_down(4.0 * TINY), (4.0 * TINY).next_down());
    assert_eq!(round_down(TINY), 0.0);
    assert_eq!(round_up(-TINY), 0.0);
    assert_eq!(Interval::point(0.0).sqrt().hi(), TINY);
}

#[test]
fn special_values() {
    let z = Interval::ZERO;
    assert_eq!(z * Interval::ENTIRE, Interval::ZERO);
    let half = Interval::new(0.0, f64::INFINITY).unwrap();
    let p = Interval::new(0.0, 1.0).unwrap() * half;
    assert!(p.contains(0.0) && p.hi() == f64::INFINITY);
    assert!(
        Interval::new(-1.0, 2.0)
            .unwrap()
            .checked_sqrt()
            .unwrap()
            .contains(0.0)
    );
    assert!(Interval::new(-2.0, -1.0).unwrap().checked_sqrt().is_err());
    let pi = Interval::new(3.0, 3.2).unwrap();
    assert_eq!(pi.cos().lo(), -1.0);
    let full = Interval::new(0.0, 7.0).unwrap();
    assert_eq!(full.sin(), Interval::UNIT);
    // huge arguments: the whole range, not a guess
    assert_eq!(Interval::point(1e300).sin(), Interval::UNIT);
}

#[test]
fn serde_round_trip_and_validation() {
    let i = Interval::new(-1.5, 2.25).unwrap();
    let s = serde_json::to_string(&i).unwrap();
    assert_eq!(s, "[-1.5,2.25]");
    let back: Interval = serde_json::from_str(&s).unwrap();
    assert_eq!(back, i);
    let err = serde_json::from_str::<Interval>("[3.0, 1.0]")
        .unwrap_err()
        .to_string();
    assert!(err.contains("exceeds"), "{err}");
}
