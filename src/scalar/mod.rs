//! The scalar the robot model is written over, once.
//!
//! Kinematics and dynamics (`crate::robot`) are generic over [`Scalar`]:
//! * `f64` — simulation and the point values of the debugging routes;
//! * [`Interval`] — sound enclosures over a box of joint values (the cell
//!   table, the Lagrange remainders of the Cartesian mapping);
//! * [`Dual`] over either — exact first derivatives (Christoffel symbols from
//!   `∂H/∂q_k`), nested `Dual<Dual<_>>` for second derivatives.
//!
//! A model parameter is stored as an [`Interval`] enclosing its real value (for
//! instance `cos α` for a DH twist that is not a multiple of 90°); the `f64`
//! scalar takes its midpoint, the interval scalar the whole enclosure.

mod dual;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

pub use dual::Dual;

use crate::interval::Interval;

/// A number type the robot model can be evaluated in.
pub trait Scalar:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// An exactly representable constant.
    fn cst(x: f64) -> Self;
    /// A model parameter known through an enclosure of its real value.
    fn param(x: Interval) -> Self;
    /// Sine (an enclosure of its range for set-valued scalars).
    fn sin(self) -> Self;
    /// Cosine (an enclosure of its range for set-valued scalars).
    fn cos(self) -> Self;
    /// Sine and cosine together.
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Zero.
    #[inline]
    fn zero() -> Self {
        Self::cst(0.0)
    }
    /// One.
    #[inline]
    fn one() -> Self {
        Self::cst(1.0)
    }
    /// An enclosure of the real part (the value itself for `f64`).
    fn enclosure(self) -> Interval;
    /// Multiplication by an exact constant `k`. Interval scalars use the
    /// known sign of `k` (two products instead of four) and are exact for
    /// `k ∈ {0, ±1}`.
    #[inline(always)]
    fn mul_f64(self, k: f64) -> Self {
        self * Self::cst(k)
    }
    /// The step function `pos` for `x > 0`, `neg` for `x < 0`, `0` at `x = 0`
    /// (Coulomb friction); over a set, an enclosure of the values taken; its
    /// derivative is zero.
    fn sign_select(x: Self, pos: f64, neg: f64) -> Self;
}

impl Scalar for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn param(x: Interval) -> Self {
        x.mid()
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn enclosure(self) -> Interval {
        Interval::point(self)
    }
    #[inline]
    fn sign_select(x: Self, pos: f64, neg: f64) -> Self {
        if x > 0.0 {
            pos
        } else if x < 0.0 {
            neg
        } else {
            0.0
        }
    }
}

impl Scalar for Interval {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Interval::point(x)
    }
    #[inline(always)]
    fn param(x: Interval) -> Self {
        x
    }
    #[inline]
    fn sin(self) -> Self {
        Interval::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        Interval::cos(self)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        Interval::sin_cos(self)
    }
    #[inline(always)]
    fn enclosure(self) -> Interval {
        self
    }
    #[inline(always)]
    fn mul_f64(self, k: f64) -> Self {
        Interval::mul_point(self, k)
    }
    fn sign_select(x: Self, pos: f64, neg: f64) -> Self {
        let mut r: Option<Interval> = None;
        let mut take = |v: f64| {
            let p = Interval::point(v);
            r = Some(r.map_or(p, |h| h.hull(p)));
        };
        if x.hi() > 0.0 {
            take(pos);
        }
        if x.lo() < 0.0 {
            take(neg);
        }
        if x.contains_zero() {
            take(0.0);
        }
        r.unwrap_or(Interval::ZERO)
    }
}
