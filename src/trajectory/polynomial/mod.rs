//! One joint's polynomial on one piece: `p(τ) = Σ_k c_k τ^k`, degree ≤ 7, in the
//! piece's local time `τ` (s), coefficients in ascending powers exactly as on
//! the wire (`coeffs[j] = [c0, c1, …]`, `docs/contract.md`).
//!
//! Two kinds of evaluation:
//! * **point values** in `f64` (Horner): position (rad), velocity (rad/s),
//!   acceleration (rad/s²), jerk (rad/s³) — for simulation and planning;
//! * **sound ranges** over a time interval `[τa, τb]`: an [`Interval`] that
//!   contains `{p⁽ᵏ⁾(τ) : τ ∈ [τa, τb]}` for the *exact real* polynomial, whatever
//!   the rounding. These are the desired-trajectory part of the reachable set,
//!   `q([t_j, t_j+1]) ⊆ q_des([t_j, t_j+1]) ⊕ (−E_q)` (`docs/maths.md` §1).
//!
//! Files (private modules, re-exported here):
//! * `values` — [`Polynomial`], [`MAX_DEGREE`], [`MAX_COEFFS`]: construction,
//!   point values, derivative, Taylor shift, time scaling (rounded to nearest);
//! * `range` — the sound ranges ([`Polynomial::derivative_range`] and its
//!   named forms) and how they are made sound: exact derivative coefficients,
//!   Horner's rule in interval arithmetic for a point;
//! * `bernstein` — the Bernstein enclosure over one interval in
//!   midpoint–radius floats (and its interval reference, for the tests);
//! * `refine` — branch and bound on an interior extreme,
//!   [`REFINEMENT_BUDGET`];
//! * `factors` — the exact binomials and falling factorials;
//! * `tests` — the unit tests.
//!
//! [`Interval`]: crate::interval::Interval

mod bernstein;
mod factors;
mod range;
mod refine;
mod values;

#[cfg(test)]
mod tests;

pub use refine::REFINEMENT_BUDGET;
pub use values::{MAX_COEFFS, MAX_DEGREE, Polynomial};
