//! Dual numbers `a + b ε` with `ε² = 0`: forward-mode derivatives.
//!
//! Evaluating a function on `Dual { re: x, du: 1 }` yields `f(x)` and `f'(x)`
//! exactly (up to the arithmetic of the inner scalar). Over [`Interval`](crate::interval::Interval)
//! the derivative part encloses `f'` over the whole box, which the Lagrange
//! remainder of the Cartesian mapping (paper eq. 6) and the Christoffel symbols
//! of the cell table need. Nesting (`Dual<Dual<S>>`) gives second derivatives.

use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use super::Scalar;
use crate::interval::Interval;

/// A dual number: value `re` and derivative `du` along one seeded direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<S> {
    /// The value.
    pub re: S,
    /// The directional derivative.
    pub du: S,
}

impl<S: Scalar> Dual<S> {
    /// A variable with derivative seed 1.
    #[inline]
    pub fn var(x: S) -> Self {
        Dual {
            re: x,
            du: S::one(),
        }
    }
    /// A constant (derivative 0).
    #[inline]
    pub fn constant(x: S) -> Self {
        Dual {
            re: x,
            du: S::zero(),
        }
    }
}

impl<S: Scalar> Add for Dual<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Dual {
            re: self.re + o.re,
            du: self.du + o.du,
        }
    }
}

impl<S: Scalar> Sub for Dual<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Dual {
            re: self.re - o.re,
            du: self.du - o.du,
        }
    }
}

impl<S: Scalar> Mul for Dual<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Dual {
            re: self.re * o.re,
            du: self.re * o.du + self.du * o.re,
        }
    }
}

impl<S: Scalar> Neg for Dual<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual {
            re: -self.re,
            du: -self.du,
        }
    }
}

impl<S: Scalar> AddAssign for Dual<S> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar> SubAssign for Dual<S> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<S: Scalar> MulAssign for Dual<S> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<S: Scalar> Scalar for Dual<S> {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Dual::constant(S::cst(x))
    }
    #[inline(always)]
    fn param(x: Interval) -> Self {
        Dual::constant(S::param(x))
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        Dual {
            re: s,
            du: c * self.du,
        }
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        Dual {
            re: c,
            du: -(s * self.du),
        }
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (
            Dual {
                re: s,
                du: c * self.du,
            },
            Dual {
                re: c,
                du: -(s * self.du),
            },
        )
    }
    #[inline]
    fn enclosure(self) -> Interval {
        self.re.enclosure()
    }
    #[inline(always)]
    fn mul_f64(self, k: f64) -> Self {
        Dual {
            re: self.re.mul_f64(k),
            du: self.du.mul_f64(k),
        }
    }
    #[inline]
    fn sign_select(x: Self, pos: f64, neg: f64) -> Self {
        Dual::constant(S::sign_select(x.re, pos, neg))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x) = x² sin x, f'(x) = 2x sin x + x² cos x.
    fn f<S: Scalar>(x: S) -> S {
        x * x * x.sin()
    }

    #[test]
    fn derivative_matches_closed_form() {
        for &x in &[-2.0, -0.3, 0.0, 0.7, 3.1] {
            let d = f(Dual::var(x));
            let exact = 2.0 * x * x.sin() + x * x * x.cos();
            assert!((d.re - f(x)).abs() < 1e-15);
            assert!((d.du - exact).abs() < 1e-14, "x={x}: {} vs {exact}", d.du);
        }
    }

    #[test]
    fn nested_duals_give_second_derivative() {
        // f''(x) = 2 sin x + 4x cos x - x² sin x
        let x = 0.9_f64;
        let xx = Dual {
            re: Dual::var(x),
            du: Dual::constant(1.0),
        };
        let r = f(xx);
        let exact = 2.0 * x.sin() + 4.0 * x * x.cos() - x * x * x.sin();
        assert!((r.du.du - exact).abs() < 1e-13);
    }

    #[test]
    fn interval_dual_encloses_point_derivatives() {
        let b = Interval::new(0.2, 0.5).unwrap();
        let d = f(Dual::var(b));
        for i in 0..=100 {
            let x = 0.2 + 0.3 * i as f64 / 100.0;
            let p = f(Dual::var(x));
            assert!(d.re.contains(p.re) && d.du.contains(p.du));
        }
    }
}
