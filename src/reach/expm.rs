//! Sound Taylor enclosures of the matrix exponential and its integrals for a
//! small linear system `ẋ = A x + b u`, `|u| ≤ 1` (Althoff 2010, Sec. 3.2;
//! Girard 2005), every bound in outward-rounded interval arithmetic — CORA does
//! not enclose the rounding of `expm`, we must.
//!
//! With `a = ‖A‖∞` (row-sum norm, rounded up) and `N` Taylor terms, the tail
//! `Σ_{i>N} (A t)^i / i!` has norm at most
//! `ρ(a t, N) = (a t)^{N+1}/(N+1)! · 1/(1 − a t/(N+2))` (for `a t < N + 2`), and
//! every entry of a matrix is bounded by its ∞-norm. This module provides
//! * `Φ(δ) = e^{Aδ}` as an interval matrix;
//! * the correction matrix `F` of the time-interval enclosure (CORA 'standard'):
//!   for `t ∈ [0, δ]`, `e^{At} x₀ ∈ conv{x₀, e^{Aδ} x₀} ⊕ F x₀` with
//!   `F = Σ_{i=2}^{N} [(i^{-i/(i-1)} − i^{-1/(i-1)}) δ^i, 0] A^i/i! ⊕ [−ρ, ρ]`;
//! * the input terms `A^i δ^{i+1}/(i+1)! b` whose Minkowski sum (each times
//!   `[−1, 1]`) plus a box `δ ρ` encloses `∫₀^δ e^{As} b u(s) ds` for every
//!   measurable `|u(s)| ≤ 1` (the Aumann integral; `∫ s^i/i! u(s) ds` lies in
//!   `δ^{i+1}/(i+1)! · [−1, 1]` by convexity).

use nalgebra::{SMatrix, SVector};

use crate::interval::Interval;

/// Why the enclosures could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExpmError {
    /// The time step is not a positive finite number.
    #[error("time step must be positive and finite, got {dt}")]
    BadStep {
        /// The step given, s.
        dt: f64,
    },
    /// `‖A‖ δ` is too large for the Taylor series to be useful.
    #[error("‖A‖·δ = {norm_dt} is too large for a Taylor enclosure (reduce the time step)")]
    StepTooLarge {
        /// `‖A‖∞ δ`.
        norm_dt: f64,
    },
}

/// Upper bound of `‖A‖∞` (largest absolute row sum).
fn norm_inf_up<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    (0..D)
        .map(|i| {
            (0..D)
                .map(|j| Interval::point(a[(i, j)].abs()))
                .sum::<Interval>()
                .hi()
        })
        .fold(0.0, f64::max)
}

/// `ρ(x, N)`: an upper bound of `Σ_{i>N} x^i/i!` for `0 ≤ x < N + 2`.
fn tail_bound(x: f64, n: usize) -> Option<f64> {
    let xi = Interval::point(x);
    let mut term = Interval::ONE; // x^{N+1}/(N+1)!
    for i in 1..=n + 1 {
        term = term * xi / Interval::point(i as f64);
    }
    let ratio = xi / Interval::point((n + 2) as f64);
    if ratio.hi() >= 1.0 {
        return None;
    }
    Some((term / (Interval::ONE - ratio)).hi())
}

/// The Taylor data of one system and step.
#[derive(Clone, Debug)]
pub struct Taylor<const D: usize> {
    /// `e^{Aδ}`.
    pub phi: SMatrix<Interval, D, D>,
    /// The time-interval correction `F`.
    pub correction: SMatrix<Interval, D, D>,
    /// `A^i δ^{i+1}/(i+1)! b`, `i = 0..=N`.
    pub input_terms: Vec<SVector<Interval, D>>,
    /// Radius of the input remainder box per unit input (`δ ρ |b|∞`).
    pub input_remainder: f64,
    /// Number of Taylor terms used.
    pub terms: usize,
}

/// `[lo·δ^i, 0]`-style coefficient of CORA's correction, enclosed: the exact
/// `(i^{-i/(i-1)} − i^{-1/(i-1)})` from `powf` with a relative margin of 1e-10
/// (libm's `pow` is within an ulp; the margin is generous).
fn correction_coefficient(i: usize) -> Interval {
    let fi = i as f64;
    let v = fi.powf(-fi / (fi - 1.0)) - fi.powf(-1.0 / (fi - 1.0));
    debug_assert!(v < 0.0);
    Interval::new(v * (1.0 + 1e-10), 0.0).expect("negative coefficient")
}

impl<const D: usize> Taylor<D> {
    /// Enclosures for `ẋ = A x + b u` and step `dt` (s), with enough terms
    /// that the tail is below `1e-17` relative to the terms kept.
    pub fn new(a: &SMatrix<f64, D, D>, b: &SVector<f64, D>, dt: f64) -> Result<Self, ExpmError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ExpmError::BadStep { dt });
        }
        let norm_dt = (Interval::point(norm_inf_up(a)) * Interval::point(dt)).hi();
        if norm_dt > 4.0 {
            return Err(ExpmError::StepTooLarge { norm_dt });
        }
        let mut n = 4;
        let rho = loop {
            match tail_bound(norm_dt, n) {
                Some(r) if r < 1e-18 || n >= 40 => break r,
                _ => n += 1,
            }
        };
        let ai = a.map(Interval::point);
        let bi = b.map(Interval::point);
        let dti = Interval::point(dt);
        let eye = SMatrix::<Interval, D, D>::identity();
        // powers A^i δ^i / i!
        let mut term = eye;
        let mut phi = eye;
        let mut correction = SMatrix::<Interval, D, D>::zeros();
        let mut input_terms = Vec::with_capacity(n + 1);
        // i = 0 input term: δ b
        input_terms.push(bi.map(|x| x * dti));
        for i in 1..=n {
            term = (term * ai).map(|x| x * dti / Interval::point(i as f64));
            phi += term;
            if i >= 2 {
                let c = correction_coefficient(i);
                correction += term.map(|x| x * c);
            }
            // A^i δ^{i+1}/(i+1)! b = (A^i δ^i / i!) b · δ/(i+1)
            let scale = dti / Interval::point((i + 1) as f64);
            input_terms.push((term * bi).map(|x| x * scale));
        }
        let tail = Interval::new(-rho, rho).expect("non-negative tail");
        phi = phi.map(|x| x + tail);
        correction = correction.map(|x| x + tail);
        let bmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let input_remainder = (dti * Interval::point(rho) * Interval::point(bmax)).hi();
        Ok(Taylor {
            phi,
            correction,
            input_terms,
            input_remainder,
            terms: n,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    /// Closed-form e^{At} for the PD error system with distinct real poles.
    fn phi_exact(kp: f64, kv: f64, t: f64) -> Matrix2<f64> {
        let disc = (kv * kv - 4.0 * kp).sqrt();
        let (l1, l2) = ((-kv + disc) / 2.0, (-kv - disc) / 2.0);
        let (e1, e2) = ((l1 * t).exp(), (l2 * t).exp());
        let d = l1 - l2;
        Matrix2::new(
            (l1 * e2 - l2 * e1) / d,
            (e1 - e2) / d,
            l1 * l2 * (e2 - e1) / d,
            (l1 * e1 - l2 * e2) / d,
        )
    }

    #[test]
    fn phi_encloses_the_closed_form() {
        let (kp, kv) = (5.0, 60.0);
        let a = Matrix2::new(0.0, 1.0, -kp, -kv);
        for dt in [1e-4, 1e-3, 4e-3, 1e-2, 3e-2] {
            let t = Taylor::new(&a, &Vector2::new(0.0, 1.0), dt).unwrap();
            let ex = phi_exact(kp, kv, dt);
            for i in 0..2 {
                for j in 0..2 {
                    let iv = t.phi[(i, j)];
                    // the closed form has its own rounding: compare with a margin
                    assert!(
                        iv.inflate(1e-13).contains(ex[(i, j)]),
                        "{dt}: {iv:?} vs {}",
                        ex[(i, j)]
                    );
                    assert!(iv.width() < 1e-13, "width {}", iv.width());
                }
            }
        }
    }

    #[test]
    fn correction_covers_the_trajectory_between_time_points() {
        let (kp, kv) = (5.0, 60.0);
        let a = Matrix2::new(0.0, 1.0, -kp, -kv);
        let dt = 4e-3;
        let t = Taylor::new(&a, &Vector2::new(0.0, 1.0), dt).unwrap();
        let x0 = Vector2::new(0.3, -1.7);
        let x1 = phi_exact(kp, kv, dt) * x0;
        let fx = t.correction.map(|v| v) * x0.map(Interval::point);
        for k in 0..=100 {
            let s = dt * k as f64 / 100.0;
            let x = phi_exact(kp, kv, s) * x0;
            // x ∈ conv{x0, x1} ⊕ F x0: find the best λ on the segment per axis
            // and check the residual is inside F x0 (componentwise test of a
            // necessary condition with λ = s/δ, the interpolation used in the proof)
            let lam = s / dt;
            let interp = x0 * (1.0 - lam) + x1 * lam;
            for c in 0..2 {
                assert!(
                    fx[c].inflate(1e-12).contains(x[c] - interp[c]),
                    "s={s} c={c}"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_steps() {
        let a = Matrix2::new(0.0, 1.0, -5.0, -60.0);
        assert!(Taylor::new(&a, &Vector2::new(0.0, 1.0), 0.0).is_err());
        assert!(Taylor::new(&a, &Vector2::new(0.0, 1.0), f64::NAN).is_err());
        assert!(matches!(
            Taylor::new(&a, &Vector2::new(0.0, 1.0), 1.0),
            Err(ExpmError::StepTooLarge { .. })
        ));
    }
}
