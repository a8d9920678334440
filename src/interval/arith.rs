//! The interval type and its outward-rounded arithmetic.
//!
//! Every operation computes its endpoints in round-to-nearest `f64` and then
//! moves the lower endpoint one ulp down (`next_down`) and the upper one ulp up
//! (`next_up`). Round-to-nearest is within half an ulp of the exact result, so
//! the exact result of every operation on every pair of members lies inside
//! the returned interval: the enclosure property all bounds in reachguard rest on.
//! A bound that would land within [`TINY`] of zero goes to `0` or `±TINY`
//! instead (further out, never a subnormal number: see [`TINY`]).
//! Negation and the midpoint-free set operations (hull, intersection) are exact
//! and not widened.
//!
//! Invariant: `lo <= hi`, neither is NaN, `lo != +inf`, `hi != -inf` (an
//! interval always contains at least one real number). Unbounded endpoints are
//! allowed (the result of a division by an interval containing zero).

use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use serde::{Deserialize, Serialize};

/// Why an interval could not be built or an operation has no interval result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntervalError {
    /// An endpoint was NaN.
    #[error("interval endpoint is NaN")]
    NaN,
    /// The lower endpoint exceeds the upper one.
    #[error("interval lower endpoint {lo} exceeds upper endpoint {hi}")]
    Inverted {
        /// Lower endpoint given.
        lo: f64,
        /// Upper endpoint given.
        hi: f64,
    },
    /// An interval holding no real number (`[+inf, +inf]` or `[-inf, -inf]`).
    #[error("interval [{lo}, {hi}] contains no real number")]
    NoRealMember {
        /// Lower endpoint given.
        lo: f64,
        /// Upper endpoint given.
        hi: f64,
    },
    /// Division by an interval that contains zero.
    #[error("division by the interval [{lo}, {hi}], which contains zero")]
    DivisionByZero {
        /// Lower endpoint of the divisor.
        lo: f64,
        /// Upper endpoint of the divisor.
        hi: f64,
    },
    /// Square root of an interval that is entirely negative.
    #[error("square root of the negative interval [{lo}, {hi}]")]
    NegativeSqrt {
        /// Lower endpoint of the argument.
        lo: f64,
        /// Upper endpoint of the argument.
        hi: f64,
    },
}

/// A closed interval `[lo, hi]` of real numbers with `f64` endpoints.
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 2]", into = "[f64; 2]")]
pub struct Interval {
    lo: f64,
    hi: f64,
}

impl TryFrom<[f64; 2]> for Interval {
    type Error = IntervalError;
    fn try_from(v: [f64; 2]) -> Result<Self, Self::Error> {
        Interval::new(v[0], v[1])
    }
}

impl From<Interval> for [f64; 2] {
    fn from(i: Interval) -> Self {
        [i.lo, i.hi]
    }
}

impl fmt::Debug for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:e}, {:e}]", self.lo, self.hi)
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", self.lo, self.hi)
    }
}

/// Outward rounding of a round-to-nearest result: the exact value lies in
/// `[x.down(), x.up()]`.
pub(crate) trait Round {
    /// An upper bound of the exact value that rounded to `self`.
    fn up(self) -> f64;
    /// A lower bound of the exact value that rounded to `self`.
    fn down(self) -> f64;
}

/// Results this close to zero are rounded outward to `±TINY` or to `0`
/// (`2⁻⁵¹¹ ≈ 1.5e-154`): never a subnormal endpoint. A product of two
/// endpoints that are `0` or at least `TINY` in magnitude is then `0` or at
/// least `2⁻¹⁰²²` — a normal number — and a sum of two such is `0` or
/// normal too, so no operation meets or makes a subnormal operand (each costs
/// a ~150-cycle microcode assist on Intel cores, and zeros are everywhere:
/// exact-zero geometry turned `0 ± 1 ulp` into chains of subnormals that made
/// the verifier 2–3× slower). Outward: the snapped bound is further from the
/// exact value than `next_up`/`next_down`'s, by at most `TINY`.
pub const TINY: f64 = 1.4916681462400413e-154;

/// An upper bound of the exact value whose round-to-nearest result is `x`
/// (`x`'s next float up, or `0`/[`TINY`] near zero).
#[inline(always)]
pub fn round_up(x: f64) -> f64 {
    x.up()
}

/// A lower bound of the exact value whose round-to-nearest result is `x`
/// (`x`'s next float down, or `0`/`-TINY` near zero).
#[inline(always)]
pub fn round_down(x: f64) -> f64 {
    x.down()
}

// `next_up`/`next_down` (bit manipulation, well-predicted branches) beat a
// branch-free `x ± max(|x|·2⁻⁵², tiny)` here: RNEA's dependency chains are
// latency-bound, and the float version's latency is about twice as long.
//
// The common case `TINY < |x| < ∞` is one predictable branch and a step of
// the bits: for such `x` the neighbour towards `+∞` is `bits + 1` when
// `x > 0` and `bits − 1` when `x < 0` (the magnitude shrinks), i.e.
// `bits + (sign ? −1 : 1)`, and it is never within `TINY` of zero (the float
// below a magnitude `> TINY` is `≥ TINY`). Everything else (zeros, `±TINY`
// and below, infinities, NaN) takes the reference path below; both give
// bit-identical results (`round_fast_path_is_the_reference`).
impl Round for f64 {
    #[inline(always)]
    fn up(self) -> f64 {
        let a = self.abs();
        if a > TINY && a < f64::INFINITY {
            let b = self.to_bits() as i64;
            f64::from_bits(b.wrapping_add((b >> 63) | 1) as u64)
        } else {
            reference_up(self)
        }
    }
    #[inline(always)]
    fn down(self) -> f64 {
        let a = self.abs();
        if a > TINY && a < f64::INFINITY {
            let b = self.to_bits() as i64;
            f64::from_bits(b.wrapping_sub((b >> 63) | 1) as u64)
        } else {
            reference_down(self)
        }
    }
}

/// [`Round::up`] by its definition: `next_up`, then snapped outward to
/// `0`/[`TINY`] within `TINY` of zero.
#[inline(never)]
fn reference_up(x: f64) -> f64 {
    let y = x.next_up();
    if y.abs() < TINY {
        // y ≤ 0 ⇒ 0 ≥ y; 0 < y < TINY ⇒ TINY ≥ y
        if y <= 0.0 { 0.0 } else { TINY }
    } else {
        y
    }
}

/// [`Round::down`] by its definition (see [`reference_up`]).
#[inline(never)]
fn reference_down(x: f64) -> f64 {
    let y = x.next_down();
    if y.abs() < TINY {
        if y >= 0.0 { 0.0 } else { -TINY }
    } else {
        y
    }
}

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
    /// The whole real line `[-inf, +inf]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    /// The point zero.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    /// The point one.
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };
    /// `[-1, 1]`, the range of `sin` and `cos`.
    pub const UNIT: Interval = Interval { lo: -1.0, hi: 1.0 };

    /// The interval `[lo, hi]`; an error when an endpoint is NaN, `lo > hi`,
    /// or the interval holds no real number.
    pub fn new(lo: f64, hi: f64) -> Result<Self, IntervalError> {
        if lo.is_nan() || hi.is_nan() {
            return Err(IntervalError::NaN);
        }
        if lo > hi {
            return Err(IntervalError::Inverted { lo, hi });
        }
        if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(IntervalError::NoRealMember { lo, hi });
        }
        Ok(Interval { lo, hi })
    }

    /// Builds an interval from endpoints already known to satisfy the invariant.
    #[inline(always)]
    pub(crate) const fn raw(lo: f64, hi: f64) -> Self {
        Interval { lo, hi }
    }

    /// The degenerate interval `[x, x]`. Panics in debug builds on NaN or infinity;
    /// use [`Interval::new`] for untrusted values.
    #[inline(always)]
    pub fn point(x: f64) -> Self {
        debug_assert!(x.is_finite(), "Interval::point({x})");
        Interval { lo: x, hi: x }
    }

    /// The interval `[mid - rad, mid + rad]`, rounded outward; `rad >= 0`.
    pub fn centered(mid: f64, rad: f64) -> Self {
        debug_assert!(rad >= 0.0 && mid.is_finite());
        Interval::raw((mid - rad).down(), (mid + rad).up())
    }

    /// The smallest interval holding both `a` and `b` (in either order).
    #[inline]
    pub fn hull_of(a: f64, b: f64) -> Self {
        debug_assert!(a.is_finite() && b.is_finite());
        Interval::raw(a.min(b), a.max(b))
    }

    /// Lower endpoint.
    #[inline(always)]
    pub fn lo(self) -> f64 {
        self.lo
    }

    /// Upper endpoint.
    #[inline(always)]
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// Whether `x` lies in the interval.
    #[inline]
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `other` lies entirely inside `self`.
    #[inline]
    pub fn contains_interval(self, other: Interval) -> bool {
        self.lo <= other.lo && other.hi <= self.hi
    }

    /// Whether the interval contains zero.
    #[inline]
    pub fn contains_zero(self) -> bool {
        self.lo <= 0.0 && 0.0 <= self.hi
    }

    /// Whether both endpoints are finite.
    #[inline]
    pub fn is_bounded(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    /// Whether the interval is a single point.
    #[inline]
    pub fn is_point(self) -> bool {
        self.lo == self.hi
    }

    /// The smallest interval containing both.
    #[inline]
    pub fn hull(self, other: Interval) -> Interval {
        Interval::raw(self.lo.min(other.lo), self.hi.max(other.hi))
    }

    /// The intersection, `None` when empty.
    #[inline]
    pub fn intersection(self, other: Interval) -> Option<Interval> {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        (lo <= hi).then_some(Interval::raw(lo, hi))
    }

    /// Whether the two intervals share a point.
    #[inline]
    pub fn overlaps(self, other: Interval) -> bool {
        self.lo <= other.hi && other.lo <= self.hi
    }

    /// An upper bound of the width `hi - lo`.
    #[inline]
    pub fn width(self) -> f64 {
        (self.hi - self.lo).up().max(0.0)
    }

    /// A midpoint inside the interval (exact halving, no overflow); 0 for the
    /// whole line, the finite endpoint's neighbourhood for half-lines.
    #[inline]
    pub fn mid(self) -> f64 {
        if self.lo == f64::NEG_INFINITY {
            if self.hi == f64::INFINITY {
                0.0
            } else {
                f64::MIN
            }
        } else if self.hi == f64::INFINITY {
            f64::MAX
        } else {
            let m = 0.5 * self.lo + 0.5 * self.hi;
            m.clamp(self.lo, self.hi)
        }
    }

    /// An upper bound `r` of the radius such that `[mid - r, mid + r]` contains
    /// the interval, with `mid = self.mid()`.
    #[inline]
    pub fn rad(self) -> f64 {
        let m = self.mid();
        (m - self.lo).max(self.hi - m).up().max(0.0)
    }

    /// The midpoint and radius of [`Interval::mid`] and [`Interval::rad`].
    #[inline]
    pub fn mid_rad(self) -> (f64, f64) {
        (self.mid(), self.rad())
    }

    /// The largest absolute value of a member, `max(|lo|, |hi|)` (exact).
    #[inline]
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// The smallest absolute value of a member (exact).
    #[inline]
    pub fn mig(self) -> f64 {
        if self.contains_zero() {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }

    /// The range of `|x|` (exact).
    #[inline]
    pub fn abs(self) -> Interval {
        Interval::raw(self.mig(), self.mag())
    }

    /// The range of `max(x, y)` (exact).
    #[inline]
    pub fn max(self, other: Interval) -> Interval {
        Interval::raw(self.lo.max(other.lo), self.hi.max(other.hi))
    }

    /// The range of `min(x, y)` (exact).
    #[inline]
    pub fn min(self, other: Interval) -> Interval {
        Interval::raw(self.lo.min(other.lo), self.hi.min(other.hi))
    }

    /// The interval widened by `r >= 0` on both sides, rounded outward.
    #[inline]
    pub fn inflate(self, r: f64) -> Interval {
        debug_assert!(r >= 0.0);
        Interval::raw((self.lo - r).down(), (self.hi + r).up())
    }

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

impl Default for Interval {
    fn default() -> Self {
        Interval::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::{Round, TINY, reference_down, reference_up};

    /// The fast path of [`Round`] gives bit-identical results to its
    /// definition (`next_up`/`next_down`, snapped near zero) on every kind
    /// of float: zeros, `±TINY` and its neighbours, subnormals, powers of two
    /// (where the ulp changes), the largest finite values, infinities, NaN,
    /// and a million random bit patterns.
    #[test]
    fn round_fast_path_is_the_reference() {
        let same = |x: f64| {
            let (u, d) = (x.up(), x.down());
            let (ru, rd) = (reference_up(x), reference_down(x));
            assert!(
                u.to_bits() == ru.to_bits() || (u.is_nan() && ru.is_nan()),
                "up({x:e}) = {u:e}, reference {ru:e}"
            );
            assert!(
                d.to_bits() == rd.to_bits() || (d.is_nan() && rd.is_nan()),
                "down({x:e}) = {d:e}, reference {rd:e}"
            );
        };
        let mut special = vec![
            0.0,
            f64::MIN_POSITIVE,
            5e-324,
            TINY,
            TINY.next_up(),
            TINY.next_down(),
            TINY.next_up().next_up(),
            1.0,
            1.0f64.next_down(),
            2.0,
            f64::MAX,
            f64::MAX.next_down(),
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(0x7fff_ffff_ffff_ffff),
            f64::from_bits(0x7ff0_0000_0000_0001),
        ];
        for e in -1074..1024 {
            let p = 2f64.powi(e);
            special.extend([p, p.next_up(), p.next_down()]);
        }
        for &x in &special {
            same(x);
            same(-x);
        }
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..1_000_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            same(f64::from_bits(s));
            // magnitudes within a factor 2⁸ of TINY
            let near = f64::from_bits(s % 0x0010_0000_0000_0000 + 0x1ff8_0000_0000_0000);
            same(near);
            same(-near);
        }
    }
}
