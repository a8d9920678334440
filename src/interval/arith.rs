//! The outward-rounded arithmetic of [`Interval`] (`docs/maths.md` §2): `+ - * /`,
//! the point forms, `sqr`, the division that refuses zero, sums, and the
//! `num_traits` zero and one.
//!
//! Every operation computes its endpoints in round-to-nearest `f64` and then
//! moves the lower endpoint one ulp down (`next_down`) and the upper one ulp up
//! (`next_up`). Round-to-nearest is within half an ulp of the exact result, so
//! the exact result of every operation on every pair of members lies inside
//! the returned interval: the enclosure property all bounds in reachguard rest on.
//! A bound that would land within [`TINY`] of zero goes to `0` or `±TINY`
//! instead (further out, never a subnormal number: see [`TINY`]).
//!
//! [`TINY`]: super::TINY
//! Negation and the midpoint-free set operations (hull, intersection) are exact
//! and not widened.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use super::error::IntervalError;
use super::interval::Interval;
use super::round::Round;

/// `max` without NaN handling (one `maxsd`): for operands known not to be NaN.
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `min` without NaN handling: for operands known not to be NaN.
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// Largest of the non-NaN values (`f64::max` ignores a NaN operand).
#[inline(always)]
fn max4(a: f64, b: f64, c: f64, d: f64) -> f64 {
    a.max(b).max(c.max(d))
}

/// Smallest of the non-NaN values.
#[inline(always)]
fn min4(a: f64, b: f64, c: f64, d: f64) -> f64 {
    a.min(b).min(c.min(d))
}

impl Interval {
    /// The range of `x²`, tighter than `x * x` when the interval straddles zero.
    #[inline]
    pub fn sqr(self) -> Interval {
        if self.lo >= 0.0 {
            Interval::raw(
                (self.lo * self.lo).down().max(0.0),
                (self.hi * self.hi).up(),
            )
        } else if self.hi <= 0.0 {
            Interval::raw(
                (self.hi * self.hi).down().max(0.0),
                (self.lo * self.lo).up(),
            )
        } else {
            let m = self.mag();
            Interval::raw(0.0, (m * m).up())
        }
    }

    /// Division that refuses a divisor containing zero.
    pub fn checked_div(self, rhs: Interval) -> Result<Interval, IntervalError> {
        if rhs.contains_zero() {
            return Err(IntervalError::DivisionByZero {
                lo: rhs.lo,
                hi: rhs.hi,
            });
        }
        Ok(self.div_nonzero(rhs))
    }

    #[inline]
    fn div_nonzero(self, rhs: Interval) -> Interval {
        let (a, b, c, d) = (
            self.lo / rhs.lo,
            self.lo / rhs.hi,
            self.hi / rhs.lo,
            self.hi / rhs.hi,
        );
        // inf/inf cannot occur: the divisor is bounded away from zero but may be
        // unbounded, and a NaN quotient (inf/inf) is ignored by min/max while
        // another quotient covers that side.
        let lo = min4(a, b, c, d);
        let hi = max4(a, b, c, d);
        if lo.is_nan() || hi.is_nan() {
            return Interval::ENTIRE;
        }
        Interval::raw(lo.down(), hi.up())
    }

    /// Multiplication by a point `k` (rounded outward): two products, and
    /// exact for `k ∈ {0, 1, −1}`.
    #[inline(always)]
    pub fn mul_point(self, k: f64) -> Interval {
        if k == 0.0 {
            Interval::ZERO
        } else if k == 1.0 {
            self
        } else if k == -1.0 {
            -self
        } else if k > 0.0 {
            Interval::raw((self.lo * k).down(), (self.hi * k).up())
        } else {
            Interval::raw((self.hi * k).down(), (self.lo * k).up())
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    #[inline(always)]
    fn add(self, rhs: Interval) -> Interval {
        Interval::raw((self.lo + rhs.lo).down(), (self.hi + rhs.hi).up())
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline(always)]
    fn sub(self, rhs: Interval) -> Interval {
        Interval::raw((self.lo - rhs.hi).down(), (self.hi - rhs.lo).up())
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline(always)]
    fn neg(self) -> Interval {
        Interval::raw(-self.hi, -self.lo)
    }
}

impl Mul for Interval {
    type Output = Interval;
    #[inline(always)]
    fn mul(self, rhs: Interval) -> Interval {
        if self.is_bounded() && rhs.is_bounded() {
            // Fast path: finite endpoints, so no product is NaN (an overflow
            // gives ±inf, which min/max order correctly).
            let (a, b, c, d) = (
                self.lo * rhs.lo,
                self.lo * rhs.hi,
                self.hi * rhs.lo,
                self.hi * rhs.hi,
            );
            let lo = fmin(fmin(a, b), fmin(c, d));
            let hi = fmax(fmax(a, b), fmax(c, d));
            return Interval::raw(lo.down(), hi.up());
        }
        let (a, b, c, d) = (
            self.lo * rhs.lo,
            self.lo * rhs.hi,
            self.hi * rhs.lo,
            self.hi * rhs.hi,
        );
        // A product 0 * inf is NaN; the true product of the members is 0, and
        // min/max skip the NaN while the product of that zero with the other,
        // finite endpoint supplies the 0. Only [0,0] * [-inf, inf] leaves no
        // non-NaN product.
        let lo = min4(a, b, c, d);
        let hi = max4(a, b, c, d);
        if lo.is_nan() {
            return Interval::ZERO;
        }
        Interval::raw(lo.down(), hi.up())
    }
}

/// Division. A divisor containing zero yields the whole real line
/// [`Interval::ENTIRE`] (sound: the set of quotients is unbounded or empty);
/// use [`Interval::checked_div`] to get an error instead.
impl Div for Interval {
    type Output = Interval;
    #[inline]
    fn div(self, rhs: Interval) -> Interval {
        if rhs.contains_zero() {
            Interval::ENTIRE
        } else {
            self.div_nonzero(rhs)
        }
    }
}

impl AddAssign for Interval {
    #[inline(always)]
    fn add_assign(&mut self, rhs: Interval) {
        *self = *self + rhs;
    }
}

impl SubAssign for Interval {
    #[inline(always)]
    fn sub_assign(&mut self, rhs: Interval) {
        *self = *self - rhs;
    }
}

impl MulAssign for Interval {
    #[inline(always)]
    fn mul_assign(&mut self, rhs: Interval) {
        *self = *self * rhs;
    }
}

impl std::ops::DivAssign for Interval {
    #[inline]
    fn div_assign(&mut self, rhs: Interval) {
        *self = *self / rhs;
    }
}

impl Mul<f64> for Interval {
    type Output = Interval;
    #[inline(always)]
    fn mul(self, rhs: f64) -> Interval {
        self.mul_point(rhs)
    }
}

impl Mul<Interval> for f64 {
    type Output = Interval;
    #[inline(always)]
    fn mul(self, rhs: Interval) -> Interval {
        rhs.mul_point(self)
    }
}

impl Add<f64> for Interval {
    type Output = Interval;
    #[inline(always)]
    fn add(self, rhs: f64) -> Interval {
        self + Interval::point(rhs)
    }
}

impl Sub<f64> for Interval {
    type Output = Interval;
    #[inline(always)]
    fn sub(self, rhs: f64) -> Interval {
        self - Interval::point(rhs)
    }
}

impl std::iter::Sum for Interval {
    fn sum<I: Iterator<Item = Interval>>(iter: I) -> Interval {
        iter.fold(Interval::ZERO, |a, b| a + b)
    }
}

impl num_traits::Zero for Interval {
    fn zero() -> Self {
        Interval::ZERO
    }
    fn is_zero(&self) -> bool {
        self.lo == 0.0 && self.hi == 0.0
    }
}

impl num_traits::One for Interval {
    fn one() -> Self {
        Interval::ONE
    }
}
