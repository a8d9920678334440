//! The interval type: a closed interval `[lo, hi]` with `f64` endpoints,
//! its constructors, queries and the exact set operations (hull,
//! intersection, `abs`, `min`, `max`: no rounding, not widened), and the
//! bounds that need one rounding (width, radius, inflation: outward,
//! `docs/maths.md` §2).
//!
//! Invariant: `lo <= hi`, neither is NaN, `lo != +inf`, `hi != -inf` (an
//! interval always contains at least one real number). Unbounded endpoints are
//! allowed (the result of a division by an interval containing zero).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::error::IntervalError;
use super::round::Round;

/// A closed interval `[lo, hi]` of real numbers with `f64` endpoints.
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 2]", into = "[f64; 2]")]
pub struct Interval {
    // (visible to the sibling files of `interval/`: the arithmetic in
    // `arith.rs` reads the endpoints directly)
    pub(super) lo: f64,
    pub(super) hi: f64,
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
}

impl Default for Interval {
    fn default() -> Self {
        Interval::ZERO
    }
}
