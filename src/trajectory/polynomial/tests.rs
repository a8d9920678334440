//! Unit tests of the polynomial: the exact factor tables, construction and
//! point values, the sound ranges, and the float Bernstein enclosure against
//! exact (double-double) values and its interval reference.

use super::bernstein::{bernstein, bernstein_intervals};
use super::factors::{BINOM, FALLING};
use super::*;
use crate::interval::Interval;
use crate::trajectory::TrajectoryError;

fn poly(c: &[f64]) -> Polynomial {
    Polynomial::new(c).unwrap()
}

/// Uniform numbers in `[0, 1)` from a xorshift generator seeded `seed`.
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn tables_are_exact() {
    assert_eq!(BINOM[7], [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0]);
    assert_eq!(BINOM[4][2], 6.0);
    assert_eq!(FALLING[7][3], 210.0);
    assert_eq!(FALLING[5][5], 120.0);
    assert_eq!(FALLING[2][0], 1.0);
}

#[test]
fn construction_errors_name_the_field() {
    assert!(matches!(
        Polynomial::new(&[]),
        Err(TrajectoryError::EmptyPolynomial { .. })
    ));
    let e = Polynomial::new(&[0.0; 9]).unwrap_err();
    assert!(matches!(e, TrajectoryError::DegreeTooHigh { found: 9, .. }));
    let e = Polynomial::new(&[0.0, 1.0, f64::NAN]).unwrap_err();
    assert_eq!(e.field(), "coeffs[2]");
    assert!(Polynomial::new(&[1.0; 8]).is_ok());
}

#[test]
fn trailing_zeros_are_trimmed() {
    let p = poly(&[1.0, 2.0, 0.0, -0.0]);
    assert_eq!(p.coeffs(), &[1.0, 2.0]);
    assert_eq!(p.degree(), 1);
    assert_eq!(poly(&[0.0, 0.0]).coeffs(), &[0.0]);
    assert!(poly(&[3.0, 0.0]).is_constant());
}

#[test]
fn evaluation_and_derivatives() {
    // p = 1 + 2τ + 3τ² + 4τ³
    let p = poly(&[1.0, 2.0, 3.0, 4.0]);
    let t = 0.5;
    assert_eq!(p.eval(t), 1.0 + 1.0 + 0.75 + 0.5);
    assert_eq!(p.velocity(t), 2.0 + 3.0 + 3.0);
    assert_eq!(p.acceleration(t), 6.0 + 12.0);
    assert_eq!(p.jerk(t), 24.0);
    assert_eq!(p.eval_derivative(4, t), 0.0);
    let d = p.derivative().unwrap();
    assert_eq!(d.coeffs(), &[2.0, 6.0, 12.0]);
}

#[test]
fn shift_and_scale() {
    let p = poly(&[1.0, -2.0, 0.5, 0.25, -0.125]);
    let s = p.shifted(0.3).unwrap();
    let k = p.time_scaled(0.5).unwrap();
    for i in 0..=10 {
        let x = i as f64 * 0.1;
        assert!((s.eval(x) - p.eval(0.3 + x)).abs() < 1e-14);
        assert!((k.eval(x) - p.eval(0.5 * x)).abs() < 1e-14);
    }
}

#[test]
fn range_of_a_parabola_is_exact_up_to_rounding() {
    // p = (τ − 1)² on [0, 3]: range [0, 4]; vertex inside, so bisection works.
    let p = poly(&[1.0, -2.0, 1.0]);
    let r = p.position_range(0.0, 3.0);
    assert!(r.contains(0.0) && r.contains(4.0), "{r:?}");
    assert!(r.lo() > -1e-12 && r.hi() < 4.0 + 1e-12, "{r:?}");
    // Monotone part: exact endpoints up to a few ulps.
    let r = p.position_range(1.5, 2.0);
    assert!(r.lo() <= 0.25 && r.lo() > 0.25 - 1e-14, "{r:?}");
    assert!(r.hi() >= 1.0 && r.hi() < 1.0 + 1e-14, "{r:?}");
    // Velocity 2τ − 2 and constant acceleration 2.
    let v = p.velocity_range(0.0, 3.0);
    assert!(v.contains(-2.0) && v.contains(4.0) && v.width() < 6.0 + 1e-12);
    assert_eq!(p.acceleration_range(0.0, 3.0), Interval::point(2.0));
    assert_eq!(p.jerk_range(0.0, 3.0), Interval::ZERO);
}

#[test]
fn range_encloses_a_value_that_rounds_badly() {
    // 0.1 is not representable; the point range at τ = 0.1 must still
    // contain the exact value of the real polynomial at the f64 0.1.
    let p = poly(&[0.0, 0.0, 0.0, 3.0]);
    let r = p.eval_interval(Interval::point(0.1));
    let t = 0.1f64;
    assert!(r.contains(3.0 * t * t * t));
    assert!(r.width() < 1e-15);
}

/// A point query by Horner's rule is exactly the value coefficient `β_0`
/// of the Bernstein enclosure over the same degenerate interval (the same
/// operations), so it is as sound as that and never wider than its range;
/// and it agrees with the float evaluation to within its rounding.
#[test]
fn point_ranges_by_horner_are_the_bernstein_value() {
    let mut next = uniform(0x9e37_79b9_7f4a_7c15_u64);
    for case in 0..2000 {
        let len = 1 + case % MAX_COEFFS;
        let c: Vec<f64> = (0..len).map(|_| 20.0 * next() - 10.0).collect();
        let p = poly(&c);
        let t = if case % 7 == 0 {
            0.0
        } else {
            3.0 * next() - 1.0
        };
        for order in 0..4 {
            let mut d = [Interval::ZERO; MAX_COEFFS];
            let n = p.derivative_coeffs(order, &mut d);
            let got = p.derivative_range(order, t, t);
            if n == 1 {
                assert_eq!(got, d[0]);
                continue;
            }
            let b = bernstein_intervals(&d[..n], t, t);
            assert_eq!(got, b.first, "case {case} order {order} t {t}");
            assert!(b.range.lo() <= got.lo() && got.hi() <= b.range.hi());
            let f = p.eval_derivative(order, t);
            assert!(got.contains(f) || (got.mid() - f).abs() <= 1e-12 * (1.0 + f.abs()));
            assert!(got.width() <= 1e-12 * (1.0 + f.abs()), "{got:?}");
        }
    }
}

/// `p(τ)` for float coefficients and `τ` in double-double (Horner with
/// error-free products and sums): within `1e-28` of the magnitude of the
/// terms, far below an ulp of the result.
fn dd_value(c: &[f64], t: f64) -> (f64, f64) {
    let two_sum = |a: f64, b: f64| {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    };
    let (mut hi, mut lo) = (c[c.len() - 1], 0.0);
    for &ck in c[..c.len() - 1].iter().rev() {
        // (hi + lo)·t, error-free in the leading product
        let p = hi * t;
        let e = hi.mul_add(t, -p);
        let (s1, e1) = two_sum(p, ck);
        let tail = e + lo * t + e1;
        (hi, lo) = two_sum(s1, tail);
    }
    (hi, lo)
}

/// The float Bernstein enclosure is sound against exact values and as
/// tight as the outward-rounded interval evaluation of the same algorithm:
/// its range contains `p(τ)` (double-double) at the ends and inside the
/// window for coefficients at the corners of their intervals (its first
/// and last coefficients the values at the ends), and its bounds are
/// within `1e-12` of the interval version's. Random polynomials of every
/// degree, coefficient scales `1e-3 … 1e3`, windows `1e-9 … 2` s at local
/// times up to 60 s.
#[test]
fn float_bernstein_is_sound_and_as_tight_as_intervals() {
    let mut next = uniform(0x5eed_1234_abcd_ef01_u64);
    for case in 0..20_000 {
        let len = 2 + case % (MAX_COEFFS - 1);
        let scale = 10f64.powf(6.0 * next() - 3.0);
        let p: Vec<Interval> = (0..len)
            .map(|k| {
                let c = scale * (2.0 * next() - 1.0);
                if k % 3 == 1 {
                    Interval::point(c).inflate(1e-12 * c.abs())
                } else {
                    Interval::point(c)
                }
            })
            .collect();
        let a = if case % 5 == 0 {
            0.0
        } else {
            60.0 * next() - 1.0
        };
        let b = a + 10f64.powf(-9.0 + 9.3 * next());
        let (f, i) = (bernstein(&p, a, b), bernstein_intervals(&p, a, b));
        let size = i.range.mag().max(1.0);
        for (x, y) in [(f.range.lo(), i.range.lo()), (f.range.hi(), i.range.hi())] {
            assert!(
                (x - y).abs() <= 1e-12 * size,
                "case {case}: float {:?} vs interval {:?}",
                f.range,
                i.range
            );
        }
        for sample in 0..8 {
            let t = match sample {
                0 => a,
                1 => b,
                _ => (a + next() * (b - a)).clamp(a, b),
            };
            let c: Vec<f64> = p
                .iter()
                .map(|x| if next() < 0.5 { x.lo() } else { x.hi() })
                .collect();
            let (vh, vl) = dd_value(&c, t);
            let inside = |iv: Interval| iv.lo() - vh <= vl && vl <= iv.hi() - vh;
            assert!(
                inside(f.range),
                "case {case}: p({t}) = {vh} + {vl} outside {:?}",
                f.range
            );
            if t == a {
                assert!(
                    inside(f.first),
                    "case {case}: p(a) = {vh} outside {:?}",
                    f.first
                );
            }
            if t == b {
                assert!(
                    inside(f.last),
                    "case {case}: p(b) = {vh} outside {:?}",
                    f.last
                );
            }
        }
    }
}

#[test]
fn reversed_and_non_finite_arguments() {
    let p = poly(&[0.0, 1.0]);
    assert_eq!(p.position_range(2.0, 1.0), p.position_range(1.0, 2.0));
    assert_eq!(p.position_range(f64::NAN, 1.0), Interval::ENTIRE);
    assert_eq!(
        poly(&[5.0]).position_range(f64::NAN, 1.0),
        Interval::point(5.0)
    );
    assert_eq!(p.eval_interval(Interval::ENTIRE), Interval::ENTIRE);
}

#[test]
fn overflowing_coefficients_stay_sound() {
    let p = poly(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e300]);
    let r = p.position_range(0.0, 1e10);
    assert!(r.hi() == f64::INFINITY || r.hi() >= 1e300);
    assert!(r.contains(0.0));
}
