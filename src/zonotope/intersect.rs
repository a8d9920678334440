//! Exact zonotope–zonotope intersection tests in 2-D and 3-D, and a sound lower
//! bound of their signed distance in 3-D.
//!
//! `Z₁ ∩ Z₂ ≠ ∅ ⇔ ∃ β, γ : c₁ + G₁β = c₂ + G₂γ ⇔ c₂ - c₁ ∈ Z(0, [G₁ G₂])`
//! (using the symmetry of `Z(0, G₂)`; Guibas, Nguyen & Zhang 2003; Althoff's
//! thesis, Sec. 2.3). The membership is decided with the facet machinery of the
//! `contains` module on the offset `c₂ - c₁` (enclosed in intervals) and the joint
//! generator list `[G₁ G₂]`, degenerate cases included. [`Overlap::Disjoint`] is
//! a proof (a separating direction evaluated with outward rounding), so the test
//! never reports two sets that share a point as disjoint.
//!
//! The signed distance `sd(Z₁, Z₂)` (the distance when disjoint, minus the
//! penetration depth when they overlap) equals `max_{‖n‖=1} (nᵀx - h(n))` for
//! `x = c₂ - c₁` and `h` the support function of `Z(0, [G₁ G₂])`; evaluating it
//! on the candidate facet normals with outward rounding gives a sound lower
//! bound, exact up to rounding when the nearest points lie on facets. A capsule
//! (segment `S` inflated by radius `r`) is cleared by `Z` when
//! `Z.signed_distance_lower_bound(&S) > r`.

use nalgebra::SVector;

use super::contains::{Containment, classify_2d, classify_3d, offset_iv, signed_distance_3d};
use super::zonotope::Zonotope;

/// The answer of an intersection test, with rounding taken into account.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Overlap {
    /// The two sets provably share no point.
    Disjoint,
    /// The two sets provably share a point.
    Intersecting,
    /// Rounding (or flat sets) leaves doubt; the sets may intersect.
    Undecided,
}

impl Overlap {
    /// Whether the sets may intersect: `false` only for a proof of
    /// [`Overlap::Disjoint`]. This is the answer a safety check must use.
    #[inline]
    pub fn may_intersect(self) -> bool {
        self != Overlap::Disjoint
    }

    /// Whether the sets are proven disjoint.
    #[inline]
    pub fn is_disjoint(self) -> bool {
        self == Overlap::Disjoint
    }
}

impl From<Containment> for Overlap {
    fn from(c: Containment) -> Self {
        match c {
            Containment::Inside => Overlap::Intersecting,
            Containment::Outside => Overlap::Disjoint,
            Containment::Undecided => Overlap::Undecided,
        }
    }
}

/// The offset `c₂ - c₁` and the joint generators `[G₁ G₂]`.
fn joint<const D: usize>(
    a: &Zonotope<D>,
    b: &Zonotope<D>,
) -> (SVector<crate::interval::Interval, D>, Vec<SVector<f64, D>>) {
    let x = offset_iv(b.center(), a.center());
    let mut g = Vec::with_capacity(a.num_generators() + b.num_generators());
    g.extend_from_slice(a.generators());
    g.extend_from_slice(b.generators());
    (x, g)
}

impl Zonotope<3> {
    /// Whether two 3-D zonotopes intersect (closed sets: touching counts), decided
    /// exactly up to rounding: [`Overlap::Disjoint`] and [`Overlap::Intersecting`]
    /// are proofs; [`Overlap::Undecided`] when rounding leaves doubt (touching or
    /// nearly touching sets, or flat joint generators). `O(p³)` for
    /// `p = p₁ + p₂` generators.
    pub fn overlap(&self, other: &Self) -> Overlap {
        let (x, g) = joint(self, other);
        classify_3d(&x, &g).into()
    }

    /// `self.overlap(other).may_intersect()`: `false` only when the zonotopes
    /// are proven disjoint.
    #[inline]
    pub fn may_intersect(&self, other: &Self) -> bool {
        self.overlap(other).may_intersect()
    }

    /// A sound lower bound of the signed Euclidean distance between the two
    /// zonotopes (m for Cartesian sets): the true signed distance (distance when
    /// disjoint, minus the penetration depth when overlapping) is never smaller
    /// than the value returned, so a positive value proves a clearance of at
    /// least that much. See the module docs.
    pub fn signed_distance_lower_bound(&self, other: &Self) -> f64 {
        let (x, g) = joint(self, other);
        signed_distance_3d(&x, &g)
    }
}

impl Zonotope<2> {
    /// Whether two 2-D zonotopes intersect; the answers as in
    /// [`Zonotope::<3>::overlap`]. `O(p²)`.
    pub fn overlap(&self, other: &Self) -> Overlap {
        let (x, g) = joint(self, other);
        classify_2d(&x, &g).into()
    }

    /// `false` only when the zonotopes are proven disjoint.
    #[inline]
    pub fn may_intersect(&self, other: &Self) -> bool {
        self.overlap(other).may_intersect()
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector2, Vector3};

    use super::*;
    use crate::interval::Interval;

    fn cube_at(x: f64, y: f64, z: f64) -> Zonotope<3> {
        Zonotope::from_intervals(&[Interval::UNIT; 3])
            .unwrap()
            .translate(&Vector3::new(x, y, z))
            .unwrap()
    }

    #[test]
    fn zonotope_cube_vs_translated_cube() {
        let a = cube_at(0.0, 0.0, 0.0);
        assert_eq!(a.overlap(&cube_at(1.0, 1.0, 1.0)), Overlap::Intersecting);
        // Touching faces at x = 1: they share points, never "disjoint".
        assert_eq!(a.overlap(&cube_at(2.0, 0.0, 0.0)), Overlap::Intersecting);
        assert_eq!(a.overlap(&cube_at(2.0, 2.0, 2.0)), Overlap::Intersecting);
        assert_eq!(a.overlap(&cube_at(2.5, 0.0, 0.0)), Overlap::Disjoint);
        assert_eq!(
            a.overlap(&cube_at(2.0, 2.0, 2.0 + 1e-12)),
            Overlap::Disjoint
        );
        // Distance 0.5 along x; penetration 0.5 for a shift of 1.5.
        let d = a.signed_distance_lower_bound(&cube_at(2.5, 0.0, 0.0));
        assert!(d <= 0.5 && d > 0.5 - 1e-12);
        let d = a.signed_distance_lower_bound(&cube_at(1.5, 0.0, 0.0));
        assert!(d <= -0.5 && d > -0.5 - 1e-12);
    }

    #[test]
    fn zonotope_rotated_cube_vs_cube() {
        // A cube rotated 45° about z, centred at (2.5, 0, 0): its vertex reaches
        // x = 2.5 - √2 ≈ 1.0858 > 1, so it misses the unit cube; at 2.4 it hits.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let rot = |x: f64| {
            Zonotope::new(
                Vector3::new(x, 0.0, 0.0),
                vec![
                    Vector3::new(s, s, 0.0),
                    Vector3::new(-s, s, 0.0),
                    Vector3::new(0.0, 0.0, 1.0),
                ],
            )
            .unwrap()
        };
        let a = cube_at(0.0, 0.0, 0.0);
        assert_eq!(a.overlap(&rot(2.5)), Overlap::Disjoint);
        assert_eq!(a.overlap(&rot(2.4)), Overlap::Intersecting);
    }

    #[test]
    fn zonotope_degenerate_overlaps() {
        // Segment from (-1, 0, 3) to (1, 0, 3) vs the unit cube: disjoint; moved
        // down to z = 1 it touches the top face.
        let seg = |z: f64| {
            Zonotope::new(Vector3::new(0.0, 0.0, z), vec![Vector3::new(1.0, 0.0, 0.0)]).unwrap()
        };
        let a = cube_at(0.0, 0.0, 0.0);
        assert_eq!(a.overlap(&seg(3.0)), Overlap::Disjoint);
        assert!(a.may_intersect(&seg(1.0)));
        // Two crossing segments in the plane z = 0 (flat joint generators).
        let s1 = Zonotope::new(Vector3::zeros(), vec![Vector3::new(1.0, 0.0, 0.0)]).unwrap();
        let s2 = Zonotope::new(
            Vector3::new(0.5, 0.0, 0.0),
            vec![Vector3::new(0.0, 1.0, 0.0)],
        )
        .unwrap();
        assert!(s1.may_intersect(&s2));
        let s3 = s2.translate(&Vector3::new(0.0, 0.0, 0.1)).unwrap();
        assert_eq!(s1.overlap(&s3), Overlap::Disjoint);
        let s4 = s2.translate(&Vector3::new(1.0, 0.0, 0.0)).unwrap();
        assert_eq!(s1.overlap(&s4), Overlap::Disjoint);
        // Two points.
        let p = Zonotope::from_point(Vector3::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(p.overlap(&p), Overlap::Intersecting);
        // 2-D squares.
        let sq = |x: f64| {
            Zonotope::new(
                Vector2::new(x, 0.0),
                vec![Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)],
            )
            .unwrap()
        };
        assert_eq!(sq(0.0).overlap(&sq(2.0)), Overlap::Intersecting);
        assert_eq!(sq(0.0).overlap(&sq(2.25)), Overlap::Disjoint);
    }
}
