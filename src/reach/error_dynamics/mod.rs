//! The closed-loop error dynamics of computed-torque control (paper eq. 4),
//! one small linear system per joint, and its reachable sets by superposition
//! — for the law evaluated continuously (the paper) or, as drives run it,
//! every minor cycle `T_s` and held (`docs/maths.md` §2–3).
//!
//! With `e = q_des − q`, `x = (∫e, e, ė)` per joint and `k = (Ki, Kp, Kv)`:
//! * continuous law: `ẋ = A x − b u` with `ë = −kᵀx − u`;
//! * sampled law (samples at `s_i = i·T_s`, the request's `t_k` is `s_0`): during
//!   a hold the feedback is the sample's, `ë(t) = −kᵀx(s_i) − u(t)`, so over
//!   `τ ∈ [0, T_s]` after a sample `x(s_i + τ) = M(τ) x(s_i) − ∫ e^{A₀(τ−σ)} b u`,
//!   `M(τ) = e^{A₀τ} − γ(τ) kᵀ` with the double integrator `A₀` (nilpotent:
//!   `e^{A₀τ}` is a polynomial) and `γ(τ) = (τ³/6, τ²/2, τ)`; `Ψ = M(T_s)`.
//!
//! `|u_j| ≤ W_j` is the disturbance: in the paper `W = H⁻¹(Q_limits)·τ_ME`;
//! here also what the drive's sampling and noise add beyond the exactly
//! modelled hold ([`crate::reach::SampledControl`]). `W` is chosen per request
//! and per phase of a candidate; the input part of the sets is linear in it.
//! Gains are diagonal, so the system splits into one 3-D system per joint
//! (PD: `Ki = 0`, the integral is carried along and never read).
//!
//! Everything a request needs is a support value in three fixed directions
//! `d` (`e`, `ė`, and `ℓ = k` for the feedback `Kp e + Kv ė + Ki ∫e = ν − q̈_des`
//! of the continuous law), so the constructor precomputes, for every
//! *segment* of time (an interval of the grid, or the part of it inside one
//! hold), the linear forms `a₀ = Φ_aᵀd`, `a₁ = Φ_bᵀd` (transition at the
//! segment's ends) and `a_F = (F Φ_a)ᵀd` (deviation from the chord: CORA's
//! correction for the continuous law; the exact chord error of the polynomial
//! `M(τ)` when sampled). The homogeneous support of a box `X₀ = m ± r` is
//! `max_{i=0,1} (sup(a_iᵀm) + rᵀ|a_i|) + sup(a_Fᵀm) + rᵀ|a_F|` per segment.
//!
//! The input part for `W = 1`: continuous, `U_k = Σ_{j≤k} h_{P(δ)}(Φ_jᵀd)`
//! (the support of `P(t_{k+1})`, containing `P(t)` for every earlier `t`);
//! sampled, the support over a segment of hold `h` is at most
//! `Σ_{lag<h} h_{P_hold}(Ψ^{lag ᵀ} M_segᵀ d) + Σ_i |d_i| c_i(τ_end)` with the
//! one-hold input set `P_hold ⊆ box(c(T_s))`, `c(τ) = (τ³/6, τ²/2, τ)`. A bound
//! `W₁` before a split time and `W₂ ≥ W₁` from it on splits the sum by lag.
//!
//! A join of the desired trajectory inside a hold acts as an input on at most
//! one sample time (the drive still uses the old piece's acceleration until
//! its next sample): its effect is a jump in `box(c(T_s))` at that sample,
//! whose response is tabulated per hold lag ([`JointErrorReach::pulse`]).
//!
//! A request then costs a few dot products per joint and segment, each
//! evaluated in plain floating point and widened once by a bound on its
//! rounding error (`SupportForm::box_support`). The precomputed quantities are
//! outward-rounded intervals; the transitions are interval products.
//!
//! Files, one concept each (private modules, re-exported here):
//! * `types` — the public types: the tables of every joint ([`ErrorReach`],
//!   [`JointErrorReach`]), the initial box, the per-interval bounds, the
//!   phased disturbance bound and the construction errors;
//! * `forms` — the support forms of a segment and their one-widening box
//!   supports, and the hull forms of a block of [`HOM_BLOCK`] intervals;
//! * `hold` — the sampled law's hold transition `M(τ)` as polynomials, its
//!   chord error, the one-hold input box and how the grid sits against the
//!   samples;
//! * `input` — the tabulated input part and its phased supports;
//! * `building` — the tables' construction, continuous and sampled, and the
//!   horizon-wide gains derived from them;
//! * `queries` — what a request asks of one joint's tables: homogeneous
//!   bounds per interval and per block, input bounds, pulses, gains.

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};

use crate::interval::Interval;

mod building;
mod forms;
mod hold;
mod input;
mod queries;
mod types;

pub use forms::HOM_BLOCK;
pub use types::{
    ErrorInterval, ErrorReach, InitialError, InputPhases, JointErrorReach, ReachError,
};

/// State dimension of one joint's error system: `(∫e, e, ė)`.
pub const ERR_DIM: usize = 3;

/// The directions whose supports are precomputed: `e`, `ė` and the feedback
/// `ℓ = (Ki, Kp, Kv)`, in this order.
pub const DIRECTIONS: usize = 3;

type Vec3 = SVector<f64, ERR_DIM>;
type IVec3 = SVector<Interval, ERR_DIM>;
type IMat3 = SMatrix<Interval, ERR_DIM, ERR_DIM>;

#[cfg(test)]
mod tests;
