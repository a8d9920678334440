//! The per-request context shared by the candidates (`docs/design.md` §4,
//! step 2): the validated request, the initial error box of every joint, its
//! horizon-wide bound, the deadline, and the cache of *homogeneous* error
//! bounds (the response to the initial box alone, `docs/maths.md` §2
//! "Spans" and "Blocks"), each computed on first use by whichever candidate
//! needs it and then shared.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::joins::Pulse;
use super::validate::Validated;
use super::verifier::{Verifier, VerifyError};
use crate::interval::Interval;
use crate::reach::{DIRECTIONS, ErrorEnvelope, ErrorInterval, ErrorReach, HOM_BLOCK, InitialError};

/// Intervals whose error bounds are computed together.
pub(super) const ERROR_CHUNK: usize = 32;

/// Per-request context shared by the candidates.
pub(super) struct Request<'v> {
    /// The error tables the bounds come from (the verifier's).
    reach: &'v ErrorReach,
    /// Joints of the robot.
    dof: usize,
    pub(super) validated: Validated,
    init: Vec<InitialError>,
    /// Homogeneous error bounds per chunk of [`ERROR_CHUNK`] intervals and
    /// joint (index `chunk · dof + joint`), computed on first use.
    hom: Vec<HomSlot>,
    /// Homogeneous error bounds per block of [`HOM_BLOCK`] intervals and
    /// joint (index `block · dof + joint`), computed on first use.
    blocks: Vec<OnceLock<ErrorInterval>>,
    /// The homogeneous bound over the whole horizon per joint and direction.
    state_bound: Vec<[f64; DIRECTIONS]>,
    /// When the computation gives up.
    deadline: Option<Instant>,
    started: Instant,
}

/// One joint's homogeneous bounds over one chunk of intervals, computed once
/// ([`Request::hom_chunk`]).
#[derive(Default)]
struct HomSlot {
    /// Some thread has started computing them.
    claimed: AtomicBool,
    bounds: OnceLock<Vec<ErrorInterval>>,
}

impl<'v> Request<'v> {
    /// The context of `validated` for `verifier`: the initial error box of
    /// every joint, `(∫e, q_des(0) − q, q̇_des(0) − q̇) ± (0, u_q, u_q̇)`, its
    /// horizon-wide bounds and empty caches; the computation gives up at
    /// `deadline` and counts its time from `started`.
    pub(super) fn new(
        verifier: &'v Verifier,
        validated: Validated,
        deadline: Option<Instant>,
        started: Instant,
    ) -> Self {
        let reach = &verifier.reach;
        let n = verifier.model.dof();
        let init = initial_errors(&validated, n);
        let state_bound = reach
            .joints
            .iter()
            .zip(&init)
            .map(|(jr, x0)| jr.state_bound(x0))
            .collect();
        Request {
            reach,
            dof: n,
            hom: (0..reach.steps.div_ceil(ERROR_CHUNK) * n)
                .map(|_| HomSlot::default())
                .collect(),
            blocks: (0..reach.steps.div_ceil(HOM_BLOCK) * n)
                .map(|_| OnceLock::new())
                .collect(),
            validated,
            init,
            state_bound,
            deadline,
            started,
        }
    }

    /// Fails once the deadline has passed (checked once per span).
    pub(super) fn check_deadline(&self) -> Result<(), VerifyError> {
        match self.deadline {
            Some(d) if Instant::now() >= d => Err(VerifyError::DeadlineExceeded {
                elapsed_us: self.started.elapsed().as_micros() as u64,
            }),
            _ => Ok(()),
        }
    }

    /// Joint `j`'s homogeneous bounds over interval `k`: from its chunk when
    /// that is cached, otherwise computed for `k` alone (not cached).
    pub(super) fn hom_single(&self, j: usize, k: usize) -> ErrorInterval {
        let n = self.dof;
        let c = k / ERROR_CHUNK;
        if let Some(v) = self.hom[c * n + j].bounds.get() {
            return v[k % ERROR_CHUNK];
        }
        let mut one = [ErrorInterval::ZERO];
        self.reach.joints[j].homogeneous(&self.init[j], k, &mut one);
        one[0]
    }

    /// Joint `j`'s homogeneous bounds over block `b` of [`HOM_BLOCK`]
    /// intervals, computed on first use (cheap: a racing thread computes the
    /// same value).
    pub(super) fn hom_block(&self, j: usize, b: usize) -> ErrorInterval {
        let n = self.dof;
        *self.blocks[b * n + j]
            .get_or_init(|| self.reach.joints[j].homogeneous_block(&self.init[j], b))
    }

    /// Joint `j`'s homogeneous bounds over chunk `c` (intervals
    /// `c·ERROR_CHUNK ..`).
    fn hom_joint(&self, c: usize, j: usize) -> Vec<ErrorInterval> {
        let first = c * ERROR_CHUNK;
        let count = ERROR_CHUNK.min(self.reach.steps - first);
        let mut v = vec![ErrorInterval::ZERO; count];
        self.reach.joints[j].homogeneous(&self.init[j], first, &mut v);
        v
    }

    /// Joint `j`'s homogeneous bounds over chunk `c`, computed on first use.
    /// Nobody waits for another thread's computation: a thread that finds
    /// the slot claimed computes the chunk's unclaimed joints (those it
    /// needs next) and then, if the slot is still empty, the slot itself (the
    /// same values: the computation is deterministic; the first to publish
    /// wins).
    pub(super) fn hom_chunk(&self, c: usize, j: usize) -> &[ErrorInterval] {
        let n = self.dof;
        let slot = &self.hom[c * n + j];
        if let Some(v) = slot.bounds.get() {
            return v;
        }
        if slot.claimed.swap(true, Ordering::AcqRel) {
            for other in j + 1..n {
                let s = &self.hom[c * n + other];
                if !s.claimed.swap(true, Ordering::AcqRel) {
                    let v = self.hom_joint(c, other);
                    s.bounds.get_or_init(|| v);
                }
            }
            if let Some(v) = slot.bounds.get() {
                return v;
            }
        }
        let v = self.hom_joint(c, j);
        slot.bounds.get_or_init(|| v)
    }

    /// The error envelopes per joint for the a priori bounds of a phase
    /// (`docs/maths.md` §3.4): the request's horizon-wide bound plus the
    /// phase's uniform `slack` and its `pulses` at their peak.
    pub(super) fn envelopes(
        &self,
        slack: &[[f64; DIRECTIONS]],
        pulses: &[Pulse],
    ) -> Vec<ErrorEnvelope> {
        self.reach
            .joints
            .iter()
            .enumerate()
            .map(|(j, jr)| ErrorEnvelope {
                base: std::array::from_fn(|d| {
                    let mut b =
                        Interval::point(self.state_bound[j][d]) + Interval::point(slack[j][d]);
                    for p in pulses {
                        b += Interval::point(p.amp[j]) * Interval::point(jr.pulse_peak(d));
                    }
                    b.hi()
                }),
                slope: jr.input_gain,
            })
            .collect()
    }
}

/// The initial error box of each of the `n` joints of `v`:
/// `(∫e, q_des(0) − q, q̇_des(0) − q̇) ± (0, u_q, u_q̇)` against the committed
/// trajectory's start.
fn initial_errors(v: &Validated, n: usize) -> Vec<InitialError> {
    let c0 = &v.committed.pieces[0];
    (0..n)
        .map(|j| {
            let row = &c0.coeffs[j];
            let qd_des = row.get(1).copied().unwrap_or(0.0);
            InitialError {
                center: [
                    Interval::point(v.integral[j]),
                    Interval::point(row[0]) - Interval::point(v.q[j]),
                    Interval::point(qd_des) - Interval::point(v.qd[j]),
                ],
                radius: [0.0, v.uq[j], v.uqd[j]],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
