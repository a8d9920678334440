//! Simulation of the true nonlinear plant: classic fourth-order Runge–Kutta
//! on `ẋ = (q̇, H⁻¹(τ − C q̇ − F − g))` with a torque law evaluated at every
//! stage (a continuous-time controller, as the Monte Carlo soundness tests need).

use super::data::Data;
use super::dynamics::{DynamicsError, forward_dynamics};
use super::model::RobotModel;

/// A torque law `τ(t, q, q̇)`: writes the motor torques (N·m) into the last slice.
pub trait TorqueLaw {
    /// The torque at time `t` (s) and state `q` (rad), `qd` (rad/s).
    fn torque(&mut self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]);
}

impl<F: FnMut(f64, &[f64], &[f64], &mut [f64])> TorqueLaw for F {
    fn torque(&mut self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        self(t, q, qd, tau)
    }
}

/// One RK4 step of length `h` (s) from time `t`, updating `q`, `qd` in place.
pub fn rk4_step<L: TorqueLaw>(
    model: &RobotModel,
    data: &mut Data<f64>,
    law: &mut L,
    t: f64,
    h: f64,
    q: &mut [f64],
    qd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.dof();
    let mut tau = vec![0.0; n];
    let mut eval = |tt: f64, qq: &[f64], vv: &[f64], data: &mut Data<f64>| {
        law.torque(tt, qq, vv, &mut tau);
        forward_dynamics(model, data, qq, vv, &tau).map(|a| a.as_slice().to_vec())
    };
    let stage = |base: &[f64], slope: &[f64], k: f64| -> Vec<f64> {
        base.iter().zip(slope).map(|(b, s)| b + k * s).collect()
    };
    let (q0, v0) = (q.to_vec(), qd.to_vec());
    let a1 = eval(t, &q0, &v0, data)?;
    let (q1, v1) = (stage(&q0, &v0, 0.5 * h), stage(&v0, &a1, 0.5 * h));
    let a2 = eval(t + 0.5 * h, &q1, &v1, data)?;
    let (q2, v2) = (stage(&q0, &v1, 0.5 * h), stage(&v0, &a2, 0.5 * h));
    let a3 = eval(t + 0.5 * h, &q2, &v2, data)?;
    let (q3, v3) = (stage(&q0, &v2, h), stage(&v0, &a3, h));
    let a4 = eval(t + h, &q3, &v3, data)?;
    for i in 0..n {
        q[i] = q0[i] + h / 6.0 * (v0[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
        qd[i] = v0[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
    Ok(())
}
