//! The error bounds of a track over a span of intervals (`docs/maths.md` §2
//! "Spans" and "Blocks", §3.5): the request's homogeneous bounds (exact per
//! interval in the first chunk, from blocks past it) inflated by the input
//! part of the track's `W`, its uniform slack and its pulses.

use super::candidate::{CandidateCheck, Track};
use super::intervals::Span;
use super::request::ERROR_CHUNK;
use crate::interval::Interval;
use crate::reach::{DIRECTIONS, ErrorInterval, HOM_BLOCK};
use crate::robot::MAX_DOF;

/// The parts of one joint's error bounds over a span that do not depend on
/// where it starts ([`CandidateCheck::error_parts`]).
#[derive(Clone, Copy)]
pub(super) struct ErrorParts {
    /// The hull of the homogeneous bounds.
    hom: ErrorInterval,
    /// The input part plus the uniform slack, per direction.
    input: [Interval; DIRECTIONS],
}

impl ErrorParts {
    const ZERO: ErrorParts = ErrorParts {
        hom: ErrorInterval::ZERO,
        input: [Interval::ZERO; DIRECTIONS],
    };
}

/// The error bounds of every joint over one span and their parts
/// ([`CandidateCheck::span_errors`]): the first `n` entries.
pub(super) struct SpanErrors {
    pub(super) errs: [ErrorInterval; MAX_DOF],
    pub(super) parts: [ErrorParts; MAX_DOF],
    pub(super) n: usize,
}

impl CandidateCheck<'_> {
    /// The parts of joint `j`'s error bounds over the span `k .. k + count`
    /// that do not depend on where the span starts: the hull of the
    /// homogeneous bounds, and the input part (which grows with `k`: the last
    /// interval's bounds the span) plus the uniform slack.
    fn error_parts(&self, track: &Track<'_>, j: usize, k: usize, count: usize) -> ErrorParts {
        ErrorParts {
            hom: self.hom_hull(j, k, k + count),
            input: self.input_part(track, j, k + count - 1),
        }
    }

    /// The input part of joint `j`'s error bounds over a span ending with
    /// interval `last`, plus the uniform slack.
    fn input_part(&self, track: &Track<'_>, j: usize, last: usize) -> [Interval; DIRECTIONS] {
        let jr = &self.verifier.reach.joints[j];
        std::array::from_fn(|d| {
            Interval::point(jr.input(last, d, &track.phases[j]))
                + Interval::point(track.slack[j][d])
        })
    }

    /// The error bounds of joint `j` over interval `k` alone (those of a
    /// span of one: [`CandidateCheck::error_parts`] finished), its
    /// homogeneous part from the chunk cache when that is filled and
    /// computed for this interval only otherwise (the same values).
    pub(super) fn error_single(&self, track: &Track<'_>, j: usize, k: usize) -> ErrorInterval {
        let parts = ErrorParts {
            hom: self.request.hom_single(j, k),
            input: self.input_part(track, j, k),
        };
        let (t0, t1) = self.verifier.interval_times(k);
        self.finish_error(track, j, &parts, t0, t1)
    }

    /// Bounds holding [`CandidateCheck::error_single`] of joint `j` over
    /// interval `k`, from the homogeneous bound of its whole block (cheaper,
    /// looser).
    pub(super) fn error_in_block(&self, track: &Track<'_>, j: usize, k: usize) -> ErrorInterval {
        let parts = ErrorParts {
            hom: self.request.hom_block(j, k / HOM_BLOCK),
            input: self.input_part(track, j, k),
        };
        let (t0, t1) = self.verifier.interval_times(k);
        self.finish_error(track, j, &parts, t0, t1)
    }

    /// A bound holding joint `j`'s homogeneous bounds over the intervals
    /// `from..to` (`from < to`). A single interval, and the intervals of the
    /// first chunk (where the fast mode of the error still decays), take the
    /// hull of the exact per-interval bounds; the rest of a longer span takes
    /// the block bounds of the blocks it touches (one pair of supports per
    /// block and direction; looser by the change within a block and by the
    /// intervals of those blocks outside the span).
    fn hom_hull(&self, j: usize, from: usize, to: usize) -> ErrorInterval {
        let split = if to - from > 1 {
            from.max(ERROR_CHUNK).min(to)
        } else {
            to
        };
        let mut h: Option<ErrorInterval> = None;
        let mut k = from;
        while k < split {
            // the rest of this chunk, read as one slice
            let (c, at) = (k / ERROR_CHUNK, k % ERROR_CHUNK);
            let upto = (split - c * ERROR_CHUNK).min(ERROR_CHUNK);
            for e in &self.request.hom_chunk(c, j)[at..upto] {
                h = Some(h.map_or(*e, |h| h.hull(e)));
            }
            k = (c + 1) * ERROR_CHUNK;
        }
        if split < to {
            for b in split / HOM_BLOCK..=(to - 1) / HOM_BLOCK {
                let e = self.request.hom_block(j, b);
                h = Some(h.map_or(e, |h| h.hull(&e)));
            }
        }
        h.expect("a span has at least one interval")
    }

    /// Joint `j`'s error bounds from `parts` over a span from `t0` to `t1`
    /// (s): the homogeneous hull inflated by the input part, the slack and
    /// the pulses of the joins before `t1` (each bounded from `t0` on).
    fn finish_error(
        &self,
        track: &Track<'_>,
        j: usize,
        parts: &ErrorParts,
        t0: f64,
        t1: f64,
    ) -> ErrorInterval {
        let jr = &self.verifier.reach.joints[j];
        let by: [f64; DIRECTIONS] = std::array::from_fn(|d| {
            let mut s = parts.input[d];
            for p in track.pulses {
                if t1 < p.t_lo {
                    continue;
                }
                s += Interval::point(p.amp[j]) * Interval::point(jr.pulse(t0, p.t_hi, d));
            }
            s.hi()
        });
        parts.hom.inflate(by)
    }

    /// The error bounds of every joint over `span` (each
    /// [`CandidateCheck::error_parts`] finished) and their parts, for
    /// [`CandidateCheck::back_errors`].
    /// Per joint, the first `dof` entries (arrays on the stack: this runs for
    /// every span).
    pub(super) fn span_errors(&self, track: &Track<'_>, span: &Span) -> SpanErrors {
        let n = self.verifier.model.dof();
        let last = span.k + span.count - 1;
        let (t0, t1) = (
            self.verifier.interval_times(span.k).0,
            self.verifier.interval_times(last).1,
        );
        // element by element (a zero fill first would be a memset per span)
        let parts: [ErrorParts; MAX_DOF] = std::array::from_fn(|j| {
            if j < n {
                self.error_parts(track, j, span.k, span.count)
            } else {
                ErrorParts::ZERO
            }
        });
        let errs = std::array::from_fn(|j| {
            if j < n {
                self.finish_error(track, j, &parts[j], t0, t1)
            } else {
                ErrorInterval::ZERO
            }
        });
        SpanErrors { errs, parts, n }
    }

    /// The error bounds of every joint over the intervals
    /// `kb .. span.k + span.count` (`kb < span.k`) from the span's `parts`:
    /// bounds holding those of a span over them (the same last interval, so
    /// the same input part; the homogeneous part widened by the intervals
    /// before the span — for a longer span from the blocks of the whole
    /// range —, the pulses bounded from `kb` on).
    pub(super) fn back_errors(
        &self,
        track: &Track<'_>,
        span: &Span,
        kb: usize,
        parts: &[ErrorParts],
    ) -> Vec<ErrorInterval> {
        let last = span.k + span.count - 1;
        let (tb, t1) = (
            self.verifier.interval_times(kb).0,
            self.verifier.interval_times(last).1,
        );
        parts
            .iter()
            .enumerate()
            .map(|(j, p)| {
                // a longer span's bounds come from blocks: widen over the
                // whole range (blocks again); a single interval's stay exact
                let hom = if span.count > 1 {
                    self.hom_hull(j, kb, span.k + span.count)
                } else {
                    p.hom.hull(&self.hom_hull(j, kb, span.k))
                };
                let wide = ErrorParts {
                    hom,
                    input: p.input,
                };
                self.finish_error(track, j, &wide, tb, t1)
            })
            .collect()
    }
}
