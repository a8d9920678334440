//! Dual numbers with `K` derivative directions at once: `a + Σ_k b_k ε_k`,
//! `ε_k ε_l = 0`.
//!
//! One sweep over `MultiDual<Interval, K>` yields enclosures of a function and
//! of its `K` partial derivatives over a box, sharing the value part (and every
//! `sin`/`cos`) between the directions: for the four gridded joints of the
//! PUMA 560 one pass instead of four `Dual` passes. The cell table
//! (paper Sec. VI) needs `∂H/∂q_k` for the Christoffel symbols and `∂H/∂q_k`,
//! `∂g/∂q_k` for the mean-value enclosures of `H` and `g`.

use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::interval::Interval;
use crate::scalar::Scalar;

/// A value and `K` directional derivatives, with a bit mask of the
/// directions that may be nonzero (the others are exactly zero and cost
/// nothing: the sine of joint `k`'s angle carries one direction, a constant
/// none). `K ≤ 16`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiDual<S, const K: usize> {
    re: S,
    du: [S; K],
    mask: u16,
}

impl<S: Scalar, const K: usize> MultiDual<S, K> {
    /// A constant (all derivatives zero).
    #[inline(always)]
    pub fn constant(x: S) -> Self {
        MultiDual {
            re: x,
            du: [S::zero(); K],
            mask: 0,
        }
    }

    /// The variable of direction `k < K` (derivative 1 along `k`, 0 elsewhere).
    #[inline]
    pub fn var(x: S, k: usize) -> Self {
        assert!(
            k < K && K <= 16,
            "MultiDual::var: direction {k} out of range"
        );
        let mut d = Self::constant(x);
        d.du[k] = S::one();
        d.mask = 1 << k;
        d
    }

    /// The value.
    #[inline(always)]
    pub fn re(&self) -> S {
        self.re
    }

    /// The derivative along direction `k`.
    #[inline(always)]
    pub fn du(&self, k: usize) -> S {
        self.du[k]
    }

    #[inline(always)]
    fn map_du(self, re: S, f: impl Fn(S) -> S) -> Self {
        let mut du = [S::zero(); K];
        if self.mask != 0 {
            for (k, d) in du.iter_mut().enumerate() {
                if self.mask & (1 << k) != 0 {
                    *d = f(self.du[k]);
                }
            }
        }
        MultiDual {
            re,
            du,
            mask: self.mask,
        }
    }
}

impl<S: Scalar, const K: usize> Add for MultiDual<S, K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mask = self.mask | o.mask;
        let mut du = self.du;
        if o.mask != 0 {
            for (k, d) in du.iter_mut().enumerate() {
                let bit = 1 << k;
                if o.mask & bit != 0 {
                    *d = if self.mask & bit != 0 {
                        *d + o.du[k]
                    } else {
                        o.du[k]
                    };
                }
            }
        }
        MultiDual {
            re: self.re + o.re,
            du,
            mask,
        }
    }
}

impl<S: Scalar, const K: usize> Sub for MultiDual<S, K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mask = self.mask | o.mask;
        let mut du = self.du;
        if o.mask != 0 {
            for (k, d) in du.iter_mut().enumerate() {
                let bit = 1 << k;
                if o.mask & bit != 0 {
                    *d = if self.mask & bit != 0 {
                        *d - o.du[k]
                    } else {
                        -o.du[k]
                    };
                }
            }
        }
        MultiDual {
            re: self.re - o.re,
            du,
            mask,
        }
    }
}

impl<S: Scalar, const K: usize> Mul for MultiDual<S, K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mask = self.mask | o.mask;
        let mut du = [S::zero(); K];
        if mask != 0 {
            for (k, d) in du.iter_mut().enumerate() {
                let bit = 1 << k;
                if mask & bit == 0 {
                    continue;
                }
                *d = match (self.mask & bit != 0, o.mask & bit != 0) {
                    (true, true) => self.re * o.du[k] + self.du[k] * o.re,
                    (true, false) => self.du[k] * o.re,
                    _ => self.re * o.du[k],
                };
            }
        }
        MultiDual {
            re: self.re * o.re,
            du,
            mask,
        }
    }
}

impl<S: Scalar, const K: usize> Neg for MultiDual<S, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map_du(-self.re, |d| -d)
    }
}

impl<S: Scalar, const K: usize> AddAssign for MultiDual<S, K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar, const K: usize> SubAssign for MultiDual<S, K> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<S: Scalar, const K: usize> MulAssign for MultiDual<S, K> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<S: Scalar, const K: usize> Scalar for MultiDual<S, K> {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::constant(S::cst(x))
    }
    #[inline(always)]
    fn param(x: Interval) -> Self {
        Self::constant(S::param(x))
    }
    #[inline]
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    #[inline]
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.map_du(s, |d| c * d), self.map_du(c, |d| -(s * d)))
    }
    #[inline]
    fn enclosure(self) -> Interval {
        self.re.enclosure()
    }
    #[inline(always)]
    fn mul_f64(self, k: f64) -> Self {
        self.map_du(self.re.mul_f64(k), |d| d.mul_f64(k))
    }
    #[inline]
    fn sign_select(x: Self, pos: f64, neg: f64) -> Self {
        Self::constant(S::sign_select(x.re, pos, neg))
    }
}

/// Multiplication by a model constant known through an enclosure.
pub(crate) trait MulParam: Scalar {
    /// `self · k` for every real in `k` (f64: the midpoint).
    fn mul_param(self, k: Interval) -> Self;
}

impl MulParam for f64 {
    #[inline(always)]
    fn mul_param(self, k: Interval) -> Self {
        self * k.mid()
    }
}

impl MulParam for Interval {
    #[inline(always)]
    fn mul_param(self, k: Interval) -> Self {
        self * k
    }
}

impl<S: MulParam, const K: usize> MulParam for MultiDual<S, K> {
    #[inline(always)]
    fn mul_param(self, k: Interval) -> Self {
        self.map_du(self.re.mul_param(k), |d| d.mul_param(k))
    }
}
