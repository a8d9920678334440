//! Rounding helpers shared by the zonotope operations (private).
//!
//! Every helper returns a bound that holds for the *exact real* result despite
//! round-to-nearest `f64` arithmetic:
//! * [`two_sum`] is Knuth's error-free transformation (`a + b = s + e` exactly,
//!   barring overflow), so sums can be bounded without any widening when they are
//!   exact;
//! * [`add_up`] / [`add_down`] / [`sub_down`] / [`mul_up`] round one operation
//!   upward / downward, [`add_iv`] / [`sub_iv`] add intervals without widening
//!   exact endpoint sums;
//! * [`sum_iv`], [`diff_iv`], [`half_iv`], [`product_iv`] and [`dot_iv`] return an
//!   [`Interval`] enclosing the exact value (a point interval when the operation
//!   was provably exact);
//! * [`mid_rad`] splits an interval into a midpoint and a radius bound that is `0`
//!   exactly for a point interval, which keeps rounding boxes away from exact data;
//! * [`Slack`] accumulates such radii per coordinate; [`absorb_box`] turns the
//!   accumulated box into generators.
//!
//! The pattern used by every operation: compute each output number as an interval,
//! keep its midpoint as the floating-point result and add its radius to the
//! coordinate's slack; the slack box `⊕ [-r, r]` then encloses the difference
//! between the exact and the represented set (for a generator `g = m + e` with
//! `|e| <= r`, `β g = β m + β e` and `β e ∈ [-r, r]` for every `β ∈ [-1, 1]`).

use nalgebra::SVector;

use super::ZonotopeError;
use crate::interval::Interval;

/// `(s, e)` with `s = fl(a + b)` and `a + b = s + e` exactly (Knuth's TwoSum;
/// valid for every finite `a`, `b` whose sum does not overflow).
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// An upper bound of `a + b`: `fl(a + b)`, moved up one ulp only when it was
/// rounded down. `+inf` on overflow upward, `-f64::MAX` on overflow downward
/// (the exact sum is below it), `+inf` for `inf - inf`.
#[inline]
pub(crate) fn add_up(a: f64, b: f64) -> f64 {
    let (s, e) = two_sum(a, b);
    if !s.is_finite() {
        return if s == f64::NEG_INFINITY {
            -f64::MAX
        } else {
            f64::INFINITY
        };
    }
    if e > 0.0 { s.next_up() } else { s }
}

/// A lower bound of `a - b`.
#[inline]
pub(crate) fn sub_down(a: f64, b: f64) -> f64 {
    -add_up(-a, b)
}

/// A lower bound of `a + b`.
#[inline]
pub(crate) fn add_down(a: f64, b: f64) -> f64 {
    -add_up(-a, -b)
}

/// An enclosure of `x + y` for intervals (exact sums of endpoints are not
/// widened, unlike `Interval + Interval`).
#[inline]
pub(crate) fn add_iv(x: Interval, y: Interval) -> Interval {
    Interval::raw(add_down(x.lo(), y.lo()), add_up(x.hi(), y.hi()))
}

/// An enclosure of `x - y` for intervals.
#[inline]
pub(crate) fn sub_iv(x: Interval, y: Interval) -> Interval {
    add_iv(x, -y)
}

/// An upper bound of `a * b` for `a, b >= 0`.
#[inline]
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    debug_assert!(a >= 0.0 && b >= 0.0);
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if (is_pow2(a) || is_pow2(b)) && p.is_finite() && p >= f64::MIN_POSITIVE {
        return p; // exact scaling by a power of two
    }
    // Round-to-nearest is within half an ulp, so the next float up is above
    // the exact product (also in the subnormal range and on underflow to 0).
    p.next_up()
}

/// An enclosure of the exact `a + b` (a point when the sum is exact).
#[inline]
pub(crate) fn sum_iv(a: f64, b: f64) -> Interval {
    let (s, e) = two_sum(a, b);
    if !s.is_finite() {
        return Interval::ENTIRE;
    }
    if e > 0.0 {
        Interval::raw(s, s.next_up())
    } else if e < 0.0 {
        Interval::raw(s.next_down(), s)
    } else {
        Interval::raw(s, s)
    }
}

/// An enclosure of the exact `a - b`.
#[inline]
pub(crate) fn diff_iv(a: f64, b: f64) -> Interval {
    sum_iv(a, -b)
}

/// An enclosure of `x / 2` for an interval `x` (exact unless subnormal).
#[inline]
pub(crate) fn half_iv(x: Interval) -> Interval {
    let half_down = |v: f64| {
        let h = v * 0.5;
        if h * 2.0 == v { h } else { h.next_down() }
    };
    let half_up = |v: f64| {
        let h = v * 0.5;
        if h * 2.0 == v { h } else { h.next_up() }
    };
    Interval::raw(half_down(x.lo()), half_up(x.hi()))
}

/// An enclosure of the exact product `a * b` of two finite numbers.
#[inline]
pub(crate) fn product_iv(a: f64, b: f64) -> Interval {
    if a == 0.0 || b == 0.0 {
        return Interval::ZERO;
    }
    let p = a * b;
    // Scaling by a power of two (±1, 0.5, 2, ...) is exact when the result is
    // a normal number.
    if (is_pow2(a) || is_pow2(b)) && p.is_finite() && p.abs() >= f64::MIN_POSITIVE {
        return Interval::raw(p, p);
    }
    if p.is_infinite() {
        return if p > 0.0 {
            Interval::raw(f64::MAX, f64::INFINITY)
        } else {
            Interval::raw(f64::NEG_INFINITY, -f64::MAX)
        };
    }
    Interval::raw(p.next_down(), p.next_up())
}

/// Whether `x` is `±2^k` and a normal number.
#[inline]
fn is_pow2(x: f64) -> bool {
    x.is_normal() && x.to_bits() & ((1u64 << 52) - 1) == 0
}

/// An enclosure of `Σ aᵢ bᵢ` over point pairs (zero terms skipped, so they add
/// no widening).
#[inline]
pub(crate) fn dot_iv(pairs: impl Iterator<Item = (f64, f64)>) -> Interval {
    let mut acc: Option<Interval> = None;
    for (a, b) in pairs {
        if a == 0.0 || b == 0.0 {
            continue;
        }
        let p = product_iv(a, b);
        acc = Some(match acc {
            None => p,
            Some(s) => add_iv(s, p),
        });
    }
    acc.unwrap_or(Interval::ZERO)
}

/// An enclosure of `x * y` for intervals: exact for point factors where
/// [`product_iv`] is, zero for an exact zero factor, else `Interval * Interval`.
#[inline]
pub(crate) fn mul_iv(x: Interval, y: Interval) -> Interval {
    if x == Interval::ZERO || y == Interval::ZERO {
        Interval::ZERO
    } else if x.is_point() && y.is_point() {
        product_iv(x.lo(), y.lo())
    } else {
        x * y
    }
}

/// An enclosure of `Σ nᵢ xᵢ` for a point vector `n` and an interval vector `x`.
#[inline]
pub(crate) fn dot_point_iv(n: impl Iterator<Item = (f64, Interval)>) -> Interval {
    let mut acc: Option<Interval> = None;
    for (a, x) in n {
        if a == 0.0 {
            continue;
        }
        let p = mul_iv(Interval::raw(a, a), x);
        acc = Some(match acc {
            None => p,
            Some(s) => add_iv(s, p),
        });
    }
    acc.unwrap_or(Interval::ZERO)
}

/// Midpoint and radius bound of a bounded interval: `[m - r, m + r] ⊇ x`, with
/// `r = 0` exactly for a point. `None` when the interval is unbounded or the
/// radius overflows.
#[inline]
pub(crate) fn mid_rad(x: Interval) -> Option<(f64, f64)> {
    if !x.is_bounded() {
        return None;
    }
    if x.is_point() {
        return Some((x.lo(), 0.0));
    }
    let m = x.mid();
    // Both differences rounded up (exact ones are not widened).
    let r = add_up(m, -x.lo()).max(add_up(x.hi(), -m));
    (m.is_finite() && r.is_finite()).then_some((m, r))
}

/// Per-coordinate radii of the rounding box accumulated by an operation.
#[derive(Debug, Clone)]
pub(crate) struct Slack<const D: usize> {
    radius: SVector<f64, D>,
    overflow: bool,
}

impl<const D: usize> Slack<D> {
    /// No slack yet.
    #[inline]
    pub(crate) fn new() -> Self {
        Slack {
            radius: SVector::zeros(),
            overflow: false,
        }
    }

    /// Adds `r >= 0` to coordinate `k` (rounded up).
    #[inline]
    pub(crate) fn add(&mut self, k: usize, r: f64) {
        debug_assert!(r >= 0.0 && k < D);
        if r > 0.0 {
            let v = add_up(self.radius[k], r);
            if !v.is_finite() {
                self.overflow = true;
            }
            self.radius[k] = v;
        }
    }

    /// The midpoint of `x`, adding its radius to coordinate `k`; marks an
    /// overflow when `x` is unbounded.
    #[inline]
    pub(crate) fn split(&mut self, k: usize, x: Interval) -> f64 {
        match mid_rad(x) {
            Some((m, r)) => {
                self.add(k, r);
                m
            }
            None => {
                self.overflow = true;
                0.0
            }
        }
    }

    /// `fl(a + b)`, adding the exact rounding error `|a + b - fl(a + b)|`
    /// (TwoSum) to coordinate `k`.
    #[inline]
    pub(crate) fn sum(&mut self, k: usize, a: f64, b: f64) -> f64 {
        let (s, e) = two_sum(a, b);
        if !s.is_finite() {
            self.overflow = true;
            return 0.0;
        }
        self.add(k, e.abs());
        s
    }

    /// Marks an overflow (a non-finite intermediate result).
    #[inline]
    pub(crate) fn set_overflow(&mut self) {
        self.overflow = true;
    }

    /// The accumulated radii, or an error naming `op` after an overflow.
    pub(crate) fn finish(self, op: &'static str) -> Result<SVector<f64, D>, ZonotopeError> {
        if self.overflow || self.radius.iter().any(|r| !r.is_finite()) {
            Err(ZonotopeError::Overflow { op })
        } else {
            Ok(self.radius)
        }
    }
}

/// The axis `k` when `g` has exactly one nonzero entry, at `k`.
#[inline]
pub(crate) fn axis_of<const D: usize>(g: &SVector<f64, D>) -> Option<usize> {
    let mut axis = None;
    for (k, &v) in g.iter().enumerate() {
        if v != 0.0 {
            if axis.is_some() {
                return None;
            }
            axis = Some(k);
        }
    }
    axis
}

/// Adds the box `[-r, r]` (componentwise, `r >= 0`) to the generator list: along
/// axis `k` with `r[k] > 0`, an existing generator parallel to `e_k` is lengthened
/// by `r[k]` (the same set as appending `r[k] e_k`), otherwise `r[k] e_k` is
/// appended. Errors when a lengthened generator overflows.
pub(crate) fn absorb_box<const D: usize>(
    generators: &mut Vec<SVector<f64, D>>,
    r: &SVector<f64, D>,
    op: &'static str,
) -> Result<(), ZonotopeError> {
    if r.iter().all(|&v| v == 0.0) {
        return Ok(());
    }
    let mut existing: [Option<usize>; D] = [None; D];
    for (i, g) in generators.iter().enumerate() {
        if let Some(k) = axis_of(g)
            && existing[k].is_none()
        {
            existing[k] = Some(i);
        }
    }
    for k in 0..D {
        let rk = r[k];
        debug_assert!(rk >= 0.0);
        if rk <= 0.0 {
            continue;
        }
        match existing[k] {
            Some(i) => {
                let v = generators[i][k];
                let len = add_up(v.abs(), rk);
                if !len.is_finite() {
                    return Err(ZonotopeError::Overflow { op });
                }
                generators[i][k] = if v < 0.0 { -len } else { len };
            }
            None => {
                let mut g = SVector::<f64, D>::zeros();
                g[k] = rk;
                generators.push(g);
            }
        }
    }
    Ok(())
}

/// Whether `a * b == c * d` as real numbers, decided exactly with Dekker's
/// TwoProduct (Veltkamp splitting, no FMA needed). `false` means "not proven":
/// arguments outside `[2^-300, 2^300]` in magnitude (where the splitting could
/// overflow or the error term underflow) are not decided.
pub(crate) fn products_equal_exactly(a: f64, b: f64, c: f64, d: f64) -> bool {
    let left_zero = a == 0.0 || b == 0.0;
    let right_zero = c == 0.0 || d == 0.0;
    if left_zero || right_zero {
        return left_zero && right_zero;
    }
    const LO: f64 = 4.909093465297727e-91; // 2^-300
    const HI: f64 = 2.037035976334486e90; // 2^300
    if [a, b, c, d].iter().any(|v| !(LO..=HI).contains(&v.abs())) {
        return false;
    }
    two_prod(a, b) == two_prod(c, d)
}

/// Veltkamp's split of `a` into `hi + lo` with 26-bit halves (exact).
#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// Dekker's TwoProduct: `a * b = p + e` exactly (no overflow, no underflow).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zonotope_rounding_helpers() {
        // 0.1 + 0.2 is inexact; 0.5 + 0.25 is exact.
        let s = sum_iv(0.1, 0.2);
        assert!(!s.is_point() && s.contains(0.30000000000000004));
        assert!(sum_iv(0.5, 0.25).is_point());
        assert_eq!(add_up(0.5, 0.25), 0.75);
        assert!(add_up(1.0, 1e-30) > 1.0);
        assert!(sub_down(1.0, 1e-30) < 1.0);
        assert_eq!(mid_rad(Interval::point(3.0)), Some((3.0, 0.0)));
        assert!(mid_rad(Interval::ENTIRE).is_none());
        assert!(products_equal_exactly(3.0, 0.1, 0.1, 3.0));
        assert!(products_equal_exactly(0.0, 5.0, 7.0, 0.0));
        assert!(!products_equal_exactly(0.1, 0.3, 0.03, 1.0));
        assert!(!products_equal_exactly(
            1.0,
            1.0 + f64::EPSILON,
            1.0 + f64::EPSILON,
            1.0 + f64::EPSILON
        ));
        // (1+u)(1-u) = 1 - u^2, rounds to 1 but is not 1.
        let u = f64::EPSILON;
        assert!(!products_equal_exactly(1.0 + u, 1.0 - u, 1.0, 1.0));
        let mut gens = vec![SVector::<f64, 2>::new(0.0, -2.0)];
        absorb_box(&mut gens, &SVector::<f64, 2>::new(0.5, 0.25), "test").unwrap();
        assert_eq!(
            gens,
            vec![
                SVector::<f64, 2>::new(0.0, -2.25),
                SVector::<f64, 2>::new(0.5, 0.0)
            ]
        );
    }
}
