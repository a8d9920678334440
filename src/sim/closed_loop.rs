//! The minor-cycle loop of the simulated cell, written once: the true plant
//! ([`Plant`]) under the drive's computed torque ([`Drive`]), sampled from a
//! noisy measurement and held, plus a disturbance torque inside `τ_ME`
//! ([`DisturbanceSource`]) — the drive's S1–S5 of `docs/maths.md` §3.1 (paper
//! eq. 1, 3–4; the verifier's assumptions 1–3 in `docs/design.md` §7). The
//! Monte Carlo soundness tests (`tests/common/plant.rs`) and the simulator
//! (`reachguard-sim`'s cell) both run it; they differ only in the
//! [`Schedule`] and the [`Randomness`] they give it:
//!
//! * **paced** (the simulator): the cell controller calls
//!   [`ClosedLoop::sample`] at each sample — it commands the drive before the
//!   first sample of each major cycle, whose measurement is the request's
//!   state — and [`ClosedLoop::step_minor`] from it; a minor cycle is a fixed
//!   number of equal RK4 steps; the brakes can hold the arm (the watchdog's
//!   category 1 stop);
//! * **clocked** (the tests): the drive samples on its own clock every `T_s`
//!   from time 0, steps lie on an absolute grid and end at every sample, and
//!   [`ClosedLoop::run`] runs the whole desired trajectory; `T_s = 0` is the
//!   paper's continuous law, evaluated at every RK4 stage (`docs/maths.md`
//!   §3.6).
//!
//! Within a step the right-hand side is smooth: the held torque changes only
//! at samples and the disturbance is held over a step (a zero-order-hold
//! input, still anywhere in `τ_ME`; the state-dependent kinds are decided from
//! the state at the step's start).

use std::collections::VecDeque;

use nalgebra::DMatrix;

use super::disturbance::{DisturbanceKind, DisturbanceSource};
use super::drive::{Drive, desired_at};
use super::plant::Plant;
use super::rng::Rng;
use crate::robot::{Data, DynamicsError, inertia_matrix};
use crate::trajectory::{JointState, Trajectory};

/// Times closer than this (s) count as equal when the clocked loop decides
/// whether a sample is due, a join is passed or the end is reached.
const TIME_TOLERANCE: f64 = 1e-12;

/// When a clocked drive samples and when it applies what it computed. A loop
/// starts on the robot file's drive ([`DriveTiming::stated`]: a sample at
/// `t = 0`, the request's `t_k`, and every `T_s` after, each torque applied
/// `controller.delay` samples after its own); [`ClosedLoop::with_timing`]
/// runs another — a drive the verifier has not been told about, what the
/// Monte Carlo's mutation checks run to show that the assumption matters
/// (issue #26).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveTiming {
    /// How long before `t = 0` the drive's last sample was, s, in
    /// `[0, T_s)`: its samples fall at `−phase + i·T_s`; the torque held from
    /// `0` to the first of them is computed from the state at `0` (the loop
    /// knows no earlier one).
    pub phase: f64,
    /// Whole samples between a measurement and the torque computed from it
    /// being applied; until `delay` samples have passed, the first torque
    /// computed is held.
    pub delay: usize,
}

impl DriveTiming {
    /// The timing the robot file states for `controller`: samples from
    /// `t = 0` (the loop's start is a sample), its `delay`.
    pub fn stated(controller: &crate::robot::Controller) -> Self {
        DriveTiming {
            phase: 0.0,
            delay: controller.delay as usize,
        }
    }
}

/// Which random streams feed the measurement noise and the disturbance.
#[derive(Clone, Debug)]
pub enum Randomness {
    /// One stream for both, drawn in time order (the Monte Carlo tests).
    Shared(Rng),
    /// A stream each, so that the disturbance does not change when the noise
    /// draws do (the simulator).
    Split {
        /// The measurement noise's.
        noise: Rng,
        /// The disturbance's (its random choices and switching times).
        disturbance: Rng,
    },
}

impl Randomness {
    fn noise(&mut self) -> &mut Rng {
        match self {
            Randomness::Shared(rng) => rng,
            Randomness::Split { noise, .. } => noise,
        }
    }

    fn disturbance(&mut self) -> &mut Rng {
        match self {
            Randomness::Shared(rng) => rng,
            Randomness::Split { disturbance, .. } => disturbance,
        }
    }
}

/// When the drive samples and where the plant's RK4 steps end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    /// The caller paces the samples ([`ClosedLoop::sample`]); a minor cycle
    /// is `substeps` RK4 steps of `T_s / substeps` from its sample, the
    /// disturbance's error velocity taken against the desired state at the
    /// sample (the simulator).
    Paced {
        /// RK4 steps per minor cycle (at least 1).
        substeps: usize,
    },
    /// The drive samples on its own clock, every `T_s` from time 0 (from
    /// `−phase` on a [`DriveTiming`]'s clock), at the end
    /// of the step that reaches the sample time (within 1e-12 s); `T_s = 0`
    /// evaluates the law at every RK4 stage. Steps end on the absolute grid of
    /// multiples of `grid`, at every sample, at every join of the desired
    /// trajectory for the continuous law (whose `q̈_des` jumps there; the held
    /// torque of a sampled law does not change at a join), and at `end`; the
    /// disturbance's error velocity is taken against the desired state at
    /// each step's start (the Monte Carlo tests).
    Clocked {
        /// The largest RK4 step, s.
        grid: f64,
        /// Where [`ClosedLoop::run`] stops, s.
        end: f64,
    },
}

/// A point the loop has reached: the end of a plant step, or the start of a
/// clocked run. The observer gets it together with the loop (the plant's
/// state, the drive, the torque held now).
#[derive(Clone, Debug)]
pub struct StepPoint {
    /// Time, s.
    pub t: f64,
    /// The length of the step that ended here, s (0 at a run's start).
    pub h: f64,
    /// The step ends its minor cycle (its sample, for a clocked loop, is
    /// already taken: the torque is the new one).
    pub closes_cycle: bool,
    /// The equivalent disturbance `d_eq` (N·m per joint, see
    /// [`Plant::equivalent_disturbance`]) at the start of the minor cycle's
    /// first step, when the loop measures it.
    pub equivalent_disturbance: Option<Vec<f64>>,
}

/// The closed loop of the simulated cell: plant, drive, disturbance and their
/// random streams, run minor cycle by minor cycle.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    plant: Plant,
    drive: Drive,
    disturbance: DisturbanceSource,
    randomness: Randomness,
    schedule: Schedule,
    /// Scratch of the drive's model (`H⁻¹` for the acceleration-worst
    /// disturbance, the equivalent disturbance).
    nominal: Data<f64>,
    /// The torque the drive applies now (N·m): held since the last sample, or
    /// the continuous law's value at the last point.
    torque: Vec<f64>,
    /// The disturbance of the current step, N·m.
    d: Vec<f64>,
    /// The continuous law's integral `∫e` (rad·s; Euler per step).
    continuous_integral: Vec<f64>,
    /// The clocked drive's next sample time, s.
    next_sample: f64,
    /// Measure the equivalent disturbance at each minor cycle's start.
    measure_model_error: bool,
    /// Power off, brakes holding: the arm does not move.
    braked: bool,
    /// When the drive samples and applies.
    timing: DriveTiming,
    /// The torques computed and not yet applied (a delayed drive), N·m.
    pending: VecDeque<Vec<f64>>,
}

impl ClosedLoop {
    /// The loop of `plant` under `drive` with a realisation of `disturbance`
    /// (within the drive's `controller.model_error`, its random choices drawn
    /// from the disturbance's stream of `randomness`), run on `schedule`.
    /// The continuous law's integral starts at the drive's.
    pub fn new(
        plant: Plant,
        drive: Drive,
        disturbance: DisturbanceKind,
        mut randomness: Randomness,
        schedule: Schedule,
    ) -> Self {
        let n = drive.model().dof();
        let timing = DriveTiming::stated(&drive.model().controller);
        let source = DisturbanceSource::new(
            disturbance,
            &drive.model().controller.model_error,
            randomness.disturbance(),
        );
        ClosedLoop {
            nominal: Data::new(drive.model()),
            continuous_integral: drive.integral().to_vec(),
            plant,
            drive,
            disturbance: source,
            randomness,
            schedule,
            torque: vec![0.0; n],
            d: vec![0.0; n],
            next_sample: 0.0,
            measure_model_error: false,
            braked: false,
            timing,
            pending: VecDeque::new(),
        }
    }

    /// The drive samples and applies on `timing` instead of the robot
    /// file's ([`DriveTiming::stated`]).
    ///
    /// # Panics
    /// If `timing.phase` is not in `[0, T_s)` or the law is continuous
    /// (`sample_time = 0`) while the timing is not the default.
    pub fn with_timing(mut self, timing: DriveTiming) -> Self {
        let ts = self.drive.model().controller.sample_time;
        assert!(
            timing == DriveTiming::default() || ts > 0.0,
            "a drive timing needs a sampled law"
        );
        assert!(
            timing.phase >= 0.0 && (timing.phase < ts || timing.phase == 0.0),
            "the sample phase {} s is not in [0, T_s = {ts} s)",
            timing.phase
        );
        self.timing = timing;
        self.next_sample = -timing.phase;
        self
    }

    /// Measures the equivalent disturbance at the start of every minor cycle
    /// ([`StepPoint::equivalent_disturbance`]): for a plant whose model is
    /// not the drive's.
    pub fn measuring_model_error(mut self) -> Self {
        self.measure_model_error = true;
        self
    }

    /// The true robot.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// When the drive samples and applies.
    pub fn timing(&self) -> DriveTiming {
        self.timing
    }

    /// The torque the drive applies now, N·m (held since the last sample; for
    /// the continuous law its value at the last point).
    pub fn torque(&self) -> &[f64] {
        &self.torque
    }

    /// Whether the brakes hold the arm.
    pub fn braked(&self) -> bool {
        self.braked
    }

    /// Engages (`true`) or releases the brakes: while engaged the drive is
    /// powered off and the arm does not move.
    pub fn set_brakes(&mut self, engaged: bool) {
        self.braked = engaged;
    }

    /// Hands the drive a new desired trajectory starting at absolute time
    /// `start` (s); samples from then on follow it.
    pub fn command(&mut self, desired: Trajectory, start: f64) {
        self.drive.command(desired, start);
    }

    /// The drive's sample at absolute time `t` (s): it measures the true
    /// state (noise from the noise stream), evaluates its law and holds the
    /// torque. For the continuous law (`T_s = 0`), the law's value at `t`.
    pub fn sample(&mut self, t: f64) {
        let (q, qd) = (self.plant.q.clone(), self.plant.qd.clone());
        if self.drive.model().controller.sample_time == 0.0 {
            let mut torque = std::mem::take(&mut self.torque);
            continuous_law(
                &mut self.drive,
                self.randomness.noise(),
                &self.continuous_integral,
                (t, false),
                (&q, &qd),
                &mut torque,
            );
            self.torque = torque;
        } else {
            self.drive.sample(t, &q, &qd, self.randomness.noise());
            self.apply_sampled();
        }
    }

    /// The torque the drive applies after a sample: the one it just computed,
    /// or, with a delay of `d` samples, the one computed `d` samples ago (the
    /// first one until then).
    fn apply_sampled(&mut self) {
        if self.timing.delay == 0 {
            self.torque.copy_from_slice(self.drive.torque());
            return;
        }
        self.pending.push_back(self.drive.torque().to_vec());
        if self.pending.len() > self.timing.delay {
            let applied = self.pending.pop_front().expect("a pending torque");
            self.torque.copy_from_slice(&applied);
        } else if self.pending.len() == 1 {
            self.torque.copy_from_slice(self.drive.torque());
        }
    }

    /// A clocked loop's whole run from time 0 to its `end`: the first sample,
    /// then minor cycles; `observe` sees the start and every step's end.
    ///
    /// # Panics
    /// On a paced loop (it has no clock of its own: its controller calls
    /// [`ClosedLoop::sample`] and [`ClosedLoop::step_minor`]).
    pub fn run(
        &mut self,
        mut observe: impl FnMut(&ClosedLoop, &StepPoint),
    ) -> Result<(), DynamicsError> {
        let Schedule::Clocked { end, .. } = self.schedule else {
            panic!("ClosedLoop::run needs a clocked schedule");
        };
        let mut t = 0.0;
        self.sample_when_due(t);
        let start = StepPoint {
            t,
            h: 0.0,
            closes_cycle: true,
            equivalent_disturbance: None,
        };
        observe(self, &start);
        while t < end - TIME_TOLERANCE {
            t = self.step_minor(t, &mut observe)?;
        }
        Ok(())
    }

    /// One minor cycle from its sample at `t_s` (s): the plant steps under
    /// the held torque plus the disturbance, `observe` called after each
    /// step. A clocked loop ends the cycle at the next sample (taken before
    /// the last step is observed) or at its end. Returns the time reached, s.
    pub fn step_minor(
        &mut self,
        t_s: f64,
        mut observe: impl FnMut(&ClosedLoop, &StepPoint),
    ) -> Result<f64, DynamicsError> {
        match self.schedule {
            Schedule::Paced { substeps } => self.step_paced(t_s, substeps, &mut observe),
            Schedule::Clocked { grid, end } => self.step_clocked(t_s, grid, end, &mut observe),
        }
    }

    /// A paced minor cycle: `substeps` equal steps from `t_s`.
    fn step_paced(
        &mut self,
        t_s: f64,
        substeps: usize,
        observe: &mut impl FnMut(&ClosedLoop, &StepPoint),
    ) -> Result<f64, DynamicsError> {
        let h = self.drive.model().controller.sample_time / substeps as f64;
        let desired = self.drive.desired_state(t_s);
        let mut reached = t_s;
        for step in 0..substeps {
            let t = t_s + step as f64 * h;
            let first = step == 0;
            let equivalent_disturbance = self.step(t, h, &desired, first)?;
            reached = t + h;
            let point = StepPoint {
                t: reached,
                h,
                closes_cycle: step + 1 == substeps,
                equivalent_disturbance,
            };
            observe(self, &point);
        }
        Ok(reached)
    }

    /// A clocked minor cycle: grid steps from `t_s` until a sample is due at
    /// a step's end (taken there) or the end is reached.
    fn step_clocked(
        &mut self,
        t_s: f64,
        grid: f64,
        end: f64,
        observe: &mut impl FnMut(&ClosedLoop, &StepPoint),
    ) -> Result<f64, DynamicsError> {
        let mut t = t_s;
        let mut first = true;
        loop {
            let t_next = self.next_step_end(t, grid, end);
            let h = t_next - t;
            let desired = self.drive.desired_state(t);
            let equivalent_disturbance = self.step(t, h, &desired, first)?;
            first = false;
            t = t_next;
            let sampled = self.sample_when_due(t);
            let closes_cycle = sampled || t >= end - TIME_TOLERANCE;
            let point = StepPoint {
                t,
                h,
                closes_cycle,
                equivalent_disturbance,
            };
            observe(self, &point);
            if closes_cycle {
                return Ok(t);
            }
        }
    }

    /// Where a clocked step from `t` ends: the next multiple of `grid`, the
    /// next sample (sampled law) or join (continuous law), or `end`.
    fn next_step_end(&self, t: f64, grid: f64, end: f64) -> f64 {
        let mut t_next = ((t / grid + 1e-9).floor() + 1.0) * grid;
        if self.drive.model().controller.sample_time > 0.0 {
            t_next = t_next.min(self.next_sample);
        } else if let Some(join) = self.next_join(t) {
            t_next = t_next.min(join);
        }
        t_next.min(end)
    }

    /// The first join of the desired trajectory after `t` (beyond the
    /// tolerance), absolute, s.
    fn next_join(&self, t: f64) -> Option<f64> {
        let (desired, start) = self.drive.desired();
        let mut acc = 0.0;
        for p in &desired.pieces {
            acc += p.duration;
            if start + acc > t + TIME_TOLERANCE {
                return Some(start + acc);
            }
        }
        None
    }

    /// The clocked drive's sample at `t` when one is due (the continuous law:
    /// always); whether it sampled.
    fn sample_when_due(&mut self, t: f64) -> bool {
        let ts = self.drive.model().controller.sample_time;
        if ts == 0.0 {
            self.sample(t);
            true
        } else if t >= self.next_sample - TIME_TOLERANCE {
            self.sample(t);
            self.next_sample += ts;
            true
        } else {
            false
        }
    }

    /// One plant step from `t` of `h` s: the disturbance advanced to `t` and
    /// taken against the error velocity from `desired`, then RK4 under the
    /// held torque plus it (the continuous law: evaluated at every stage), or
    /// the arm held still by the brakes. At a minor cycle's `first` step the
    /// equivalent disturbance is measured when asked for.
    fn step(
        &mut self,
        t: f64,
        h: f64,
        desired: &JointState,
        first: bool,
    ) -> Result<Option<Vec<f64>>, DynamicsError> {
        self.disturb(t, desired);
        let equivalent_disturbance = if first && self.measure_model_error {
            let model = self.drive.model();
            Some(self.plant.equivalent_disturbance(
                model,
                &mut self.nominal,
                &self.torque,
                &self.d,
            )?)
        } else {
            None
        };
        if self.braked {
            // power off, brakes holding: the arm does not move
            self.plant.qd.iter_mut().for_each(|v| *v = 0.0);
        } else if self.drive.model().controller.sample_time == 0.0 {
            self.step_continuous(t, h, desired)?;
        } else {
            // the torque is held: only the state moves
            let applied: Vec<f64> = self
                .torque
                .iter()
                .zip(&self.d)
                .map(|(a, b)| a + b)
                .collect();
            self.plant.step_held(h, &applied)?;
        }
        Ok(equivalent_disturbance)
    }

    /// The disturbance over the step from `t`: advanced to `t` (switching
    /// times), its value from the error velocity `q̇_des − q̇` against
    /// `desired` and, for the acceleration-worst kind, `H⁻¹` of the drive's
    /// model at the true `q`.
    fn disturb(&mut self, t: f64, desired: &JointState) {
        self.disturbance.advance(t, self.randomness.disturbance());
        let n = self.d.len();
        let ed: Vec<f64> = (0..n).map(|j| desired.qd[j] - self.plant.qd[j]).collect();
        let (model, data, q) = (self.drive.model(), &mut self.nominal, &self.plant.q);
        let hinv = || -> DMatrix<f64> {
            inertia_matrix(model, data, q)
                .try_inverse()
                .expect("SPD inertia")
        };
        self.disturbance.value(t, hinv, &ed, &mut self.d);
    }

    /// The continuous law's step: the law at every stage (its noise drawn per
    /// stage) plus the disturbance; the stages belong to the step's own
    /// piece: at a join that ends the step the last stage takes the old
    /// piece. Then the continuous integral of the error (Euler is enough
    /// here).
    fn step_continuous(
        &mut self,
        t: f64,
        h: f64,
        desired: &JointState,
    ) -> Result<(), DynamicsError> {
        let ClosedLoop {
            plant,
            drive,
            randomness,
            continuous_integral,
            d,
            ..
        } = self;
        plant.step_with(h, |off, q, qd, out| {
            let noise = randomness.noise();
            continuous_law(
                drive,
                noise,
                continuous_integral,
                (t + off, off == h),
                (q, qd),
                out,
            );
            for (o, dj) in out.iter_mut().zip(d.iter()) {
                *o += dj;
            }
        })?;
        for ((zj, want), got) in continuous_integral.iter_mut().zip(&desired.q).zip(&plant.q) {
            *zj += h * (want - got);
        }
        Ok(())
    }
}

/// The torque (N·m, into `tau`) of the continuous law at `at = (t, old)` —
/// absolute time, s, and whether a time at a join takes the piece that ends
/// there — and the true `state = (q, q̇)`, its measurement drawn afresh from
/// `noise`, with the integral `z` (rad·s).
fn continuous_law(
    drive: &mut Drive,
    noise: &mut Rng,
    z: &[f64],
    (t, old): (f64, bool),
    (q, qd): (&[f64], &[f64]),
    tau: &mut [f64],
) {
    let (desired, start) = drive.desired();
    let s = desired_at(desired, t - start, old);
    let n = q.len();
    let (mut qm, mut qdm) = (vec![0.0; n], vec![0.0; n]);
    drive.sensor().measure(q, qd, &s, noise, &mut qm, &mut qdm);
    drive.law(&s, &qm, &qdm, z, tau);
}

#[cfg(test)]
mod tests;
