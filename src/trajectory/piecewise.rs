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

use serde::{Deserialize, Serialize};

use crate::interval::Interval;

use super::error::{Quantity, TrajectoryError, positive_duration};
use super::polynomial::{MAX_COEFFS, Polynomial};
use super::state::JointState;

/// Slivers shorter than this (s) are dropped by [`Trajectory::slice`] rather than
/// kept as pieces of a near-zero duration.
pub const MIN_PIECE_DURATION: f64 = 1e-9;

/// Values of a row (|c_k| weighted by `max(1, duration)^k`) above this count as
/// overflow in [`Trajectory::validate`]: leaves ample room below `f64::MAX` for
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

/// One piece's ranges as [`Timeline::visit_piece_ranges`] lends them: per
/// joint, position (rad), velocity (rad/s), acceleration (rad/s²); a slice is
/// empty when that derivative was not asked for.
#[derive(Debug, Clone, Copy)]
pub struct PieceRanges<'a> {
    /// Range of each joint's position (rad).
    pub q: &'a [Interval],
    /// Range of each joint's velocity (rad/s).
    pub qd: &'a [Interval],
    /// Range of each joint's acceleration (rad/s²).
    pub qdd: &'a [Interval],
}

/// Joints whose ranges [`Timeline::visit_piece_ranges`] keeps on the stack
/// (more take one allocation per call).
const STACK_JOINTS: usize = 16;

/// Tolerances of a continuity check. A quantity passes when
/// `|a − b| ≤ tol · max(1, |a|, |b|)` (absolute near zero, relative for large values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuityTolerance {
    /// Position tolerance (rad, relative above 1 rad).
    pub position: f64,
    /// Velocity tolerance (rad/s, relative above 1 rad/s).
    pub velocity: f64,
    /// Acceleration tolerance (rad/s², relative above 1 rad/s²).
    pub acceleration: f64,
}

impl ContinuityTolerance {
    /// The same tolerance for all three quantities.
    pub fn uniform(tol: f64) -> Self {
        ContinuityTolerance {
            position: tol,
            velocity: tol,
            acceleration: tol,
        }
    }

    fn of(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Position => self.position,
            Quantity::Velocity => self.velocity,
            Quantity::Acceleration => self.acceleration,
        }
    }
}

impl Default for ContinuityTolerance {
    /// `1e-9` for each quantity: far above the rounding of the planners here,
    /// far below anything a controller could notice.
    fn default() -> Self {
        ContinuityTolerance::uniform(1e-9)
    }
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

    /// Checks that `next` starts where this trajectory ends: equal joint count
    /// and, per joint, position, velocity and acceleration within `tol`. The
    /// error names `next`'s row (`pieces[0].coeffs[j]`), the joint and the
    /// quantity that jumps.
    pub fn check_continuity(
        &self,
        next: &Trajectory,
        tol: &ContinuityTolerance,
    ) -> Result<(), TrajectoryError> {
        let end = self.end_state()?;
        let start = next.start_state()?;
        compare_states(&end, &start, tol, "pieces[0]")
    }

    /// Checks the joins between consecutive pieces of this trajectory (C²
    /// within `tol`); the error names the later piece's row.
    pub fn check_internal_continuity(
        &self,
        tol: &ContinuityTolerance,
    ) -> Result<(), TrajectoryError> {
        for (i, w) in self.pieces.windows(2).enumerate() {
            let end = w[0].state_at(w[0].duration);
            let start = w[1].state_at(0.0);
            compare_states(&end, &start, tol, &format!("pieces[{}]", i + 1))?;
        }
        Ok(())
    }
}

/// Checks that `a` ends where `b` begins; see [`Trajectory::check_continuity`].
pub fn check_continuity(
    a: &Trajectory,
    b: &Trajectory,
    tol: &ContinuityTolerance,
) -> Result<(), TrajectoryError> {
    a.check_continuity(b, tol)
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
fn checked_duration(p: &Piece, index: usize) -> Result<f64, TrajectoryError> {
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

fn compare_states(
    end: &JointState,
    start: &JointState,
    tol: &ContinuityTolerance,
    piece_field: &str,
) -> Result<(), TrajectoryError> {
    if end.joints() != start.joints() {
        return Err(TrajectoryError::WrongLength {
            field: format!("{piece_field}.coeffs"),
            expected: end.joints(),
            found: start.joints(),
        });
    }
    for j in 0..end.joints() {
        for quantity in Quantity::ALL {
            let (a, b) = match quantity {
                Quantity::Position => (end.q[j], start.q[j]),
                Quantity::Velocity => (end.qd[j], start.qd[j]),
                Quantity::Acceleration => (end.qdd[j], start.qdd[j]),
            };
            let t = tol.of(quantity);
            let scale = 1.0f64.max(a.abs()).max(b.abs());
            let within = (a - b).abs() <= t * scale; // false for NaN
            if !within {
                return Err(TrajectoryError::Discontinuous {
                    field: format!("{piece_field}.coeffs[{j}]"),
                    joint: j,
                    quantity,
                    end: a,
                    start: b,
                    tolerance: t,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two pieces, two joints, C² at the join at t = 0.5:
    /// piece 0: q0 = τ², q1 = 1 − τ; piece 1 continues q0 = 0.25 + τ + τ², q1 = 0.5 − τ.
    fn two_pieces() -> Trajectory {
        Trajectory::new(vec![
            Piece::new(0.5, vec![vec![0.0, 0.0, 1.0], vec![1.0, -1.0]]),
            Piece::new(0.25, vec![vec![0.25, 1.0, 1.0], vec![0.5, -1.0]]),
        ])
    }

    #[test]
    fn a_timeline_parses_every_row_once_and_names_a_malformed_one() {
        let t = Timeline::new(two_pieces()).unwrap();
        assert_eq!(t.polynomials(1)[0].coeffs(), [0.25, 1.0, 1.0]);
        assert_eq!(t.polynomials(0)[1].coeffs(), [1.0, -1.0]);
        assert!(t.start(1).contains(0.5) && t.end().contains(0.75));
        let cases = [
            (vec![vec![0.0], vec![]], "pieces[1].coeffs[1]"),
            (vec![vec![0.0], vec![f64::NAN]], "pieces[1].coeffs[1][0]"),
            (vec![vec![0.0; 9], vec![0.0]], "pieces[1].coeffs[0]"),
        ];
        for (rows, field) in cases {
            let mut traj = two_pieces();
            traj.pieces[1].coeffs = rows;
            let e = Timeline::new(traj).unwrap_err();
            assert_eq!(e.field(), field, "{e}");
        }
        let e = Timeline::new(Trajectory::new(vec![])).unwrap_err();
        assert_eq!(e.field(), "pieces");
    }

    #[test]
    fn json_contract_round_trips() {
        let json = r#"{"pieces": [{"duration": 0.004, "coeffs": [[1.0, 2.0], [3.0]]}]}"#;
        let t: Trajectory = serde_json::from_str(json).unwrap();
        assert_eq!(t.pieces[0].duration, 0.004);
        assert_eq!(t.pieces[0].coeffs, vec![vec![1.0, 2.0], vec![3.0]]);
        let back: Trajectory = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(back, t);
        assert!(t.validate(2).is_ok());
    }

    #[test]
    fn evaluation_across_pieces() {
        let t = two_pieces();
        assert_eq!(t.total_duration(), 0.75);
        assert!(t.duration_enclosure().unwrap().contains(0.75));
        assert_eq!(t.position_at(0.25).unwrap(), vec![0.0625, 0.75]);
        assert_eq!(t.velocity_at(0.6).unwrap()[0], 1.0 + 2.0 * (0.6 - 0.5));
        assert_eq!(t.acceleration_at(0.7).unwrap(), vec![2.0, 0.0]);
        assert_eq!(t.jerk_at(0.7).unwrap(), vec![0.0, 0.0]);
        // The boundary belongs to the later piece; both agree here.
        let s = t.state_at(0.5).unwrap();
        assert_eq!(s.q, vec![0.25, 0.5]);
        assert_eq!(s.qd, vec![1.0, -1.0]);
        let e = t.end_state().unwrap();
        assert_eq!(e.q, vec![0.25 + 0.25 + 0.0625, 0.25]);
        assert_eq!(e, t.state_at(0.75).unwrap());
        assert!(
            t.check_internal_continuity(&ContinuityTolerance::default())
                .is_ok()
        );
    }

    #[test]
    fn time_outside_the_domain_is_an_error() {
        let t = two_pieces();
        assert_eq!(t.position_at(-0.1).unwrap_err().field(), "t");
        assert_eq!(t.position_at(0.76).unwrap_err().field(), "t");
        assert_eq!(t.position_at(f64::NAN).unwrap_err().field(), "t");
        assert_eq!(t.ranges(0.2, 0.1).unwrap_err().field(), "tb");
        assert_eq!(t.ranges(-1.0, 0.1).unwrap_err().field(), "ta");
        assert_eq!(t.ranges(0.0, 0.8).unwrap_err().field(), "tb");
        assert!(Trajectory::default().end_state().is_err());
        let bad = Trajectory::new(vec![Piece::new(f64::NAN, vec![vec![0.0]])]);
        assert_eq!(
            bad.position_at(0.0).unwrap_err().field(),
            "pieces[0].duration"
        );
    }

    #[test]
    fn ranges_hull_over_pieces() {
        let t = two_pieces();
        // [0.4, 0.6]: q0 from 0.16 to 0.25 + 0.1 + 0.01 = 0.36.
        let r = t.ranges(0.4, 0.6).unwrap();
        assert!(r.q[0].contains(0.16) && r.q[0].contains(0.36));
        assert!(
            r.q[0].lo() > 0.16 - 1e-12 && r.q[0].hi() < 0.36 + 1e-12,
            "{:?}",
            r.q[0]
        );
        assert!(r.qd[0].contains(0.8) && r.qd[0].contains(1.2));
        assert!(r.qd[0].width() < 0.4 + 1e-12);
        assert!(r.qdd[0].contains(2.0) && r.qdd[0].width() < 1e-12);
        assert!(r.q[1].contains(0.4) && r.q[1].contains(0.6));
        // A point query at the join contains both sides' values.
        let r = t.ranges(0.5, 0.5).unwrap();
        assert!(r.q[0].contains(0.25) && r.q[0].width() < 1e-12);
        // Whole trajectory.
        let r = t.ranges(0.0, t.total_duration()).unwrap();
        assert!(r.q[0].contains(0.0) && r.q[0].contains(0.5625));
    }

    #[test]
    fn validation_names_each_field() {
        let ok = two_pieces();
        assert!(ok.validate(2).is_ok());
        let field = |t: &Trajectory| t.validate(2).unwrap_err().field().to_string();

        assert_eq!(field(&Trajectory::default()), "pieces");
        let mut t = ok.clone();
        t.pieces[1].duration = 0.0;
        assert_eq!(field(&t), "pieces[1].duration");
        t.pieces[1].duration = -1.0;
        assert_eq!(field(&t), "pieces[1].duration");
        t.pieces[1].duration = f64::INFINITY;
        assert_eq!(field(&t), "pieces[1].duration");
        let mut t = ok.clone();
        t.pieces[1].coeffs.push(vec![0.0]);
        assert!(matches!(
            t.validate(2),
            Err(TrajectoryError::WrongLength {
                expected: 2,
                found: 3,
                ..
            })
        ));
        assert_eq!(field(&t), "pieces[1].coeffs");
        let mut t = ok.clone();
        t.pieces[0].coeffs[1] = vec![0.0; 9];
        assert!(matches!(
            t.validate(2),
            Err(TrajectoryError::DegreeTooHigh { found: 9, .. })
        ));
        assert_eq!(field(&t), "pieces[0].coeffs[1]");
        let mut t = ok.clone();
        t.pieces[0].coeffs[1] = vec![];
        assert_eq!(field(&t), "pieces[0].coeffs[1]");
        let mut t = ok.clone();
        t.pieces[1].coeffs[0][2] = f64::NAN;
        assert!(matches!(
            t.validate(2),
            Err(TrajectoryError::NonFinite { .. })
        ));
        assert_eq!(field(&t), "pieces[1].coeffs[0][2]");
        let mut t = ok.clone();
        t.pieces[1].coeffs[1] = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e300];
        t.pieces[1].duration = 100.0;
        assert!(matches!(
            t.validate(2),
            Err(TrajectoryError::Overflow { .. })
        ));
        assert_eq!(field(&t), "pieces[1].coeffs[1]");
        let t = Trajectory::new(vec![
            Piece::new(f64::MAX, vec![vec![0.0]]),
            Piece::new(f64::MAX, vec![vec![0.0]]),
        ]);
        assert_eq!(t.validate(1).unwrap_err().field(), "pieces");
        // And the prefix the service adds.
        let e = Trajectory::default()
            .validate(6)
            .unwrap_err()
            .prefixed("candidates[1].trajectory");
        assert_eq!(e.field(), "candidates[1].trajectory.pieces");
    }

    #[test]
    fn unvalidated_rows_do_not_panic() {
        let t = Trajectory::new(vec![Piece::new(
            1.0,
            vec![vec![0.0; 9], vec![f64::NAN], vec![]],
        )]);
        let q = t.position_at(0.5).unwrap();
        assert!(q.iter().all(|v| v.is_nan()));
        let r = t.ranges(0.0, 1.0).unwrap();
        assert!(r.q.iter().all(|i| *i == Interval::ENTIRE));
    }

    #[test]
    fn continuity_reports_joint_and_quantity() {
        let a = two_pieces();
        let tol = ContinuityTolerance::default();
        let end = a.end_state().unwrap();
        let mut rows: Vec<Vec<f64>> = (0..2)
            .map(|j| vec![end.q[j], end.qd[j], end.qdd[j] / 2.0])
            .collect();
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(a.check_continuity(&b, &tol).is_ok());
        rows[1][1] += 1e-6;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        let e = check_continuity(&a, &b, &tol).unwrap_err();
        assert!(matches!(
            e,
            TrajectoryError::Discontinuous {
                joint: 1,
                quantity: Quantity::Velocity,
                ..
            }
        ));
        assert_eq!(e.field(), "pieces[0].coeffs[1]");
        rows[1][1] -= 1e-6;
        rows[0][2] += 1.0;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::Discontinuous {
                joint: 0,
                quantity: Quantity::Acceleration,
                ..
            })
        ));
        rows[0][0] += 1.0;
        let b = Trajectory::single(Piece::new(0.1, rows.clone()));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::Discontinuous {
                joint: 0,
                quantity: Quantity::Position,
                ..
            })
        ));
        let b = Trajectory::single(Piece::new(0.1, vec![vec![0.0]]));
        assert!(matches!(
            a.check_continuity(&b, &tol),
            Err(TrajectoryError::WrongLength { .. })
        ));
        // A broken internal join.
        let mut c = a.clone();
        c.pieces[1].coeffs[0][0] += 0.5;
        let e = c.check_internal_continuity(&tol).unwrap_err();
        assert_eq!(e.field(), "pieces[1].coeffs[0]");
    }

    #[test]
    fn append_slice_scale_and_stationary() {
        let mut t = two_pieces();
        assert_eq!(t.stationary_from(), None);
        let end = t.end_state().unwrap();
        t.append(&Trajectory::single(Piece::constant(0.25, &end.q).unwrap()));
        assert_eq!(t.pieces.len(), 3);
        assert_eq!(t.stationary_from(), Some(0.75));
        assert_eq!(t.total_duration(), 1.0);

        let s = t.slice(0.3, 0.6).unwrap();
        assert_eq!(s.pieces.len(), 2);
        assert!((s.total_duration() - 0.3).abs() < 1e-15);
        for k in 0..=30 {
            let x = k as f64 * 0.01;
            let a = s.position_at(x.min(s.total_duration())).unwrap();
            let b = t.position_at(0.3 + x).unwrap();
            assert!(
                (a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14,
                "{x}"
            );
        }
        assert_eq!(t.slice(0.6, 0.3).unwrap_err().field(), "tb");

        let h = t.time_scaled(0.5).unwrap();
        assert_eq!(h.total_duration(), 2.0);
        let a = h.state_at(0.8).unwrap();
        let b = t.state_at(0.4).unwrap();
        assert!((a.q[0] - b.q[0]).abs() < 1e-15);
        assert!((a.qd[0] - 0.5 * b.qd[0]).abs() < 1e-15);
        assert!((a.qdd[0] - 0.25 * b.qdd[0]).abs() < 1e-15);
        assert_eq!(t.time_scaled(0.0).unwrap_err().field(), "sigma");
        let both = two_pieces().then(two_pieces());
        assert_eq!(both.pieces.len(), 4);
    }
}

/// A trajectory with its pieces located in global time once (start times as
/// enclosures of the exact sums of durations) and its rows parsed once into
/// [`Polynomial`]s, for repeated range queries without re-summing or
/// re-parsing: nothing downstream of [`Timeline::new`] can meet a malformed
/// row. [`Timeline::piece_ranges`] keeps the pieces apart, so a discontinuous
/// acceleration at a join (a stop starting from an accelerating state) does
/// not smear one piece's values over the other's time.
#[derive(Clone, Debug)]
pub struct Timeline {
    traj: Trajectory,
    starts: Vec<Interval>,
    end: Interval,
    /// `polys[i][j]`: joint `j`'s polynomial on piece `i`.
    polys: Vec<Vec<Polynomial>>,
}

impl Timeline {
    /// Locates and parses the pieces of `traj`; errors, naming the field
    /// (`pieces[i].duration`, `pieces[i].coeffs[j]`, `pieces[i].coeffs[j][k]`),
    /// on no pieces, a bad duration or a row that is not a polynomial.
    pub fn new(traj: Trajectory) -> Result<Self, TrajectoryError> {
        if traj.pieces.is_empty() {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        }
        let mut starts = Vec::with_capacity(traj.pieces.len());
        let mut polys = Vec::with_capacity(traj.pieces.len());
        let mut s = Interval::ZERO;
        for (i, p) in traj.pieces.iter().enumerate() {
            starts.push(s);
            s += Interval::point(checked_duration(p, i)?);
            let rows = p.coeffs.iter().enumerate().map(|(j, row)| {
                Polynomial::new(row).map_err(|mut e| {
                    let at = e.field().strip_prefix("coeffs").unwrap_or("").to_string();
                    *e.field_mut() = format!("pieces[{i}].coeffs[{j}]{at}");
                    e
                })
            });
            polys.push(rows.collect::<Result<Vec<_>, _>>()?);
        }
        Ok(Timeline {
            traj,
            starts,
            end: s,
            polys,
        })
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// Piece `i`'s polynomials, one per joint.
    pub fn polynomials(&self, i: usize) -> &[Polynomial] {
        &self.polys[i]
    }

    /// An enclosure of the exact start time of piece `i`, s.
    pub fn start(&self, i: usize) -> Interval {
        self.starts[i]
    }

    /// An enclosure of the exact end time, s.
    pub fn end(&self) -> Interval {
        self.end
    }

    /// Sound ranges of `q`, `qd`, `qdd` over global times `[ta, tb]` (s), one
    /// entry per piece that may be active then, each over that piece's share of
    /// the window only. Together they cover every instant of `[ta, tb]` that
    /// lies in the trajectory; times past the end get the end state.
    pub fn piece_ranges(&self, ta: f64, tb: f64) -> Vec<StateRanges> {
        self.piece_ranges_of(ta, tb, [true; 3])
    }

    /// [`Timeline::piece_ranges`] of the derivatives `want = [q, qd, qdd]`
    /// only; the others are left empty (the Bernstein ranges are most of the
    /// cost, and the velocity checks need `qd` alone).
    pub fn piece_ranges_of(&self, ta: f64, tb: f64, want: [bool; 3]) -> Vec<StateRanges> {
        let mut out = Vec::with_capacity(2);
        self.visit_piece_ranges(ta, tb, want, |_, r| {
            out.push(StateRanges {
                q: r.q.to_vec(),
                qd: r.qd.to_vec(),
                qdd: r.qdd.to_vec(),
            })
        });
        out
    }

    /// [`Timeline::piece_ranges_of`] without allocating (for the verifier's
    /// hot loop): calls `f(p, ranges)` for the `p`-th piece that may be active
    /// in `[ta, tb]` (s), in time order, at least once; the slices are per
    /// joint, empty for a derivative not in `want`.
    pub fn visit_piece_ranges(
        &self,
        ta: f64,
        tb: f64,
        want: [bool; 3],
        mut f: impl FnMut(usize, PieceRanges<'_>),
    ) {
        let first = self
            .starts
            .partition_point(|s| s.hi() < ta)
            .saturating_sub(1);
        // per-joint scratch on the stack for up to `STACK_JOINTS` joints
        let mut stack = [[Interval::ZERO; STACK_JOINTS]; 3];
        let mut heap: [Vec<Interval>; 3] = Default::default();
        let mut emit = |i: usize, lo: f64, hi: f64, p: usize| {
            let rows = &self.polys[i];
            let joints = rows.len();
            let [bq, bqd, bqdd]: [&mut [Interval]; 3] = if joints <= STACK_JOINTS {
                let [a, b, c] = &mut stack;
                [&mut a[..joints], &mut b[..joints], &mut c[..joints]]
            } else {
                for h in heap.iter_mut() {
                    h.resize(joints, Interval::ZERO);
                }
                let [a, b, c] = &mut heap;
                [&mut a[..], &mut b[..], &mut c[..]]
            };
            let order = |k: usize, buf: &mut [Interval]| -> usize {
                if !want[k] {
                    return 0;
                }
                for (o, poly) in buf.iter_mut().zip(rows) {
                    *o = poly.derivative_range(k, lo, hi);
                }
                joints
            };
            let (nq, nqd, nqdd) = (order(0, bq), order(1, bqd), order(2, bqdd));
            f(
                p,
                PieceRanges {
                    q: &bq[..nq],
                    qd: &bqd[..nqd],
                    qdd: &bqdd[..nqdd],
                },
            );
        };
        let mut count = 0;
        for i in first..self.traj.pieces.len() {
            let p = &self.traj.pieces[i];
            let s = self.starts[i];
            if s.lo() > tb {
                break;
            }
            let d = p.duration;
            let piece_end = s + Interval::point(d);
            if ta > piece_end.hi() {
                continue;
            }
            let lo = (Interval::point(ta) - s).lo().max(0.0);
            let hi = (Interval::point(tb) - s).hi().min(d);
            if lo > hi {
                continue;
            }
            emit(i, lo, hi, count);
            count += 1;
        }
        if count == 0 {
            let last = self.traj.pieces.len() - 1;
            let d = self.traj.pieces[last].duration;
            emit(last, d, d, 0);
        }
    }
}
