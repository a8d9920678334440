//! A sound enclosure of `H⁻¹` over an interval matrix `[H]` (paper eq. 4 needs
//! `H⁻¹(Q_limits)`; the table stores it per cell).
//!
//! With an approximate inverse `C ≈ mid([H])⁻¹` (any `C` will do: soundness
//! does not depend on its accuracy) and `R = I − C[H]` in interval arithmetic,
//! `ρ = ‖R‖∞ < 1` proves every `H ∈ [H]` invertible. Then, for each such `H`,
//! `H⁻¹ = C + R_H H⁻¹` with `R_H = I − C H ∈ [R]`, and
//! `‖H⁻¹ − C‖∞ ≤ ρ ‖C‖∞ / (1 − ρ)` (Neumann series), which bounds every entry.
//! Starting from `X₀ = C ± ρ‖C‖∞/(1−ρ)`, the iteration `X ← (C + [R] X) ∩ X`
//! keeps `H⁻¹` inside and tightens `X`. The true `H(q)` is symmetric, so is its
//! inverse: the result is intersected with its transpose.
//!
//! When `ρ ≥ 1` the enclosure fails and the caller subdivides the cell (or
//! reports an error); nothing is guessed.

use nalgebra::DMatrix;

use crate::interval::Interval;

/// Why an inverse could not be enclosed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum InverseError {
    /// `‖I − C[H]‖∞` is not below 1 (upper bound given; infinite if the
    /// midpoint matrix is singular).
    NotContractive {
        /// The upper bound reached.
        rho: f64,
    },
    /// Two enclosures of the inverse were disjoint: a bug in the inputs (the
    /// matrix enclosure holds no real symmetric matrix).
    Inconsistent,
}

/// Iterations of the tightening fixpoint.
const ITERATIONS: usize = 6;

/// Encloses the inverse of every real symmetric matrix in `h` (row-major
/// `n×n`), row-major `n×n`.
pub(crate) fn enclose_inverse(h: &[Interval], n: usize) -> Result<Vec<Interval>, InverseError> {
    debug_assert_eq!(h.len(), n * n);
    let mid = DMatrix::from_fn(n, n, |i, j| h[i * n + j].mid());
    let c = mid
        .try_inverse()
        .ok_or(InverseError::NotContractive { rho: f64::INFINITY })?;
    if c.iter().any(|v| !v.is_finite()) {
        return Err(InverseError::NotContractive { rho: f64::INFINITY });
    }
    // R = I − C [H]
    let mut r = vec![Interval::ZERO; n * n];
    for i in 0..n {
        for j in 0..n {
            let mut acc = Interval::ZERO;
            for l in 0..n {
                acc += h[l * n + j].mul_point(c[(i, l)]);
            }
            let delta = if i == j {
                Interval::ONE
            } else {
                Interval::ZERO
            };
            r[i * n + j] = delta - acc;
        }
    }
    let row_norm = |row: &mut dyn Iterator<Item = f64>| -> f64 {
        row.fold(Interval::ZERO, |s, v| s + Interval::point(v)).hi()
    };
    let rho = (0..n)
        .map(|i| row_norm(&mut (0..n).map(|j| r[i * n + j].mag())))
        .fold(0.0_f64, f64::max);
    // NaN-safe: anything but a proven ρ < 1 fails
    if rho.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
        return Err(InverseError::NotContractive { rho });
    }
    let cnorm = (0..n)
        .map(|i| row_norm(&mut (0..n).map(|j| c[(i, j)].abs())))
        .fold(0.0_f64, f64::max);
    let radius = (Interval::point(rho) * Interval::point(cnorm)
        / (Interval::ONE - Interval::point(rho)))
    .hi();
    let mut x: Vec<Interval> = (0..n * n)
        .map(|e| Interval::centered(c[(e / n, e % n)], radius))
        .collect();
    let mut y = vec![Interval::ZERO; n * n];
    for _ in 0..ITERATIONS {
        for i in 0..n {
            for j in 0..n {
                let mut acc = Interval::point(c[(i, j)]);
                for l in 0..n {
                    acc += r[i * n + l] * x[l * n + j];
                }
                y[i * n + j] = acc;
            }
        }
        let mut shrink = 0.0_f64;
        for (xe, &ye) in x.iter_mut().zip(&y) {
            let t = xe.intersection(ye).ok_or(InverseError::Inconsistent)?;
            let w0 = xe.width();
            if w0 > 0.0 {
                shrink = shrink.max(1.0 - t.width() / w0);
            }
            *xe = t;
        }
        if shrink < 1e-3 {
            break;
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let t = x[i * n + j]
                .intersection(x[j * n + i])
                .ok_or(InverseError::Inconsistent)?;
            x[i * n + j] = t;
            x[j * n + i] = t;
        }
    }
    Ok(x)
}
