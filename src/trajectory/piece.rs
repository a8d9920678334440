//! One piece of a piecewise-polynomial trajectory: a duration and one
//! [`Polynomial`] row per joint in the piece's local time `τ ∈ [0, duration]`
//! (`docs/contract.md`: `{"duration": 0.004, "coeffs": [[c0, c1, …], …]}`;
//! `docs/design.md` §3, `src/trajectory/`), its validation against the wire
//! contract, and point values and sound ranges in local time.
//!
//! A piece that has not passed [`Piece::validate`] never panics: malformed
//! rows evaluate to NaN (point values) or [`Interval::ENTIRE`] (ranges).

use serde::{Deserialize, Serialize};

use crate::interval::Interval;

use super::error::{TrajectoryError, positive_duration};
use super::polynomial::{MAX_COEFFS, Polynomial};
use super::state::JointState;

/// Values of a row (|c_k| weighted by `max(1, duration)^k`) above this count as
/// overflow in [`Piece::validate`]: leaves ample room below `f64::MAX` for
/// the interval computations on derivatives up to jerk.
const OVERFLOW_BOUND: f64 = 1e290;

/// One piece: `duration` (s) and one polynomial row per joint, coefficients in
/// ascending powers of the local time (`coeffs[j][k]` in rad/s^k).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Piece {
    /// Duration of the piece (s), finite and > 0 when valid.
    #[schema(exclusive_minimum = 0.0)]
    pub duration: f64,
    /// `coeffs[j]` = joint `j`'s coefficients `[c0, c1, …]` (at most 8).
    #[schema(value_type = crate::schema::JointPolynomials)]
    pub coeffs: Vec<Vec<f64>>,
}

impl Piece {
    /// A piece from raw rows (not validated; see [`Piece::validate`]).
    pub fn new(duration: f64, coeffs: Vec<Vec<f64>>) -> Self {
        Piece { duration, coeffs }
    }

    /// A piece from polynomials; errors (field `duration`) when the duration (s)
    /// is not finite and positive.
    pub fn from_polynomials(duration: f64, polys: &[Polynomial]) -> Result<Self, TrajectoryError> {
        positive_duration(duration, "duration")?;
        Ok(Piece {
            duration,
            coeffs: polys.iter().map(|p| p.coeffs().to_vec()).collect(),
        })
    }

    /// A stationary piece holding the positions `q` (rad) for `duration` (s).
    pub fn constant(duration: f64, q: &[f64]) -> Result<Self, TrajectoryError> {
        positive_duration(duration, "duration")?;
        super::error::all_finite(q, "q")?;
        Ok(Piece {
            duration,
            coeffs: q.iter().map(|&v| vec![v]).collect(),
        })
    }

    /// Number of joint rows.
    pub fn joints(&self) -> usize {
        self.coeffs.len()
    }

    /// Joint `joint`'s polynomial; `None` when the row is missing or malformed.
    pub fn polynomial(&self, joint: usize) -> Option<Polynomial> {
        self.coeffs
            .get(joint)
            .and_then(|row| Polynomial::try_from_row(row))
    }

    /// Checks the piece against the contract for `joints` joints. Field paths
    /// are relative to the piece (`duration`, `coeffs`, `coeffs[2]`, `coeffs[2][4]`).
    pub fn validate(&self, joints: usize) -> Result<(), TrajectoryError> {
        positive_duration(self.duration, "duration")?;
        if self.coeffs.len() != joints {
            return Err(TrajectoryError::WrongLength {
                field: "coeffs".into(),
                expected: joints,
                found: self.coeffs.len(),
            });
        }
        let scale = self.duration.max(1.0);
        for (j, row) in self.coeffs.iter().enumerate() {
            if row.is_empty() {
                return Err(TrajectoryError::EmptyPolynomial {
                    field: format!("coeffs[{j}]"),
                });
            }
            if row.len() > MAX_COEFFS {
                return Err(TrajectoryError::DegreeTooHigh {
                    field: format!("coeffs[{j}]"),
                    found: row.len(),
                });
            }
            let mut bound = 0.0;
            let mut power = 1.0;
            for (k, &c) in row.iter().enumerate() {
                if !c.is_finite() {
                    return Err(TrajectoryError::NonFinite {
                        field: format!("coeffs[{j}][{k}]"),
                        value: c,
                    });
                }
                if c != 0.0 {
                    bound += c.abs() * power;
                }
                power *= scale;
            }
            if bound.is_nan() || bound > OVERFLOW_BOUND {
                return Err(TrajectoryError::Overflow {
                    field: format!("coeffs[{j}]"),
                });
            }
        }
        Ok(())
    }

    /// The `order`-th time derivative of every joint at local time `τ` (s)
    /// (order 0: rad, 1: rad/s, 2: rad/s², 3: rad/s³). NaN for malformed rows.
    pub fn derivative_at(&self, order: usize, tau: f64) -> Vec<f64> {
        (0..self.joints())
            .map(|j| {
                self.polynomial(j)
                    .map_or(f64::NAN, |p| p.eval_derivative(order, tau))
            })
            .collect()
    }

    /// Position, velocity and acceleration of every joint at local time `τ` (s).
    pub fn state_at(&self, tau: f64) -> JointState {
        JointState {
            q: self.derivative_at(0, tau),
            qd: self.derivative_at(1, tau),
            qdd: self.derivative_at(2, tau),
        }
    }

    /// Sound ranges of the `order`-th derivative of every joint over the local
    /// interval `[ta, tb]` (s); [`Interval::ENTIRE`] for malformed rows.
    pub fn derivative_ranges(&self, order: usize, ta: f64, tb: f64) -> Vec<Interval> {
        (0..self.joints())
            .map(|j| {
                self.polynomial(j)
                    .map_or(Interval::ENTIRE, |p| p.derivative_range(order, ta, tb))
            })
            .collect()
    }

    /// Whether every row is a constant polynomial (zero velocity and
    /// acceleration throughout the piece).
    pub fn is_stationary(&self) -> bool {
        (0..self.joints()).all(|j| self.polynomial(j).is_some_and(|p| p.is_constant()))
    }
}
