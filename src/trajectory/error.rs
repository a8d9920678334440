//! Typed errors of the trajectory module.
//!
//! Every error names the offending input by a `field` path in the wire
//! contract's spelling (`pieces[3].coeffs[2]`, `pieces[0].duration`, `t`, …) so
//! the service can answer `{"error": message, "field": path}`
//! (`docs/contract.md`). [`TrajectoryError::prefixed`] prepends the location of the
//! trajectory in the request (`candidates[1].trajectory`). Nothing in this
//! module panics on bad input; it returns one of these.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::polynomial::MAX_COEFFS;

/// A kinematic quantity of a joint trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Joint position `q` (rad).
    Position,
    /// Joint velocity `qd` (rad/s).
    Velocity,
    /// Joint acceleration `qdd` (rad/s²).
    Acceleration,
}

impl Quantity {
    /// The three quantities in the order of the derivative they are: `q, qd, qdd`.
    pub const ALL: [Quantity; 3] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// The order of the time derivative of the position (0, 1, 2).
    pub fn order(self) -> usize {
        match self {
            Quantity::Position => 0,
            Quantity::Velocity => 1,
            Quantity::Acceleration => 2,
        }
    }

    /// The SI unit of the quantity for a revolute joint.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Acceleration => "rad/s²",
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        })
    }
}

/// Why a trajectory, or an argument of a trajectory operation, is not acceptable.
///
/// `Display` is `"{field}: {message}"`; [`TrajectoryError::field`] and
/// [`TrajectoryError::message`] give the two parts separately.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// The trajectory has no pieces.
    #[error("{field}: a trajectory needs at least one piece")]
    NoPieces {
        /// Path of the offending field.
        field: String,
    },
    /// A number is NaN or infinite.
    #[error("{field}: {value} is not a finite number")]
    NonFinite {
        /// Path of the offending field.
        field: String,
        /// The value given.
        value: f64,
    },
    /// A duration (s) is not finite or not greater than zero.
    #[error("{field}: duration {value} s must be finite and greater than 0")]
    InvalidDuration {
        /// Path of the offending field.
        field: String,
        /// The value given (s).
        value: f64,
    },
    /// A list has the wrong number of entries (usually: one per joint).
    #[error("{field}: expected {expected} entries (one per joint), found {found}")]
    WrongLength {
        /// Path of the offending field.
        field: String,
        /// Number of entries required.
        expected: usize,
        /// Number of entries given.
        found: usize,
    },
    /// A polynomial without any coefficient.
    #[error("{field}: a polynomial needs at least one coefficient")]
    EmptyPolynomial {
        /// Path of the offending field.
        field: String,
    },
    /// More than eight coefficients (degree above 7).
    #[error("{field}: {found} coefficients given, at most {max} allowed (degree at most 7)", max = MAX_COEFFS)]
    DegreeTooHigh {
        /// Path of the offending field.
        field: String,
        /// Number of coefficients given.
        found: usize,
    },
    /// The polynomial's values over its piece exceed the `f64` range.
    #[error("{field}: the polynomial's values over its piece overflow f64")]
    Overflow {
        /// Path of the offending field.
        field: String,
    },
    /// A number lies outside the range the operation accepts.
    #[error("{field}: {value} is outside the accepted range [{lo}, {hi}]")]
    OutOfRange {
        /// Path of the offending field.
        field: String,
        /// The value given.
        value: f64,
        /// Smallest accepted value.
        lo: f64,
        /// Largest accepted value.
        hi: f64,
    },
    /// Two trajectories (or two pieces) do not join continuously.
    #[error(
        "{field}: {quantity} of joint {joint} jumps from {end} to {start} at the join (tolerance {tolerance})"
    )]
    Discontinuous {
        /// Path of the offending field: the row of the later piece.
        field: String,
        /// Joint index (0-based).
        joint: usize,
        /// The quantity that jumps.
        quantity: Quantity,
        /// Its value at the end of the earlier trajectory (rad, rad/s or rad/s²).
        end: f64,
        /// Its value at the start of the later trajectory.
        start: f64,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
}

impl TrajectoryError {
    /// Path of the offending field, e.g. `pieces[3].coeffs[2]`.
    pub fn field(&self) -> &str {
        match self {
            TrajectoryError::NoPieces { field }
            | TrajectoryError::NonFinite { field, .. }
            | TrajectoryError::InvalidDuration { field, .. }
            | TrajectoryError::WrongLength { field, .. }
            | TrajectoryError::EmptyPolynomial { field }
            | TrajectoryError::DegreeTooHigh { field, .. }
            | TrajectoryError::Overflow { field }
            | TrajectoryError::OutOfRange { field, .. }
            | TrajectoryError::Discontinuous { field, .. } => field,
        }
    }

    pub(super) fn field_mut(&mut self) -> &mut String {
        match self {
            TrajectoryError::NoPieces { field }
            | TrajectoryError::NonFinite { field, .. }
            | TrajectoryError::InvalidDuration { field, .. }
            | TrajectoryError::WrongLength { field, .. }
            | TrajectoryError::EmptyPolynomial { field }
            | TrajectoryError::DegreeTooHigh { field, .. }
            | TrajectoryError::Overflow { field }
            | TrajectoryError::OutOfRange { field, .. }
            | TrajectoryError::Discontinuous { field, .. } => field,
        }
    }

    /// The human-readable message without the field path.
    pub fn message(&self) -> String {
        let full = self.to_string();
        let skip = self.field().len() + 2; // "{field}: "
        full.get(skip..).unwrap_or(&full).to_string()
    }

    /// The same error with `prefix` prepended to the field path
    /// (`"candidates[1].trajectory"` + `"pieces[0]"` →
    /// `"candidates[1].trajectory.pieces[0]"`).
    pub fn prefixed(mut self, prefix: &str) -> Self {
        if !prefix.is_empty() {
            let field = self.field_mut();
            *field = if field.is_empty() {
                prefix.to_string()
            } else if field.starts_with('[') {
                format!("{prefix}{field}")
            } else {
                format!("{prefix}.{field}")
            };
        }
        self
    }
}

/// Checks that `value` is finite; otherwise a [`TrajectoryError::NonFinite`] for `field`.
pub(crate) fn finite(value: f64, field: impl FnOnce() -> String) -> Result<f64, TrajectoryError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TrajectoryError::NonFinite {
            field: field(),
            value,
        })
    }
}

/// Checks that every entry of `values` is finite (field `name[i]`).
pub(crate) fn all_finite(values: &[f64], name: &str) -> Result<(), TrajectoryError> {
    for (i, &v) in values.iter().enumerate() {
        finite(v, || format!("{name}[{i}]"))?;
    }
    Ok(())
}

/// Checks that `values` has `expected` entries (field `name`).
pub(crate) fn length(values: &[f64], expected: usize, name: &str) -> Result<(), TrajectoryError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(TrajectoryError::WrongLength {
            field: name.to_string(),
            expected,
            found: values.len(),
        })
    }
}

/// Checks that a duration (s) is finite and positive.
pub(crate) fn positive_duration(value: f64, field: &str) -> Result<f64, TrajectoryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TrajectoryError::InvalidDuration {
            field: field.to_string(),
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_message_and_prefix() {
        let e = TrajectoryError::DegreeTooHigh {
            field: "pieces[3].coeffs[2]".into(),
            found: 9,
        };
        assert_eq!(e.field(), "pieces[3].coeffs[2]");
        assert_eq!(
            e.message(),
            "9 coefficients given, at most 8 allowed (degree at most 7)"
        );
        assert_eq!(
            e.to_string(),
            format!("pieces[3].coeffs[2]: {}", e.message())
        );
        let p = e.prefixed("candidates[1].trajectory");
        assert_eq!(p.field(), "candidates[1].trajectory.pieces[3].coeffs[2]");
        let q = TrajectoryError::NoPieces {
            field: "[0]".into(),
        }
        .prefixed("x");
        assert_eq!(q.field(), "x[0]");
    }

    #[test]
    fn helpers_name_fields() {
        assert_eq!(
            all_finite(&[0.0, f64::NAN], "q0").unwrap_err().field(),
            "q0[1]"
        );
        assert_eq!(length(&[0.0], 2, "qd0").unwrap_err().field(), "qd0");
        assert!(positive_duration(0.0, "t_b").is_err());
        assert!(positive_duration(f64::INFINITY, "t_b").is_err());
        assert_eq!(positive_duration(0.1, "t_b"), Ok(0.1));
    }
}
