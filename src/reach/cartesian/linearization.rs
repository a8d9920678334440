//! The robot linearised at the centre `c` of a joint box (paper eq. 6,
//! `docs/maths.md` §4, "Linearisation with a remainder"): every point's
//! `p(c)` and the joint axes there in midpoint–radius form (from
//! [`crate::reach::frames`]), the box radii and every point's
//! Lagrange-remainder radius `ρ = ½ Σ_{m≤k} L_m t_m`; the storage kept between
//! linearisations, and the per-link enclosures built from it.

use super::support::SUPPORT_ERR;
use super::{CapsuleEnclosure, CartesianModel, LinkEnclosure, PointEnclosure};
use crate::interval::{Interval, round_up};
use crate::reach::frames::{AxisMidRad, FrameMidRad, frames_at};
use crate::robot::spatial::V3;
use crate::robot::{MAX_DOF, RobotModel};

pub(super) fn icross(a: V3<Interval>, b: V3<Interval>) -> V3<Interval> {
    crate::robot::spatial::cross(a, b)
}

/// The robot linearised at the centre of a joint box: frame origins and other
/// link points at `c` (midpoint–radius floats), the joint axes there,
/// the box radii `r`, and every point's Lagrange-remainder radius. Answers
/// support queries for all links at once (the light-curtain test) and builds
/// the per-link enclosures (the `sets` of a response).
#[derive(Clone, Debug)]
pub struct Linearization<'g> {
    /// `p(c)` of every point in midpoint–radius form, `p(c) ∈ p̂ ± r_p`
    /// componentwise.
    pub(super) center_mr: Vec<([f64; 3], [f64; 3])>,
    /// Remainder-ball radius of every point, m.
    pub(super) remainders: Vec<f64>,
    /// Joint axes `z_{i-1}` and points `o_{i-1}` on them, in midpoint–radius
    /// form (the first `dof` entries).
    pub(super) axes_mr: [AxisMidRad; MAX_DOF],
    /// Box radii, rad (the first `dof` entries; 0 beyond).
    pub(super) r: [f64; MAX_DOF],
    /// The capsules (point indices per link).
    pub(super) geometry: &'g CartesianModel,
}

/// An upper bound of the exact value of a float sum of at most
/// `3 MAX_DOF + 3 = 51` roundings of non-negative products (the remainder
/// radius `½ Σ_m L_m t_m`; `γ₅₁ < 2⁻⁴⁷`): `ρ (1 + 2⁻⁴⁷)` plus the underflow,
/// rounded up.
fn remainder_bound(rho: f64) -> f64 {
    round_up(rho + rho * SUPPORT_ERR + 64.0 * crate::interval::TINY)
}

/// The storage of a [`Linearization`], kept between linearisations so that
/// a caller linearising at every span allocates once
/// ([`Linearization::with_buffers`], [`Linearization::into_buffers`]).
#[derive(Clone, Debug, Default)]
pub struct LinearizationBuffers {
    center_mr: Vec<([f64; 3], [f64; 3])>,
    remainders: Vec<f64>,
}

impl<'g> Linearization<'g> {
    /// Linearises `model` over the joint box `q` (rad).
    pub fn new(model: &RobotModel, geometry: &'g CartesianModel, q: &[Interval]) -> Self {
        Self::with_buffers(model, geometry, q, LinearizationBuffers::default())
    }

    /// [`Linearization::new`] in `buffers` (cleared first; the result is the
    /// same whatever they held).
    pub fn with_buffers(
        model: &RobotModel,
        geometry: &'g CartesianModel,
        q: &[Interval],
        buffers: LinearizationBuffers,
    ) -> Self {
        let n = model.dof();
        assert_eq!(q.len(), n, "Linearization: q has the wrong length");
        assert!(n <= MAX_DOF, "Linearization: more than MAX_DOF joints");
        let mut c = [0.0; MAX_DOF];
        let mut r = [0.0; MAX_DOF];
        for (i, x) in q.iter().enumerate() {
            (c[i], r[i]) = x.mid_rad();
        }
        let mut frames_mr = [FrameMidRad::IDENTITY; MAX_DOF];
        frames_at(model, &c[..n], &mut frames_mr[..n]);
        let mut axes_mr = [AxisMidRad::BASE; MAX_DOF];
        for i in 1..n {
            axes_mr[i] = frames_mr[i - 1].axis();
        }
        // t_m = r_m (r_m + 2 S_m) with S_m = Σ_{i<m} r_i, so that
        // Σ_{i,j≤k} r_i r_j L_{max(i,j)} = Σ_{m≤k} L_m t_m: float sums of
        // non-negative terms, widened once per point (`remainder_bound`)
        let mut t = [0.0; MAX_DOF];
        let mut prefix = 0.0;
        for (tm, &rm) in t.iter_mut().zip(&r[..n]) {
            *tm = rm * (rm + 2.0 * prefix);
            prefix += rm;
        }
        let LinearizationBuffers {
            mut center_mr,
            mut remainders,
        } = buffers;
        center_mr.clear();
        remainders.clear();
        center_mr.reserve(geometry.points.len());
        remainders.reserve(geometry.points.len());
        for p in &geometry.points {
            let Some(k) = p.link else {
                center_mr.push(([0.0; 3], [0.0; 3]));
                remainders.push(0.0);
                continue;
            };
            center_mr.push(frames_mr[k].point(p.x));
            let mut rho = 0.0;
            for m in 0..=k {
                rho += p.dist[m] * t[m];
            }
            remainders.push(remainder_bound(0.5 * rho));
        }
        Linearization {
            center_mr,
            remainders,
            axes_mr,
            r,
            geometry,
        }
    }

    /// Its storage, for the next [`Linearization::with_buffers`].
    pub fn into_buffers(self) -> LinearizationBuffers {
        LinearizationBuffers {
            center_mr: self.center_mr,
            remainders: self.remainders,
        }
    }

    /// The link moving point `e` (`None`: fixed).
    #[inline]
    pub(super) fn owner(&self, e: usize) -> Option<usize> {
        self.geometry.points[e].link
    }

    /// Joint `i`'s axis `z_{i-1}` and point `o_{i-1}` as intervals (from
    /// their midpoint–radius form).
    pub(super) fn axis(&self, i: usize) -> (V3<Interval>, V3<Interval>) {
        let a = &self.axes_mr[i];
        let iv =
            |m: [f64; 3], r: [f64; 3]| std::array::from_fn(|c| Interval::point(m[c]).inflate(r[c]));
        (iv(a.z, a.z_rad), iv(a.o, a.o_rad))
    }

    /// `p(c)` of point `e` as intervals (from its midpoint–radius form).
    pub(super) fn center(&self, e: usize) -> V3<Interval> {
        let (m, r) = &self.center_mr[e];
        std::array::from_fn(|c| Interval::point(m[c]).inflate(r[c]))
    }

    fn point_enclosure(&self, e: usize) -> PointEnclosure {
        let p = self.center(e);
        let gens = match self.owner(e) {
            None => Vec::new(),
            Some(k) => (0..=k)
                .filter(|&i| self.r[i] > 0.0)
                .map(|i| {
                    let (z, o) = self.axis(i);
                    let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                    icross(z, d).map(|v| v * self.r[i])
                })
                .collect(),
        };
        PointEnclosure {
            center: p,
            gens,
            remainder: self.remainders[e],
        }
    }

    /// The enclosure of frame `k`'s origin (`O_k`, carried by link `k`) over
    /// the box; `None` past the last frame.
    pub fn origin(&self, k: usize) -> Option<PointEnclosure> {
        (k + 1 < self.center_mr.len() && self.owner(k + 1) == Some(k))
            .then(|| self.point_enclosure(k + 1))
    }

    /// The per-link enclosures (for output and zonotope tests).
    pub fn enclosures(&self) -> Vec<LinkEnclosure> {
        self.geometry
            .links
            .iter()
            .map(|l| LinkEnclosure {
                capsules: l
                    .capsules
                    .iter()
                    .map(|c| CapsuleEnclosure {
                        ends: c.ends.iter().map(|&e| self.point_enclosure(e)).collect(),
                        radius: c.radius,
                    })
                    .collect(),
            })
            .collect()
    }
}

/// Encloses every link of the robot over the joint box `q` (rad): one
/// [`LinkEnclosure`] per link.
pub fn link_enclosures(
    model: &RobotModel,
    geometry: &CartesianModel,
    q: &[Interval],
) -> Vec<LinkEnclosure> {
    Linearization::new(model, geometry, q).enclosures()
}
