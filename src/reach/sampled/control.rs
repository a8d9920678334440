//! The sampled-data controller model of one robot (`docs/maths.md` §3.1):
//! its sample time, measurement noise and gains, the paper's `W = H⁻¹ τ_ME`,
//! `|H⁻¹|` and the slopes of the inverse dynamics, set up once and shared.

use super::second_derivatives::second_derivatives_shared;
use super::slopes::DynamicsSlopes;
use crate::cells::JointDependence;
use crate::robot::{ControlLaw, RobotModel};

/// The sampled-data controller model of one robot: immutable, shared.
#[derive(Clone, Debug)]
pub struct SampledControl {
    /// Minor cycle `T_s`, s (0: the law is evaluated continuously).
    pub sample_time: f64,
    /// Feedback measurement error of the positions, rad (half-widths).
    pub eps_q: Vec<f64>,
    /// Feedback measurement error of the velocities, rad/s.
    pub eps_qd: Vec<f64>,
    pub(super) kp: Vec<f64>,
    pub(super) kv: Vec<f64>,
    pub(super) ki: Vec<f64>,
    /// The paper's `W = H⁻¹(Q_limits) τ_ME`, rad/s².
    pub(super) w_me: Vec<f64>,
    /// `hinv[j·n + k] ≥ |H⁻¹(q)_jk|` over the joint limits.
    pub(super) hinv: Vec<f64>,
    pub(super) slopes: DynamicsSlopes,
    /// The longest time an integral drift can accumulate, s (the horizon).
    pub(super) horizon: f64,
    /// Largest jump of `q_des` at a join a sample may see (the continuity
    /// tolerance), rad.
    pub(super) join_tolerance: f64,
    pub(super) pid: bool,
}

/// The margin of `q` around the joint limits the slopes hold over, rad: the
/// segment between the true state (strictly inside the limits: checked) and
/// the measured one stays within the limits widened by the noise, plus a
/// little for the rounding.
pub(super) fn slope_margin(model: &RobotModel) -> Vec<f64> {
    let c = &model.controller;
    c.measurement_error.q.iter().map(|&e| e + 1e-6).collect()
}

/// Whether the controller samples or measures with noise (then the slopes
/// of the inverse dynamics enter the bound).
fn noisy(model: &RobotModel) -> bool {
    let c = &model.controller;
    c.sample_time > 0.0
        || c.measurement_error
            .q
            .iter()
            .chain(&c.measurement_error.qd)
            .any(|&e| e > 0.0)
}

impl SampledControl {
    /// Computes ahead of [`SampledControl::new`] the part of its set-up that
    /// depends on the model alone — the second derivatives of `H` and `g`
    /// over the joint limits, by dual numbers over sub-boxes (≈ 0.5 s for the
    /// PUMA 560) — so a service can do it while it loads its cell table.
    /// `new` for an equal model then reuses the result (or waits for it if
    /// it is still being computed). Nothing to do for a model whose
    /// controller is neither sampled nor noisy.
    pub fn prepare(model: &RobotModel) {
        if noisy(model) {
            let dep = JointDependence::analyse(model);
            let gridded: Vec<usize> = (0..model.dof())
                .filter(|&j| dep.joints[j].needs_grid())
                .collect();
            second_derivatives_shared(model, &slope_margin(model), &gridded);
        }
    }

    /// The model for `model`'s controller with the paper's `w_me = H⁻¹ τ_ME`
    /// (rad/s² per joint), `hinv` (`n×n` row-major, `≥ |H⁻¹_jk|` over the
    /// joint limits), a cell table's slopes (see [`DynamicsSlopes::new`]), the
    /// horizon (s) and the join tolerance of the desired trajectories (rad).
    pub fn new(
        model: &RobotModel,
        w_me: Vec<f64>,
        hinv: Vec<f64>,
        table_slopes: Option<&(Vec<f64>, Vec<f64>)>,
        horizon: f64,
        join_tolerance: f64,
    ) -> Self {
        let n = model.dof();
        let c = &model.controller;
        let ts = c.sample_time;
        // the segment between the true state (strictly inside the limits:
        // checked) and the measured one stays within the limits widened by
        // the noise (plus a little for the rounding)
        let margin_q = slope_margin(model);
        let slopes = if noisy(model) {
            let mut s = DynamicsSlopes::new(
                model,
                &margin_q,
                table_slopes.map(|(h, g)| (h.as_slice(), g.as_slice())),
            );
            // with exact speeds evaluated continuously the friction
            // compensation sees the true sign: no Coulomb jump
            if ts == 0.0 && c.measurement_error.qd.iter().all(|&e| e == 0.0) {
                s.coulomb.iter_mut().for_each(|c| *c = 0.0);
            }
            s
        } else {
            DynamicsSlopes::zero(n)
        };
        SampledControl {
            sample_time: ts,
            eps_q: c.measurement_error.q.clone(),
            eps_qd: c.measurement_error.qd.clone(),
            kp: c.kp.clone(),
            kv: c.kv.clone(),
            ki: c.ki.clone(),
            w_me,
            hinv,

            slopes,
            horizon,
            join_tolerance,
            pid: c.law == ControlLaw::Pid,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.kp.len()
    }

    /// The slopes of the inverse dynamics in use.
    pub fn slopes(&self) -> &DynamicsSlopes {
        &self.slopes
    }

    /// The paper's `W = H⁻¹ τ_ME` (no sampling, no noise), rad/s².
    pub fn model_error_bound(&self) -> Vec<f64> {
        self.w_me.clone()
    }
}
