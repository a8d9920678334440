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

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

use super::frames::{AxisMidRad, FrameMidRad, frames_at};
use crate::interval::{Interval, round_up};
use crate::robot::spatial::V3;
use crate::robot::{MAX_DOF, RobotModel};
use crate::zonotope::{Zonotope, ZonotopeError};
use nalgebra::Vector3;

/// A point fixed in a link's frame (or the base origin) whose enclosure the
/// linearisation computes once and every link containing it shares.
#[derive(Clone, Debug)]
struct PointSpec {
    /// The link (frame index); `None` for the base origin.
    link: Option<usize>,
    /// Coordinates in the link frame, m (zero for a frame origin).
    x: [f64; 3],
    /// `dist[j]`: upper bound of `|p − o_{j-1}|` over all configurations for
    /// the joints `j ≤ link` that move the point, m.
    dist: Vec<f64>,
}

/// One capsule of a link: the segment between two points (indices into the
/// model's points; one index when they coincide) inflated by a radius.
#[derive(Clone, Debug)]
pub struct CapsuleGeometry {
    /// Indices of the segment ends.
    pub ends: Vec<usize>,
    /// Capsule radius, m.
    pub radius: f64,
}

/// One link's collision body: the union of its capsules.
#[derive(Clone, Debug)]
pub struct LinkGeometry {
    /// The capsules (possibly none).
    pub capsules: Vec<CapsuleGeometry>,
}

/// The geometry of every link: the points to enclose and the capsules.
///
/// Frame origins are shared points: `O_k` belongs to the *first* link that
/// carries it (it moves with joints `1..=k` only — fewer generators and a
/// smaller remainder than seen from link `k+1`), so a capsule end at link
/// `k+1`'s `−p*` reuses it.
#[derive(Clone, Debug)]
pub struct CartesianModel {
    points: Vec<PointSpec>,
    /// Per link, base to tip.
    pub links: Vec<LinkGeometry>,
}

fn norm_up(v: [f64; 3]) -> f64 {
    v.iter()
        .map(|&x| Interval::point(x).sqr())
        .sum::<Interval>()
        .sqrt()
        .hi()
}

impl CartesianModel {
    /// Precomputes the link geometry of `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        let plen: Vec<f64> = model
            .links
            .iter()
            .map(|l| {
                let p = &l.dh.pstar;
                p.iter().map(|x| x.sqr()).sum::<Interval>().sqrt().hi()
            })
            .collect();
        let dist = |k: usize, x: [f64; 3]| -> Vec<f64> {
            let xn = norm_up(x);
            (0..=k)
                .map(|j| {
                    let chain: Interval = plen[j..=k].iter().map(|&v| Interval::point(v)).sum();
                    (chain + Interval::point(xn)).hi()
                })
                .collect()
        };
        // point 0: the base origin; point k+1: the origin of frame k+1 (link k)
        let mut points = vec![PointSpec {
            link: None,
            x: [0.0; 3],
            dist: Vec::new(),
        }];
        for k in 0..n {
            points.push(PointSpec {
                link: Some(k),
                x: [0.0; 3],
                dist: dist(k, [0.0; 3]),
            });
        }
        let mut links = Vec::with_capacity(n);
        for (k, l) in model.links.iter().enumerate() {
            let back = [
                -l.dh.pstar[0].mid(),
                -l.dh.pstar[1].mid(),
                -l.dh.pstar[2].mid(),
            ];
            let exact_back = l.dh.pstar_point.map(|p| [-p[0], -p[1], -p[2]]);
            let mut index = |x: [f64; 3]| -> usize {
                if x == [0.0; 3] {
                    k + 1
                } else if Some(x) == exact_back || (exact_back.is_none() && x == back) {
                    // frame k's origin seen from frame k+1: exact only when p* is
                    k
                } else {
                    points.push(PointSpec {
                        link: Some(k),
                        x,
                        dist: dist(k, x),
                    });
                    points.len() - 1
                }
            };
            let capsules = l
                .collision
                .iter()
                .map(|c| {
                    let ia = index(c.a);
                    let ib = if c.b == c.a { ia } else { index(c.b) };
                    CapsuleGeometry {
                        ends: if ia == ib { vec![ia] } else { vec![ia, ib] },
                        radius: c.radius,
                    }
                })
                .collect();
            links.push(LinkGeometry { capsules });
        }
        CartesianModel { points, links }
    }
}

/// The enclosure of one point of a link over a joint box:
/// `center ⊕ Σ_i gens[i]·[−1, 1] ⊕ ball(remainder)`.
#[derive(Clone, Debug)]
pub struct PointEnclosure {
    /// `p(c)`, m.
    pub center: [Interval; 3],
    /// `J_i(c)·r_i` for the joints that move the point, m.
    pub gens: Vec<[Interval; 3]>,
    /// Radius of the Lagrange-remainder ball, m.
    pub remainder: f64,
}

impl PointEnclosure {
    /// An upper bound of `max nᵀp` over the enclosure.
    pub fn support(&self, n: [f64; 3], n_norm: f64) -> f64 {
        let dot = |v: &[Interval; 3]| v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
        let mut h = dot(&self.center);
        for g in &self.gens {
            h += Interval::point(dot(g).mag());
        }
        (h + Interval::point(self.remainder) * Interval::point(n_norm)).hi()
    }

    /// A zonotope containing the enclosure (the ball by its bounding box).
    pub fn zonotope(&self) -> Result<Zonotope<3>, ZonotopeError> {
        let mut slack = [self.remainder; 3];
        let mut center = Vector3::zeros();
        for a in 0..3 {
            let (m, r) = self.center[a].mid_rad();
            center[a] = m;
            slack[a] = (Interval::point(slack[a]) + Interval::point(r)).hi();
        }
        let mut gens = Vec::with_capacity(self.gens.len() + 3);
        for g in &self.gens {
            let mut v = Vector3::zeros();
            for a in 0..3 {
                let (m, r) = g[a].mid_rad();
                v[a] = m;
                slack[a] = (Interval::point(slack[a]) + Interval::point(r)).hi();
            }
            gens.push(v);
        }
        for (a, &s) in slack.iter().enumerate() {
            if s > 0.0 {
                let mut v = Vector3::zeros();
                v[a] = s;
                gens.push(v);
            }
        }
        Zonotope::new(center, gens)
    }
}

/// The enclosure of one capsule of a link over a joint box.
#[derive(Clone, Debug)]
pub struct CapsuleEnclosure {
    /// The segment ends' enclosures.
    pub ends: Vec<PointEnclosure>,
    /// Capsule radius, m.
    pub radius: f64,
}

impl CapsuleEnclosure {
    /// An upper bound of `max nᵀx` over every point of the capsule, for a
    /// direction `n` (any length; `n_norm ≥ |n|`); NaN-safe (a NaN is `+inf`).
    pub fn support(&self, n: [f64; 3], n_norm: f64) -> f64 {
        let seg = self
            .ends
            .iter()
            .map(|e| e.support(n, n_norm))
            .fold(f64::NEG_INFINITY, max_nan_up);
        if !seg.is_finite() {
            return seg;
        }
        (Interval::point(seg) + Interval::point(self.radius) * Interval::point(n_norm)).hi()
    }

    /// A zonotope containing the capsule: `enclose(P_a, P_b) ⊕ box(radius)`.
    pub fn zonotope(&self) -> Result<Zonotope<3>, ZonotopeError> {
        let mut z = self.ends[0].zonotope()?;
        for e in &self.ends[1..] {
            z = z.enclose(&e.zonotope()?)?;
        }
        if self.radius > 0.0 {
            let r = Interval::new(-self.radius, self.radius).expect("radius >= 0");
            z = z.minkowski_sum(&Zonotope::from_intervals(&[r, r, r])?)?;
        }
        Ok(z)
    }
}

/// The larger of `a` and `b`, `+inf` when either is NaN: a support bound that
/// cannot be computed must not read as "far away".
fn max_nan_up(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::INFINITY
    } else {
        a.max(b)
    }
}

/// The enclosure of one link over a joint box: its capsules'.
#[derive(Clone, Debug)]
pub struct LinkEnclosure {
    /// Per capsule.
    pub capsules: Vec<CapsuleEnclosure>,
}

impl LinkEnclosure {
    /// An upper bound of `max nᵀx` over every point of the link's body, for a
    /// direction `n` (any length; `n_norm ≥ |n|`); `-inf` without capsules.
    pub fn support(&self, n: [f64; 3], n_norm: f64) -> f64 {
        self.capsules
            .iter()
            .map(|c| c.support(n, n_norm))
            .fold(f64::NEG_INFINITY, max_nan_up)
    }

    /// A zonotope containing the link's body (the capsules' zonotopes
    /// enclosed together), `None` for a link without capsules.
    pub fn zonotope(&self) -> Result<Option<Zonotope<3>>, ZonotopeError> {
        let mut z: Option<Zonotope<3>> = None;
        for c in &self.capsules {
            let zc = c.zonotope()?;
            z = Some(match z {
                None => zc,
                Some(z) => z.enclose(&zc)?,
            });
        }
        Ok(z)
    }
}

fn icross(a: V3<Interval>, b: V3<Interval>) -> V3<Interval> {
    crate::robot::spatial::cross(a, b)
}

#[cfg(test)]
fn idot(a: &V3<Interval>, b: &V3<Interval>) -> Interval {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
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
    center_mr: Vec<([f64; 3], [f64; 3])>,
    /// Remainder-ball radius of every point, m.
    remainders: Vec<f64>,
    /// Joint axes `z_{i-1}` and points `o_{i-1}` on them, in midpoint–radius
    /// form (the first `dof` entries).
    axes_mr: [AxisMidRad; MAX_DOF],
    /// Box radii, rad (the first `dof` entries; 0 beyond).
    r: [f64; MAX_DOF],
    /// The capsules (point indices per link).
    geometry: &'g CartesianModel,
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

/// An upper bound of the exact value of a float sum of at most
/// `3 MAX_DOF + 3 = 51` roundings of non-negative products (the remainder
/// radius `½ Σ_m L_m t_m`; `γ₅₁ < 2⁻⁴⁷`): `ρ (1 + 2⁻⁴⁷)` plus the underflow,
/// rounded up.
fn remainder_bound(rho: f64) -> f64 {
    round_up(rho + rho * SUPPORT_ERR + 64.0 * crate::interval::TINY)
}

/// The relative widening of the float supports, `2⁻⁴⁷`: at least `2γ₂₇`,
/// the longest chain of roundings in one term of [`Linearization::max_support`]
/// for up to [`crate::robot::MAX_DOF`] joints (cross product 2, difference 1,
/// dot 3, lever weight 1, the sum over `3 + n` terms).
const SUPPORT_ERR: f64 = 7.105427357601002e-15;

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
    fn owner(&self, e: usize) -> Option<usize> {
        self.geometry.points[e].link
    }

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
    fn point_support(&self, e: usize, n: [f64; 3], n_norm: f64) -> f64 {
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
    fn max_support_intervals(&self, n: [f64; 3], n_norm: f64) -> f64 {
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

    /// Joint `i`'s axis `z_{i-1}` and point `o_{i-1}` as intervals (from
    /// their midpoint–radius form).
    fn axis(&self, i: usize) -> (V3<Interval>, V3<Interval>) {
        let a = &self.axes_mr[i];
        let iv =
            |m: [f64; 3], r: [f64; 3]| std::array::from_fn(|c| Interval::point(m[c]).inflate(r[c]));
        (iv(a.z, a.z_rad), iv(a.o, a.o_rad))
    }

    /// `p(c)` of point `e` as intervals (from its midpoint–radius form).
    fn center(&self, e: usize) -> V3<Interval> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Data, forward_kinematics};

    /// A support that is not a number is the worst case, never "far away":
    /// folds over capsules and links stay NaN-safe.
    #[test]
    fn a_nan_support_is_infinite() {
        assert_eq!(max_nan_up(f64::NAN, 1.0), f64::INFINITY);
        assert_eq!(max_nan_up(1.0, f64::NAN), f64::INFINITY);
        assert_eq!(max_nan_up(f64::NEG_INFINITY, -2.0), -2.0);
        let link = LinkEnclosure {
            capsules: vec![
                CapsuleEnclosure {
                    ends: vec![PointEnclosure {
                        center: [Interval::ZERO; 3],
                        gens: vec![],
                        remainder: 0.0,
                    }],
                    radius: 0.1,
                },
                CapsuleEnclosure {
                    ends: vec![PointEnclosure {
                        center: [Interval::ENTIRE; 3],
                        gens: vec![],
                        remainder: 0.0,
                    }],
                    radius: 0.1,
                },
            ],
        };
        let h = link.support([1.0, 0.0, 0.0], 1.0);
        assert!(h == f64::INFINITY, "{h}");
        // the float support of a linearisation with an unbounded point
        let model = RobotModel::puma560();
        let geo = CartesianModel::new(&model);
        let q = vec![Interval::point(0.3); 6];
        let mut lin = Linearization::new(&model, &geo, &q);
        let e = geo.links[2].capsules[0].ends[0];
        lin.center_mr[e].1[0] = f64::INFINITY;
        assert_eq!(lin.max_support([0.0, 1.0, 0.0], 1.0), f64::INFINITY);
        lin.center_mr[e].0[1] = f64::NAN;
        assert_eq!(lin.max_support([0.0, 1.0, 0.0], 1.0), f64::INFINITY);
        // without capsules a link has no body: −∞, it cannot collide
        let none = LinkEnclosure { capsules: vec![] };
        assert_eq!(none.support([1.0, 0.0, 0.0], 1.0), f64::NEG_INFINITY);
        assert!(none.zonotope().unwrap().is_none());
    }

    fn xorshift(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random joint box of width up to `w` (rad) inside the joint limits.
    fn random_box(model: &RobotModel, w: f64, seed: &mut u64) -> Vec<Interval> {
        model
            .links
            .iter()
            .map(|l| {
                let a = l.limits.q_min + xorshift(seed) * (l.limits.q_max - l.limits.q_min - w);
                Interval::new(a, a + w * xorshift(seed)).unwrap()
            })
            .collect()
    }

    /// The float supports agree with the interval reference to rounding
    /// (both are sound bounds of the same quantity), over random boxes of the
    /// PUMA and directions of many lengths.
    #[test]
    fn float_supports_agree_with_intervals() {
        let model = RobotModel::puma560();
        let geo = CartesianModel::new(&model);
        let mut seed = 0x51ed_2701_u64;
        for round in 0..2000 {
            let w = [0.0, 1e-6, 0.004, 0.05, 0.4][round % 5];
            let q = random_box(&model, w, &mut seed);
            let lin = Linearization::new(&model, &geo, &q);
            let s = 10f64.powf(6.0 * xorshift(&mut seed) - 3.0);
            let mut n = [0.0; 3];
            for c in &mut n {
                // zeros (axis-aligned curtains) are common
                *c = if xorshift(&mut seed) < 0.2 {
                    0.0
                } else {
                    s * (2.0 * xorshift(&mut seed) - 1.0)
                };
            }
            let norm = Interval::point(n[0]).sqr()
                + Interval::point(n[1]).sqr()
                + Interval::point(n[2]).sqr();
            let nn = norm.sqrt().hi();
            let (f, i) = (lin.max_support(n, nn), lin.max_support_intervals(n, nn));
            assert!(
                (f - i).abs() <= 1e-12 * (1.0 + i.abs()),
                "box {q:?} n {n:?}: float {f} vs intervals {i}"
            );
        }
    }

    /// The float centres and remainder radii contain the outward-rounded
    /// interval evaluation of the same formulas (`F(c) x` by the interval
    /// kinematics, `½ Σ_m L_m t_m` in intervals), so they bound the exact
    /// values, and are as tight to rounding; over random boxes of every
    /// width, including points and boxes reaching the joint limits.
    #[test]
    fn reused_buffers_give_the_linearization_of_fresh_ones() {
        let model = RobotModel::puma560();
        let geo = CartesianModel::new(&model);
        let mut seed = 0x5eed_u64;
        let mut buffers = LinearizationBuffers::default();
        for round in 0..200 {
            let w = [0.0, 1e-4, 0.2, 1.5][round % 4];
            let q = random_box(&model, w, &mut seed);
            let fresh = Linearization::new(&model, &geo, &q);
            let reused = Linearization::with_buffers(&model, &geo, &q, buffers);
            // bit for bit, whatever the buffers held before
            let bits = |l: &Linearization<'_>| -> Vec<u64> {
                l.center_mr
                    .iter()
                    .flat_map(|(m, r)| m.iter().chain(r))
                    .chain(&l.remainders)
                    .map(|x| x.to_bits())
                    .collect()
            };
            assert_eq!(bits(&reused), bits(&fresh), "round {round}");
            let n = [0.6, -0.3, 0.74];
            assert_eq!(
                reused.max_support(n, 1.0).to_bits(),
                fresh.max_support(n, 1.0).to_bits()
            );
            buffers = reused.into_buffers();
        }
    }

    #[test]
    fn float_centres_and_remainders_enclose_the_interval_reference() {
        let model = RobotModel::puma560();
        let geo = CartesianModel::new(&model);
        let mut data = Data::<Interval>::new(&model);
        let mut seed = 0xc0ffee_u64;
        for round in 0..3000 {
            let w = [0.0, 1e-9, 1e-4, 0.01, 0.2, 1.5][round % 6];
            let q = random_box(&model, w, &mut seed);
            let lin = Linearization::new(&model, &geo, &q);
            let (c, r): (Vec<Interval>, Vec<f64>) = q
                .iter()
                .map(|x| (Interval::point(x.mid()), x.rad()))
                .unzip();
            let frames = forward_kinematics(&model, &mut data, &c).to_vec();
            let mut t = Vec::new();
            let mut prefix = Interval::ZERO;
            for &ri in &r {
                let rm = Interval::point(ri);
                t.push(rm * (rm + prefix * Interval::point(2.0)));
                prefix += rm;
            }
            for (e, p) in geo.points.iter().enumerate() {
                let Some(k) = p.link else { continue };
                let f = &frames[k];
                let reference = if p.x == [0.0; 3] {
                    f.pos
                } else {
                    f.apply(p.x.map(Interval::point))
                };
                let (m, rad) = lin.center_mr[e];
                for a in 0..3 {
                    let (lo, hi) = (reference[a].lo(), reference[a].hi());
                    assert!(
                        m[a] - rad[a] <= lo && hi <= m[a] + rad[a],
                        "point {e} axis {a}: {m:?} ± {rad:?} misses {:?}",
                        reference[a]
                    );
                    assert!(
                        rad[a] <= reference[a].rad() + 1e-13 * (1.0 + m[a].abs()),
                        "point {e} axis {a}: radius {} vs interval {}",
                        rad[a],
                        reference[a].rad()
                    );
                }
                let mut rho = Interval::ZERO;
                for m in 0..=k {
                    rho += Interval::point(p.dist[m]) * t[m];
                }
                let exact = (rho * Interval::point(0.5)).hi();
                let got = lin.remainders[e];
                assert!(
                    exact <= got && got <= exact * (1.0 + 1e-12) + 1e-150,
                    "point {e}: remainder {got} vs interval {exact}"
                );
            }
        }
    }

    /// With every centre and axis widened to intervals of radius up to 1 mm
    /// (so that the radius terms `B_i` matter), the float support bounds the
    /// exact value of `nᵀp + Σ r_i |(n × z_i)·(p − o_i)| + ρ|n|` at random
    /// members and corners (evaluated in interval arithmetic at the member).
    #[test]
    fn float_supports_bound_wide_inputs() {
        let model = RobotModel::puma560();
        let geo = CartesianModel::new(&model);
        let mut seed = 0x0dd_ba11_u64;
        for _ in 0..300 {
            let q: Vec<Interval> = model
                .links
                .iter()
                .map(|l| {
                    let a = l.limits.q_min
                        + xorshift(&mut seed) * (l.limits.q_max - l.limits.q_min - 0.1);
                    Interval::new(a, a + 0.1 * xorshift(&mut seed)).unwrap()
                })
                .collect();
            let mut lin = Linearization::new(&model, &geo, &q);
            for (_, rad) in lin.center_mr.iter_mut() {
                for r in rad.iter_mut() {
                    *r += 1e-3 * xorshift(&mut seed);
                }
            }
            for a in lin.axes_mr[..model.dof()].iter_mut() {
                for r in a.z_rad.iter_mut().chain(a.o_rad.iter_mut()) {
                    *r += 1e-3 * xorshift(&mut seed);
                }
            }
            let n = [
                2.0 * xorshift(&mut seed) - 1.0,
                if xorshift(&mut seed) < 0.3 {
                    0.0
                } else {
                    2.0 * xorshift(&mut seed) - 1.0
                },
                2.0 * xorshift(&mut seed) - 1.0,
            ];
            let nn = 2.0;
            let pick = |x: Interval, seed: &mut u64| -> f64 {
                match (xorshift(seed) * 3.0) as u32 {
                    0 => x.lo(),
                    1 => x.hi(),
                    _ => (x.lo() + xorshift(seed) * (x.hi() - x.lo())).clamp(x.lo(), x.hi()),
                }
            };
            for _ in 0..20 {
                let axes: Vec<(V3<Interval>, V3<Interval>)> = (0..model.dof())
                    .map(|i| lin.axis(i))
                    .map(|(z, o)| {
                        (
                            z.map(|x| Interval::point(pick(x, &mut seed))),
                            o.map(|x| Interval::point(pick(x, &mut seed))),
                        )
                    })
                    .collect();
                for caps in &geo.links {
                    for c in &caps.capsules {
                        for &e in &c.ends {
                            let p = lin.center(e).map(|x| Interval::point(pick(x, &mut seed)));
                            let ni = n.map(Interval::point);
                            let mut h = idot(&ni, &p);
                            if let Some(k) = lin.owner(e) {
                                for i in 0..=k {
                                    let (z, o) = axes[i];
                                    let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                                    let lever = idot(&icross(ni, z), &d);
                                    h += Interval::point(lever.mag()) * Interval::point(lin.r[i]);
                                }
                            }
                            h += Interval::point(lin.remainders[e]) * Interval::point(nn);
                            let f = lin.point_support(e, n, nn);
                            assert!(
                                h.hi() <= f,
                                "point {e}: member value {} > float support {f}",
                                h.hi()
                            );
                        }
                    }
                }
            }
        }
    }
}
