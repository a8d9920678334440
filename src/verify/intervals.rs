//! The time grid of the reachable sets (`docs/maths.md` §2): interval `k` is
//! `[kδ, (k+1)δ]`, enclosed outward, and a span is a run of consecutive
//! intervals checked as one box ("Spans").

use super::verifier::Verifier;
use crate::interval::Interval;

/// A span of intervals under check: `k .. k + count`, over `[t0, t1]` (s,
/// enclosing the exact times).
#[derive(Clone, Copy, Debug)]
pub(super) struct Span {
    pub(super) k: usize,
    pub(super) count: usize,
    pub(super) t0: f64,
    pub(super) t1: f64,
}

impl Verifier {
    /// Start and end (s) of interval `k`, enclosing the exact `[kδ, (k+1)δ]`.
    pub(super) fn interval_times(&self, k: usize) -> (f64, f64) {
        let dt = Interval::point(self.config.time_step);
        (
            (dt * Interval::point(k as f64)).lo().max(0.0),
            (dt * Interval::point((k + 1) as f64)).hi(),
        )
    }

    /// The span of the `count` intervals from `k`: from the start of the
    /// first to the end of the last.
    pub(super) fn span(&self, k: usize, count: usize) -> Span {
        let (t0, _) = self.interval_times(k);
        let (_, t1) = self.interval_times(k + count - 1);
        Span { k, count, t0, t1 }
    }

    /// The first interval whose start may lie after `t` (s): intervals before
    /// it end by `t`.
    pub(super) fn first_interval_after(&self, t: f64) -> usize {
        ((t / self.config.time_step) * (1.0 - 1e-12))
            .floor()
            .max(0.0) as usize
    }
}
