//! The tabulated input part of the sets for `W = 1` (`docs/maths.md` §2,
//! "Input set" and "Two-phase `W`"; §3.2 for the sampled law's lag sums
//! through `M` at a class's ends and its chord error, plus the current hold's
//! part), and its support for a phased bound `W₁`, `W₂`.

use super::forms::SUPPORT_ERR;
use super::{DIRECTIONS, InputPhases};
use crate::interval::{Interval, TINY, round_up};

/// The tabulated input part (`W = 1`).
#[derive(Clone, Debug)]
pub(super) enum InputTable {
    /// `acc[k][d] = U_k`.
    Continuous { acc: Vec<[Interval; DIRECTIONS]> },
    /// Per position class `p` within a hold: `ends[p][h][d]` and
    /// `ends[p + 1][h][d]` are the sums over the `h` completed holds seen
    /// through `M` at the class's two ends, `chord[p][h][d]` through its chord
    /// error, `tail[p][d]` the current hold's part.
    Sampled {
        ends: Vec<Vec<[Interval; DIRECTIONS]>>,
        chord: Vec<Vec<[Interval; DIRECTIONS]>>,
        tail: Vec<[f64; DIRECTIONS]>,
    },
}

impl InputTable {
    /// The sampled input part's support along direction `d` at any time of
    /// the segment of class `p` in hold `h`, for the phased bound `w`. The
    /// set there is `M(τ) P(s_h) ⊕ P_hold(τ)`, and `v ↦ h_{P(s_h)}(v)` is convex,
    /// so over `τ` it is at most its larger value at the class's two ends
    /// plus its value along the chord error (sublinearity), plus the current
    /// hold's part.
    ///
    /// A float sum with one widening (as
    /// [`SupportForm::box_support`](super::forms::SupportForm::box_support)): the
    /// tabulated supports' upper ends, clamped at 0 (an upper bound stays one,
    /// the weights being `≥ 0`), times the phase bounds; the one difference,
    /// the holds before the split, rounded up on its own. At most 6 roundings
    /// per term, covered by [`SUPPORT_ERR`] `≥ 2γ₁₀`; a NaN reads as `+∞`.
    pub(super) fn sampled_support(
        &self,
        p: usize,
        h: usize,
        d: usize,
        w: &InputPhases,
        ts: f64,
    ) -> f64 {
        let InputTable::Sampled { ends, chord, tail } = self else {
            unreachable!("a sampled table");
        };
        let split = (w.split / ts).floor();
        // a NaN split (never produced) counts as "no second phase"
        let one_phase = split.is_nan() || split < 0.0 || (h as f64) < split;
        let phased = |acc: &Vec<[Interval; DIRECTIONS]>| -> f64 {
            let u = |j: usize| acc[j.min(acc.len() - 1)][d];
            if one_phase {
                return u(h).hi().max(0.0) * w.before;
            }
            // the holds from the split on (lags < h − split) are in the second phase
            let late = u(h - split as usize);
            let early = round_up(u(h).hi() - late.lo()).max(0.0);
            late.hi().max(0.0) * w.after + early * w.before
        };
        let current = if one_phase { w.before } else { w.after };
        let a = phased(&ends[p]);
        let b = phased(&ends[p + 1]);
        let sum = a.max(b) + phased(&chord[p]) + tail[p][d].max(0.0) * current;
        if sum.is_nan() {
            return f64::INFINITY;
        }
        round_up(sum + sum * SUPPORT_ERR + 4.0 * TINY)
    }

    /// [`InputTable::sampled_support`] in outward-rounded interval
    /// arithmetic (the reference the float sum is tested against).
    #[cfg(test)]
    pub(super) fn sampled_support_intervals(
        &self,
        p: usize,
        h: usize,
        d: usize,
        w: &InputPhases,
        ts: f64,
    ) -> f64 {
        let InputTable::Sampled { ends, chord, tail } = self else {
            unreachable!("a sampled table");
        };
        let iv = Interval::point;
        let split = (w.split / ts).floor();
        let phased = |acc: &Vec<[Interval; DIRECTIONS]>| -> Interval {
            let u = |j: usize| acc[j.min(acc.len() - 1)][d];
            if split.is_nan() || split < 0.0 || (h as f64) < split {
                return u(h) * iv(w.before);
            }
            let late = u(h - split as usize);
            let early = iv((u(h) - late).hi().max(0.0));
            late * iv(w.after) + early * iv(w.before)
        };
        let current = if split.is_nan() || split < 0.0 || (h as f64) < split {
            w.before
        } else {
            w.after
        };
        let a = phased(&ends[p]).hi();
        let b = phased(&ends[p + 1]).hi();
        (iv(a.max(b)) + phased(&chord[p]) + iv(tail[p][d]) * iv(current)).hi()
    }
}
