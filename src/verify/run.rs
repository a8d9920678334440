//! A run: the intervals of a track checked from one interval to another, or
//! up to the first stationary one, in windows bisected where they fail
//! (`docs/design.md` §4, step 4; `docs/maths.md` §2 "Spans", §8), what it
//! found ([`Run`]), which checks it performs ([`Want`]), and the search for
//! the first failing interval ([`first_failure`], pure).

use super::candidate::{CandidateCheck, Track};
use super::error_bounds::ErrorParts;
use super::intervals::Span;
use super::verifier::VerifyError;
use super::wire::{ReachableSet, Reason};
use crate::interval::Interval;
use crate::reach::ErrorInterval;

/// Which checks a run performs.
#[derive(Clone, Copy)]
pub(super) struct Want {
    pub(super) torque: bool,
    pub(super) sets: bool,
    /// Keep the spans that pass, with their error bounds, so that their
    /// torques can be checked once the run is known to stop in time
    /// ([`CandidateCheck::kept_torques`]); only without `torque` and `sets`.
    pub(super) keep: bool,
}

impl Want {
    /// Neither torques nor sets: does it stop in time at all?
    pub(super) const QUICK: Want = Want {
        torque: false,
        sets: false,
        keep: false,
    };

    /// Without torques, keeping the spans that pass for their torque check
    /// once the run is known to stop in time.
    pub(super) const KEEP: Want = Want {
        torque: false,
        sets: false,
        keep: true,
    };

    /// Every check of Def. 3, and the sets when they are asked for.
    pub(super) fn all(sets: bool) -> Want {
        Want {
            torque: true,
            sets,
            keep: false,
        }
    }

    /// A braking probe: without torques; it keeps its spans when no sets
    /// are asked for, so the chosen stop's torques are then checked on them,
    /// not on the stop checked again.
    pub(super) fn probe(sets: bool) -> Want {
        Want {
            torque: false,
            sets: false,
            keep: !sets,
        }
    }
}

/// A span that passed a check without torques, with what its torque check
/// needs ([`CandidateCheck::kept_torques`]).
pub(super) struct Kept {
    pub(super) span: Span,
    /// Per joint (`dof` entries).
    pub(super) parts: Vec<ErrorParts>,
    pub(super) errs: Vec<ErrorInterval>,
}

/// What a run over a range of intervals found.
pub(super) struct Run {
    /// First violation and the start time of its interval.
    pub(super) violation: Option<(Reason, f64)>,
    pub(super) stationary_time: Option<f64>,
    pub(super) clearance: f64,
    pub(super) torque: Option<Vec<Interval>>,
    pub(super) sets: Vec<ReachableSet>,
    /// The spans that passed, in time order, when kept ([`Want::keep`]).
    pub(super) kept: Vec<Kept>,
}

impl Run {
    fn new() -> Self {
        Run {
            violation: None,
            stationary_time: None,
            clearance: f64::INFINITY,
            torque: None,
            sets: Vec::new(),
            kept: Vec::new(),
        }
    }

    /// A run that failed before checking anything.
    pub(super) fn failed(reason: Reason, t: f64) -> Self {
        Run {
            violation: Some((reason, t)),
            ..Run::new()
        }
    }

    pub(super) fn add_torque(&mut self, t: Vec<Interval>) {
        self.torque = Some(match self.torque.take() {
            None => t,
            Some(h) => h.iter().zip(&t).map(|(a, b)| a.hull(*b)).collect(),
        });
    }

    /// Folds in a span's clearance (NaN-safe: an undefined margin is a
    /// collision, never "no collision").
    fn add_clearance(&mut self, c: f64) {
        self.clearance = if c.is_nan() {
            f64::NEG_INFINITY
        } else {
            self.clearance.min(c)
        };
    }

    /// Folds in the run that followed this one: its violation when this one
    /// has none, its stationary time, clearance, torques and sets.
    pub(super) fn merge(&mut self, later: Run) {
        if self.violation.is_none() {
            self.violation = later.violation;
        }
        self.stationary_time = later.stationary_time;
        self.add_clearance(later.clearance);
        if let Some(t) = later.torque {
            self.add_torque(t);
        }
        self.sets.extend(later.sets);
    }
}

/// The first interval of `k .. k + count` that fails alone, and why, or
/// `None` when spans that pass cover them all. `check(k, n)` checks the `n`
/// intervals from `k` as one span (`None`: it passes). A span that fails is
/// bisected down to single intervals, so no violation rests on a coarse
/// check; `known` is a failure already expected of the whole span, which is
/// then split without being checked.
///
/// A collision over a span whose left half passes lies in its right half:
/// near a curtain the clearance shrinks towards the end of the span, so the
/// right half would fail as a whole too. It is split without that check, and
/// so on down, which covers the span by parts that shrink geometrically
/// towards the collision (`n/2, n/4, …, 1, 1`), one check each, where
/// checking every right half first takes two. Other failures (limits,
/// torques) are bisected plainly. Which spans are checked changes only the
/// cost and the margins, never soundness: every interval is covered by a
/// span that passed or is the violation found alone.
pub(crate) fn first_failure<E>(
    k: usize,
    count: usize,
    known: Option<Reason>,
    check: &mut impl FnMut(usize, usize) -> Result<Option<Reason>, E>,
) -> Result<Option<(usize, Reason)>, E> {
    let failure = match known {
        Some(reason) if count > 1 => reason,
        _ => match check(k, count)? {
            None => return Ok(None),
            Some(reason) if count == 1 => return Ok(Some((k, reason))),
            Some(reason) => reason,
        },
    };
    let left = count / 2;
    if let Some(found) = first_failure(k, left, None, check)? {
        return Ok(Some(found));
    }
    let right_known = (failure == Reason::Collision).then_some(failure);
    first_failure(k + left, count - left, right_known, check)
}

impl CandidateCheck<'_> {
    /// Checks intervals `from..to`, or up to the first stationary interval,
    /// and accumulates. Spans of [`VerifierConfig::window`] intervals are
    /// checked as one box first and bisected only where that fails, down to
    /// single intervals (so no verdict rests on a coarse check failing, and a
    /// violation is located at its first interval). With `want.sets` every
    /// interval is checked on its own.
    ///
    /// [`VerifierConfig::window`]: super::VerifierConfig::window
    pub(super) fn run(
        &mut self,
        track: &Track<'_>,
        from: usize,
        to: usize,
        want: Want,
    ) -> Result<Run, VerifyError> {
        let config = &self.verifier.config;
        let mut run = Run::new();
        // Def. 3 binds only until stationary: find the first stationary interval
        let k_still = if track.t_still.is_finite() {
            ((track.t_still / config.time_step).floor().max(0.0) as usize).max(from)
        } else {
            to
        };
        let window = if want.sets { 1 } else { config.window.max(1) };
        // the first stationary interval, looked for only once a window could
        // reach it (a run that fails before never needs it; the windows are
        // the same either way: none before this one can contain it)
        let mut end: Option<usize> = None;
        let mut k = from;
        loop {
            let limit = end.unwrap_or(to);
            if k >= limit {
                break;
            }
            if end.is_none() && k + window > k_still {
                end = Some(
                    (k_still..to)
                        .find(|&k| self.stationary_at(track, k))
                        .unwrap_or(to),
                );
                continue;
            }
            let w = window.min(limit - k);
            if !self.check_tree(track, k, w, want, &mut run)? {
                return Ok(run);
            }
            k += w;
        }
        let end = end.unwrap_or(to);
        if end < to {
            run.stationary_time = Some(self.verifier.interval_times(end).0);
        }
        Ok(run)
    }

    /// Checks `count` intervals from `k` by spans ([`first_failure`]) and
    /// folds every span that decides into `run` (those that pass, and the
    /// violation found on a single interval); `false` once a violation is
    /// recorded.
    fn check_tree(
        &mut self,
        track: &Track<'_>,
        k: usize,
        count: usize,
        want: Want,
        run: &mut Run,
    ) -> Result<bool, VerifyError> {
        let mut check = |k: usize, count: usize| -> Result<Option<Reason>, VerifyError> {
            let o = self.check_span(track, k, count, want)?;
            if o.violation.is_none() || count == 1 {
                run.add_clearance(o.clearance);
                if let Some(t) = o.torque {
                    run.add_torque(t);
                }
                if let Some(s) = o.set {
                    run.sets.push(s);
                }
                if let Some(kept) = o.kept {
                    run.kept.push(kept);
                }
            }
            Ok(o.violation)
        };
        Ok(match first_failure(k, count, None, &mut check)? {
            None => true,
            Some((k, reason)) => {
                run.violation = Some((reason, self.verifier.interval_times(k).0));
                false
            }
        })
    }
}

#[cfg(test)]
mod tests;
