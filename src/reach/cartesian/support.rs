//! The support of every link body along a direction from a
//! [`Linearization`] (`docs/maths.md` §4 and §5, the light-curtain test): per
//! point `nᵀp + Σ_i r_i |(n × z_i)·(p − o_i)| + ρ·|n|` as a float sum widened
//! once (as the error dynamics' box supports, §2 "One-widening float
//! supports"), the larger end per capsule plus its radius, and the
//! outward-rounded interval evaluation it is tested against.

use super::Linearization;
use super::enclosure::max_nan_up;
#[cfg(test)]
use super::linearization::icross;
use crate::interval::{Interval, round_up};
use crate::robot::MAX_DOF;
#[cfg(test)]
use crate::robot::spatial::V3;

#[cfg(test)]
pub(super) fn idot(a: &V3<Interval>, b: &V3<Interval>) -> Interval {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The parts of a point's support along `n` that depend on joint `i`'s axis
/// and `n` only: `u = n × ẑ_i`, `|n| ⊗ |ẑ_i|` and `|n| ⊗ r_z,i` (the absolute
/// cross products of [`Linearization::point_support`]).
#[derive(Clone, Copy, Debug, Default)]
struct AxisDir {
    u: [f64; 3],
    uz: [f64; 3],
    ur: [f64; 3],
}

/// The relative widening of the float supports, `2⁻⁴⁷`: at least `2γ₂₇`,
/// the longest chain of roundings in one term of [`Linearization::max_support`]
/// for up to [`crate::robot::MAX_DOF`] joints (cross product 2, difference 1,
/// dot 3, lever weight 1, the sum over `3 + n` terms).
pub(super) const SUPPORT_ERR: f64 = 7.105427357601002e-15;

impl Linearization<'_> {
    /// An upper bound of `max nᵀx` over every point of every link body, for a
    /// direction `n` with `|n| ≤ n_norm`: per point
    /// `nᵀp + Σ_i r_i |(n × z_i)·(p − o_i)| + ρ·|n|` (the support of its
    /// enclosure, since `nᵀ(z × d) = (n × z)·d`), the larger end per link, plus
    /// the capsule radius. NaN-safe: a NaN reads as `+inf`.
    pub fn max_support(&self, n: [f64; 3], n_norm: f64) -> f64 {
        // the points' supports, each computed once (no allocation for up to
        // 64 points)
        let mut stack = [f64::NAN; 64];
        let mut heap = Vec::new();
        let points = self.center_mr.len();
        let cache: &mut [f64] = if points <= stack.len() {
            &mut stack[..points]
        } else {
            heap.resize(points, f64::NAN);
            &mut heap
        };
        let dirs = self.axis_dirs(n);
        let mut best = f64::NEG_INFINITY;
        for caps in &self.geometry.links {
            for c in &caps.capsules {
                let mut seg = f64::NEG_INFINITY;
                for &e in &c.ends {
                    if cache[e].is_nan() {
                        cache[e] = self.point_support_with(e, n, n_norm, &dirs);
                    }
                    seg = max_nan_up(seg, cache[e]);
                }
                let h = if seg.is_finite() {
                    (Interval::point(seg) + Interval::point(c.radius) * Interval::point(n_norm))
                        .hi()
                } else {
                    seg
                };
                best = max_nan_up(best, h);
            }
        }
        best
    }

    /// The support of point `e`'s enclosure along `n` as a float sum with one
    /// widening (as `error_dynamics`' box supports). With every input in
    /// midpoint–radius form (`p ∈ p̂ ± r_p`, `z_i ∈ ẑ_i ± r_z`, `o_i ∈ ô_i ± r_o`)
    /// and `L_i = (n × z_i)·(p − o_i)`:
    /// `|L_i| ≤ |L̂_i| + γ·A_i + B_i`, where `L̂_i` is computed from the
    /// midpoints in round-to-nearest, `A_i = Σ_c (|n|⊗|ẑ|)_c (|p̂_c| + |ô_c|)`
    /// bounds its rounding (`(|n|⊗x)_c = |n_a| x_b + |n_b| x_a`, the absolute
    /// cross product) and
    /// `B_i = Σ_c (|n|⊗r_z)_c (|p̂ − ô|_c + r_p,c + r_o,c) + (|n|⊗|ẑ|)_c (r_p,c + r_o,c)`
    /// the radii; `nᵀp ≤ nᵀp̂ + Σ|n_c| r_p,c`. The sum's own rounding (at most
    /// 27 in a chain) is covered by `2⁻⁴⁷` of the absolute terms; underflow by
    /// `TINY`s (products of these magnitudes never come near the subnormals).
    #[cfg(test)]
    pub(super) fn point_support(&self, e: usize, n: [f64; 3], n_norm: f64) -> f64 {
        self.point_support_with(e, n, n_norm, &self.axis_dirs(n))
    }

    /// The per-axis parts of [`Linearization::point_support`] that depend on
    /// the direction only, once per query instead of once per point and axis.
    fn axis_dirs(&self, n: [f64; 3]) -> [AxisDir; MAX_DOF] {
        let na = n.map(f64::abs);
        // the absolute cross product |n| ⊗ x
        let across = |x: [f64; 3]| {
            [
                na[1] * x[2] + na[2] * x[1],
                na[2] * x[0] + na[0] * x[2],
                na[0] * x[1] + na[1] * x[0],
            ]
        };
        let mut dirs = [AxisDir::default(); MAX_DOF];
        for (d, ax) in dirs
            .iter_mut()
            .zip(&self.axes_mr)
            .take(self.geometry.links.len())
        {
            let z = ax.z;
            *d = AxisDir {
                u: [
                    n[1] * z[2] - n[2] * z[1],
                    n[2] * z[0] - n[0] * z[2],
                    n[0] * z[1] - n[1] * z[0],
                ],
                uz: across(z.map(f64::abs)),
                ur: across(ax.z_rad),
            };
        }
        dirs
    }

    /// [`Linearization::point_support`] with the direction's per-axis parts
    /// `dirs` ([`Linearization::axis_dirs`]).
    fn point_support_with(
        &self,
        e: usize,
        n: [f64; 3],
        n_norm: f64,
        dirs: &[AxisDir; MAX_DOF],
    ) -> f64 {
        let (p, p_rad) = &self.center_mr[e];
        let na = n.map(f64::abs);
        let mut centre = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
        let mut abs = (n[0] * p[0]).abs() + (n[1] * p[1]).abs() + (n[2] * p[2]).abs();
        let mut spread = na[0] * p_rad[0] + na[1] * p_rad[1] + na[2] * p_rad[2];
        if let Some(k) = self.owner(e) {
            for i in 0..=k {
                let ri = self.r[i];
                if ri <= 0.0 {
                    continue;
                }
                let ax = &self.axes_mr[i];
                let o = ax.o;
                let AxisDir { u, uz, ur } = dirs[i];
                let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                let lever = (u[0] * d[0] + u[1] * d[1] + u[2] * d[2]).abs();
                let mut a_i = 0.0;
                let mut b_i = 0.0;
                for c in 0..3 {
                    let rd = p_rad[c] + ax.o_rad[c];
                    a_i += uz[c] * (p[c].abs() + o[c].abs());
                    b_i += ur[c] * (d[c].abs() + rd) + uz[c] * rd;
                }
                centre += ri * lever;
                abs += ri * (lever + a_i);
                spread += ri * b_i;
            }
        }
        let rho = self.remainders[e] * n_norm;
        let err = (abs + spread + rho) * SUPPORT_ERR + 64.0 * crate::interval::TINY;
        round_up(centre + spread + rho + err)
    }

    /// [`Linearization::max_support`] in outward-rounded interval arithmetic
    /// (the reference the float sums are tested against).
    #[cfg(test)]
    pub(super) fn max_support_intervals(&self, n: [f64; 3], n_norm: f64) -> f64 {
        let ni = n.map(Interval::point);
        let nn = Interval::point(n_norm);
        let u: Vec<(V3<Interval>, Interval)> = (0..self.geometry.links.len())
            .map(|i| {
                let (z, o) = self.axis(i);
                let u = icross(ni, z);
                let uo = idot(&u, &o);
                (u, uo)
            })
            .collect();
        let point_support: Vec<f64> = (0..self.center_mr.len())
            .zip(&self.remainders)
            .map(|(e, &rho)| {
                let p = &self.center(e);
                let mut h = idot(&ni, p);
                if let Some(k) = self.owner(e) {
                    for i in 0..=k {
                        if self.r[i] > 0.0 {
                            let (ui, uo) = &u[i];
                            let lever = idot(ui, p) - *uo;
                            h += Interval::point(lever.mag()).mul_point(self.r[i]);
                        }
                    }
                }
                (h + Interval::point(rho) * nn).hi()
            })
            .collect();
        self.geometry
            .links
            .iter()
            .flat_map(|l| &l.capsules)
            .map(|c| {
                let seg = c
                    .ends
                    .iter()
                    .map(|&e| point_support[e])
                    .fold(f64::NEG_INFINITY, max_nan_up);
                if !seg.is_finite() {
                    return seg;
                }
                (Interval::point(seg) + Interval::point(c.radius) * nn).hi()
            })
            .fold(f64::NEG_INFINITY, max_nan_up)
    }
}
