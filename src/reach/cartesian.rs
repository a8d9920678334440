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
//! `p(c)` and `J_i(c)` are evaluated in outward-rounded interval arithmetic at the
//! point `c`, so rounding is enclosed too.
//!
//! A link's body is the segment `a–b` (link frame) inflated by its radius; its
//! set is contained in `conv(P_a ∪ P_b) ⊕ ball(radius)` where `P_a`, `P_b` are the
//! endpoint enclosures above, so its support along `n` is
//! `max(h_{P_a}(n), h_{P_b}(n)) + radius·|n|`.

use crate::interval::Interval;
use crate::robot::spatial::{Transform, V3};
use crate::robot::{Data, RobotModel, forward_kinematics};
use crate::zonotope::{Zonotope, ZonotopeError};
use nalgebra::Vector3;

/// Per-link geometry precomputed from the model: endpoints and the
/// configuration-independent distance bounds `L_{j,k}`.
#[derive(Clone, Debug)]
pub struct LinkGeometry {
    /// Segment ends in the link frame, m (one entry when they coincide).
    pub ends: Vec<[f64; 3]>,
    /// Capsule radius, m.
    pub radius: f64,
    /// `dist[e][j]`: upper bound of `|p_e − o_{j-1}|` over all configurations,
    /// for joints `j ≤ k`, m.
    dist: Vec<Vec<f64>>,
}

/// The geometry of every link.
#[derive(Clone, Debug)]
pub struct CartesianModel {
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
        let plen: Vec<f64> = model
            .links
            .iter()
            .map(|l| {
                let p = &l.dh.pstar;
                p.iter().map(|x| x.sqr()).sum::<Interval>().sqrt().hi()
            })
            .collect();
        let links = model
            .links
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let (a, b) = (l.collision.a, l.collision.b);
                let ends = if a == b { vec![a] } else { vec![a, b] };
                let dist = ends
                    .iter()
                    .map(|&x| {
                        let xn = norm_up(x);
                        (0..=k)
                            .map(|j| {
                                plen[j..=k]
                                    .iter()
                                    .map(|&v| Interval::point(v))
                                    .sum::<Interval>()
                                    .hi()
                                    + xn
                            })
                            .map(|v| v.next_up())
                            .collect()
                    })
                    .collect();
                LinkGeometry {
                    ends,
                    radius: l.collision.radius,
                    dist,
                }
            })
            .collect();
        CartesianModel { links }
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

/// The enclosure of one link over a joint box.
#[derive(Clone, Debug)]
pub struct LinkEnclosure {
    /// The segment ends' enclosures.
    pub ends: Vec<PointEnclosure>,
    /// Capsule radius, m.
    pub radius: f64,
}

impl LinkEnclosure {
    /// An upper bound of `max nᵀx` over every point of the link's body, for a
    /// direction `n` (any length; `n_norm ≥ |n|`).
    pub fn support(&self, n: [f64; 3], n_norm: f64) -> f64 {
        let seg = self
            .ends
            .iter()
            .map(|e| e.support(n, n_norm))
            .fold(f64::NEG_INFINITY, f64::max);
        (Interval::point(seg) + Interval::point(self.radius) * Interval::point(n_norm)).hi()
    }

    /// A zonotope containing the link's body: `enclose(P_a, P_b) ⊕ box(radius)`.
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

fn icross(a: V3<Interval>, b: V3<Interval>) -> V3<Interval> {
    crate::robot::spatial::cross(a, b)
}

/// Encloses every link of the robot over the joint box `q` (rad): one
/// [`LinkEnclosure`] per link. `data` is interval scratch for the model.
pub fn link_enclosures(
    model: &RobotModel,
    geometry: &CartesianModel,
    data: &mut Data<Interval>,
    q: &[Interval],
) -> Vec<LinkEnclosure> {
    let n = model.dof();
    assert_eq!(q.len(), n, "link_enclosures: q has the wrong length");
    let (c, r): (Vec<Interval>, Vec<f64>) = q
        .iter()
        .map(|x| {
            let (m, rad) = x.mid_rad();
            (Interval::point(m), rad)
        })
        .unzip();
    let frames: Vec<Transform<Interval>> = forward_kinematics(model, data, &c).to_vec();
    // joint i's axis and a point on it: frame i-1 (the base for i = 0)
    let axis = |i: usize| -> (V3<Interval>, V3<Interval>) {
        if i == 0 {
            (
                [Interval::ZERO, Interval::ZERO, Interval::ONE],
                [Interval::ZERO; 3],
            )
        } else {
            let t = &frames[i - 1];
            ([t.rot[0][2], t.rot[1][2], t.rot[2][2]], t.pos)
        }
    };
    let axes: Vec<_> = (0..n).map(axis).collect();
    geometry
        .links
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let t = &frames[k];
            let ends = g
                .ends
                .iter()
                .zip(&g.dist)
                .map(|(x, dist)| {
                    let p = t.apply(x.map(Interval::point));
                    let gens = (0..=k)
                        .filter(|&i| r[i] > 0.0)
                        .map(|i| {
                            let (z, o) = axes[i];
                            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                            icross(z, d).map(|v| v * r[i])
                        })
                        .collect();
                    // ρ = ½ Σ_{i,j≤k} r_i r_j L_{max(i,j)}
                    let mut rho = Interval::ZERO;
                    for i in 0..=k {
                        for j in 0..=k {
                            if r[i] > 0.0 && r[j] > 0.0 {
                                rho += Interval::point(r[i]) * Interval::point(r[j])
                                    * Interval::point(dist[i.max(j)]);
                            }
                        }
                    }
                    PointEnclosure {
                        center: p,
                        gens,
                        remainder: (rho * Interval::point(0.5)).hi(),
                    }
                })
                .collect();
            LinkEnclosure {
                ends,
                radius: g.radius,
            }
        })
        .collect()
}
