//! One candidate's check (`docs/design.md` §4, steps 3 and 6): the context
//! its steps share ([`CandidateCheck`]: the verifier, the request and this
//! computation's scratch data), the desired trajectory under check
//! ([`Track`]), the first phase (the candidate's own motion, [`Prefix`]) and
//! the verdict (`docs/maths.md` §8).

use super::joins::{Joins, Pulse, motion_bounds};
use super::request::Request;
use super::run::{Run, Want};
use super::validate::CandidatePlan;
use super::verifier::{Verifier, VerifyError};
use super::wire::{Reason, TorqueBounds, Verdict};
use crate::interval::Interval;
use crate::reach::{DIRECTIONS, InputPhases, LinearizationBuffers, MotionBounds};
use crate::robot::Data;
use crate::trajectory::{Timeline, Trajectory};

/// A candidate's checks: the verifier, the request and this computation's
/// scratch data.
pub(super) struct CandidateCheck<'a> {
    pub(super) verifier: &'a Verifier,
    pub(super) request: &'a Request<'a>,
    /// The dynamics' scratch data (the torque engine's).
    pub(super) data: Data<Interval>,
    /// The link sets' storage, reused from span to span.
    pub(super) lin: LinearizationBuffers,
}

/// A desired trajectory under check with everything its error bounds need.
pub(super) struct Track<'t> {
    pub(super) timeline: &'t Timeline,
    /// Uniform inflation per joint and direction.
    pub(super) slack: &'t [[f64; DIRECTIONS]],
    pub(super) pulses: &'t [Pulse],
    /// The disturbance bound per joint.
    pub(super) phases: &'t [InputPhases],
    /// Extra width of the held `ν` (noise, integrator drift) per joint.
    pub(super) nu_noise: &'t [f64],
    /// The desired motion is still from here on (s; `inf`: never).
    pub(super) t_still: f64,
}

/// The first phase of a candidate: its own motion (committed + candidate).
pub(super) struct Prefix {
    /// `committed ++ candidate` (or the committed alone), parsed.
    pub(super) timeline: Timeline,
    pub(super) joins: Joins,
    pub(super) motion: MotionBounds,
    /// `W` per joint over the prefix.
    pub(super) w: Vec<f64>,
    pub(super) nu_noise: Vec<f64>,
    /// First interval not entirely before the stop.
    pub(super) k_stop: usize,
}

impl<'a> CandidateCheck<'a> {
    /// The checks of a candidate of `request`, with their own scratch data.
    pub(super) fn new(verifier: &'a Verifier, request: &'a Request<'a>) -> Self {
        CandidateCheck {
            verifier,
            request,
            data: Data::new(&verifier.model),
            lin: LinearizationBuffers::default(),
        }
    }

    /// The first phase of `plan`: its trajectory, joins, motion and `W`, or
    /// the violation that ends the candidate at once.
    fn prefix(&self, plan: &CandidatePlan) -> Result<Result<Prefix, Run>, VerifyError> {
        let committed = &self.request.validated.committed;
        let traj = match plan {
            CandidatePlan::Move(t) => committed.clone().then(t.clone()),
            CandidatePlan::Stop => committed.clone(),
        };
        let timeline = Timeline::new(traj)?;
        let mut joins = Joins::default();
        joins.add(&self.verifier.model, &timeline, 0);
        let motion = motion_bounds(&timeline, 0, self.verifier.model.dof());
        let (slack, pulses) = joins.slack(&self.verifier.reach);
        let env = self.request.envelopes(&slack, &pulses);
        let d = match self.verifier.sampled.disturbance(&motion, &env, None) {
            Ok(d) => d,
            Err(_) => return Ok(Err(Run::failed(Reason::SamplingLimit, 0.0))),
        };
        let k_stop = self
            .verifier
            .first_interval_after(timeline.trajectory().total_duration());
        Ok(Ok(Prefix {
            timeline,
            joins,
            motion,
            w: d.w,
            nu_noise: d.nu_noise,
            k_stop,
        }))
    }

    /// Checks the prefix up to the stop (the desired motion is never still).
    fn head(&mut self, p: &Prefix, want: Want) -> Result<Run, VerifyError> {
        let (slack, pulses) = p.joins.slack(&self.verifier.reach);
        let phases: Vec<InputPhases> = p.w.iter().map(|&w| InputPhases::constant(w)).collect();
        let track = Track {
            timeline: &p.timeline,
            slack: &slack,
            pulses: &pulses,
            phases: &phases,
            nu_noise: &p.nu_noise,
            t_still: f64::INFINITY,
        };
        self.run(&track, 0, p.k_stop, want)
    }

    /// The verdict on one candidate: its prefix checked in full, then the
    /// stop the braking search chooses ([`CandidateCheck::choose_stop`]),
    /// checked in full.
    pub(super) fn verdict(
        mut self,
        name: &str,
        plan: &CandidatePlan,
    ) -> Result<Verdict, VerifyError> {
        let include_sets = self.request.validated.include_sets;
        let verdict = |run: Run, stopped: Option<(f64, Trajectory)>| {
            verdict_of(name, include_sets, run, stopped)
        };
        let want_all = Want::all(include_sets);
        let p = match self.prefix(plan)? {
            Ok(p) => p,
            Err(run) => return Ok(verdict(run, None)),
        };
        let mut head = self.head(&p, want_all)?;
        if head.violation.is_some() {
            return Ok(verdict(head, None));
        }
        let (tail, t_b, stop) = self.choose_stop(&p, want_all)?;
        head.merge(tail);
        Ok(verdict(head, Some((t_b, stop))))
    }
}

/// The verdict on candidate `name` from its `run` and, once its prefix has
/// passed, the braking time (s) and trajectory of its stop; the sets only
/// when the request asks for them (`include_sets`).
fn verdict_of(
    name: &str,
    include_sets: bool,
    run: Run,
    stopped: Option<(f64, Trajectory)>,
) -> Verdict {
    let (safe, reason, violation_time) = match run.violation {
        None => (true, Reason::Ok, None),
        Some((reason, t)) => (false, reason, Some(t)),
    };
    let (braking_time, stop) = match stopped {
        Some((t_b, stop)) => (Some(t_b), Some(stop)),
        None => (None, None),
    };
    Verdict {
        name: name.to_string(),
        safe,
        reason,
        violation_time,
        braking_time,
        stationary_time: if safe { run.stationary_time } else { None },
        clearance: (!run.clearance.is_nan() && run.clearance != f64::INFINITY)
            .then_some(run.clearance),
        torque_bounds: run.torque.as_ref().map(|t| TorqueBounds {
            lo: t.iter().map(|x| x.lo()).collect(),
            hi: t.iter().map(|x| x.hi()).collect(),
        }),
        stop,
        // absent when not asked for or when no interval was checked
        sets: (include_sets && !run.sets.is_empty()).then_some(run.sets),
    }
}
