//! What the verifier knows of the dynamics (`DynamicsBounds`), and a
//! cell-table-free bound on the disturbance `W = H⁻¹(Q_limits)·τ_ME` of the
//! error dynamics (paper eq. 4).
//!
//! `H(q) = H_rigid(q) + diag(Jm G²)` with `H_rigid ⪰ 0`, so by Weyl's
//! inequality `λ_min(H(q)) ≥ μ = min_j Jm_j G_j²` for every `q`, hence
//! `‖H⁻¹(q)‖₂ ≤ 1/μ` and every entry `|H⁻¹_jk| ≤ 1/μ`:
//! `W_j ≤ Σ_k τME_k / μ`. Sound for every configuration, needs nothing but the
//! robot file — and loose (the cell table's `H⁻¹` enclosures are tighter); it
//! is what the verifier falls back to when no table is given.

use crate::cells::{CellError, CellTable, hinv_bound, w_bound};
use crate::interval::Interval;
use crate::robot::RobotModel;

/// What the verifier knows of the dynamics over the joint limits: the
/// paper's `W = H⁻¹(Q_limits)·τ_ME`, entrywise bounds of `|H⁻¹|` and, from a
/// cell table, of the slopes `|∂H/∂q|`, `|∂g/∂q|` (for the sampled-data torque
/// deviations, which vary per request).
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsBounds {
    /// `W_j ≥ max_q Σ_k |H⁻¹(q)|_jk τME_k`, rad/s².
    pub w: Vec<f64>,
    /// `abs[j·n + k] ≥ max_q |H⁻¹(q)|_jk`, 1/(kg·m²), row-major.
    pub abs: Vec<f64>,
    /// `(dh, dg)` of [`CellTable::slope_bounds`] (`None` without a table:
    /// the verifier encloses them itself, more loosely).
    pub slopes: Option<(Vec<f64>, Vec<f64>)>,
}

impl DynamicsBounds {
    /// From the cell table's `H⁻¹` enclosures (refuses a table built for
    /// another model).
    pub fn from_table(table: &CellTable, model: &RobotModel) -> Result<Self, CellError> {
        let (dh, dg) = table.slope_bounds();
        Ok(DynamicsBounds {
            w: w_bound(table, model)?,
            abs: hinv_bound(table, model)?,
            slopes: Some((dh.to_vec(), dg.to_vec())),
        })
    }

    /// The table-free rotor bound ([`rotor_disturbance_bound`]): every entry
    /// of `H⁻¹` is at most `1/μ`. `None` when some joint has no rotor inertia.
    pub fn rotor(model: &RobotModel) -> Option<Self> {
        let mu = rotor_floor(model)?;
        let n = model.dof();
        let inv = (Interval::ONE / Interval::point(mu)).hi();
        Some(DynamicsBounds {
            w: rotor_disturbance_bound(model)?,
            abs: vec![inv; n * n],
            slopes: None,
        })
    }
}

/// `μ = min_j Jm_j G_j²` rounded down, when positive.
fn rotor_floor(model: &RobotModel) -> Option<f64> {
    let mu = model
        .links
        .iter()
        .map(|l| {
            let g = Interval::point(l.motor.gear_ratio);
            (Interval::point(l.motor.inertia) * g.sqr()).lo()
        })
        .fold(f64::INFINITY, f64::min);
    (mu > 0.0).then_some(mu)
}

/// The rotor bound of `W` (rad/s² per joint); `None` when some joint has no
/// rotor inertia (then `μ = 0` and only a cell table can bound `H⁻¹`).
pub fn rotor_disturbance_bound(model: &RobotModel) -> Option<Vec<f64>> {
    let mu = rotor_floor(model)?;
    let total: Interval = model
        .controller
        .model_error
        .iter()
        .map(|&t| Interval::point(t))
        .sum();
    let w = (total / Interval::point(mu)).hi();
    Some(vec![w; model.dof()])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Data, inertia_matrix};

    #[test]
    fn rotor_bound_dominates_sampled_inverse_inertia() {
        let model = RobotModel::puma560();
        let w = rotor_disturbance_bound(&model).unwrap();
        let mut data = Data::<f64>::new(&model);
        let tau = &model.controller.model_error;
        let mut seed = 7u64;
        for _ in 0..500 {
            let q: Vec<f64> = model
                .links
                .iter()
                .map(|l| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                    l.limits.q_min + u * (l.limits.q_max - l.limits.q_min)
                })
                .collect();
            let hinv = inertia_matrix(&model, &mut data, &q).try_inverse().unwrap();
            for j in 0..6 {
                let wj: f64 = (0..6).map(|k| hinv[(j, k)].abs() * tau[k]).sum();
                assert!(wj <= w[j], "W[{j}] {wj} > bound {}", w[j]);
            }
        }
    }
}
