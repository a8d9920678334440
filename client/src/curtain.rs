//! A light curtain and the cell controller's latch (paper Sec. IV-C, eq. 7;
//! `docs/contract.md` §4). The curtain is interrupted while any part of the
//! person reaches the plane `nᵀx = d`; the interruption reaches the cell
//! controller `t_r` later (the response time, taken at its worst). The cell
//! latches the first reported interruption until a reset confirms the zone
//! empty — here when the whole person has been beyond the plane for
//! `reset_after` seconds — and reports `since_interrupted = t_k − t_report`.
//! The verifier adds `t_r` itself, so the boundary it assumes,
//! `d − v_max (t_r + since_interrupted + t)`, is where a person who crossed
//! the plane at `t_report − t_r` and moved at ≤ `v_max` can be at most.

use crate::geometry::{P3, min_along};
use reachguard::robot::Capsule;

/// One curtain and its latch.
#[derive(Clone, Debug)]
pub struct Curtain {
    /// Unit normal, from the robot towards the person.
    pub normal: P3,
    /// Plane offset, m.
    pub offset: f64,
    response_time: f64,
    reset_after: f64,
    /// Interruptions not yet reported: the times they began.
    pending: Option<f64>,
    /// When the latched interruption was reported to the cell, s.
    latched: Option<f64>,
    /// Since when the person has been wholly beyond the plane, s.
    clear_since: Option<f64>,
    /// Interruptions seen (for the report).
    pub interruptions: usize,
    /// Resets made.
    pub resets: usize,
    interrupted_now: bool,
}

impl Curtain {
    /// A curtain `nᵀx = offset` (unit `normal`), reporting `response_time` (s)
    /// after an interruption, reset after the zone has been clear for
    /// `reset_after` (s).
    pub fn new(normal: P3, offset: f64, response_time: f64, reset_after: f64) -> Self {
        Curtain {
            normal,
            offset,
            response_time,
            reset_after,
            pending: None,
            latched: None,
            clear_since: Some(f64::NEG_INFINITY),
            interruptions: 0,
            resets: 0,
            interrupted_now: false,
        }
    }

    /// Observes the person's body at time `t` (s), called at every plant step.
    pub fn observe(&mut self, t: f64, body: &[Capsule]) {
        let nearest = body
            .iter()
            .map(|c| min_along(c, self.normal))
            .fold(f64::INFINITY, f64::min);
        let interrupted = nearest <= self.offset;
        if interrupted {
            if !self.interrupted_now {
                self.interruptions += 1;
            }
            if self.latched.is_none() && self.pending.is_none() {
                self.pending = Some(t);
            }
            self.clear_since = None;
        } else if self.clear_since.is_none() {
            self.clear_since = Some(t);
        }
        self.interrupted_now = interrupted;
        if let Some(t0) = self.pending
            && t >= t0 + self.response_time
        {
            self.latched = Some(t0 + self.response_time);
            self.pending = None;
        }
        // the reset: the zone confirmed empty (nothing of the person at or
        // past the plane for `reset_after`, no interruption in flight)
        if self.latched.is_some()
            && self.pending.is_none()
            && self.clear_since.is_some_and(|c| t - c >= self.reset_after)
        {
            self.latched = None;
            self.resets += 1;
        }
    }

    /// What the cell sends at `t_k` (s): the time since the latched
    /// interruption was reported, or `None` while the zone is confirmed empty.
    pub fn since_interrupted(&self, t_k: f64) -> Option<f64> {
        self.latched.map(|t| (t_k - t).max(0.0))
    }

    /// Whether an interruption is latched now (reported and not yet reset):
    /// the robot must be, or be braking to, stationary (ISO 10218-1).
    pub fn latched(&self) -> bool {
        self.latched.is_some()
    }

    /// Whether the person is at or past the plane now.
    pub fn interrupted(&self) -> bool {
        self.interrupted_now
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(depth: f64) -> [Capsule; 1] {
        [Capsule {
            a: [depth + 0.1, 0.0, 0.0],
            b: [depth + 0.1, 0.0, 1.0],
            radius: 0.1,
        }]
    }

    #[test]
    fn reports_after_the_response_time_latches_and_resets_only_when_clear() {
        let mut c = Curtain::new([1.0, 0.0, 0.0], 1.0, 0.05, 0.5);
        let dt = 0.001;
        let mut t = 0.0;
        let mut step = |c: &mut Curtain, depth: f64, until: f64| {
            while t < until - 1e-12 {
                t += dt;
                c.observe(t, &at(depth));
            }
        };
        step(&mut c, 1.5, 1.0);
        assert_eq!(c.since_interrupted(1.0), None);
        assert!(!c.latched());
        step(&mut c, 0.9, 1.04); // crossed at 1.001
        assert_eq!(c.since_interrupted(1.04), None, "not yet reported");
        step(&mut c, 0.9, 1.2);
        let s = c.since_interrupted(1.2).unwrap();
        assert!(c.latched());
        assert!((s - (1.2 - 1.051)).abs() < 1e-9, "{s}");
        // the person steps back: the latch holds for `reset_after`
        step(&mut c, 1.5, 1.6);
        assert!(c.since_interrupted(1.6).is_some());
        step(&mut c, 1.5, 1.8);
        assert_eq!(c.since_interrupted(1.8), None, "reset after 0.5 s clear");
        assert!(!c.latched());
        assert_eq!((c.interruptions, c.resets), (1, 1));
    }
}
