//! What a phase's desired trajectory adds to its error bounds (`docs/maths.md`
//! §3.5 "Joins, phases"): at each join of its pieces, position and velocity
//! jumps within the continuity tolerance (uniform slack) and acceleration
//! jumps the drive may see one sample late (pulses); and the bounds of its
//! speed, acceleration and jerk that `W` needs (§3.3).

use super::verifier::JOIN_ON_SAMPLE;
use crate::interval::Interval;
use crate::reach::{DIRECTIONS, ErrorReach, MotionBounds};
use crate::robot::RobotModel;
use crate::trajectory::Timeline;

/// Pulses tracked in time per trajectory; smaller ones become uniform slack.
const MAX_PULSES: usize = 8;

/// A jump of the desired trajectory at a join that a sample may see late:
/// an input of at most `amp[j]` (rad/s²) on `[t, t + T_s]`, `t ∈ [t_lo, t_hi]`.
#[derive(Clone, Debug)]
pub(super) struct Pulse {
    pub(super) t_lo: f64,
    pub(super) t_hi: f64,
    pub(super) amp: Vec<f64>,
}

/// The joins of a trajectory: uniform slack (position and velocity jumps)
/// and pulses.
#[derive(Clone, Debug, Default)]
pub(super) struct Joins {
    /// `Σ |Δq| + |Δq̇|` per joint.
    jumps: Vec<Interval>,
    pulses: Vec<Pulse>,
}

/// Whether a join at a time in `t` (s, an enclosure) is a sample instant
/// of the drive with sample time `ts` (s): within [`JOIN_ON_SAMPLE`] of
/// `i·T_s`. The drive then switches to the new piece at that sample (the
/// contract), so no late sample sees the old one. Always true for a
/// continuous law (`ts = 0`).
pub(super) fn on_sample(ts: f64, t: Interval) -> bool {
    if ts == 0.0 {
        return true;
    }
    let i = (t.mid() / ts).round();
    let s = Interval::point(i) * Interval::point(ts);
    (s.hi() - t.lo()).abs() <= JOIN_ON_SAMPLE && (t.hi() - s.lo()).abs() <= JOIN_ON_SAMPLE
}

impl Joins {
    /// Adds the joins of the pieces of `timeline` from piece `from` on
    /// (consecutive pairs), for the drive of `model`.
    #[allow(clippy::needless_range_loop)] // per joint, as in the formula
    pub(super) fn add(&mut self, model: &RobotModel, timeline: &Timeline, from: usize) {
        let n = model.dof();
        if self.jumps.is_empty() {
            self.jumps = vec![Interval::ZERO; n];
        }
        let ctl = &model.controller;
        let pieces = &timeline.trajectory().pieces;
        let mut t = timeline.start(from);
        for i in from..pieces.len().saturating_sub(1) {
            let duration = pieces[i].duration;
            t += Interval::point(duration);
            let tau = Interval::point(duration);
            let (a, b) = (timeline.polynomials(i), timeline.polynomials(i + 1));
            let mut amp = vec![0.0; n];
            for j in 0..n {
                let (pa, pb) = (&a[j], &b[j]);
                let jump = |order: usize| {
                    (pa.eval_derivative_interval(order, tau)
                        - pb.eval_derivative_interval(order, Interval::ZERO))
                    .mag()
                };
                let (dq, dqd, dqdd) = (jump(0), jump(1), jump(2));
                self.jumps[j] += Interval::point(dq) + Interval::point(dqd);
                // the old piece's q̈_des, and its q_des, q̇_des in the
                // sample's feedback, until the next sample
                amp[j] = (Interval::point(dqdd)
                    + Interval::point(ctl.kp[j]) * Interval::point(dq)
                    + Interval::point(ctl.kv[j]) * Interval::point(dqd))
                .hi();
            }
            if !on_sample(ctl.sample_time, t) {
                self.pulses.push(Pulse {
                    t_lo: t.lo(),
                    t_hi: t.hi(),
                    amp,
                });
            }
        }
    }

    /// The uniform slack per joint and direction of these joins for the error
    /// systems of `reach`: a jump `Δ` of the error state moves a later bound
    /// by at most `jump_gain · Σ|Δ|`; pulses beyond the [`MAX_PULSES`] largest
    /// count with their peak throughout. Returns the slack and the pulses
    /// kept.
    pub(super) fn slack(&self, reach: &ErrorReach) -> (Vec<[f64; DIRECTIONS]>, Vec<Pulse>) {
        let mut pulses = self.pulses.clone();
        pulses.sort_by(|a, b| {
            let m = |p: &Pulse| p.amp.iter().cloned().fold(0.0, f64::max);
            m(b).total_cmp(&m(a))
        });
        let folded = pulses.split_off(pulses.len().min(MAX_PULSES));
        let slack = reach
            .joints
            .iter()
            .enumerate()
            .map(|(j, jr)| {
                let d = self.jumps.get(j).map_or(0.0, |x| x.hi());
                std::array::from_fn(|dir| {
                    let mut s = Interval::ZERO;
                    if d != 0.0 {
                        s += Interval::point(jr.jump_gain[dir]) * Interval::point(d);
                    }
                    for p in &folded {
                        s += Interval::point(p.amp[j]) * Interval::point(jr.pulse_peak(dir));
                    }
                    s.hi()
                })
            })
            .collect();
        (slack, pulses)
    }
}

/// Bounds of the desired motion of the pieces of `timeline` from piece
/// `from` on (speed, acceleration, jerk) for `n` joints.
pub(super) fn motion_bounds(timeline: &Timeline, from: usize, n: usize) -> MotionBounds {
    let mut m = MotionBounds::zero(n);
    for (i, p) in timeline.trajectory().pieces.iter().enumerate().skip(from) {
        for (order, out) in [(1, &mut m.qd), (2, &mut m.qdd), (3, &mut m.jerk)] {
            for (o, poly) in out.iter_mut().zip(timeline.polynomials(i)) {
                *o = o.max(poly.derivative_range(order, 0.0, p.duration).mag());
            }
        }
    }
    m
}

#[cfg(test)]
mod tests;
