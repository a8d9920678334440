//! The cell's physical side of one trajectory (paper Sec. II–III;
//! `docs/design.md` §6–7): the closed loop of the true plant, the drive, the
//! disturbance and the noise ([`reachguard::sim::ClosedLoop`], paced by the
//! cell controller), the latched light curtains, and the monitor. Step 4 of
//! a major cycle — the plant runs through it, minor cycle by minor cycle — is
//! [`Physics::run_cycle`]; the sample at `t_k` that becomes the request's
//! state is [`Physics::sample_request`].

use std::sync::Arc;

use reachguard::robot::ControlLaw;
use reachguard::sim::{ClosedLoop, Drive, Plant, Randomness, Rng, Schedule, Sensor};
use reachguard::trajectory::{Piece, Trajectory};
use reachguard::verify::{Human, LightCurtain};

use super::error::CellError;
use super::monitor::Monitor;
use super::report::TrajectoryReport;
use super::trajectory::Inputs;
use crate::curtain::Curtain;
use crate::planner::at_rest;
use crate::scenario::Scenario;

/// How long the drive holds the start before the first verified path, s.
const HOLD_AT_START: f64 = 2.0;

/// The measured state a request carries: the drive's measurement `(q̃, q̃̇)`
/// at `t_k` and, for PID, the integral its law used there.
pub(super) struct Measured {
    /// `(q̃, q̃̇)`, rad and rad/s.
    pub(super) state: (Vec<f64>, Vec<f64>),
    /// `∫e`, rad·s (PID only).
    pub(super) integral: Option<Vec<f64>>,
    /// The time from the drive's last sample to `t_k`, s: stated (0, the
    /// cell samples its drive at `t_k`) when the robot file says the drive
    /// is not synchronised, absent otherwise.
    pub(super) sample_phase: Option<f64>,
}

/// The physical side: what moves, what senses the person, what watches.
pub(super) struct Physics {
    /// Plant, drive, disturbance and noise.
    pub(super) closed_loop: ClosedLoop,
    /// Drive samples per major cycle.
    per_cycle: usize,
    /// The light curtains with the cell's latch.
    curtains: Vec<Curtain>,
    /// The monitor of the true robot and person.
    monitor: Monitor,
}

impl Physics {
    /// The plant at rest at the trajectory's start, its drive holding it
    /// there; the disturbance and noise seeded from the trajectory's seed
    /// (and, with parametric error, the plant's masses and inertias).
    pub(super) fn new(inputs: Inputs<'_>) -> Result<Physics, CellError> {
        let Inputs { setup, spec } = inputs;
        let model = &setup.model;
        let scenario = setup.scenario;
        let run = setup.run;
        let n = model.dof();
        let ctl = &model.controller;
        let ts = ctl.sample_time;
        let per_cycle = (run.cycle / ts).round() as usize;
        if per_cycle == 0 || (per_cycle as f64 * ts - run.cycle).abs() > 1e-9 {
            return Err(CellError::Cycle {
                run: run.name.clone(),
                cycle: run.cycle,
                sample: ts,
            });
        }
        let substeps = ((ts / scenario.plant.step).round() as usize).max(1);
        let mut rng = Rng::new(spec.seed);
        let noise = rng.fork();
        let disturbance = rng.fork();
        let plant_model = if scenario.plant.parametric_error > 0.0 {
            Arc::new(reachguard::sim::perturbed(
                model,
                scenario.plant.parametric_error,
                &mut rng,
            ))
        } else {
            model.clone()
        };
        let sensor = Sensor::new(
            scenario.plant.noise,
            vec![scenario.plant.encoder_resolution; n],
            ctl.measurement_error.clone(),
        )?;
        let hold = Trajectory::single(Piece::constant(HOLD_AT_START, &spec.start)?);
        let mut closed_loop = ClosedLoop::new(
            Plant::new(plant_model, &spec.start, &vec![0.0; n]),
            Drive::new(model.clone(), sensor, hold, 0.0),
            scenario.plant.disturbance,
            Randomness::Split { noise, disturbance },
            Schedule::Paced { substeps },
        );
        if scenario.plant.parametric_error > 0.0 {
            closed_loop = closed_loop.measuring_model_error();
        }
        Ok(Physics {
            closed_loop,
            per_cycle,
            curtains: curtains(scenario),
            monitor: Monitor::new(model, scenario.cell.curtains[0].normal),
        })
    }

    /// `t_k` of cycle `k`, s.
    pub(super) fn cycle_start(&self, k: usize) -> f64 {
        (k * self.per_cycle) as f64 * self.closed_loop.drive().model().controller.sample_time
    }

    /// The monitor at time `t` (see [`Monitor::observe`]).
    pub(super) fn observe(&mut self, inputs: Inputs<'_>, t: f64, report: &mut TrajectoryReport) {
        let lp = &self.closed_loop;
        self.monitor
            .observe(inputs, lp, &mut self.curtains, t, report);
    }

    /// The drive's sample at `t_k` (after the committed motion was handed to
    /// it): its measurement is the request's state.
    pub(super) fn sample_request(&mut self, t_k: f64) -> Measured {
        self.closed_loop.sample(t_k);
        let drive = self.closed_loop.drive();
        let state = (drive.measured().0.to_vec(), drive.measured().1.to_vec());
        let integral = (drive.model().controller.law == ControlLaw::Pid)
            .then(|| drive.integral_used().to_vec());
        let sample_phase = (!drive.model().controller.synchronised).then_some(0.0);
        Measured {
            state,
            integral,
            sample_phase,
        }
    }

    /// The human as the latched curtains report it at `t_k` (paper eq. 7),
    /// and each curtain's time since its interruption.
    pub(super) fn human(&self, inputs: Inputs<'_>, t_k: f64) -> (Human, Vec<Option<f64>>) {
        let since: Vec<Option<f64>> = self
            .curtains
            .iter()
            .map(|c| c.since_interrupted(t_k))
            .collect();
        let cell = &inputs.setup.scenario.cell;
        let human = Human {
            light_curtains: self
                .curtains
                .iter()
                .zip(&since)
                .map(|(c, s)| LightCurtain {
                    normal: c.normal,
                    offset: c.offset,
                    since_interrupted: *s,
                })
                .collect(),
            v_max: Some(cell.v_max),
            response_time: Some(cell.response_time),
        };
        (human, since)
    }

    /// Step 4: the plant runs from `t_k` through one major cycle under the
    /// drive, one minor cycle per drive sample (the first sample, at `t_k`,
    /// was the request's). Returns `true` when the desired motion reached
    /// the goal while `on_master` (the trajectory is done; its duration is
    /// recorded).
    pub(super) fn run_cycle(
        &mut self,
        inputs: Inputs<'_>,
        t_k: f64,
        on_master: bool,
        report: &mut TrajectoryReport,
    ) -> Result<bool, CellError> {
        let model = inputs.setup.model.clone();
        let ts = model.controller.sample_time;
        for i in 0..self.per_cycle {
            let t_s = t_k + i as f64 * ts;
            if i > 0 {
                self.closed_loop.sample(t_s);
            }
            let desired = self.closed_loop.drive().desired_state(t_s);
            if on_master
                && at_rest(&desired)
                && desired
                    .q
                    .iter()
                    .zip(&inputs.spec.goal)
                    .all(|(a, b)| (a - b).abs() <= 1e-9)
            {
                report.duration = Some(t_s);
                return Ok(true);
            }
            let tau = self.closed_loop.torque();
            for (j, l) in model.links.iter().enumerate() {
                report.max_torque_share =
                    report.max_torque_share.max(tau[j].abs() / l.limits.tau_max);
            }
            let Physics {
                closed_loop,
                curtains,
                monitor,
                ..
            } = self;
            closed_loop.step_minor(t_s, |lp, point| {
                monitor.after_step(inputs, lp, curtains, point, report);
            })?;
        }
        Ok(false)
    }

    /// The curtains' interruptions and resets into the report.
    pub(super) fn finish(&self, report: &mut TrajectoryReport) {
        report.interruptions = self.curtains.iter().map(|c| c.interruptions).sum();
        report.resets = self.curtains.iter().map(|c| c.resets).sum();
    }
}

/// The scenario's light curtains, none interrupted yet.
fn curtains(scenario: &Scenario) -> Vec<Curtain> {
    scenario
        .cell
        .curtains
        .iter()
        .map(|c| {
            Curtain::new(
                c.normal,
                c.offset,
                scenario.cell.response_time,
                scenario.cell.reset_after,
            )
        })
        .collect()
}
