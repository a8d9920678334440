//! Piecewise-polynomial joint trajectories: the form in which every desired
//! trajectory travels (committed path, candidates, planned stops; `docs/design.md`
//! and `docs/contract.md`) and is verified (paper Sec. II, Fig. 1: a
//! verified path is a major-cycle piece followed by a controlled stop).
//!
//! A [`Trajectory`] is a sequence of [`Piece`]s; piece `i` lasts `duration` s
//! and holds one [`Polynomial`] row per joint in its local time
//! `τ ∈ [0, duration]`. Global time `t` (s) runs from 0 at the start of the
//! first piece. JSON: `{"pieces": [{"duration": 0.004, "coeffs": [[c0, c1, …], …]}]}`.
//!
//! **Soundness of the ranges over global time.** The start of piece `i` is the
//! exact real sum of the earlier durations; it is carried as an outward-rounded
//! [`Interval`], and the local time interval `[ta − S_i, tb − S_i]` is computed
//! from it with outward rounding and then clipped to `[0, duration]`: it
//! contains every true local time. Every piece whose time span might meet
//! `[ta, tb]` contributes the
//! sound Bernstein range of its polynomial (see [`Polynomial::derivative_range`]);
//! the result is the hull. At a join both neighbours are included.
//!
//! Operations on a trajectory that has not passed [`Trajectory::validate`] never
//! panic: malformed rows evaluate to NaN (point values) or
//! [`Interval::ENTIRE`] (ranges), and bad durations give an error.
//!
//! The piece itself (`piece.rs`), continuity at joins (`continuity.rs`) and
//! the trajectory located and parsed once for the verifier
//! ([`Timeline`](super::Timeline), `timeline.rs`) have files of their own.

use serde::{Deserialize, Serialize};

use crate::interval::Interval;

use super::error::{TrajectoryError, positive_duration};
use super::piece::Piece;
use super::polynomial::Polynomial;
use super::state::JointState;

/// Slivers shorter than this (s) are dropped by [`Trajectory::slice`] rather than
/// kept as pieces of a near-zero duration.
pub const MIN_PIECE_DURATION: f64 = 1e-9;

/// Sound per-joint ranges of position (rad), velocity (rad/s) and acceleration
/// (rad/s²) over a time interval.
#[derive(Debug, Clone, PartialEq)]
pub struct StateRanges {
    /// Range of each joint's position (rad).
    pub q: Vec<Interval>,
    /// Range of each joint's velocity (rad/s).
    pub qd: Vec<Interval>,
    /// Range of each joint's acceleration (rad/s²).
    pub qdd: Vec<Interval>,
}

/// A piecewise-polynomial trajectory of all joints; global time `t` (s) starts
/// at 0 at the beginning of the first piece.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// The pieces, in time order (at least one; at most the service's
    /// `verifier.max_pieces`).
    #[schema(min_items = 1)]
    pub pieces: Vec<Piece>,
}

/// A piece located in global time: nominal start (s, rounded sum) and an
/// interval enclosing the exact start.
struct Located<'a> {
    index: usize,
    piece: &'a Piece,
    start: f64,
    start_enc: Interval,
}

impl Trajectory {
    /// A trajectory from its pieces (not validated).
    pub fn new(pieces: Vec<Piece>) -> Self {
        Trajectory { pieces }
    }

    /// A trajectory of one piece.
    pub fn single(piece: Piece) -> Self {
        Trajectory {
            pieces: vec![piece],
        }
    }

    /// Number of joints: the rows of the first piece (0 without pieces).
    pub fn joints(&self) -> usize {
        self.pieces.first().map_or(0, Piece::joints)
    }

    /// Checks the trajectory against the wire contract for a robot with
    /// `joints` joints. The error names the field: `pieces` (no pieces, total
    /// duration overflow), `pieces[i].duration` (not finite or ≤ 0),
    /// `pieces[i].coeffs` (not one row per joint), `pieces[i].coeffs[j]` (empty
    /// row, more than 8 coefficients, values overflowing), `pieces[i].coeffs[j][k]`
    /// (NaN or infinite coefficient).
    pub fn validate(&self, joints: usize) -> Result<(), TrajectoryError> {
        if self.pieces.is_empty() {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        }
        for (i, p) in self.pieces.iter().enumerate() {
            p.validate(joints)
                .map_err(|e| e.prefixed(&format!("pieces[{i}]")))?;
        }
        let total = self.total_duration();
        if !total.is_finite() {
            return Err(TrajectoryError::InvalidDuration {
                field: "pieces".into(),
                value: total,
            });
        }
        Ok(())
    }

    /// Total duration (s): the sum of the piece durations, rounded to nearest.
    pub fn total_duration(&self) -> f64 {
        self.pieces.iter().fold(0.0, |acc, p| acc + p.duration)
    }

    /// An interval enclosing the exact total duration (s). Errors on a bad duration.
    pub fn duration_enclosure(&self) -> Result<Interval, TrajectoryError> {
        let mut total = Interval::ZERO;
        for (i, p) in self.pieces.iter().enumerate() {
            total += Interval::point(checked_duration(p, i)?);
        }
        Ok(total)
    }

    /// The pieces with their start times; errors on a bad duration.
    fn located(&self) -> Result<Vec<Located<'_>>, TrajectoryError> {
        let mut out = Vec::with_capacity(self.pieces.len());
        let mut start = 0.0;
        let mut start_enc = Interval::ZERO;
        for (index, piece) in self.pieces.iter().enumerate() {
            let d = checked_duration(piece, index)?;
            out.push(Located {
                index,
                piece,
                start,
                start_enc,
            });
            start += d;
            start_enc += Interval::point(d);
        }
        Ok(out)
    }

    /// The piece containing global time `t` (s) and the local time in it.
    fn locate(&self, t: f64) -> Result<(&Piece, f64), TrajectoryError> {
        let located = self.located()?;
        let Some(last) = located.last() else {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        };
        let end = (last.start_enc + Interval::point(last.piece.duration)).hi();
        if !(t.is_finite() && (0.0..=end).contains(&t)) {
            return Err(TrajectoryError::OutOfRange {
                field: "t".into(),
                value: t,
                lo: 0.0,
                hi: end,
            });
        }
        let l = located
            .iter()
            .find(|l| t < l.start + l.piece.duration)
            .unwrap_or(last);
        Ok((l.piece, (t - l.start).clamp(0.0, l.piece.duration)))
    }

    /// The `order`-th time derivative of every joint at global time `t` (s)
    /// (order 0: rad, 1: rad/s, 2: rad/s², 3: rad/s³). At a join the later
    /// piece is used (the end of the last piece at `t = total`). Errors (field
    /// `t`) when `t` is outside `[0, total duration]`.
    pub fn derivative_at(&self, order: usize, t: f64) -> Result<Vec<f64>, TrajectoryError> {
        let (piece, tau) = self.locate(t)?;
        Ok(piece.derivative_at(order, tau))
    }

    /// Positions `q` (rad) at global time `t` (s).
    pub fn position_at(&self, t: f64) -> Result<Vec<f64>, TrajectoryError> {
        self.derivative_at(0, t)
    }

    /// Velocities `qd` (rad/s) at global time `t` (s).
    pub fn velocity_at(&self, t: f64) -> Result<Vec<f64>, TrajectoryError> {
        self.derivative_at(1, t)
    }

    /// Accelerations `qdd` (rad/s²) at global time `t` (s).
    pub fn acceleration_at(&self, t: f64) -> Result<Vec<f64>, TrajectoryError> {
        self.derivative_at(2, t)
    }

    /// Jerks (rad/s³) at global time `t` (s).
    pub fn jerk_at(&self, t: f64) -> Result<Vec<f64>, TrajectoryError> {
        self.derivative_at(3, t)
    }

    /// Position, velocity and acceleration at global time `t` (s).
    pub fn state_at(&self, t: f64) -> Result<JointState, TrajectoryError> {
        let (piece, tau) = self.locate(t)?;
        Ok(piece.state_at(tau))
    }

    /// The state at `t = 0`.
    pub fn start_state(&self) -> Result<JointState, TrajectoryError> {
        match self.pieces.first() {
            Some(p) => Ok(p.state_at(0.0)),
            None => Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            }),
        }
    }

    /// The end state: position (rad), velocity (rad/s) and acceleration (rad/s²)
    /// at the end of the last piece.
    pub fn end_state(&self) -> Result<JointState, TrajectoryError> {
        match self.pieces.last() {
            Some(p) => Ok(p.state_at(p.duration)),
            None => Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            }),
        }
    }

    /// Sound ranges of the `order`-th derivative of every joint over the global
    /// time interval `[ta, tb]` (s): the hull over the pieces touched, each
    /// containing the exact range of the real polynomial (see the module docs).
    /// Requires `0 ≤ ta ≤ tb ≤ total duration` (errors on fields `ta`, `tb`);
    /// joints missing from a piece get [`Interval::ENTIRE`].
    pub fn derivative_ranges(
        &self,
        order: usize,
        ta: f64,
        tb: f64,
    ) -> Result<Vec<Interval>, TrajectoryError> {
        let located = self.located()?;
        let Some(last) = located.last() else {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        };
        let end = (last.start_enc + Interval::point(last.piece.duration)).hi();
        if !(ta.is_finite() && (0.0..=end).contains(&ta)) {
            return Err(TrajectoryError::OutOfRange {
                field: "ta".into(),
                value: ta,
                lo: 0.0,
                hi: end,
            });
        }
        if !(tb.is_finite() && (ta..=end).contains(&tb)) {
            return Err(TrajectoryError::OutOfRange {
                field: "tb".into(),
                value: tb,
                lo: ta,
                hi: end,
            });
        }
        let joints = self.joints();
        let mut out: Vec<Option<Interval>> = vec![None; joints];
        for l in &located {
            let d = l.piece.duration;
            let piece_end = l.start_enc + Interval::point(d);
            if ta > piece_end.hi() || tb < l.start_enc.lo() {
                continue;
            }
            // Enclosure of the local times {t − S : t ∈ [ta, tb]} for the exact S,
            // clipped to the piece's own domain [0, d].
            let lo = (Interval::point(ta) - l.start_enc).lo().max(0.0);
            let hi = (Interval::point(tb) - l.start_enc).hi().min(d);
            if lo > hi {
                continue;
            }
            accumulate(&mut out, l.piece.derivative_ranges(order, lo, hi));
        }
        if out.iter().any(Option::is_none) {
            // Only beyond the exact end (within rounding): the end value.
            let d = last.piece.duration;
            accumulate(&mut out, last.piece.derivative_ranges(order, d, d));
        }
        Ok(out
            .into_iter()
            .map(|r| r.unwrap_or(Interval::ENTIRE))
            .collect())
    }

    /// Sound ranges of `q` (rad), `qd` (rad/s), `qdd` (rad/s²) of every joint over
    /// the global time interval `[ta, tb]` (s); see [`Trajectory::derivative_ranges`].
    pub fn ranges(&self, ta: f64, tb: f64) -> Result<StateRanges, TrajectoryError> {
        Ok(StateRanges {
            q: self.derivative_ranges(0, ta, tb)?,
            qd: self.derivative_ranges(1, ta, tb)?,
            qdd: self.derivative_ranges(2, ta, tb)?,
        })
    }

    /// Appends the pieces of `other` (its time 0 becomes this trajectory's end).
    pub fn append(&mut self, other: &Trajectory) {
        self.pieces.extend(other.pieces.iter().cloned());
    }

    /// This trajectory followed by `other`.
    pub fn then(mut self, other: Trajectory) -> Trajectory {
        self.pieces.extend(other.pieces);
        self
    }

    /// The global time (s) from which the desired trajectory is stationary to
    /// its end (every row of every remaining piece is constant, so
    /// `qd = qdd = 0`): the start of the trailing run of stationary pieces, or
    /// `None` when the last piece moves.
    pub fn stationary_from(&self) -> Option<f64> {
        let first_still = self
            .pieces
            .iter()
            .rposition(|p| !p.is_stationary())
            .map_or(0, |i| i + 1);
        if first_still == self.pieces.len() {
            return None;
        }
        Some(
            self.pieces[..first_still]
                .iter()
                .fold(0.0, |acc, p| acc + p.duration),
        )
    }

    /// The part of the trajectory on `[ta, tb]` (s), re-based to start at 0.
    /// Pieces cut at `ta` are Taylor-shifted; slivers shorter than
    /// [`MIN_PIECE_DURATION`] are dropped (unless nothing else remains).
    /// Requires a valid trajectory and `0 ≤ ta < tb ≤ total duration`.
    pub fn slice(&self, ta: f64, tb: f64) -> Result<Trajectory, TrajectoryError> {
        let located = self.located()?;
        let total = self.total_duration();
        if located.is_empty() {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        }
        if !(ta.is_finite() && ta >= 0.0 && ta < total) {
            return Err(TrajectoryError::OutOfRange {
                field: "ta".into(),
                value: ta,
                lo: 0.0,
                hi: total,
            });
        }
        if !(tb.is_finite() && tb > ta && tb <= total) {
            return Err(TrajectoryError::OutOfRange {
                field: "tb".into(),
                value: tb,
                lo: ta,
                hi: total,
            });
        }
        let mut pieces = Vec::new();
        let mut fallback = None;
        for l in &located {
            let d = l.piece.duration;
            let a = (ta - l.start).max(0.0);
            let b = (tb - l.start).min(d);
            if b <= a {
                continue;
            }
            let piece = shifted_piece(l.piece, a, b - a)
                .map_err(|e| e.prefixed(&format!("pieces[{}]", l.index)))?;
            if b - a < MIN_PIECE_DURATION {
                fallback.get_or_insert(piece);
                continue;
            }
            pieces.push(piece);
        }
        if pieces.is_empty() {
            pieces.extend(fallback);
        }
        if pieces.is_empty() {
            return Err(TrajectoryError::OutOfRange {
                field: "tb".into(),
                value: tb,
                lo: ta,
                hi: total,
            });
        }
        Ok(Trajectory { pieces })
    }

    /// The same motion traversed at constant speed `σ` (> 0; `σ = 0.5` takes
    /// twice as long): `q_σ(t) = q(σ t)`, durations divided by `σ`.
    pub fn time_scaled(&self, sigma: f64) -> Result<Trajectory, TrajectoryError> {
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(TrajectoryError::OutOfRange {
                field: "sigma".into(),
                value: sigma,
                lo: f64::MIN_POSITIVE,
                hi: f64::MAX,
            });
        }
        let mut pieces = Vec::with_capacity(self.pieces.len());
        for (i, p) in self.pieces.iter().enumerate() {
            let duration = positive_duration(p.duration / sigma, "duration")
                .map_err(|e| e.prefixed(&format!("pieces[{i}]")))?;
            let mut coeffs = Vec::with_capacity(p.coeffs.len());
            for (j, row) in p.coeffs.iter().enumerate() {
                let poly = Polynomial::new(row)
                    .and_then(|q| q.time_scaled(sigma))
                    .map_err(|e| reroot(e, &format!("pieces[{i}].coeffs[{j}]")))?;
                coeffs.push(poly.coeffs().to_vec());
            }
            pieces.push(Piece { duration, coeffs });
        }
        Ok(Trajectory { pieces })
    }
}

/// A polynomial's error (field `coeffs` or `coeffs[k]`, relative to the row)
/// re-rooted at the row's path `row_field`.
fn reroot(e: TrajectoryError, row_field: &str) -> TrajectoryError {
    let inner = e.field().to_string();
    let suffix = inner.strip_prefix("coeffs").unwrap_or("");
    let field = format!("{row_field}{suffix}");
    replace_field(e, field)
}

fn replace_field(e: TrajectoryError, field: String) -> TrajectoryError {
    use TrajectoryError as E;
    match e {
        E::NoPieces { .. } => E::NoPieces { field },
        E::NonFinite { value, .. } => E::NonFinite { field, value },
        E::InvalidDuration { value, .. } => E::InvalidDuration { field, value },
        E::WrongLength {
            expected, found, ..
        } => E::WrongLength {
            field,
            expected,
            found,
        },
        E::EmptyPolynomial { .. } => E::EmptyPolynomial { field },
        E::DegreeTooHigh { found, .. } => E::DegreeTooHigh { field, found },
        E::Overflow { .. } => E::Overflow { field },
        E::OutOfRange { value, lo, hi, .. } => E::OutOfRange {
            field,
            value,
            lo,
            hi,
        },
        E::Discontinuous {
            joint,
            quantity,
            end,
            start,
            tolerance,
            ..
        } => E::Discontinuous {
            field,
            joint,
            quantity,
            end,
            start,
            tolerance,
        },
    }
}

/// The duration of piece `index` if it is finite and ≥ 0 (s).
pub(super) fn checked_duration(p: &Piece, index: usize) -> Result<f64, TrajectoryError> {
    if p.duration.is_finite() && p.duration >= 0.0 {
        Ok(p.duration)
    } else {
        Err(TrajectoryError::InvalidDuration {
            field: format!("pieces[{index}].duration"),
            value: p.duration,
        })
    }
}

fn accumulate(out: &mut [Option<Interval>], ranges: Vec<Interval>) {
    for (o, r) in out.iter_mut().zip(ranges) {
        *o = Some(o.map_or(r, |x| x.hull(r)));
    }
}

/// `piece` restricted to local times `[a, a + duration]`, re-based to 0.
fn shifted_piece(piece: &Piece, a: f64, duration: f64) -> Result<Piece, TrajectoryError> {
    let mut coeffs = Vec::with_capacity(piece.coeffs.len());
    for (j, row) in piece.coeffs.iter().enumerate() {
        let p = Polynomial::new(row)
            .and_then(|p| if a == 0.0 { Ok(p) } else { p.shifted(a) })
            .map_err(|e| reroot(e, &format!("coeffs[{j}]")))?;
        coeffs.push(p.coeffs().to_vec());
    }
    Ok(Piece { duration, coeffs })
}

#[cfg(test)]
mod tests;
