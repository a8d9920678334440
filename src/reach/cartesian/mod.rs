//! Mapping joint boxes to Cartesian space: one enclosure per link and time
//! interval (paper Sec. IV-B, eq. 6).
//!
//! For a joint box `[q] = c ± r` and a point `x` fixed in link `k`'s frame,
//! `p(q) = F_k(q) x` is linearised at `c` with a Lagrange remainder:
//! `p(q) ∈ p(c) + Σ_i J_i(c) (q_i − c_i) + ½ Σ_ij (q_i − c_i)(q_j − c_j) ∂²p/∂q_i∂q_j(ξ)`.
//! For revolute joints `J_i = z_{i-1} × (p − o_{i-1})` (joint `i` rotates about
//! `z_{i-1}` through `o_{i-1}`) and, for `i ≤ j ≤ k`,
//! `∂²p/∂q_i∂q_j = z_{i-1} × (z_{j-1} × (p − o_{j-1}))`, whose length is at most
//! `|p − o_{j-1}| ≤ L_{j,k}(x) = Σ_{l=j}^{k} |p*_l| + |x|` for *every* `q`. The
//! remainder is therefore inside a ball of radius
//! `ρ = ½ Σ_{i,j≤k} r_i r_j L_{max(i,j),k}(x)` — second order in the box
//! radius, cheap, and sound for boxes of any size (beyond the paper, which
//! bounds the second derivatives over all of `Q_limits`).
//! `p(c)` and `J_i(c)` are evaluated at the point `c` as floats with rigorous
//! radii (the frames by [`super::frames`], the points and supports as float
//! sums widened once), so rounding is enclosed too; the outward-rounded
//! interval evaluation of the same formulas is their test reference.
//!
//! A link's body is a union of capsules, each a segment `a–b` anywhere in the
//! link frame inflated by its radius; a capsule's set is contained in
//! `conv(P_a ∪ P_b) ⊕ ball(radius)` where `P_a`, `P_b` are the endpoint
//! enclosures above, so its support along `n` is
//! `max(h_{P_a}(n), h_{P_b}(n)) + radius·|n|`, and the link's the largest over
//! its capsules.
//!
//! Files, one concept each (private modules, re-exported here):
//! * `geometry` — [`CartesianModel`]: the points every link's capsules need,
//!   shared between links, with their distance bounds `L_{j,k}(x)`;
//! * `enclosure` — [`PointEnclosure`], [`CapsuleEnclosure`],
//!   [`LinkEnclosure`]: the enclosures over a joint box, their supports and
//!   zonotopes;
//! * `linearization` — [`Linearization`]: the robot linearised at a box
//!   centre (midpoint–radius points and axes, remainder radii), its reusable
//!   storage and the per-link enclosures ([`link_enclosures`]);
//! * `support` — the float support of every link body along a direction
//!   ([`Linearization::max_support`]), widened once, and its interval
//!   reference.

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

mod enclosure;
mod geometry;
mod linearization;
mod support;

pub use enclosure::{CapsuleEnclosure, LinkEnclosure, PointEnclosure};
pub use geometry::{CapsuleGeometry, CartesianModel, LinkGeometry};
pub use linearization::{Linearization, LinearizationBuffers, link_enclosures};

#[cfg(test)]
mod tests;
