//! One trajectory of the closed loop, major cycle by major cycle (paper
//! Sec. II, Fig. 2–3; `docs/design.md` §6): every `t_k` the cell controller
//! plans (steps 1–3: the committed motion handed to the drive, the sample at
//! `t_k` as the request's state, the proposals), asks, lets the plant run
//! through the cycle (step 4) and switches at `t_k + Δ` (step 5).
//! [`drive_trajectory`] is the loop; the [`Cell`] holds its parts: the inputs
//! it never changes, the physical side, the controller and the report.

use super::ask::{self, Decision, Verify};
use super::control::{Controller, CyclePlan};
use super::error::CellError;
use super::physics::Physics;
use super::report::TrajectoryReport;
use super::spec::{CellSetup, TrajectorySpec};
use super::watchdog::Brakes;
use crate::faults::FaultHook;
use crate::link::Link;
use crate::planner::at_rest;

/// What one trajectory's loop reads and never changes.
#[derive(Clone, Copy)]
pub(super) struct Inputs<'s> {
    /// The set-up.
    pub(super) setup: &'s CellSetup<'s>,
    /// The trajectory.
    pub(super) spec: &'s TrajectorySpec,
}

/// The state of one trajectory's closed loop: the physical side (plant,
/// drive, disturbance, person, curtains, monitor), the cell controller's
/// (verified path, master, path state, watchdog) and the report it fills.
struct Cell<'s> {
    inputs: Inputs<'s>,
    physics: Physics,
    control: Controller,
    report: TrajectoryReport,
}

impl<'s> Cell<'s> {
    fn new(setup: &'s CellSetup<'s>, spec: &'s TrajectorySpec) -> Result<Self, CellError> {
        let inputs = Inputs { setup, spec };
        let physics = Physics::new(inputs)?;
        // the first verified path: the drive holding the start
        let held = physics.closed_loop.drive().desired().0.clone();
        Ok(Cell {
            inputs,
            control: Controller::new(inputs, held),
            physics,
            report: TrajectoryReport::starting(spec),
        })
    }

    /// Steps 1–3 at `t_k`: the committed motion handed to the drive as sent,
    /// the sample at `t_k` as the request's state, the master (replanned at
    /// rest) and the proposals.
    fn plan(&mut self, t_k: f64) -> Result<CyclePlan, CellError> {
        let inputs = self.inputs;
        let committed = self.control.commit(t_k, inputs.setup.run.cycle)?;
        let verified = &self.control.verified;
        self.physics
            .closed_loop
            .command(verified.path.clone(), verified.start);
        let measured = self.physics.sample_request(t_k);
        let end = committed.end_state()?;
        self.control
            .replan_at_rest(inputs, &end, &mut self.report)?;
        let braking = self.control.braking(&end);
        let proposals = self.control.proposals(inputs, &end, braking)?;
        let (human, since) = self.physics.human(inputs, t_k);
        Ok(CyclePlan {
            committed,
            end,
            measured,
            human,
            since,
            braking,
            proposals,
        })
    }

    /// Step 3c: asks the service (or nothing while braking) and tallies the
    /// answer; then the watchdog.
    fn ask(&mut self, t_k: f64, plan: &CyclePlan, link: &mut dyn Verify) -> Decision {
        let decision = ask::ask(self.inputs, t_k, plan, link, &mut self.report);
        let lp = &mut self.physics.closed_loop;
        let still = lp
            .plant()
            .qd
            .iter()
            .all(|v| v.abs() <= self.inputs.setup.stationary_speed);
        let brakes = self.control.watchdog.after_cycle(
            !plan.proposals.is_empty(),
            decision.late || decision.error.is_some(),
            lp.braked(),
            at_rest(&plan.end) && still,
        );
        match brakes {
            Brakes::Keep => {}
            Brakes::Release => lp.set_brakes(false),
            Brakes::Engage => {
                lp.set_brakes(true);
                self.report.cat1_stops += 1;
            }
        }
        decision
    }

    /// Step 4 (see [`Physics::run_cycle`]): `true` when the goal is reached.
    fn run_cycle(&mut self, t_k: f64) -> Result<bool, CellError> {
        let on_master = self.control.master.is_some();
        self.physics
            .run_cycle(self.inputs, t_k, on_master, &mut self.report)
    }

    /// Step 5 (see [`Controller::switch`]): the drive gets the new verified
    /// path at `t_next`, if any.
    fn switch(&mut self, t_k: f64, t_next: f64, plan: CyclePlan, decision: Decision) {
        let trace = self.inputs.setup.trace;
        let report = &mut self.report;
        if let Some(path) = self
            .control
            .switch(trace, (t_k, t_next), plan, decision, report)
        {
            self.physics.closed_loop.command(path, t_next);
        }
    }

    fn finish(self) -> TrajectoryReport {
        let mut report = self.report;
        self.physics.finish(&mut report);
        report
    }
}

/// Drives one trajectory to its goal (or until it runs out of patience):
/// every major cycle plan, ask, run the plant, switch.
pub fn drive_trajectory(
    setup: &CellSetup<'_>,
    spec: &TrajectorySpec,
    link: &mut Link,
    faults: &mut dyn FaultHook,
) -> Result<TrajectoryReport, CellError> {
    let mut cell = Cell::new(setup, spec)?;
    cell.physics.observe(cell.inputs, 0.0, &mut cell.report);
    let limit = spec.duration * setup.patience_factor + setup.patience_s + spec.script.end();
    for k in 0.. {
        let t_k = cell.physics.cycle_start(k);
        if t_k > limit {
            break;
        }
        for e in faults.before_cycle(t_k, setup.run.cycle, link) {
            *cell.report.faults.entry(e.to_string()).or_default() += 1;
        }
        let plan = cell.plan(t_k)?;
        let decision = cell.ask(t_k, &plan, link);
        if cell.run_cycle(t_k)? {
            break;
        }
        cell.switch(t_k, cell.physics.cycle_start(k + 1), plan, decision);
    }
    Ok(cell.finish())
}
