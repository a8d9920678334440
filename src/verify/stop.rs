//! The stop after a candidate's prefix (`docs/maths.md` §7; `docs/design.md`
//! §4, steps 3 and 5): a stop planned for one braking time ([`StopPlan`]: the
//! category-2 stop, its joins and the second `W`) apart from its check, the
//! stop with the longest braking time checked first, the braking search of
//! the paper's Fig. 4 below it ([`search_braking`], pure) and the chosen
//! stop checked in full.

use super::candidate::{CandidateCheck, Prefix, Track};
use super::joins::{Pulse, motion_bounds};
use super::run::{Run, Want};
use super::verifier::VerifyError;
use super::wire::Reason;
use crate::reach::{DIRECTIONS, InputPhases};
use crate::trajectory::{Timeline, Trajectory, stop_trajectory};

/// A planned stop after a candidate's prefix and the bounds its check needs
/// ([`CandidateCheck::plan_stop`]): the fields of its [`Track`].
pub(super) struct StopPlan {
    /// The prefix followed by the stop, parsed.
    full: Timeline,
    /// The stop alone.
    stop: Trajectory,
    slack: Vec<[f64; DIRECTIONS]>,
    pulses: Vec<Pulse>,
    phases: Vec<InputPhases>,
    nu_noise: Vec<f64>,
    t_still: f64,
}

impl StopPlan {
    /// The track of this planned stop.
    fn track(&self) -> Track<'_> {
        Track {
            timeline: &self.full,
            slack: &self.slack,
            pulses: &self.pulses,
            phases: &self.phases,
            nu_noise: &self.nu_noise,
            t_still: self.t_still,
        }
    }
}

/// The outcome of the stop with the longest braking time
/// ([`CandidateCheck::longest_stop`]).
enum Longest {
    /// It stops in time: its check in full (with a violation when its
    /// torques exceed the limits) and the stop.
    Final(Run, Trajectory),
    /// It does not stop in time: the start of its first violating
    /// interval, s.
    Fails(f64),
}

impl Longest {
    /// The failure of a run that has a violation.
    fn fails(run: &Run) -> Longest {
        Longest::Fails(run.violation.expect("a failed run").1)
    }
}

/// The outcome of a braking probe: `None` when the stop is safe in time
/// (no violation, stationary within the horizon), else the start time of the
/// first violating interval.
type ProbeOutcome = Option<f64>;

/// What the probes of a braking search leave ([`CandidateCheck::probe_stop`]).
#[derive(Default)]
struct Probes {
    /// The latest probe that failed: its run, stop and braking time (s).
    failed: Option<(Run, Trajectory, f64)>,
    /// The latest probe that stopped in time, planned and checked: usually
    /// the chosen one (its grid index, plan and run).
    in_time: Option<(usize, StopPlan, Run)>,
}

/// The braking search of the paper's Fig. 4 below the longest braking time:
/// the index of the longest time on `times` (ascending) whose stop is safe
/// in time, or `None`. `t_s` is when the stop starts, `t_fail` when the
/// stop with the longest time fails (so the longest has been probed already),
/// and `probe(i)` checks `times[i]`.
///
/// A stop that fails at `t_f` suggests the robot must be still before `t_f`,
/// so the first probe is the longest braking time ending before it (when a
/// failure says nothing — it came no earlier than the failed stop's own end
/// — the search bisects instead); after a success it gallops upwards (+1, +2, +4
/// grid steps) and bisects once it has a failure above. The best braking time
/// is usually the first guess or the next. Monotonicity in the braking time is a heuristic for
/// speed, not an assumption of soundness: the chosen stop is verified in full
/// by the caller.
pub(crate) fn search_braking<E>(
    times: &[f64],
    t_s: f64,
    t_fail: f64,
    mut probe: impl FnMut(usize) -> Result<ProbeOutcome, E>,
) -> Result<Option<usize>, E> {
    let Some(last) = times.len().checked_sub(1) else {
        return Ok(None);
    };
    let mut t_fail = t_fail;
    let mut lo: Option<usize> = None;
    let mut hi = last;
    let mut gallop = 1;
    let mut bisecting = false;
    loop {
        let floor = lo.map_or(0, |l| l + 1);
        if floor >= hi {
            break;
        }
        let guess = match lo {
            None if t_fail >= t_s + times[hi] => (floor + hi) / 2,
            None => times[..hi]
                .iter()
                .rposition(|&tb| t_s + tb < t_fail)
                .unwrap_or(0),
            Some(l) if !bisecting => l + gallop,
            Some(l) => (l + hi) / 2,
        };
        let i = guess.clamp(floor, hi - 1);
        match probe(i)? {
            None => {
                // +1 after the first success, then +2, +4, …
                if lo.is_some() {
                    gallop *= 2;
                }
                lo = Some(i);
            }
            Some(t) => {
                hi = i;
                t_fail = t;
                bisecting = lo.is_some();
            }
        }
    }
    Ok(lo)
}

impl CandidateCheck<'_> {
    /// The outcome of stopping with braking time `t_b` after the prefix.
    fn stop_run(
        &mut self,
        p: &Prefix,
        t_b: f64,
        want: Want,
    ) -> Result<(Run, Trajectory), VerifyError> {
        Ok(match self.plan_stop(p, t_b)? {
            Ok(plan) => (self.check_stop(p, &plan, want)?, plan.stop),
            Err(failed) => failed,
        })
    }

    /// The stop with braking time `t_b` after the prefix and the bounds its
    /// check needs (`W` for the stop phase, joins, slack), or the run that
    /// fails at once (no `W` certified for the stop).
    fn plan_stop(
        &self,
        p: &Prefix,
        t_b: f64,
    ) -> Result<Result<StopPlan, (Run, Trajectory)>, VerifyError> {
        let (config, reach) = (&self.verifier.config, &self.verifier.reach);
        let traj = p.timeline.trajectory();
        let end = traj.end_state()?;
        let t_s = traj.total_duration();
        let horizon = reach.steps as f64 * config.time_step;
        let dwell = (horizon - t_s - t_b).max(0.0) + 2.0 * config.time_step;
        let stop = stop_trajectory(&end.q, &end.qd, t_b, dwell)?;
        let mut full = traj.clone();
        full.append(&stop);
        let full = Timeline::new(full)?;
        // the prefix's joins, the join to the stop, the stop's own joins
        let mut joins = p.joins.clone();
        let seam = traj.pieces.len() - 1;
        joins.add(&self.verifier.model, &full, seam);
        let (slack, pulses) = joins.slack(reach);
        let env = self.request.envelopes(&slack, &pulses);
        let motion = p
            .motion
            .max(&motion_bounds(&full, seam + 1, self.verifier.model.dof()));
        let d = match self.verifier.sampled.disturbance(&motion, &env, Some(&p.w)) {
            Ok(d) => d,
            Err(_) => {
                let t = self.verifier.interval_times(p.k_stop).0;
                return Ok(Err((Run::failed(Reason::SamplingLimit, t), stop)));
            }
        };
        // the desired motion is still from the end of the braking piece on
        let t_still = full.start(full.trajectory().pieces.len() - 1).hi();
        let phases =
            p.w.iter()
                .zip(&d.w)
                .map(|(&before, &after)| InputPhases {
                    before,
                    after,
                    split: t_s,
                })
                .collect();
        let nu_noise = d
            .nu_noise
            .iter()
            .zip(&p.nu_noise)
            .map(|(a, b)| a.max(*b))
            .collect();
        Ok(Ok(StopPlan {
            full,
            stop,
            slack,
            pulses,
            phases,
            nu_noise,
            t_still,
        }))
    }

    /// Checks the planned stop `plan` from the end of the prefix on.
    fn check_stop(&mut self, p: &Prefix, plan: &StopPlan, want: Want) -> Result<Run, VerifyError> {
        let steps = self.verifier.reach.steps;
        let mut run = self.run(&plan.track(), p.k_stop, steps, want)?;
        if run.violation.is_none() && run.stationary_time.is_none() {
            let t = self.verifier.interval_times(steps - 1).0;
            run.violation = Some((Reason::NoStop, t));
        }
        Ok(run)
    }

    /// The stop with the longest braking time `t_b`, which usually stops in
    /// time: [`Longest::Final`] when it does (its check in full, with
    /// `want`), else [`Longest::Fails`] with the start of its first
    /// violating interval. Without sets, its torques are checked only once
    /// it is known to stop in time: most stops that fail do so by collision,
    /// and their torques are never needed. The outcome is that of checking
    /// it with torques at once: the same spans when no torque fails, and a
    /// check in full when one does.
    fn longest_stop(&mut self, p: &Prefix, t_b: f64, want: Want) -> Result<Longest, VerifyError> {
        let plan = if want.sets {
            None
        } else {
            match self.plan_stop(p, t_b)? {
                Ok(plan) => Some(plan),
                Err((run, _)) => return Ok(Longest::fails(&run)),
            }
        };
        if let Some(plan) = &plan {
            let mut run = self.check_stop(p, plan, Want::KEEP)?;
            if run.violation.is_some() {
                return Ok(Longest::fails(&run));
            }
            if self.kept_torques(&plan.track(), &mut run)? {
                return Ok(Longest::Final(run, plan.stop.clone()));
            }
        }
        // with sets, or a torque failed: the check in full
        let (full, stop) = match plan {
            Some(plan) => (self.check_stop(p, &plan, want)?, plan.stop),
            None => self.stop_run(p, t_b, want)?,
        };
        Ok(match full.violation {
            None => Longest::Final(full, stop),
            // torques failed first: does it stop in time at all? (known when
            // the check without torques ran: it did)
            Some((Reason::TorqueLimit, _)) => {
                let late = match want.sets {
                    true => self.stop_run(p, t_b, Want::QUICK)?.0.violation,
                    false => None,
                };
                match late {
                    None => Longest::Final(full, stop),
                    Some((_, t)) => Longest::Fails(t),
                }
            }
            Some(_) => Longest::fails(&full),
        })
    }

    /// The stop after the prefix `p` as the braking search chooses it
    /// (Fig. 4), checked in full with `want`: its run, braking time (s) and
    /// trajectory. The longest braking time first; below it, the search with
    /// probes ([`search_braking`]); when no time on the grid stops in time,
    /// the shortest tried.
    pub(super) fn choose_stop(
        &mut self,
        p: &Prefix,
        want: Want,
    ) -> Result<(Run, f64, Trajectory), VerifyError> {
        let grid = &self.verifier.braking;
        let last = grid.len() - 1;
        let t_fail = match self.longest_stop(p, grid[last], want)? {
            // safe, or it stops in time but its torques exceed the
            // limits: shorter stops brake harder (Fig. 4), unsafe
            Longest::Final(full, stop) => return Ok((full, grid[last], stop)),
            Longest::Fails(t) => t,
        };
        let probe = Want::probe(want.sets);
        let t_s = p.timeline.trajectory().total_duration();
        let mut probes = Probes::default();
        let chosen = search_braking(grid, t_s, t_fail, |i| {
            self.probe_stop(p, i, probe, &mut probes)
        })?;
        let Some(chosen) = chosen else {
            // no braking time on the grid stops in time: report the shortest
            // tried (the longest, in full, when the grid has one time)
            return Ok(match probes.failed {
                Some((run, stop, t_b)) => (run, t_b, stop),
                None => {
                    let (run, stop) = self.stop_run(p, grid[last], want)?;
                    (run, grid[last], stop)
                }
            });
        };
        let (tail, stop) = self.chosen_in_full(p, chosen, probes.in_time, probe, want)?;
        Ok((tail, grid[chosen], stop))
    }

    /// One probe of the braking search: the stop with the braking time of
    /// grid index `i`, planned and checked with `probe`; its failure or its
    /// success recorded in `probes`.
    fn probe_stop(
        &mut self,
        p: &Prefix,
        i: usize,
        probe: Want,
        probes: &mut Probes,
    ) -> Result<ProbeOutcome, VerifyError> {
        let t_b = self.verifier.braking[i];
        let plan = match self.plan_stop(p, t_b)? {
            Ok(plan) => plan,
            Err((run, stop)) => {
                let t = run.violation.map(|(_, t)| t);
                probes.failed = Some((run, stop, t_b));
                return Ok(t);
            }
        };
        let run = self.check_stop(p, &plan, probe)?;
        Ok(match run.violation {
            None => {
                probes.in_time = Some((i, plan, run));
                None
            }
            Some((_, t)) => {
                probes.failed = Some((run, plan.stop, t_b));
                Some(t)
            }
        })
    }

    /// The chosen stop (grid index `chosen`) in full: its plan kept from the
    /// probe (`in_time`, checked with `probe`), and the torques of the
    /// probe's spans — the same result as checking it again with torques (the
    /// same spans when no torque fails; checked again in full with `want`
    /// when one does, or with sets).
    fn chosen_in_full(
        &mut self,
        p: &Prefix,
        chosen: usize,
        in_time: Option<(usize, StopPlan, Run)>,
        probe: Want,
        want: Want,
    ) -> Result<(Run, Trajectory), VerifyError> {
        Ok(match in_time {
            Some((i, plan, mut run)) if i == chosen => {
                if probe.keep && self.kept_torques(&plan.track(), &mut run)? {
                    (run, plan.stop)
                } else {
                    (self.check_stop(p, &plan, want)?, plan.stop)
                }
            }
            _ => self.stop_run(p, self.verifier.braking[chosen], want)?,
        })
    }
}

#[cfg(test)]
mod tests;
