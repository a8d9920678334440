//! Sampled-data computed torque: the bound `W` of the error dynamics for the
//! loop as it really runs (`docs/maths.md` §3 has the derivation and proof).
//!
//! The drive samples at `t_k + i·T_s` (`T_s` = the robot file's
//! `controller.sample_time`; the request's `t_k` is a sample), measures
//! `q̃ = q + η_q`, `q̃̇ = q̇ + η_q̇` (`|η| ≤ ε`, `controller.measurement_error`),
//! evaluates `ν_i = q̈_des(s_i) + Kp ẽ_i + Kv ẽ̇_i + Ki z_i` and
//! `τ_i = H(q̃)ν_i + C(q̃, q̃̇)q̃̇ + F(q̃̇) + g(q̃)`, and holds `τ_i` until the next
//! sample. The true arm obeys `H(q)q̈ + n(q, q̇) = τ_i + d(t)`, `|d| ≤ τ_ME`.
//! Against the continuous law the error then obeys
//! `ë = −Kp e − Kv ė − Ki ∫e − w` with
//!
//! ```text
//! w = [q̈_des(s_i) − q̈_des(t)] + [fb(s_i) − fb(t)] − Kp η_q − Kv η_q̇ + Ki (z_i − ∫e)
//!     + H(q)⁻¹ (Δτ + d),      Δτ = τ_id(x̃_i, ν_i) − τ_id(x(t), ν_i)
//! ```
//!
//! (`fb = Kp e + Kv ė + Ki ∫e`, `τ_id(x, ν) = H(q)ν + n(x)`). Each term is bounded
//! from a priori bounds on `|e|`, `|ė|`, `|fb|` (which the sets computed with the
//! resulting `W` then confirm: a fixed point, certified), the trajectory's
//! speeds, accelerations and jerks, the noise, and slopes of the inverse
//! dynamics precomputed here over the joint limits. A join of the desired
//! trajectory inside a hold contributes a *pulse* (its jumps of `q̈_des`, and of
//! `Kp q_des`, `Kv q̇_des`), bounded separately with the kernels of
//! [`crate::reach::JointErrorReach::pulse`]. Everything is divided by
//! `1 − Kv T_s` because `ė(s_i) − ė(t)` contains `w` itself.
//!
//! With `T_s = 0` and no noise this is exactly the paper's `W = H⁻¹ τ_ME`.
//!
//! Files, one concept each (private modules, re-exported here):
//! * `slopes` — [`DynamicsSlopes`]: bounds of the inverse dynamics' parts and
//!   their slopes over the joint limits, from a cell table or by dual numbers
//!   over sub-boxes;
//! * `second_derivatives` — the second derivatives of `H` and `g` over the
//!   widened limits, computed once per model and shared;
//! * `a_priori` — [`MotionBounds`] of the desired motion and the
//!   [`ErrorEnvelope`]s the a priori bounds of the fixed point rest on;
//! * `control` — [`SampledControl`], the controller model of one robot;
//! * `fixed_point` — the bound map and its certified fixed point
//!   ([`SampledControl::disturbance`], [`DisturbanceBound`], [`SampledError`]).

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

mod a_priori;
mod control;
mod fixed_point;
mod second_derivatives;
mod slopes;

pub use a_priori::{ErrorEnvelope, MotionBounds};
pub use control::SampledControl;
pub use fixed_point::{DisturbanceBound, SampledError};
pub use slopes::DynamicsSlopes;

#[cfg(test)]
mod tests;
