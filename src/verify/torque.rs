//! The torques of Def. 3 as the drive really holds them (`docs/maths.md` §3.5
//! "the torque the drive holds", §6): the torque applied during a span was
//! computed at a sample up to `T_s` earlier from the measured state, so its
//! inputs reach back one sample time and are widened by the noise; their
//! demanded torques against the limits; and the deferred torque check of the
//! spans a run kept (`docs/design.md` §4, step 5).

use super::candidate::{CandidateCheck, Track};
use super::intervals::Span;
use super::run::Run;
use super::verifier::VerifyError;
use super::wire::Reason;
use crate::cells::CellError;
use crate::interval::Interval;
use crate::reach::ErrorInterval;

/// What the drive may hold during a span (see `CandidateCheck::held_inputs`).
pub(super) struct HeldInputs {
    /// The measured positions: the true state over `[t0 − T_s, t1]` widened
    /// by the measurement noise, hulled over the pieces.
    q: Vec<Interval>,
    /// The measured velocities, likewise.
    qd: Vec<Interval>,
    /// `ν` per joint, one vector per piece active in `[t0 − T_s, t1]` (at
    /// least one).
    nu: Vec<Vec<Interval>>,
}

impl HeldInputs {
    /// The hull of `ν` over the pieces, per joint (`n` joints).
    pub(super) fn nu_hull(&self, n: usize) -> Vec<Interval> {
        (0..n)
            .map(|j| {
                self.nu
                    .iter()
                    .map(|v| v[j])
                    .reduce(Interval::hull)
                    .expect("a piece")
            })
            .collect()
    }
}

/// The torque check of a span's held inputs.
pub(super) struct TorqueCheck {
    /// The hull of the demanded torques over every piece; `None` when the
    /// measured state leaves the table's joint range.
    pub(super) tau: Option<Vec<Interval>>,
    /// [`Reason::TorqueLimit`] when `tau` exceeds the limits,
    /// [`Reason::JointLimit`] when the measured state leaves the table's
    /// joint range (the robot is at its joint limit within the noise).
    pub(super) violation: Option<Reason>,
}

impl CandidateCheck<'_> {
    /// The first interval the held inputs of `span` reach back to: the
    /// torque applied in `[t0, t1]` was computed at a sample in
    /// `[t0 − T_s, t1]` (whole intervals).
    pub(super) fn reach_back(&self, span: &Span) -> usize {
        let ts = self.verifier.model.controller.sample_time;
        let back = if ts > 0.0 {
            (ts / self.verifier.config.time_step).ceil() as usize
        } else {
            0
        };
        span.k.saturating_sub(back)
    }

    /// The inputs the drive may hold during `span`. The torque applied in
    /// `[t0, t1]` was computed at a sample in `[t0 − T_s, t1]` from the
    /// measured state and the desired acceleration then: the error bounds
    /// `werrs` reach back one sample time (over the intervals from
    /// [`CandidateCheck::reach_back`] to the span's end), the true state is
    /// widened by the measurement noise, and `ν = q̈_des + feedback` is
    /// widened by the noise's share of the feedback (and the integrator's
    /// drift), per trajectory piece active then.
    pub(super) fn held_inputs(
        &self,
        track: &Track<'_>,
        span: &Span,
        werrs: &[ErrorInterval],
    ) -> HeldInputs {
        let n = self.verifier.model.dof();
        let ctl = &self.verifier.model.controller;
        let ts = ctl.sample_time;
        let (tb, _) = self.verifier.interval_times(self.reach_back(span));
        let ta = if ts > 0.0 {
            (span.t0 - ts).max(tb).max(0.0)
        } else {
            span.t0
        };
        let mut qs = vec![Interval::ZERO; n];
        let mut qds = vec![Interval::ZERO; n];
        let mut nus: Vec<Vec<Interval>> = Vec::with_capacity(2);
        track
            .timeline
            .visit_piece_ranges(ta, span.t1, [true; 3], |p, des| {
                let mut nu = Vec::with_capacity(n);
                for j in 0..n {
                    let qj = (des.q[j] - werrs[j].e).inflate(ctl.measurement_error.q[j]);
                    let qdj = (des.qd[j] - werrs[j].ed).inflate(ctl.measurement_error.qd[j]);
                    if p == 0 {
                        qs[j] = qj;
                        qds[j] = qdj;
                    } else {
                        qs[j] = qs[j].hull(qj);
                        qds[j] = qds[j].hull(qdj);
                    }
                    nu.push(des.qdd[j] + werrs[j].feedback.inflate(track.nu_noise[j]));
                }
                nus.push(nu);
            });
        HeldInputs {
            q: qs,
            qd: qds,
            nu: nus,
        }
    }

    /// The demanded torques of the held inputs and their check: the torque
    /// engine's bounds over the measured-state box with each piece's `ν`,
    /// hulled, against the torque limits. A measured state outside the
    /// table's joint range is a [`Reason::JointLimit`] (the robot is at its
    /// joint limit within the noise; every piece is still evaluated); any
    /// other engine error — two sound engines that disagree — is a bug: an
    /// internal error, never a verdict.
    pub(super) fn held_torque(&mut self, held: &HeldInputs) -> Result<TorqueCheck, VerifyError> {
        let mut tau: Option<Vec<Interval>> = None;
        let mut out_of_grid = false;
        for nu in &held.nu {
            match self.verifier.torque.torque_bounds(
                &self.verifier.model,
                &mut self.data,
                &held.q,
                &held.qd,
                nu,
            ) {
                Ok(t) => {
                    tau = Some(match tau {
                        None => t,
                        Some(h) => h.iter().zip(&t).map(|(a, b)| a.hull(*b)).collect(),
                    })
                }
                Err(CellError::OutOfGrid { .. }) => out_of_grid = true,
                Err(e) => return Err(VerifyError::Internal(format!("torque bounds: {e}"))),
            }
        }
        Ok(match (tau, out_of_grid) {
            (Some(tau), false) => TorqueCheck {
                violation: self.torque_limit(&tau),
                tau: Some(tau),
            },
            _ => TorqueCheck {
                tau: None,
                violation: Some(Reason::JointLimit),
            },
        })
    }

    /// The torque check of the spans `run` kept (a run without torques that
    /// stopped in time), in time order, folded into `run`: `true` when every
    /// one is within the limits. The spans are those a run with torques
    /// would have checked when no torque fails (the tree bisects only where
    /// a check fails), so a `true` gives that run's result exactly; on a
    /// `false` the caller checks the run again with torques, which locates
    /// the violation.
    pub(super) fn kept_torques(
        &mut self,
        track: &Track<'_>,
        run: &mut Run,
    ) -> Result<bool, VerifyError> {
        for kept in std::mem::take(&mut run.kept) {
            self.request.check_deadline()?;
            let span = &kept.span;
            let kb = self.reach_back(span);
            let back = (kb < span.k).then(|| self.back_errors(track, span, kb, &kept.parts));
            let held = self.held_inputs(track, span, back.as_deref().unwrap_or(&kept.errs));
            let check = self.held_torque(&held)?;
            if check.violation.is_some() {
                return Ok(false);
            }
            if let Some(t) = check.tau {
                run.add_torque(t);
            }
        }
        Ok(true)
    }

    /// The torque limits on the demanded torques `tau`: `|τ| ≤ τ_max` per joint.
    fn torque_limit(&self, tau: &[Interval]) -> Option<Reason> {
        let within = tau
            .iter()
            .zip(&self.verifier.model.links)
            .all(|(t, l)| t.mag() <= l.limits.tau_max);
        (!within).then_some(Reason::TorqueLimit)
    }
}
