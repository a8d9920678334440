//! The enclosures of a link over a joint box (paper eq. 6, `docs/maths.md`
//! §4): a point as `center ⊕ Σ gens·[−1, 1] ⊕ ball(remainder)`, a capsule as
//! `conv(P_a ∪ P_b) ⊕ ball(radius)`, a link as the union of its capsules;
//! their supports along a direction (NaN-safe) and zonotopes containing them.

use nalgebra::Vector3;

use crate::interval::Interval;
use crate::zonotope::{Zonotope, ZonotopeError};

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
pub(super) fn max_nan_up(a: f64, b: f64) -> f64 {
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
