//! The true robot: nonlinear rigid-body dynamics `H(q) q̈ + C(q, q̇) q̇ + g(q)
//! = τ + d` (paper eq. 1, with the disturbance `d` of [`super::disturbance`]),
//! integrated with the classical Runge–Kutta method ([`rk4_step`]) at a fine step.
//!
//! The plant's model may differ from the one the drive computes with
//! (parametric error: masses and inertias off by a stated fraction, see
//! [`perturbed`]). The verifier covers that only while the *equivalent*
//! disturbance `d_eq = d + rnea_nominal(q, q̇, q̈) − rnea_true(q, q̇, q̈)` stays
//! inside `τ_ME`; [`Plant::equivalent_disturbance`] measures it so a run can
//! report whether the assumption held.

use std::sync::Arc;

use super::rng::Rng;
use crate::robot::{Data, DynamicsError, RobotModel, forward_dynamics, rk4_step, rnea};

/// The state of the true robot and the model it moves by.
#[derive(Clone, Debug)]
pub struct Plant {
    model: Arc<RobotModel>,
    data: Data<f64>,
    /// Joint positions, rad.
    pub q: Vec<f64>,
    /// Joint velocities, rad/s.
    pub qd: Vec<f64>,
}

impl Plant {
    /// The robot `model` at rest-or-moving state `(q, qd)` (rad, rad/s).
    pub fn new(model: Arc<RobotModel>, q: &[f64], qd: &[f64]) -> Self {
        Plant {
            data: Data::new(&model),
            model,
            q: q.to_vec(),
            qd: qd.to_vec(),
        }
    }

    /// The model the plant moves by.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// Joint accelerations (rad/s²) at `(q, qd)` under the applied torque
    /// `tau` (N·m, drive torque plus disturbance).
    pub fn acceleration(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<Vec<f64>, DynamicsError> {
        Ok(forward_dynamics(&self.model, &mut self.data, q, qd, tau)?
            .as_slice()
            .to_vec())
    }

    /// One RK4 step of `h` seconds with the applied torque (N·m) held
    /// constant over the step, as a drive holds its torque between samples.
    pub fn step_held(&mut self, h: f64, tau: &[f64]) -> Result<(), DynamicsError> {
        self.step_with(h, |_, _, _, out| out.copy_from_slice(tau))
    }

    /// One RK4 step of `h` seconds with the applied torque given per stage by
    /// `torque(stage time offset in [0, h], q, qd, out)` — a law evaluated
    /// continuously. Stage offsets are 0, h/2, h/2, h.
    pub fn step_with(
        &mut self,
        h: f64,
        mut torque: impl FnMut(f64, &[f64], &[f64], &mut [f64]),
    ) -> Result<(), DynamicsError> {
        rk4_step(
            &self.model,
            &mut self.data,
            &mut torque,
            0.0,
            h,
            &mut self.q,
            &mut self.qd,
        )
    }

    /// The disturbance (N·m per joint) the drive's `nominal` model sees when
    /// this plant is driven by `tau` (drive torque, N·m) plus `d` (the
    /// explicit disturbance) at its current state: `d + rnea_nominal(q, q̇, q̈)
    /// − rnea_true(q, q̇, q̈)`, with `q̈` the plant's true acceleration. Equal
    /// to `d` when the plant's model is the nominal one.
    pub fn equivalent_disturbance(
        &mut self,
        nominal: &RobotModel,
        nominal_data: &mut Data<f64>,
        tau: &[f64],
        d: &[f64],
    ) -> Result<Vec<f64>, DynamicsError> {
        let n = self.q.len();
        let applied: Vec<f64> = tau.iter().zip(d).map(|(a, b)| a + b).collect();
        let (q, qd) = (self.q.clone(), self.qd.clone());
        let qdd = self.acceleration(&q, &qd, &applied)?;
        let mut nom = vec![0.0; n];
        rnea(nominal, nominal_data, &q, &qd, &qdd, &mut nom);
        // rnea_true(q, q̇, q̈) = τ + d by construction of q̈
        Ok((0..n).map(|j| nom[j] - tau[j]).collect())
    }
}

/// A copy of `model` whose link masses and inertia tensors are each scaled by
/// an independent random factor in `[1 − fraction, 1 + fraction]` (e.g.
/// `fraction = 0.01` for ±1 %), the centres of mass kept: the true robot of a
/// parametric model error.
pub fn perturbed(model: &RobotModel, fraction: f64, rng: &mut Rng) -> RobotModel {
    let mut m = model.clone();
    for l in &mut m.links {
        l.mass *= 1.0 + rng.uniform(-fraction, fraction);
        let s = 1.0 + rng.uniform(-fraction, fraction);
        for row in &mut l.inertia {
            for x in row.iter_mut() {
                *x *= s;
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 conserves the energy of the unactuated arm without gravity,
    /// friction off, to the step's order.
    #[test]
    fn the_free_arm_keeps_its_energy() {
        let mut model = RobotModel::puma560();
        model.gravity = [0.0; 3];
        model.friction = false;
        let model = Arc::new(model);
        let q0 = [0.1, -0.4, 0.3, 0.2, -0.5, 0.7];
        let qd0 = [0.8, -0.5, 0.6, 1.0, -0.9, 1.2];
        let mut p = Plant::new(model.clone(), &q0, &qd0);
        let mut data = Data::new(&model);
        let energy = |data: &mut Data<f64>, q: &[f64], qd: &[f64]| {
            let h = crate::robot::inertia_matrix(&model, data, q);
            let v = nalgebra::DVector::from_column_slice(qd);
            0.5 * (v.transpose() * h * &v)[(0, 0)]
        };
        let e0 = energy(&mut data, &q0, &qd0);
        for _ in 0..2000 {
            p.step_held(0.0005, &[0.0; 6]).unwrap();
        }
        let e1 = energy(&mut data, &p.q, &p.qd);
        assert!(((e1 - e0) / e0).abs() < 1e-8, "{e0} → {e1}");
        assert!((p.q[0] - q0[0]).abs() > 0.1, "the arm moved");
    }

    /// Gravity compensation holds the nominal arm still; the equivalent
    /// disturbance of the nominal plant is the explicit one, and that of a
    /// perturbed plant is what its parameters add.
    #[test]
    fn equivalent_disturbance_is_the_explicit_one_for_the_nominal_plant() {
        let nominal = RobotModel::puma560();
        let q0 = [0.3, -0.6, 0.4, 0.0, 0.5, 0.0];
        let mut nd = Data::new(&nominal);
        let mut g = vec![0.0; 6];
        rnea(&nominal, &mut nd, &q0, &[0.0; 6], &[0.0; 6], &mut g);
        let d = [0.05, -0.02, 0.01, 0.0, 0.003, -0.004];
        let mut p = Plant::new(Arc::new(nominal.clone()), &q0, &[0.0; 6]);
        let eq = p.equivalent_disturbance(&nominal, &mut nd, &g, &d).unwrap();
        for j in 0..6 {
            assert!(
                (eq[j] - d[j]).abs() < 1e-9,
                "joint {j}: {} vs {}",
                eq[j],
                d[j]
            );
        }
        for _ in 0..200 {
            p.step_held(0.0005, &g).unwrap();
        }
        assert!(p.q.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9));
        let heavy = perturbed(&nominal, 0.05, &mut Rng::new(5));
        let mut p = Plant::new(Arc::new(heavy), &q0, &[0.0; 6]);
        let eq = p
            .equivalent_disturbance(&nominal, &mut nd, &g, &[0.0; 6])
            .unwrap();
        assert!(eq.iter().any(|x| x.abs() > 0.01), "{eq:?}");
    }
}
