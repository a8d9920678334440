//! [`Polynomial`]: one joint on one piece, `p(τ) = Σ_k c_k τ^k` of degree
//! ≤ 7 with the wire's coefficients (`docs/contract.md`): construction
//! (trailing zeros dropped), **point values** in `f64` by Horner's rule —
//! position (rad), velocity (rad/s), acceleration (rad/s²), jerk (rad/s³), for
//! simulation and planning — and the trajectory definitions built from it, all
//! rounded to nearest: the derivative, the Taylor shift, time scaling. The
//! sound ranges are in `range.rs`.

use super::factors::FALLING;
use crate::trajectory::TrajectoryError;

/// Highest polynomial degree accepted (the wire contract allows ≤ 7).
pub const MAX_DEGREE: usize = 7;
/// Largest number of coefficients of one polynomial (`MAX_DEGREE + 1`).
pub const MAX_COEFFS: usize = MAX_DEGREE + 1;

/// A polynomial of degree ≤ 7 with finite `f64` coefficients in ascending powers
/// of the local time `τ` (s). Position coefficients are in rad/s^k.
///
/// Trailing zero coefficients are dropped on construction (the zero polynomial
/// keeps one coefficient), so [`Polynomial::coeffs`] has `degree() + 1` entries.
#[derive(Clone, Copy, PartialEq)]
pub struct Polynomial {
    pub(super) c: [f64; MAX_COEFFS],
    pub(super) len: usize,
}

impl std::fmt::Debug for Polynomial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Polynomial").field(&self.coeffs()).finish()
    }
}

impl Default for Polynomial {
    fn default() -> Self {
        Polynomial::zero()
    }
}

impl Polynomial {
    /// The polynomial with coefficients `coeffs` (ascending powers). Errors
    /// (field `coeffs` or `coeffs[k]`): no coefficient, more than eight, a
    /// non-finite coefficient.
    pub fn new(coeffs: &[f64]) -> Result<Self, TrajectoryError> {
        if coeffs.is_empty() {
            return Err(TrajectoryError::EmptyPolynomial {
                field: "coeffs".into(),
            });
        }
        if coeffs.len() > MAX_COEFFS {
            return Err(TrajectoryError::DegreeTooHigh {
                field: "coeffs".into(),
                found: coeffs.len(),
            });
        }
        for (k, &v) in coeffs.iter().enumerate() {
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite {
                    field: format!("coeffs[{k}]"),
                    value: v,
                });
            }
        }
        let mut c = [0.0; MAX_COEFFS];
        c[..coeffs.len()].copy_from_slice(coeffs);
        Ok(Self::from_array(c))
    }

    /// Like [`Polynomial::new`], but `None` instead of an error (for rows of an
    /// unvalidated piece).
    pub(crate) fn try_from_row(coeffs: &[f64]) -> Option<Self> {
        if coeffs.is_empty() || coeffs.len() > MAX_COEFFS || coeffs.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut c = [0.0; MAX_COEFFS];
        c[..coeffs.len()].copy_from_slice(coeffs);
        Some(Self::from_array(c))
    }

    /// From a full array of eight coefficients; the caller guarantees finiteness.
    fn from_array(c: [f64; MAX_COEFFS]) -> Self {
        debug_assert!(c.iter().all(|v| v.is_finite()));
        let mut len = MAX_COEFFS;
        while len > 1 && c[len - 1] == 0.0 {
            len -= 1;
        }
        // Normalise the dropped tail (and `-0.0`) so that equality is structural.
        let mut c = c;
        for v in &mut c[len..] {
            *v = 0.0;
        }
        Polynomial { c, len }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Polynomial {
            c: [0.0; MAX_COEFFS],
            len: 1,
        }
    }

    /// The constant polynomial `c0` (rad). Errors when `c0` is not finite.
    pub fn constant(c0: f64) -> Result<Self, TrajectoryError> {
        Self::new(&[c0])
    }

    /// The coefficients in ascending powers, `degree() + 1` of them.
    pub fn coeffs(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// The degree (0 for constants, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.len - 1
    }

    /// Whether the polynomial is constant (degree 0): zero velocity and acceleration.
    pub fn is_constant(&self) -> bool {
        self.len == 1
    }

    /// The value `p(τ)` at local time `τ` (s), by Horner's scheme in `f64`.
    pub fn eval(&self, tau: f64) -> f64 {
        self.coeffs()
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * tau + c)
    }

    /// The `order`-th time derivative at `τ` (s): order 0 position (rad),
    /// 1 velocity (rad/s), 2 acceleration (rad/s²), 3 jerk (rad/s³), … .
    pub fn eval_derivative(&self, order: usize, tau: f64) -> f64 {
        if order >= self.len {
            return 0.0;
        }
        let mut acc = 0.0;
        for j in (order..self.len).rev() {
            acc = acc * tau + self.c[j] * FALLING[j][order];
        }
        acc
    }

    /// Velocity `p'(τ)` (rad/s).
    pub fn velocity(&self, tau: f64) -> f64 {
        self.eval_derivative(1, tau)
    }

    /// Acceleration `p''(τ)` (rad/s²).
    pub fn acceleration(&self, tau: f64) -> f64 {
        self.eval_derivative(2, tau)
    }

    /// Jerk `p'''(τ)` (rad/s³).
    pub fn jerk(&self, tau: f64) -> f64 {
        self.eval_derivative(3, tau)
    }

    /// The derivative polynomial, coefficients rounded to nearest `f64` (for
    /// point evaluation; the sound ranges never use it). Returns an error only
    /// if a coefficient overflows.
    pub fn derivative(&self) -> Result<Polynomial, TrajectoryError> {
        let mut c = [0.0; MAX_COEFFS];
        for j in 1..self.len {
            c[j - 1] = self.c[j] * j as f64;
        }
        Self::checked(c)
    }

    /// The polynomial `x ↦ p(τ0 + x)` (Taylor shift by `τ0` s), coefficients
    /// rounded to nearest (a trajectory definition, not a bound).
    pub fn shifted(&self, tau0: f64) -> Result<Polynomial, TrajectoryError> {
        let mut c = self.c;
        let n = self.len;
        for k in 0..n.saturating_sub(1) {
            for j in (k..n - 1).rev() {
                c[j] += tau0 * c[j + 1];
            }
        }
        Self::checked(c)
    }

    /// The polynomial `x ↦ p(σ x)`: the same values traversed at speed `σ`
    /// (coefficients `c_k σ^k`, rounded to nearest).
    pub fn time_scaled(&self, sigma: f64) -> Result<Polynomial, TrajectoryError> {
        let mut c = self.c;
        let mut s = 1.0;
        for v in c.iter_mut().take(self.len) {
            *v *= s;
            s *= sigma;
        }
        Self::checked(c)
    }

    fn checked(c: [f64; MAX_COEFFS]) -> Result<Polynomial, TrajectoryError> {
        for (k, &v) in c.iter().enumerate() {
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite {
                    field: format!("coeffs[{k}]"),
                    value: v,
                });
            }
        }
        Ok(Self::from_array(c))
    }
}
