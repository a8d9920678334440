//! The exact integer factors of the polynomial algorithms: binomial
//! coefficients (the Bernstein basis change, step 4 of the sound ranges in
//! `range.rs`) and falling factorials (derivative coefficients, step 1).

use super::values::MAX_COEFFS;

/// `BINOM[n][k] = C(n, k)` for `n, k ≤ 7` (exact in `f64`).
pub(super) const BINOM: [[f64; MAX_COEFFS]; MAX_COEFFS] = binomials();

/// `FALLING[j][k] = j!/(j−k)!` for `k ≤ j ≤ 7` (0 above the diagonal; exact in `f64`).
pub(super) const FALLING: [[f64; MAX_COEFFS]; MAX_COEFFS] = falling_factorials();

const fn binomials() -> [[f64; MAX_COEFFS]; MAX_COEFFS] {
    let mut b = [[0.0; MAX_COEFFS]; MAX_COEFFS];
    let mut n = 0;
    while n < MAX_COEFFS {
        b[n][0] = 1.0;
        let mut k = 1;
        while k <= n {
            b[n][k] = b[n - 1][k - 1] + if k < n { b[n - 1][k] } else { 0.0 };
            k += 1;
        }
        n += 1;
    }
    b
}

const fn falling_factorials() -> [[f64; MAX_COEFFS]; MAX_COEFFS] {
    let mut f = [[0.0; MAX_COEFFS]; MAX_COEFFS];
    let mut j = 0;
    while j < MAX_COEFFS {
        f[j][0] = 1.0;
        let mut k = 1;
        while k <= j {
            f[j][k] = f[j][k - 1] * (j + 1 - k) as f64;
            k += 1;
        }
        j += 1;
    }
    f
}
