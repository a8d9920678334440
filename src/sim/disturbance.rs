//! The disturbance torque of the true plant: every effect the drive's computed
//! torque does not model acts as a joint torque `d(t)` with `|d_j| ≤ τ_ME,j`
//! (`controller.model_error`; paper Sec. III, the model error `τ_ME`; the
//! verifier's assumption 1 in `docs/design.md` §7). The kinds below pick `d`
//! anywhere in that box — constant, switching, bang-bang against the error,
//! and the worst case in acceleration space — so the Monte Carlo tests and the
//! simulator exercise the corners the verifier must cover.

use nalgebra::DMatrix;

use super::rng::Rng;

/// How the disturbance torque `d(t) ∈ [−τ_ME, τ_ME]` behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbanceKind {
    /// None: `d = 0`.
    Zero,
    /// A constant, random corner or interior value.
    Constant,
    /// Piecewise constant corners, switching at random times (5–50 ms).
    Switching,
    /// Bang-bang against the tracking error velocity: `d = τ_ME·sign(ė)` or
    /// its negation, pushing the error outward.
    BangBang,
    /// Bang-bang at a random frequency per joint (2–40 Hz).
    Square,
    /// The worst case in acceleration space for one random joint `j`:
    /// `d = ±τ_ME ∘ sign(row j of H⁻¹(q))`, the sign following `ė_j`
    /// (outward) or fixed.
    AccelerationWorst,
}

/// Every kind that moves the plant (all but [`DisturbanceKind::Zero`]).
pub const DISTURBANCES: [DisturbanceKind; 5] = [
    DisturbanceKind::Constant,
    DisturbanceKind::Switching,
    DisturbanceKind::BangBang,
    DisturbanceKind::Square,
    DisturbanceKind::AccelerationWorst,
];

/// One realisation of a [`DisturbanceKind`]: its random choices and switching
/// state.
#[derive(Clone, Debug)]
pub struct DisturbanceSource {
    kind: DisturbanceKind,
    /// `τ_ME` per joint, N·m.
    bound: Vec<f64>,
    value: Vec<f64>,
    next_switch: f64,
    freq: Vec<f64>,
    phase: Vec<f64>,
    sign: f64,
    joint: usize,
    follow_error: bool,
}

impl DisturbanceSource {
    /// A realisation of `kind` within `±bound` (N·m per joint), its random
    /// choices drawn from `rng`.
    pub fn new(kind: DisturbanceKind, bound: &[f64], rng: &mut Rng) -> Self {
        let pick = |rng: &mut Rng, t: f64| match rng.next_u64() % 3 {
            0 => t,
            1 => -t,
            _ => rng.uniform(-t, t),
        };
        DisturbanceSource {
            kind,
            bound: bound.to_vec(),
            value: bound.iter().map(|&t| pick(rng, t)).collect(),
            next_switch: rng.uniform(0.005, 0.05),
            freq: bound.iter().map(|_| rng.uniform(2.0, 40.0)).collect(),
            phase: bound.iter().map(|_| rng.uniform(0.0, 6.3)).collect(),
            sign: rng.sign(),
            joint: (rng.next_u64() % bound.len().max(1) as u64) as usize,
            follow_error: rng.unit() < 0.7,
        }
    }

    /// The kind.
    pub fn kind(&self) -> DisturbanceKind {
        self.kind
    }

    /// Advances the switching state to time `t` (s). Call it between
    /// integration steps only, so that the piecewise kinds stay constant
    /// within a step.
    pub fn advance(&mut self, t: f64, rng: &mut Rng) {
        if let DisturbanceKind::Switching = self.kind {
            while t >= self.next_switch {
                for (v, &m) in self.value.iter_mut().zip(&self.bound) {
                    *v = if rng.unit() < 0.5 { m } else { -m };
                }
                self.next_switch += rng.uniform(0.005, 0.05);
            }
        }
    }

    /// The disturbance (N·m) over the step starting at `t` (s) with tracking
    /// error velocity `ed = q̇_des − q̇` (rad/s); `hinv()` gives `H⁻¹` at the
    /// true state (called only by [`DisturbanceKind::AccelerationWorst`]).
    /// Every entry of `out` is within `±τ_ME`.
    pub fn value(&self, t: f64, hinv: impl FnOnce() -> DMatrix<f64>, ed: &[f64], out: &mut [f64]) {
        let n = out.len();
        let tau_me = &self.bound;
        match self.kind {
            DisturbanceKind::Zero => out.fill(0.0),
            DisturbanceKind::Constant | DisturbanceKind::Switching => {
                out.copy_from_slice(&self.value)
            }
            DisturbanceKind::BangBang => {
                for j in 0..n {
                    let s = if ed[j] >= 0.0 { 1.0 } else { -1.0 };
                    out[j] = self.sign * s * tau_me[j];
                }
            }
            DisturbanceKind::Square => {
                for j in 0..n {
                    let s = (std::f64::consts::TAU * self.freq[j] * t + self.phase[j]).sin();
                    out[j] = if s >= 0.0 { tau_me[j] } else { -tau_me[j] };
                }
            }
            DisturbanceKind::AccelerationWorst => {
                let hinv = hinv();
                let j = self.joint;
                // ë_j = … − (H⁻¹ d)_j: push the error outward (or one way)
                let s = if self.follow_error {
                    if ed[j] >= 0.0 { -1.0 } else { 1.0 }
                } else {
                    self.sign
                };
                for k in 0..n {
                    let r = hinv[(j, k)];
                    out[k] = s * if r >= 0.0 { tau_me[k] } else { -tau_me[k] };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_stays_inside_the_bound() {
        let bound = [0.09, 0.1, 0.08, 0.02, 0.02, 0.02];
        let mut rng = Rng::new(3);
        let hinv = || DMatrix::from_fn(6, 6, |i, j| (i as f64 - j as f64).sin());
        for kind in DISTURBANCES.into_iter().chain([DisturbanceKind::Zero]) {
            let mut d = DisturbanceSource::new(kind, &bound, &mut rng);
            let mut out = [0.0; 6];
            let mut reached = [0.0f64; 6];
            for k in 0..400 {
                let t = k as f64 * 0.001;
                d.advance(t, &mut rng);
                let ed: Vec<f64> = (0..6).map(|j| (t * 17.0 + j as f64).sin()).collect();
                d.value(t, hinv, &ed, &mut out);
                for j in 0..6 {
                    assert!(out[j].abs() <= bound[j], "{kind:?} joint {j}: {}", out[j]);
                    reached[j] = reached[j].max(out[j].abs());
                }
            }
            if kind != DisturbanceKind::Zero && kind != DisturbanceKind::Constant {
                // the bang-bang kinds sit on the bound
                assert!(reached.iter().zip(&bound).all(|(r, b)| r == b), "{kind:?}");
            }
        }
    }
}
