//! What a request asks of one joint's precomputed tables: the homogeneous
//! bounds (the response to the initial box alone) per interval from the
//! segments' support forms and per block from the block hulls
//! (`docs/maths.md` §2, "Time-interval correction", "Blocks"), the input
//! part's bound for a phased `W` (§2, "Input set", "Two-phase `W`"; §3.2),
//! the pulse of a join inside a hold (§3.5, "Pulses") and the horizon-wide
//! gains (§3.3).

use super::hold::Clock;
use super::input::InputTable;
use super::{DIRECTIONS, ERR_DIM, ErrorInterval, InitialError, InputPhases, JointErrorReach};
use crate::interval::{Interval, round_down, round_up};

impl JointErrorReach {
    /// Homogeneous bounds over the whole block `b` of [`HOM_BLOCK`](super::HOM_BLOCK)
    /// intervals (`b·HOM_BLOCK ..`, the last block possibly shorter): one
    /// pair of box supports per direction instead of two per interval. They
    /// hold the hull of [`JointErrorReach::homogeneous`] over the block's
    /// intervals, looser by how much the transition changes within it.
    pub fn homogeneous_block(&self, x0: &InitialError, b: usize) -> ErrorInterval {
        let (m, r) = x0.as_box();
        let blk = &self.blocks[b];
        let iv = |d: usize| {
            let (ha, la) = blk[d].a.box_support(&m, &r);
            let (hf, lf) = blk[d].af.box_support(&m, &r);
            Interval::new(round_down(la + lf), round_up(ha + hf)).unwrap_or(Interval::ENTIRE)
        };
        ErrorInterval {
            e: iv(0),
            ed: iv(1),
            feedback: iv(2),
        }
    }

    /// Number of blocks of [`HOM_BLOCK`](super::HOM_BLOCK) intervals.
    pub fn blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Homogeneous bounds (the response to the initial box alone, no input)
    /// of `e`, `ė` and the feedback over the consecutive intervals
    /// `k .. k + out.len()` (the supports at segment ends are shared by
    /// neighbours).
    pub fn homogeneous(&self, x0: &InitialError, k: usize, out: &mut [ErrorInterval]) {
        let (m, r) = x0.as_box();
        let spi = self.segments_per_interval;
        // supports at segment boundaries: a0 of segment g = a1 of g − 1
        let point = |g: usize, dir: usize| -> (f64, f64) {
            if g < self.segments.len() {
                self.segments[g][dir].a0.box_support(&m, &r)
            } else {
                self.segments[g - 1][dir].a1.box_support(&m, &r)
            }
        };
        let mut g = k * spi;
        let mut prev: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(g, d));
        for slot in out.iter_mut() {
            let mut hi = [f64::NEG_INFINITY; DIRECTIONS];
            let mut lo = [f64::INFINITY; DIRECTIONS];
            for _ in 0..spi {
                let seg = &self.segments[g];
                let next: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(g + 1, d));
                for d in 0..DIRECTIONS {
                    let (h0, l0) = prev[d];
                    let (h1, l1) = next[d];
                    let (hf, lf) = seg[d].af.box_support(&m, &r);
                    hi[d] = hi[d].max(round_up(h0.max(h1) + hf));
                    lo[d] = lo[d].min(round_down(l0.min(l1) + lf));
                }
                prev = next;
                g += 1;
            }
            let iv = |d: usize| Interval::new(lo[d], hi[d]).unwrap_or(Interval::ENTIRE);
            *slot = ErrorInterval {
                e: iv(0),
                ed: iv(1),
                feedback: iv(2),
            };
        }
    }

    /// Upper bound of the input part's support along direction `d` over
    /// interval `k` for the phased bound `w` (`w.after ≥ w.before`).
    pub fn input(&self, k: usize, d: usize, w: &InputPhases) -> f64 {
        let p = Interval::point;
        match &self.input {
            InputTable::Continuous { acc } => {
                let u = |j: usize| acc[j.min(acc.len() - 1)][d];
                let split = (w.split / self.dt).floor();
                // a NaN split (never produced) counts as "no second phase"
                if split.is_nan() || split < 0.0 || (k as f64) < split {
                    return (u(k) * p(w.before)).hi();
                }
                // lags 0 ..= k − split act in the second phase, the rest in the first
                let late = u(k - split as usize);
                let early = p((u(k) - late).hi().max(0.0));
                (late * p(w.after) + early * p(w.before)).hi()
            }
            InputTable::Sampled { .. } => {
                let (class, hold) = match self.clock {
                    Clock::Fine { m } => (k % m, k / m),
                    Clock::Coarse { m } => (0, k * m + m - 1),
                    Clock::Continuous => unreachable!("sampled table"),
                };
                self.input
                    .sampled_support(class, hold, d, w, self.sample_time)
            }
        }
    }

    /// Upper bound of the response along `d`, at any time from `t0` on (s),
    /// to an input of size at most 1 on a window of one sample time that a
    /// join at `t_join ≤ t0` (s, its latest possible time) opens (0 without
    /// sampling): the window ends at the next sample, at most `T_s` later.
    pub fn pulse(&self, t0: f64, t_join: f64, d: usize) -> f64 {
        if self.clock == Clock::Continuous {
            return 0.0;
        }
        let p = &self.pulse[d];
        let holds = ((t0 - t_join).max(0.0) / self.sample_time * (1.0 - 1e-12)).floor() - 1.0;
        let h = if holds > 0.0 { holds as usize } else { 0 };
        p[h.min(p.len() - 1)]
    }

    /// The pulse bound at its peak (any time).
    pub fn pulse_peak(&self, d: usize) -> f64 {
        self.pulse[d][0]
    }

    /// The homogeneous bound of each direction over the whole horizon for the
    /// initial box `x0` (`Σ_i gain[d][i] (|m_i| + r_i)`).
    pub fn state_bound(&self, x0: &InitialError) -> [f64; DIRECTIONS] {
        let (m, r) = x0.as_box();
        std::array::from_fn(|d| {
            (0..ERR_DIM)
                .map(|i| {
                    Interval::point(self.state_gain[d][i])
                        * (Interval::point(m[i].abs()) + Interval::point(r[i]))
                })
                .sum::<Interval>()
                .hi()
        })
    }

    /// Number of precomputed intervals.
    pub fn len(&self) -> usize {
        self.steps
    }

    /// Whether no interval is precomputed.
    pub fn is_empty(&self) -> bool {
        self.steps == 0
    }
}
