//! The checks every robot-file value goes through ([`Check`]): finite,
//! non-negative, positive, one value per link, each failure naming its field
//! (`link[2].mass: must be finite and >= 0, got -1`) — the messages tests and
//! clients match.

use super::error::RobotFileError;

/// Collects the first validation failure with its field path.
pub(super) struct Check<'a> {
    pub(super) origin: &'a str,
}

impl Check<'_> {
    pub(super) fn fail(
        &self,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> RobotFileError {
        RobotFileError::Invalid {
            origin: self.origin.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    pub(super) fn finite(&self, field: &str, x: f64) -> Result<f64, RobotFileError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.fail(field, format!("must be a finite number, got {x}")))
        }
    }

    pub(super) fn nonneg(&self, field: &str, x: f64) -> Result<f64, RobotFileError> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.fail(field, format!("must be finite and >= 0, got {x}")))
        }
    }

    pub(super) fn positive(&self, field: &str, x: f64) -> Result<f64, RobotFileError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.fail(field, format!("must be finite and > 0, got {x}")))
        }
    }

    pub(super) fn per_joint(
        &self,
        field: &str,
        v: &[f64],
        n: usize,
        each: impl Fn(&str, f64) -> Result<f64, RobotFileError>,
    ) -> Result<Vec<f64>, RobotFileError> {
        if v.len() != n {
            return Err(self.fail(
                field,
                format!("must have one value per link ({n}), got {}", v.len()),
            ));
        }
        v.iter()
            .enumerate()
            .map(|(i, &x)| each(&format!("{field}[{i}]"), x))
            .collect()
    }
}
