//! Sound ranges of a [`Polynomial`] and its derivatives over a time interval
//! `[τa, τb]`: an [`Interval`] that contains `{p⁽ᵏ⁾(τ) : τ ∈ [τa, τb]}` for the
//! *exact real* polynomial, whatever the rounding — the desired-trajectory
//! part of the reachable set, `q([t_j, t_j+1]) ⊆ q_des([t_j, t_j+1]) ⊕ (−E_q)`
//! (`docs/maths.md` §1). Point queries go by Horner's rule in interval
//! arithmetic ([`horner`]), windows by the Bernstein enclosure
//! (`bernstein.rs`) tightened by branch and bound (`refine.rs`).
//!
//! # How the ranges are made sound
//!
//! The range of `p` over `[a, b]` is enclosed by its **Bernstein coefficients**
//! on that interval. Each step below encloses the exact real result of the
//! previous one; the implementation
//! ([`bernstein`](super::bernstein::bernstein)) runs them in midpoint–radius
//! floats with a running error bound (every rounding adds `u|result|` to a
//! radius that also carries the inputs' radii), which is as sound as
//! outward-rounded interval arithmetic and cheaper (with the point queries
//! moved to Horner's rule, the Bernstein work of a 4-candidate
//! verification went from 0.82 to 0.44 M instructions) — the interval version
//! is kept as its test reference:
//!
//! 1. The derivative's coefficients `c_j · j!/(j−k)!`: the integer factors are
//!    exact; the product is enclosed by the one-ulp interval on the side given
//!    by its exact error (fused multiply-add), a point when it is exact.
//! 2. Taylor shift to `a`: the coefficients `e_k` of `p(a + x)` (repeated
//!    synthetic division by `x − a`).
//! 3. Scaling to `u ∈ [0, 1]`: `d_k = e_k h^k` with `h` an enclosure of
//!    the exact `b − a`. For every `h' ∈ h` (in particular the exact one) the
//!    exact coefficients of `p(a + h'u)` lie in the `d_k`.
//! 4. Bernstein coefficients `β_i = Σ_{k≤i} C(i,k)/C(n,k) · d_k` (division by
//!    the exact integer `C(n,k)`, then a Pascal triangle of additions).
//!    Because the Bernstein basis on `[0, 1]` is non-negative and sums to one, `p(a + h'u)` is a convex combination of the
//!    exact `β_i` for `u ∈ [0, 1]`, so the range lies in `[min β_i, max β_i]`.
//!
//! Each step encloses the exact real result of the previous one, so the final
//! interval contains the exact range. `β_0 = p(a)` and `β_n = p(b)`, so where
//! the polynomial is monotone on `[a, b]` the enclosure is the endpoint values
//! up to rounding; otherwise the excess is `O(h²)`. To tighten further, the
//! side (lower or upper bound) whose extreme Bernstein coefficient is an
//! interior one is refined by branch and bound: the subinterval holding the
//! current bound is bisected until the bound comes from an end coefficient
//! (a point value) or the budget is spent. The leaves always cover `[a, b]`
//! and each bound is sound, so the minimum over the leaves is sound.
//! For intervals of 1–4 ms on typical motions the width is the true width plus
//! a few ulps (far below 1e-9).

use crate::interval::{Interval, round_down, round_up};

use super::factors::FALLING;
use super::refine::enclose;
use super::values::{MAX_COEFFS, Polynomial};

impl Polynomial {
    /// The interval coefficients of the `order`-th derivative (each encloses the
    /// exact `c_j · j!/(j−order)!`); returns how many there are (≥ 1).
    pub(super) fn derivative_coeffs(
        &self,
        order: usize,
        out: &mut [Interval; MAX_COEFFS],
    ) -> usize {
        if order >= self.len {
            out[0] = Interval::ZERO;
            return 1;
        }
        for j in order..self.len {
            let f = FALLING[j][order];
            out[j - order] = product_enclosure(self.c[j], f);
        }
        self.len - order
    }

    /// A sound enclosure of the range of the `order`-th derivative over the
    /// local time interval between `ta` and `tb` (s, either order): contains
    /// `p⁽ᵒʳᵈᵉʳ⁾(τ)` of the exact real polynomial for every real `τ` in it.
    /// Non-finite arguments give [`Interval::ENTIRE`]. See the module docs.
    pub fn derivative_range(&self, order: usize, ta: f64, tb: f64) -> Interval {
        let mut d = [Interval::ZERO; MAX_COEFFS];
        let n = self.derivative_coeffs(order, &mut d);
        if n == 1 {
            return d[0];
        }
        if !(ta.is_finite() && tb.is_finite()) {
            return Interval::ENTIRE;
        }
        let (a, b) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        if a == b {
            return horner(&d[..n], a);
        }
        enclose(&d[..n], a, b)
    }

    /// Sound range of the position (rad) over `[ta, tb]` (s).
    pub fn position_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(0, ta, tb)
    }

    /// Sound range of the velocity (rad/s) over `[ta, tb]` (s).
    pub fn velocity_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(1, ta, tb)
    }

    /// Sound range of the acceleration (rad/s²) over `[ta, tb]` (s).
    pub fn acceleration_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(2, ta, tb)
    }

    /// Sound range of the jerk (rad/s³) over `[ta, tb]` (s).
    pub fn jerk_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(3, ta, tb)
    }

    /// Evaluation at an interval time argument `t` (s): an enclosure of
    /// `{p(τ) : τ ∈ t}` for the exact polynomial (for a point interval, a
    /// rigorous enclosure of the exact value). Unbounded `t` gives
    /// [`Interval::ENTIRE`] unless `p` is constant.
    pub fn eval_interval(&self, t: Interval) -> Interval {
        self.derivative_range(0, t.lo(), t.hi())
    }

    /// The `order`-th derivative at an interval time argument `t` (s); see
    /// [`Polynomial::eval_interval`].
    pub fn eval_derivative_interval(&self, order: usize, t: Interval) -> Interval {
        self.derivative_range(order, t.lo(), t.hi())
    }
}

/// The tightest interval holding the exact real product `c · f` of two finite
/// numbers: the rounded product `r` and its exact error `c·f − r` (by a fused
/// multiply-add, which rounds once) tell on which side of `r` the exact value
/// lies; an exact product is a point.
fn product_enclosure(c: f64, f: f64) -> Interval {
    if c == 0.0 || f == 1.0 {
        return Interval::point(c * f);
    }
    let r = c * f;
    // Near the subnormal range the error term itself may round to zero; there
    // (and on overflow) use the outward-rounded interval product.
    if !r.is_finite() || r.abs() < 1e-290 {
        return Interval::point(c) * Interval::point(f);
    }
    let err = c.mul_add(f, -r);
    if err == 0.0 {
        Interval::point(r)
    } else if err > 0.0 {
        Interval::hull_of(r, r.next_up())
    } else {
        Interval::hull_of(r.next_down(), r)
    }
}

/// `x · i` for a point `x`, rounded outward: two products instead of the four
/// of a general interval product (the exact range of `x·y` over `y ∈ i` has its
/// ends at `x·lo` and `x·hi`).
#[inline]
pub(super) fn mul_point(x: f64, i: Interval) -> Interval {
    let (p, q) = (x * i.lo(), x * i.hi());
    let (lo, hi) = if p <= q { (p, q) } else { (q, p) };
    if lo.is_nan() || hi.is_nan() {
        // 0 · inf: leave it to the general product.
        return Interval::point(x) * i;
    }
    Interval::new(round_down(lo), round_up(hi)).unwrap_or(Interval::ENTIRE)
}

/// The value at the point `a` (finite) of the polynomial with interval
/// coefficients `p` (ascending powers), by Horner's rule in outward-rounded
/// interval arithmetic: an enclosure of the exact value, `n` operations
/// instead of the enclosure's `O(n²)`. These are the very operations of the
/// first pass of the interval Taylor shift (`bernstein_intervals`), whose
/// `β_0` is this value (tested bit for bit).
fn horner(p: &[Interval], a: f64) -> Interval {
    let n = p.len() - 1;
    if a == 0.0 {
        return p[0];
    }
    let mut acc = p[n];
    for &c in p[..n].iter().rev() {
        acc = c + mul_point(a, acc);
    }
    acc
}
