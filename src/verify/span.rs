//! One span's check, in the order of Def. 3 (`docs/maths.md` §8; `docs/design.md`
//! §4, step 4): the true state (joint and velocity boxes), the joint and
//! velocity limits, the link sets (eq. 6, maths §4) and their clearance to the
//! human (eq. 7, maths §5), the held torques ([`super::torque`]), the sets
//! for the output; and whether one interval is provably stationary.

use super::candidate::{CandidateCheck, Track};
use super::intervals::Span;
use super::run::{Kept, Want};
use super::torque::HeldInputs;
use super::verifier::VerifyError;
use super::wire::{LinkSet, ReachableSet, Reason};
use crate::interval::Interval;
use crate::reach::{ErrorInterval, Linearization};
use crate::robot::MAX_DOF;

/// The result of checking one span of intervals.
pub(super) struct SpanOutcome {
    pub(super) violation: Option<Reason>,
    pub(super) clearance: f64,
    pub(super) torque: Option<Vec<Interval>>,
    pub(super) set: Option<ReachableSet>,
    /// The span and its error bounds, kept for a torque check later
    /// ([`Want::keep`]).
    pub(super) kept: Option<Kept>,
}

/// The collision check on a span's clearance: `≤ 0` is a collision, and so
/// is a clearance that is not a number (never "far").
pub(super) fn collision(clearance: f64) -> Option<Reason> {
    (clearance.is_nan() || clearance <= 0.0).then_some(Reason::Collision)
}

impl<'a> CandidateCheck<'a> {
    /// Checks the `count` intervals from `k` of `track` as one span (the hull
    /// of their boxes: sound for each of them, looser), in the order of Def. 3:
    /// joint and velocity limits, the clearance to the human, the held
    /// torques; the sets when asked for. Stationarity is only decided for
    /// single intervals.
    pub(super) fn check_span(
        &mut self,
        track: &Track<'_>,
        k: usize,
        count: usize,
        want: Want,
    ) -> Result<SpanOutcome, VerifyError> {
        self.request.check_deadline()?;
        let span = self.verifier.span(k, count);
        let se = self.span_errors(track, &span);
        let (errs, parts) = (&se.errs[..se.n], &se.parts[..se.n]);
        let (q_all, qd_all) = self.true_state(track, &span, errs);
        let (q, qd) = (&q_all[..se.n], &qd_all[..se.n]);
        let v_stat = self.verifier.config.stationary_speed;
        debug_assert!(
            !(count == 1 && span.t0 >= track.t_still && qd.iter().all(|x| x.mag() <= v_stat)),
            "stationary intervals are cut off by run()"
        );
        // the link sets are only needed against a human or for the output
        let lin = (want.sets || !self.request.validated.human.curtains.is_empty())
            .then(|| self.link_sets(q));
        let clearance = lin
            .as_ref()
            .map_or(f64::INFINITY, |l| self.clearance(l, span.t1));
        let limit = self.limits(q, qd);
        let mut violation = limit.or_else(|| collision(clearance));
        // torques need the state inside the joint limits; a span with a
        // violation is bisected, and its torques are not needed
        let need_torque =
            want.torque && limit != Some(Reason::JointLimit) && (count == 1 || violation.is_none());
        let held = (need_torque || want.sets).then(|| {
            let kb = self.reach_back(&span);
            let back = (kb < span.k).then(|| self.back_errors(track, &span, kb, parts));
            self.held_inputs(track, &span, back.as_deref().unwrap_or(errs))
        });
        let mut torque = None;
        if let Some(held) = held.as_ref().filter(|_| need_torque) {
            let check = self.held_torque(held)?;
            violation = violation.or(check.violation);
            torque = check.tau;
        }
        let set = if want.sets {
            let held = held.as_ref().expect("computed for sets");
            let lin = lin.as_ref().expect("built for sets");
            Some(self.set_out(&span, (q, qd), torque.as_deref(), held, lin)?)
        } else {
            None
        };
        if let Some(l) = lin {
            self.lin = l.into_buffers();
        }
        let kept = (want.keep && violation.is_none()).then(|| Kept {
            span,
            parts: parts.to_vec(),
            errs: errs.to_vec(),
        });
        Ok(SpanOutcome {
            violation,
            clearance,
            torque,
            set,
            kept,
        })
    }

    /// The true state over `span`: `q ⊆ q_des([t]) ⊖ E_e`,
    /// `q̇ ⊆ q̇_des([t]) ⊖ E_ė` with the span's error bounds `errs`, one box per
    /// trajectory piece active in the span and their hull (positions and
    /// velocities are continuous, so the hull is sound over the joins); the
    /// first `dof` entries.
    fn true_state(
        &self,
        track: &Track<'_>,
        span: &Span,
        errs: &[ErrorInterval],
    ) -> ([Interval; MAX_DOF], [Interval; MAX_DOF]) {
        let n = self.verifier.model.dof();
        let mut q = [Interval::ZERO; MAX_DOF];
        let mut qd = [Interval::ZERO; MAX_DOF];
        track
            .timeline
            .visit_piece_ranges(span.t0, span.t1, [true, true, false], |p, des| {
                for j in 0..n {
                    let (qj, qdj) = (des.q[j] - errs[j].e, des.qd[j] - errs[j].ed);
                    if p == 0 {
                        q[j] = qj;
                        qd[j] = qdj;
                    } else {
                        q[j] = q[j].hull(qj);
                        qd[j] = qd[j].hull(qdj);
                    }
                }
            });
        (q, qd)
    }

    /// The joint and velocity limits on the true-state boxes: the first one
    /// broken, joints first. Strict: the a priori argument (`W` over the
    /// joint limits, the bounds of `H⁻¹`) needs the state inside the open
    /// limits.
    fn limits(&self, q: &[Interval], qd: &[Interval]) -> Option<Reason> {
        let limits = self.verifier.model.links.iter().map(|l| &l.limits);
        let joint_ok = q
            .iter()
            .zip(limits.clone())
            .all(|(x, l)| l.q_min < x.lo() && x.hi() < l.q_max);
        let speed_ok = qd.iter().zip(limits).all(|(x, l)| x.mag() < l.qd_max);
        if !joint_ok {
            Some(Reason::JointLimit)
        } else if !speed_ok {
            Some(Reason::VelocityLimit)
        } else {
            None
        }
    }

    /// The link enclosures (eq. 6) over the joint box `q`: every point of
    /// every link for every configuration in `q`.
    fn link_sets(&mut self, q: &[Interval]) -> Linearization<'a> {
        Linearization::with_buffers(
            &self.verifier.model,
            &self.verifier.geometry,
            q,
            std::mem::take(&mut self.lin),
        )
    }

    /// The clearance of the link sets `lin` to the human until `t1` (light
    /// curtains, eq. 7), m: a lower bound of the distance, `≤ 0` or NaN when
    /// they may touch.
    fn clearance(&self, lin: &Linearization<'_>, t1: f64) -> f64 {
        self.request
            .validated
            .human
            .clearance(t1, |dir, norm| lin.max_support(dir, norm))
    }

    /// The sets of `span` for the output: the true-state boxes `(q, q̇)`, the
    /// demanded torques (when checked), the hull of the held `ν` and one
    /// zonotope per capsule of the link sets `lin`, in link order.
    fn set_out(
        &self,
        span: &Span,
        (q, qd): (&[Interval], &[Interval]),
        torque: Option<&[Interval]>,
        held: &HeldInputs,
        lin: &Linearization<'_>,
    ) -> Result<ReachableSet, VerifyError> {
        let nu = held.nu_hull(self.verifier.model.dof());
        Ok(ReachableSet {
            t0: span.t0,
            t1: span.t1,
            q_lo: q.iter().map(|x| x.lo()).collect(),
            q_hi: q.iter().map(|x| x.hi()).collect(),
            qd_lo: qd.iter().map(|x| x.lo()).collect(),
            qd_hi: qd.iter().map(|x| x.hi()).collect(),
            tau_lo: torque.map(|t| t.iter().map(|x| x.lo()).collect()),
            tau_hi: torque.map(|t| t.iter().map(|x| x.hi()).collect()),
            nu_lo: nu.iter().map(|x| x.lo()).collect(),
            nu_hi: nu.iter().map(|x| x.hi()).collect(),
            links: lin
                .enclosures()
                .iter()
                .enumerate()
                .flat_map(|(link, e)| e.capsules.iter().map(move |c| (link, c)))
                .map(|(link, c)| {
                    c.zonotope()
                        .map(|z| LinkSet::new(link, &z))
                        .map_err(|e| VerifyError::Internal(format!("link set: {e}")))
                })
                .collect::<Result<_, _>>()?,
        })
    }

    /// Whether the robot is provably stationary over interval `k`: the desired
    /// motion is still (`t_k ≥ t_still`) and every joint speed is within
    /// `V_stationary` (only the velocity boxes are needed).
    pub(super) fn stationary_at(&self, track: &Track<'_>, k: usize) -> bool {
        let (t0, t1) = self.verifier.interval_times(k);
        if t0 < track.t_still {
            return false;
        }
        let v_stat = self.verifier.config.stationary_speed;
        let n = self.verifier.model.dof().min(MAX_DOF);
        // each joint's error bound only once it is needed (the first moving
        // joint decides), from its block's bound first and from the
        // interval's own only where that is not still: the same answer
        // (the block's bound holds the interval's), mostly without the
        // interval's chunk
        let mut loose: [Option<Interval>; MAX_DOF] = [None; MAX_DOF];
        let mut exact: [Option<Interval>; MAX_DOF] = [None; MAX_DOF];
        let mut still = true;
        track
            .timeline
            .visit_piece_ranges(t0, t1, [false, true, false], |_, des| {
                still = still
                    && des.qd.iter().take(n).enumerate().all(|(j, &qd)| {
                        let e =
                            *loose[j].get_or_insert_with(|| self.error_in_block(track, j, k).ed);
                        (qd - e).mag() <= v_stat || {
                            let e =
                                *exact[j].get_or_insert_with(|| self.error_single(track, j, k).ed);
                            (qd - e).mag() <= v_stat
                        }
                    });
            });
        still
    }
}
