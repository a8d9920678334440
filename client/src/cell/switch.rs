//! The switch of step 4 of the loop in `mod.rs` (paper Sec. II; `docs/design.md` §7,
//! assumption 10): at `t_next = t_k + Δ` the cell switches to the chosen
//! candidate followed by its verified stop — only if a safe answer with its
//! stop arrived in time — or the last verified path, which ends stationary,
//! goes on. The stops are counted here, once, by the cause the first choice
//! was refused for.

use reachguard::trajectory::Trajectory;

use super::ask::Decision;
use super::control::{Controller, CyclePlan, VerifiedPath};
use super::report::{CycleRecord, TrajectoryReport};
use crate::planner::at_rest;

impl Controller {
    /// The switch at `t_next` (s) after the cycle at `t_k` (s): the new
    /// verified path for the drive from `t_next`, or `None` when the last
    /// verified path goes on. Counts kept cycles and stops; with `trace`,
    /// records the cycle.
    pub(super) fn switch(
        &mut self,
        trace: bool,
        (t_k, t_next): (f64, f64),
        plan: CyclePlan,
        mut decision: Decision,
        report: &mut TrajectoryReport,
    ) -> Option<Trajectory> {
        let moving_on = !at_rest(&plan.end);
        let mut command = None;
        let mut clearance = None;
        let chosen_name = match decision.chosen.take() {
            Some((i, verdict)) => {
                let p = &plan.proposals[i];
                clearance = verdict.clearance;
                let Some(stop) = verdict.stop else {
                    // a safe verdict always carries its stop; without
                    // one nothing is switched to
                    report.kept += 1;
                    self.at = None;
                    return None;
                };
                let path = match &p.trajectory {
                    Some(t) => t.clone().then(stop),
                    None => stop,
                };
                command = Some(path.clone());
                self.verified = VerifiedPath {
                    path,
                    start: t_next,
                };
                if p.trajectory.is_none() {
                    if self.at.is_some() && report.cycles > 1 {
                        report.stop_only += 1;
                        let cause = decision.first_cause.clone().unwrap_or_default();
                        report.count_stop(moving_on, cause);
                    }
                    self.at = None;
                } else {
                    self.at = p.end;
                }
                p.name.clone()
            }
            None if plan.braking => "brake".into(),
            None => {
                report.kept += 1;
                if self.at.is_some() {
                    let cause = decision
                        .first_cause
                        .clone()
                        .unwrap_or_else(|| "none safe".into());
                    report.count_stop(moving_on, cause);
                }
                self.at = None;
                "keep".into()
            }
        };
        if trace {
            let speed = self.at.map_or(0.0, |p| p.speed);
            let record = cycle_record(t_k, (chosen_name, speed, clearance), &plan, &decision);
            report.cycle_trace.push(record);
        }
        command
    }
}

/// The trace's record of the cycle at `t_k` (s) that chose `(name, path
/// speed at its end, clearance)`.
fn cycle_record(
    t_k: f64,
    (chosen, speed, clearance): (String, f64, Option<f64>),
    plan: &CyclePlan,
    decision: &Decision,
) -> CycleRecord {
    let first = plan.proposals.first().map(|p| &p.name);
    CycleRecord {
        t: t_k,
        chosen,
        speed,
        service_us: decision.service_us,
        round_trip_us: decision.round_trip_us,
        clearance,
        first_refused: decision
            .refused
            .first()
            .filter(|(name, _)| Some(name) == first)
            .map(|(_, r)| r.clone()),
        since_interrupted: plan.since.first().copied().flatten(),
    }
}
