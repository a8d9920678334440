//! The link geometry of a robot for its Cartesian enclosures (paper eq. 6,
//! `docs/maths.md` §4): the points the capsules' ends need, each fixed in a
//! link frame and shared by every link that carries it, with the bounds
//! `L_{j,k}(x) = Σ_{l=j}^{k} |p*_l| + |x|` of its distance to the joint axes
//! over all configurations, and the capsules of every link.

use crate::interval::Interval;
use crate::robot::RobotModel;

/// A point fixed in a link's frame (or the base origin) whose enclosure the
/// linearisation computes once and every link containing it shares.
#[derive(Clone, Debug)]
pub(super) struct PointSpec {
    /// The link (frame index); `None` for the base origin.
    pub(super) link: Option<usize>,
    /// Coordinates in the link frame, m (zero for a frame origin).
    pub(super) x: [f64; 3],
    /// `dist[j]`: upper bound of `|p − o_{j-1}|` over all configurations for
    /// the joints `j ≤ link` that move the point, m.
    pub(super) dist: Vec<f64>,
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
    pub(super) points: Vec<PointSpec>,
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
