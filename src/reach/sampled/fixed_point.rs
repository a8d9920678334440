//! The bound map of the sampled drive and its certified fixed point
//! (`docs/maths.md` §3.3 for the terms of `W`, §3.4 for the iteration, the
//! certificate `Φ(W*) ≤ W*` and why the sets are then sound).

use super::{ErrorEnvelope, MotionBounds, SampledControl};
use crate::robot::MAX_DOF;

/// Fixed-point iterations before giving up.
const MAX_ITERATIONS: usize = 60;

/// The factor that turns a plain `f64` evaluation of a sum of products of
/// non-negative numbers into an upper bound of its exact value (see
/// `SampledControl::step`).
const ROUND_UP: f64 = 1.0 + 1e-9;

/// The result of [`SampledControl::disturbance`].
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceBound {
    /// `W_j`, rad/s² (certified: the a priori bounds it rests on are confirmed
    /// by the sets computed with it).
    pub w: Vec<f64>,
    /// The held `ν_i` differs from the continuous law's `q̈_des + fb` at the
    /// sample by at most this (noise and the integrator's drift), rad/s².
    pub nu_noise: Vec<f64>,
}

/// Why the sampled-data bound failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SampledError {
    /// The fixed point does not converge: the motion is too fast for the
    /// minor cycle to be bounded.
    #[error("the sampled-data deviation cannot be bounded for this motion")]
    Diverges,
}

impl SampledControl {
    /// The parts of the bound map that do not change while iterating: the
    /// Coriolis and gravity slopes along `q` and the slopes along `q̇` for the
    /// speeds `speed` (rad/s per joint, bounding `|q̇|` along the segment
    /// between the true and the measured state), rounded up.
    fn fixed_slopes(&self, speed: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.dof();
        let s = &self.slopes;
        let mut base_q = vec![0.0; n * n];
        let mut slope_v = vec![0.0; n * n];
        for k in 0..n {
            for m in 0..n {
                let mut v = if k == m { s.viscous[k] } else { 0.0 };
                for a in 0..n {
                    v += 2.0 * s.gam[(k * n + a) * n + m] * speed[a];
                }
                slope_v[k * n + m] = v * ROUND_UP;
                if !s.active[m] {
                    continue;
                }
                let mut q = s.dg[k * n + m];
                for a in 0..n {
                    let row = ((k * n + a) * n) * n;
                    let mut c = 0.0;
                    for b in 0..n {
                        c += s.dgam[row + b * n + m] * speed[b];
                    }
                    q += c * speed[a];
                }
                base_q[k * n + m] = q * ROUND_UP;
            }
        }
        (base_q, slope_v)
    }

    /// One application of the bound map: the disturbance bound implied by the
    /// a priori bound `w` (and `we`, the bound of `H⁻¹(Δτ + d)`), with the
    /// fixed slopes of [`SampledControl::fixed_slopes`]. Returns
    /// `(w', we', nu_noise)`.
    ///
    /// Plain `f64`, and still an upper bound once multiplied by
    /// [`ROUND_UP`]: every input is a non-negative upper bound and every
    /// operation a sum or product of non-negative numbers, so each result is
    /// within a factor `1 ± γ_d` of its exact value, `d` the number of
    /// roundings along the longest path (`d < 10⁴` for 16 joints, `γ_d < 2·10⁻¹²`).
    fn step(
        &self,
        motion: &MotionBounds,
        env: &[ErrorEnvelope],
        fixed: &(Vec<f64>, Vec<f64>),
        w: &[f64],
        we: &[f64],
    ) -> (PerJoint, PerJoint, PerJoint) {
        let n = self.dof();
        let ts = self.sample_time;
        let (base_q, slope_v) = fixed;
        let mut nu = [0.0; MAX_DOF];
        let mut nu_noise = [0.0; MAX_DOF];
        let mut dq = [0.0; MAX_DOF];
        let mut dqd = [0.0; MAX_DOF];
        for j in 0..n {
            let e_d = env[j].a_priori(1, w[j]);
            let f = env[j].a_priori(2, w[j]);
            // the controller's integral drifts from ∫e by the rectangle rule
            // and the noise (and a join's position jump) per sample
            let z = if self.pid {
                self.horizon * (ts * e_d * 0.5 + self.eps_q[j] + self.join_tolerance)
            } else {
                0.0
            };
            nu_noise[j] = self.kp[j] * self.eps_q[j] + self.kv[j] * self.eps_qd[j] + self.ki[j] * z;
            nu[j] = motion.qdd[j] + f + nu_noise[j];
            // |q̃ − q(t)| ≤ ε_q + T_s |q̇|, |q̃̇ − q̇(t)| ≤ ε_q̇ + T_s |q̈|
            dq[j] = self.eps_q[j] + ts * (motion.qd[j] + e_d);
            dqd[j] = self.eps_qd[j] + ts * (nu[j] + we[j]);
        }
        let s = &self.slopes;
        let mut w_new = [0.0; MAX_DOF];
        let mut we_new = [0.0; MAX_DOF];
        let mut dtau = [0.0; MAX_DOF];
        for (k, dt) in dtau[..n].iter_mut().enumerate() {
            let mut t = s.coulomb[k];
            for m in 0..n {
                let mut slope_q = base_q[k * n + m];
                if s.active[m] {
                    for (l, nu_l) in nu[..n].iter().enumerate() {
                        slope_q += s.dh[(k * n + l) * n + m] * nu_l;
                    }
                }
                t += slope_q * dq[m] + slope_v[k * n + m] * dqd[m];
            }
            *dt = t;
        }
        for j in 0..n {
            let mut we_j = self.w_me[j];
            for (k, dt) in dtau[..n].iter().enumerate() {
                we_j += self.hinv[j * n + k] * dt;
            }
            we_new[j] = we_j * ROUND_UP;
            // the held q̈_des lags the current one by at most T_s · max|q⃛_des|
            // inside a piece (joins are pulses)
            w_new[j] = (ts * motion.jerk[j] + nu_noise[j] + we_j) * ROUND_UP;
            nu_noise[j] *= ROUND_UP;
        }
        (w_new, we_new, nu_noise)
    }

    /// `v` (one value per joint) on the stack.
    fn per_joint(&self, v: &[f64]) -> PerJoint {
        let mut a = [0.0; MAX_DOF];
        a[..self.dof()].copy_from_slice(v);
        a
    }

    /// The first cap of `w` that the speeds along the segment rest on
    /// (checked at the end).
    fn initial_cap(&self, floor: Option<&[f64]>) -> PerJoint {
        let n = self.dof();
        // the speeds along the segment rest on a cap of w, checked at the end;
        // w ends above a floor (a stop after its prefix), so a floor at or
        // above the usual cap starts it at twice the floor (a cap at the
        // floor itself is always exceeded and redone)
        let mut cap = self.per_joint(&self.w_me);
        for c in &mut cap[..n] {
            *c = 4.0 * *c + 1e-9;
        }
        if let Some(fl) = floor {
            for (c, &f) in cap.iter_mut().zip(fl) {
                if f >= *c {
                    *c = 2.0 * f;
                }
            }
        }
        cap
    }

    /// Iterates the bound map with the fixed slopes `fixed` from `W_me` (at
    /// least `floor`) until it changes by less than `10⁻⁷` relative, at most
    /// [`MAX_ITERATIONS`] times: `(w, we)`, not yet certified.
    fn iterate(
        &self,
        motion: &MotionBounds,
        env: &[ErrorEnvelope],
        fixed: &(Vec<f64>, Vec<f64>),
        floor: Option<&[f64]>,
    ) -> Result<(PerJoint, PerJoint), SampledError> {
        let n = self.dof();
        let mut w = self.per_joint(&self.w_me);
        clamp_to_floor(&mut w, floor);
        let mut we = self.per_joint(&self.w_me);
        let mut converged = false;
        for _ in 0..MAX_ITERATIONS {
            let (mut w2, we2, _) = self.step(motion, env, fixed, &w, &we);
            clamp_to_floor(&mut w2, floor);
            if w2[..n].iter().chain(&we2[..n]).any(|x| !x.is_finite()) {
                return Err(SampledError::Diverges);
            }
            converged = (0..n).all(|j| {
                w2[j] <= w[j] * (1.0 + 1e-7) + 1e-300 && we2[j] <= we[j] * (1.0 + 1e-7) + 1e-300
            });
            w = w2;
            we = we2;
            if converged {
                break;
            }
        }
        if !converged {
            return Err(SampledError::Diverges);
        }
        Ok((w, we))
    }

    /// The certified disturbance bound for a phase with desired motion
    /// `motion` and error envelopes `env` (per joint), at least `floor`
    /// (a previous phase's bound, per joint) when given.
    pub fn disturbance(
        &self,
        motion: &MotionBounds,
        env: &[ErrorEnvelope],
        floor: Option<&[f64]>,
    ) -> Result<DisturbanceBound, SampledError> {
        let n = self.dof();
        let mut cap = self.initial_cap(floor);
        for _ in 0..8 {
            let speed: Vec<f64> = (0..n)
                .map(|a| (motion.qd[a] + env[a].a_priori(1, cap[a]) + self.eps_qd[a]) * ROUND_UP)
                .collect();
            let fixed = self.fixed_slopes(&speed);
            let (w, we) = self.iterate(motion, env, &fixed, floor)?;
            // certify a point slightly above: Φ(w*) ≤ w* (all coefficients are
            // non-negative, so the map is monotone and this bounds the true |w|)
            let up = |v: &PerJoint| -> PerJoint { v.map(|x| x * (1.0 + 1e-4) + 1e-12) };
            let (w_star, we_star) = (up(&w), up(&we));
            if (0..n).any(|j| w_star[j] > cap[j]) {
                // the speeds assumed a smaller w: widen the cap and redo
                cap = w_star.map(|x| 2.0 * x);
                continue;
            }
            let (mut w_chk, we_chk, nu_noise) = self.step(motion, env, &fixed, &w_star, &we_star);
            clamp_to_floor(&mut w_chk, floor);
            if (0..n).all(|j| w_chk[j] <= w_star[j] && we_chk[j] <= we_star[j]) {
                return Ok(DisturbanceBound {
                    w: w_star[..n].to_vec(),
                    nu_noise: nu_noise[..n].to_vec(),
                });
            }
            return Err(SampledError::Diverges);
        }
        Err(SampledError::Diverges)
    }
}

/// One value per joint on the stack (the first `dof` are used).
type PerJoint = [f64; MAX_DOF];

/// Raises `v` to at least `floor` (per joint) when given.
fn clamp_to_floor(v: &mut PerJoint, floor: Option<&[f64]>) {
    if let Some(fl) = floor {
        for (x, f) in v.iter_mut().zip(fl) {
            *x = x.max(*f);
        }
    }
}
