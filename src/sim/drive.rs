//! The low-level controller as a drive runs it (paper Sec. III, eq. 3–4; the
//! verifier's assumptions 2 and 3 in `docs/design.md` §7): every minor cycle
//! `T_s` it measures the state (encoder quantisation plus noise, inside
//! `controller.measurement_error`), evaluates the computed-torque law
//!
//! ```text
//! τ = H(q̃) ν + C(q̃, q̃̇) q̃̇ + g(q̃),   ν = q̈_des + Kp e + Kv ė + Ki ∫e,   e = q_des − q̃
//! ```
//!
//! with its own (nominal) model at the measured state `q̃`, and holds `τ` until
//! the next sample. PID integrates the measured error by the rectangle rule.
//! A sample at a join of the desired trajectory (within 1 ns) takes the new
//! piece; beyond the desired trajectory's end the drive holds its end state.

use std::sync::Arc;

use super::rng::Rng;
use crate::robot::{Data, RobotModel, StateUncertainty, rnea};
use crate::trajectory::{JointState, Trajectory};

/// How the measurement error behaves inside its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Noise {
    /// No noise (quantisation only, if any).
    None,
    /// Uniform in the box, fresh every sample.
    Uniform,
    /// A corner of the box, fresh every sample.
    Corners,
    /// Against the tracking error: the measurement reads the error smaller.
    Adversarial,
}

/// Why a sensor cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorError {
    /// The quantisation alone exceeds the measurement-error bound.
    #[error(
        "encoder resolution {quantum} rad of joint {joint} errs by up to {half} rad, more than the measurement error {bound} rad"
    )]
    Resolution {
        /// Joint index.
        joint: usize,
        /// The encoder's step, rad.
        quantum: f64,
        /// Half of it, rad.
        half: f64,
        /// The bound, rad.
        bound: f64,
    },
    /// A vector has the wrong length.
    #[error("{field}: expected {expected} values, got {got}")]
    Length {
        /// The field.
        field: &'static str,
        /// Joints.
        expected: usize,
        /// Given.
        got: usize,
    },
}

/// The drive's encoders and velocity estimate: the measured state differs from
/// the true one by at most `bound` per joint.
#[derive(Clone, Debug)]
pub struct Sensor {
    noise: Noise,
    /// Encoder step per joint, rad (0: none).
    quantum: Vec<f64>,
    bound: StateUncertainty,
}

impl Sensor {
    /// A sensor with error at most `bound`: positions rounded to multiples of
    /// `quantum` (rad per joint; 0 = no quantisation), then `noise` of at most
    /// `bound.q − quantum/2` (positions) and `bound.qd` (velocities).
    pub fn new(
        noise: Noise,
        quantum: Vec<f64>,
        bound: StateUncertainty,
    ) -> Result<Self, SensorError> {
        let n = bound.q.len();
        for (field, got) in [("quantum", quantum.len()), ("bound.qd", bound.qd.len())] {
            if got != n {
                return Err(SensorError::Length {
                    field,
                    expected: n,
                    got,
                });
            }
        }
        for (j, (&s, &b)) in quantum.iter().zip(&bound.q).enumerate() {
            if s / 2.0 > b {
                return Err(SensorError::Resolution {
                    joint: j,
                    quantum: s,
                    half: s / 2.0,
                    bound: b,
                });
            }
        }
        Ok(Sensor {
            noise,
            quantum,
            bound,
        })
    }

    /// Exact measurements.
    pub fn exact(joints: usize) -> Self {
        Sensor {
            noise: Noise::None,
            quantum: vec![0.0; joints],
            bound: StateUncertainty {
                q: vec![0.0; joints],
                qd: vec![0.0; joints],
            },
        }
    }

    /// The bound on the measurement error.
    pub fn bound(&self) -> &StateUncertainty {
        &self.bound
    }

    /// Measures the true `(q, qd)` into `(qm, qdm)`; `desired` is the drive's
    /// desired state at this sample (used by [`Noise::Adversarial`]).
    pub fn measure(
        &self,
        q: &[f64],
        qd: &[f64],
        desired: &JointState,
        rng: &mut Rng,
        qm: &mut [f64],
        qdm: &mut [f64],
    ) {
        for j in 0..q.len() {
            let step = self.quantum[j];
            let base = if step > 0.0 {
                (q[j] / step).round() * step
            } else {
                q[j]
            };
            // what noise may add on top of the quantisation error
            let eq = (self.bound.q[j] - step / 2.0).max(0.0);
            let ev = self.bound.qd[j];
            let (a, b) = match self.noise {
                Noise::None => (0.0, 0.0),
                Noise::Uniform => (rng.uniform(-eq, eq), rng.uniform(-ev, ev)),
                Noise::Corners => (eq * rng.sign(), ev * rng.sign()),
                Noise::Adversarial => {
                    let e = desired.q[j] - q[j];
                    let ed = desired.qd[j] - qd[j];
                    (eq * e.signum(), ev * ed.signum())
                }
            };
            qm[j] = base + a;
            qdm[j] = qd[j] + b;
        }
    }
}

/// The desired state of `traj` at `t` (s after its start), from the piece that
/// starts at or before `t`: a sample at a join (within 1e-9 s) takes the new
/// piece (`old`: the piece that ends there, for a drive that breaks the
/// contract). Before the start and after the end the nearest end's state.
pub fn desired_at(traj: &Trajectory, t: f64, old: bool) -> JointState {
    let mut start = 0.0;
    let last = traj.pieces.len().saturating_sub(1);
    for (i, p) in traj.pieces.iter().enumerate() {
        let end = start + p.duration;
        let at_join = (t - end).abs() < 1e-9;
        if i == last || t < end - 1e-9 || (at_join && old) {
            let tau = (t - start).clamp(0.0, p.duration);
            return p.state_at(tau);
        }
        start = end;
    }
    JointState::at_rest(&[])
}

/// The drive: computed torque from its nominal model, sampled and held.
#[derive(Clone, Debug)]
pub struct Drive {
    model: Arc<RobotModel>,
    data: Data<f64>,
    sensor: Sensor,
    desired: Trajectory,
    /// Absolute time (s) at which `desired` starts.
    start: f64,
    integral: Vec<f64>,
    /// The integral the last sample's law used.
    integral_used: Vec<f64>,
    tau: Vec<f64>,
    qm: Vec<f64>,
    qdm: Vec<f64>,
    err: Vec<f64>,
    /// Velocity by backward difference of the measured positions (instead
    /// of measured within the sensor's bound); the last sample's position.
    estimator: Option<BackwardDifference>,
}

/// A velocity estimate `(q̃_i − q̃_{i−1}) / T_s` from the measured positions:
/// what many drives compute, with an error the sensor's velocity bound does
/// not describe (quantisation over `T_s`, and a lag of about `T_s·|q̈|/2`).
#[derive(Clone, Debug)]
struct BackwardDifference {
    /// The position measured at the previous sample, rad.
    previous: Option<Vec<f64>>,
}

/// Whether the robot file says the drive estimates its velocity.
fn model_estimates_velocity(model: &RobotModel) -> bool {
    model.controller.measurement.velocity == crate::robot::VelocityEstimate::BackwardDifference
}

impl Drive {
    /// A drive computing with `model` (its `controller` gives gains,
    /// `sample_time` and how the velocity is measured: a
    /// `backward_difference` drive estimates it, [`Drive::estimating_velocity`]),
    /// measuring with `sensor`, executing `desired` from the absolute time
    /// `start` (s); its integrator starts at zero.
    pub fn new(model: Arc<RobotModel>, sensor: Sensor, desired: Trajectory, start: f64) -> Self {
        let n = model.dof();
        let estimates = model_estimates_velocity(&model);
        Drive {
            data: Data::new(&model),
            model,
            sensor,
            desired,
            start,
            integral: vec![0.0; n],
            integral_used: vec![0.0; n],
            tau: vec![0.0; n],
            qm: vec![0.0; n],
            qdm: vec![0.0; n],
            err: vec![0.0; n],
            estimator: estimates.then_some(BackwardDifference { previous: None }),
        }
    }

    /// The drive estimates its velocity by backward difference of the
    /// measured positions (a drive the verifier is not told about: the
    /// mutation checks of the Monte Carlo). At the first sample, with no
    /// earlier one, the previous position is taken as `q̃ − T_s q̇`.
    pub fn estimating_velocity(mut self) -> Self {
        self.estimator = Some(BackwardDifference { previous: None });
        self
    }

    /// Whether the velocity the law sees is a backward difference of the
    /// measured positions (rather than measured within the sensor's bound).
    pub fn estimates_velocity(&self) -> bool {
        self.estimator.is_some()
    }

    /// The drive's model (gains, sample time, limits).
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// Sets the integrator `∫e` (rad·s per joint).
    pub fn set_integral(&mut self, z: &[f64]) {
        self.integral.copy_from_slice(z);
    }

    /// Replaces the desired trajectory: `desired` starts at absolute time
    /// `start` (s). Samples at or after `start` follow it.
    pub fn command(&mut self, desired: Trajectory, start: f64) {
        self.desired = desired;
        self.start = start;
    }

    /// The desired trajectory being executed and its absolute start (s).
    pub fn desired(&self) -> (&Trajectory, f64) {
        (&self.desired, self.start)
    }

    /// The desired state at absolute time `t` (s).
    pub fn desired_state(&self, t: f64) -> JointState {
        desired_at(&self.desired, t - self.start, false)
    }

    /// One sample at absolute time `t` (s) of the true state `(q, qd)`:
    /// measures, evaluates the law, holds the torque (returned, N·m) and
    /// integrates the measured error.
    pub fn sample(&mut self, t: f64, q: &[f64], qd: &[f64], rng: &mut Rng) -> &[f64] {
        let s = self.desired_state(t);
        self.sensor
            .measure(q, qd, &s, rng, &mut self.qm, &mut self.qdm);
        if let Some(estimator) = &mut self.estimator {
            let ts = self.model.controller.sample_time;
            let previous = estimator
                .previous
                .get_or_insert_with(|| (0..q.len()).map(|j| self.qm[j] - ts * qd[j]).collect());
            for ((v, &now), before) in self.qdm.iter_mut().zip(&self.qm).zip(previous.iter()) {
                *v = (now - before) / ts;
            }
            previous.copy_from_slice(&self.qm);
        }
        self.integral_used.copy_from_slice(&self.integral);
        let (qm, qdm) = (self.qm.clone(), self.qdm.clone());
        let z = self.integral.clone();
        let mut tau = std::mem::take(&mut self.tau);
        self.law(&s, &qm, &qdm, &z, &mut tau);
        self.tau = tau;
        let ts = self.model.controller.sample_time;
        for j in 0..q.len() {
            self.integral[j] += ts * self.err[j];
        }
        &self.tau
    }

    /// The law at desired state `s` and measured state `(qm, qdm)` with
    /// integral `z`, into `tau` (N·m); the measured error is kept for the
    /// integrator.
    pub fn law(&mut self, s: &JointState, qm: &[f64], qdm: &[f64], z: &[f64], tau: &mut [f64]) {
        let ctl = &self.model.controller;
        let n = qm.len();
        let mut nu = vec![0.0; n];
        for j in 0..n {
            self.err[j] = s.q[j] - qm[j];
            nu[j] = s.qdd[j]
                + ctl.kp[j] * self.err[j]
                + ctl.kv[j] * (s.qd[j] - qdm[j])
                + ctl.ki[j] * z[j];
        }
        rnea(&self.model, &mut self.data, qm, qdm, &nu, tau);
    }

    /// The torque held now, N·m.
    pub fn torque(&self) -> &[f64] {
        &self.tau
    }

    /// The state the last sample measured: `(q̃, q̃̇)`.
    pub fn measured(&self) -> (&[f64], &[f64]) {
        (&self.qm, &self.qdm)
    }

    /// The integral `∫e` the last sample's law used (what a verify request's
    /// `state.integral` must carry for that sample), rad·s.
    pub fn integral_used(&self) -> &[f64] {
        &self.integral_used
    }

    /// The integrator now (after the last sample's update), rad·s.
    pub fn integral(&self) -> &[f64] {
        &self.integral
    }

    /// The sensor.
    pub fn sensor(&self) -> &Sensor {
        &self.sensor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::rest_to_rest;

    fn bound() -> StateUncertainty {
        StateUncertainty {
            q: vec![1e-5; 6],
            qd: vec![1e-4; 6],
        }
    }

    #[test]
    fn measurements_stay_inside_the_bound_and_are_quantised() {
        let desired = JointState::at_rest(&[0.1; 6]);
        let mut rng = Rng::new(11);
        for noise in [
            Noise::None,
            Noise::Uniform,
            Noise::Corners,
            Noise::Adversarial,
        ] {
            let sensor = Sensor::new(noise, vec![1e-5; 6], bound()).unwrap();
            let (mut qm, mut qdm) = ([0.0; 6], [0.0; 6]);
            for _ in 0..1000 {
                let q: Vec<f64> = (0..6).map(|_| rng.uniform(-3.0, 3.0)).collect();
                let qd: Vec<f64> = (0..6).map(|_| rng.uniform(-1.5, 1.5)).collect();
                sensor.measure(&q, &qd, &desired, &mut rng, &mut qm, &mut qdm);
                for j in 0..6 {
                    assert!((qm[j] - q[j]).abs() <= 1e-5 * (1.0 + 1e-9), "{noise:?}");
                    assert!((qdm[j] - qd[j]).abs() <= 1e-4 * (1.0 + 1e-9), "{noise:?}");
                }
            }
            if noise == Noise::None {
                let r = qm[0] / 1e-5;
                assert!((r - r.round()).abs() < 1e-6, "quantised: {r}");
            }
        }
        let coarse = Sensor::new(Noise::None, vec![3e-5; 6], bound());
        assert!(matches!(
            coarse,
            Err(SensorError::Resolution { joint: 0, .. })
        ));
    }

    #[test]
    fn an_estimating_drive_differences_its_quantised_positions() {
        let model = Arc::new(RobotModel::puma560());
        let ts = model.controller.sample_time;
        let traj = rest_to_rest(&[0.0; 6], &[0.3; 6], 1.0).unwrap();
        let sensor = Sensor::new(Noise::None, vec![2e-5; 6], bound()).unwrap();
        let mut drive = Drive::new(model, sensor, traj, 0.0).estimating_velocity();
        let mut rng = Rng::new(3);
        let qd = [0.1, -0.2, 0.05, 0.0, 0.3, -0.1];
        let mut previous: Option<Vec<f64>> = None;
        for i in 0..5 {
            // the true robot moving at constant speed
            let q: Vec<f64> = qd.iter().map(|v| 0.2 + v * ts * i as f64).collect();
            drive.sample(ts * i as f64, &q, &qd, &mut rng);
            let (qm, qdm) = drive.measured();
            for j in 0..6 {
                let r = qm[j] / 2e-5;
                assert!((r - r.round()).abs() < 1e-6, "quantised: {r}");
                if let Some(p) = &previous {
                    assert_eq!(qdm[j], (qm[j] - p[j]) / ts, "sample {i}, joint {j}");
                }
                // within the quantisation over the sample time of the truth
                assert!(
                    (qdm[j] - qd[j]).abs() <= 2e-5 / ts * (1.0 + 1e-9),
                    "{i} {j}"
                );
            }
            previous = Some(qm.to_vec());
        }
    }

    #[test]
    fn the_held_torque_changes_only_at_samples_and_tracks_the_desired_motion() {
        let model = Arc::new(RobotModel::puma560());
        let traj = rest_to_rest(&[0.0; 6], &[0.3, -0.2, 0.4, 0.5, -0.3, 0.2], 1.0).unwrap();
        let mut drive = Drive::new(model.clone(), Sensor::exact(6), traj.clone(), 0.0);
        let mut plant = super::super::Plant::new(model.clone(), &[0.0; 6], &[0.0; 6]);
        let mut rng = Rng::new(1);
        let ts = model.controller.sample_time;
        let h = ts / 8.0;
        let mut t = 0.0;
        let mut worst: f64 = 0.0;
        for k in 0..(1.2 / h).round() as usize {
            if k % 8 == 0 {
                drive.sample(t, &plant.q.clone(), &plant.qd.clone(), &mut rng);
            }
            let tau = drive.torque().to_vec();
            plant.step_held(h, &tau).unwrap();
            t += h;
            let s = drive.desired_state(t);
            for j in 0..6 {
                worst = worst.max((s.q[j] - plant.q[j]).abs());
            }
        }
        // exact model, no disturbance: only the sampling separates the plant
        // from the desired motion
        assert!(worst < 1e-3, "tracking error {worst}");
        let end = traj.end_state().unwrap();
        assert!(
            plant
                .q
                .iter()
                .zip(&end.q)
                .all(|(a, b)| (a - b).abs() < 1e-4)
        );
    }
}
