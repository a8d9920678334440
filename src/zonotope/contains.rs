//! Exact point containment for 2-D and 3-D zonotopes, with a three-valued answer,
//! and the facet machinery that the zonotope–zonotope test reuses.
//!
//! A full-dimensional zonotope `Z(0, G) ⊂ R^D` has the H-representation
//! `{ x : |nᵀx| <= Σᵢ |nᵀgᵢ| for every facet normal n }`, where the facet normals
//! are the normals of the hyperplanes spanned by `D - 1` linearly independent
//! generators (Althoff's thesis, Th. 2.1; Althoff, Stursberg & Buss 2010): in 2-D
//! the perpendiculars `g⊥ = (-g_y, g_x)`, in 3-D the cross products `gᵢ × gⱼ`.
//! Lower-dimensional zonotopes (fewer than `D` independent generators: a flat
//! zonogon, a segment, a point) add the normals of their affine hull and, in
//! 3-D, the in-plane edge normals `m × gₖ` (with `m` the plane normal) or the
//! line's direction and two perpendiculars.
//!
//! Two proofs, both under outward rounding:
//! * **Outside.** For *any* vector `n`, `|nᵀx| > h(n) = Σ|nᵀgᵢ|` proves
//!   `x ∉ Z(0, G)` (a separating hyperplane). The candidate normals are computed in
//!   plain `f64` — an inaccurate normal is still a valid direction — and the test is
//!   evaluated in interval arithmetic on the exact `f64` normal, so rounding can
//!   only make the test miss a separation (then the answer is `Undecided`), never
//!   invent one. The candidates cover every facet normal and the degenerate
//!   H-representations, so up to rounding every point outside is detected.
//! * **Inside.** Needs the complete facet list: every generator pair is classified
//!   as exactly parallel (the cross product is decided to be exactly zero with
//!   Dekker's error-free products) or provably non-parallel (its interval cross
//!   product excludes zero), the dimension is proven full (some facet has
//!   `Σ|nᵀgᵢ| > 0` over the whole interval normal, i.e. a nonzero `D × D`
//!   minor), and every facet inequality holds for every normal in its interval
//!   enclosure. Otherwise the answer is `Undecided`. Flat zonotopes are never
//!   proven to contain a point (their data is inexact in general).
//!
//! The cost is `O(p³)` for `p` generators in 3-D (`O(p²)` in 2-D); reduce the
//! order first when `p` is large.

use nalgebra::{SVector, Vector2, Vector3};

use super::sound::{
    add_iv, add_up, diff_iv, dot_iv, dot_point_iv, mul_iv, product_iv, products_equal_exactly,
    sub_down, sub_iv,
};
use super::zonotope::{Zonotope, all_finite};
use crate::interval::Interval;

/// The answer of a point containment test, with rounding taken into account.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Containment {
    /// The point provably lies in the (closed) zonotope.
    Inside,
    /// The point provably lies outside the zonotope.
    Outside,
    /// Rounding (or a flat zonotope) leaves doubt; the point may be inside.
    Undecided,
}

impl Containment {
    /// Whether the point may lie in the zonotope: `false` only for a proof of
    /// [`Containment::Outside`] (the "not provably outside" reading).
    #[inline]
    pub fn may_contain(self) -> bool {
        self != Containment::Outside
    }
}

/// An upper bound of `h(n) = Σᵢ |nᵀgᵢ|` for a point normal `n`.
#[inline]
fn support_up<const D: usize>(n: &SVector<f64, D>, gens: &[SVector<f64, D>]) -> f64 {
    let mut h = 0.0;
    for g in gens {
        h = add_up(h, dot_iv(n.iter().copied().zip(g.iter().copied())).mag());
    }
    h
}

/// A lower bound of `|nᵀx| - h(n)` over `x ∈ x_I` (positive ⇒ separated).
#[inline]
fn gap_down<const D: usize>(
    n: &SVector<f64, D>,
    x: &SVector<Interval, D>,
    gens: &[SVector<f64, D>],
) -> f64 {
    let t = dot_point_iv(n.iter().copied().zip(x.iter().copied()));
    sub_down(t.mig(), support_up(n, gens))
}

/// Whether the point normal `n` proves `x ∉ Z(0, G)` for every `x ∈ x_I`.
#[inline]
pub(crate) fn separates<const D: usize>(
    n: &SVector<f64, D>,
    x: &SVector<Interval, D>,
    gens: &[SVector<f64, D>],
) -> bool {
    all_finite(n) && gap_down(n, x, gens) > 0.0
}

/// A lower bound of `(|nᵀx| - h(n)) / ‖n‖`, a lower bound of the signed
/// distance from `x` to `Z(0, G)` for any nonzero `n` (support-function duality:
/// the signed distance is the maximum of `nᵀx - h(n)` over unit `n`).
pub(crate) fn signed_gap_down<const D: usize>(
    n: &SVector<f64, D>,
    x: &SVector<Interval, D>,
    gens: &[SVector<f64, D>],
) -> f64 {
    if !all_finite(n) {
        return f64::NEG_INFINITY;
    }
    let norm = n
        .iter()
        .fold(Interval::ZERO, |s, &v| add_iv(s, Interval::point(v).sqr()))
        .sqrt();
    let g = gap_down(n, x, gens).clamp(-f64::MAX, f64::MAX);
    // A positive gap over an upper bound of ‖n‖, a negative one over a lower
    // bound (which may underflow to 0: then no finite bound).
    let divisor = if g > 0.0 { norm.hi() } else { norm.lo() };
    if !(divisor.is_finite() && divisor > 0.0) {
        return if g > 0.0 { 0.0 } else { f64::NEG_INFINITY };
    }
    (Interval::point(g) / Interval::point(divisor)).lo()
}

/// Whether the facet inequality `|nᵀx| <= Σ|nᵀgᵢ|` holds for every normal `n` in
/// the interval vector `n_I` and every `x ∈ x_I`, and whether `Σ|nᵀgᵢ| > 0` for
/// every `n ∈ n_I` (a witness of full dimension).
fn facet_holds<const D: usize>(
    n: &SVector<Interval, D>,
    x: &SVector<Interval, D>,
    gens: &[SVector<f64, D>],
) -> (bool, bool) {
    let t = n
        .iter()
        .zip(x.iter())
        .fold(Interval::ZERO, |s, (&a, &b)| add_iv(s, mul_iv(a, b)));
    let mut h = Interval::ZERO;
    for g in gens {
        let d = n.iter().zip(g.iter()).fold(Interval::ZERO, |s, (&a, &b)| {
            add_iv(s, mul_iv(a, Interval::raw(b, b)))
        });
        h = add_iv(h, d.abs());
    }
    (t.mag() <= h.lo(), h.lo() > 0.0)
}

/// The generators that are not exactly zero.
fn nonzero<const D: usize>(gens: &[SVector<f64, D>]) -> Vec<SVector<f64, D>> {
    gens.iter()
        .filter(|g| g.iter().any(|&v| v != 0.0))
        .copied()
        .collect()
}

/// The axis vectors `e₁ … e_D`.
fn axes<const D: usize>() -> impl Iterator<Item = SVector<f64, D>> {
    (0..D).map(|k| {
        let mut e = SVector::<f64, D>::zeros();
        e[k] = 1.0;
        e
    })
}

/// Containment when there are no (nonzero) generators: `x` must be zero.
fn classify_point<const D: usize>(x: &SVector<Interval, D>) -> Containment {
    if x.iter().any(|v| !v.contains_zero()) {
        Containment::Outside
    } else if x.iter().all(|v| v.is_point()) {
        Containment::Inside
    } else {
        Containment::Undecided
    }
}

/// The longest generator (1-norm); `gens` is nonempty.
fn longest<const D: usize>(gens: &[SVector<f64, D>]) -> SVector<f64, D> {
    let mut best = gens[0];
    let mut len = best.lp_norm(1);
    for g in &gens[1..] {
        let l = g.lp_norm(1);
        if l > len {
            best = *g;
            len = l;
        }
    }
    best
}

/// Three-valued `x ∈ Z(0, G)` in 2-D for an enclosure `x_I` of the offset.
pub(crate) fn classify_2d(x: &Vector2<Interval>, gens: &[Vector2<f64>]) -> Containment {
    let g = nonzero(gens);
    let perp = |v: &Vector2<f64>| Vector2::new(-v[1], v[0]);
    // Outside: axes, the perpendicular of every generator (the edge normals),
    // and the longest generator (the direction of a segment).
    if axes::<2>().any(|e| separates(&e, x, &g)) {
        return Containment::Outside;
    }
    if g.is_empty() {
        return classify_point(x);
    }
    if separates(&longest(&g), x, &g) || g.iter().any(|v| separates(&perp(v), x, &g)) {
        return Containment::Outside;
    }
    // Inside: the perpendiculars are exact, so the edge list is complete; the
    // dimension is full when some edge normal has a positive support.
    let mut full = false;
    for v in &g {
        let n = perp(v).map(|c| Interval::raw(c, c));
        let (holds, witness) = facet_holds(&n, x, &g);
        if !holds {
            return Containment::Undecided;
        }
        full |= witness;
    }
    if full {
        Containment::Inside
    } else {
        Containment::Undecided
    }
}

/// The `f64` cross product.
#[inline]
fn cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}

/// The exact cross product `a × b` enclosed componentwise, and per component
/// whether it was proven to be exactly zero.
fn cross_iv(a: &Vector3<f64>, b: &Vector3<f64>) -> (Vector3<Interval>, bool) {
    let comp = |p: f64, q: f64, r: f64, s: f64| {
        // p q - r s
        if products_equal_exactly(p, q, r, s) {
            (Interval::ZERO, true)
        } else {
            (sub_iv(product_iv(p, q), product_iv(r, s)), false)
        }
    };
    let (x, zx) = comp(a[1], b[2], a[2], b[1]);
    let (y, zy) = comp(a[2], b[0], a[0], b[2]);
    let (z, zz) = comp(a[0], b[1], a[1], b[0]);
    (Vector3::new(x, y, z), zx && zy && zz)
}

/// Every candidate separating direction in 3-D for the nonzero generators `g`
/// (nonempty): the axes; the longest generator `u` and two perpendiculars of it;
/// every nonzero `gᵢ × gⱼ`; and `m × gₖ` for the longest cross product `m`.
pub(crate) fn candidate_normals_3d(g: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let p = g.len();
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(6 + p * p.saturating_sub(1) / 2 + p);
    out.extend(axes::<3>());
    if p == 0 {
        return out;
    }
    let u = longest(g);
    out.push(u);
    let k = (0..3)
        .min_by(|&i, &j| u[i].abs().total_cmp(&u[j].abs()))
        .unwrap_or(0);
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    let a = cross(&u, &e);
    out.push(a);
    out.push(cross(&u, &a));
    let mut m: Option<Vector3<f64>> = None;
    let mut m_len = 0.0;
    for i in 0..p {
        for j in (i + 1)..p {
            let n = cross(&g[i], &g[j]);
            if n.iter().all(|&v| v == 0.0) || !all_finite(&n) {
                continue;
            }
            let l = n.lp_norm(1);
            if l > m_len {
                m_len = l;
                m = Some(n);
            }
            out.push(n);
        }
    }
    if let Some(m) = m {
        out.extend(g.iter().map(|v| cross(&m, v)));
    }
    out
}

/// Three-valued `x ∈ Z(0, G)` in 3-D for an enclosure `x_I` of the offset.
pub(crate) fn classify_3d(x: &Vector3<Interval>, gens: &[Vector3<f64>]) -> Containment {
    let g = nonzero(gens);
    if g.is_empty() {
        return if axes::<3>().any(|e| separates(&e, x, &g)) {
            Containment::Outside
        } else {
            classify_point(x)
        };
    }
    if candidate_normals_3d(&g).iter().any(|n| separates(n, x, &g)) {
        return Containment::Outside;
    }
    // Inside: classify every pair; all facets must hold; rank 3 must be proven.
    let mut full = false;
    for i in 0..g.len() {
        for j in (i + 1)..g.len() {
            let (n, exact_zero) = cross_iv(&g[i], &g[j]);
            if exact_zero {
                continue; // parallel: no facet
            }
            if n.iter().all(|c| c.contains_zero()) {
                return Containment::Undecided; // maybe parallel, maybe a facet
            }
            let (holds, witness) = facet_holds(&n, x, &g);
            if !holds {
                return Containment::Undecided;
            }
            full |= witness;
        }
    }
    if full {
        Containment::Inside
    } else {
        Containment::Undecided
    }
}

/// A sound lower bound of the signed Euclidean distance from `x` (any point of
/// `x_I`) to `Z(0, G)` in 3-D: the distance when outside, minus the distance to
/// the boundary when inside (see [`signed_gap_down`]).
pub(crate) fn signed_distance_3d(x: &Vector3<Interval>, gens: &[Vector3<f64>]) -> f64 {
    let g = nonzero(gens);
    candidate_normals_3d(&g)
        .iter()
        .map(|n| signed_gap_down(n, x, &g))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `p - c` enclosed componentwise.
pub(crate) fn offset_iv<const D: usize>(
    p: &SVector<f64, D>,
    c: &SVector<f64, D>,
) -> SVector<Interval, D> {
    SVector::from_fn(|k, _| diff_iv(p[k], c[k]))
}

impl Zonotope<2> {
    /// Whether the point `p` lies in the zonotope (2-D, exact H-representation):
    /// [`Containment::Inside`] and [`Containment::Outside`] are proofs despite
    /// rounding, [`Containment::Undecided`] means rounding left doubt (typically
    /// a point on or within a few ulps of the boundary, or a flat zonotope). A
    /// non-finite `p` is `Undecided`.
    pub fn contains_point(&self, p: &Vector2<f64>) -> Containment {
        if !all_finite(p) {
            return Containment::Undecided;
        }
        classify_2d(&offset_iv(p, self.center()), self.generators())
    }
}

impl Zonotope<3> {
    /// Whether the point `p` lies in the zonotope (3-D, facet normals from the
    /// generator cross products, degenerate cases included): [`Containment::Inside`]
    /// and [`Containment::Outside`] are proofs despite rounding,
    /// [`Containment::Undecided`] means doubt (near the boundary, a generator
    /// pair that rounding cannot classify as parallel or not, or a flat
    /// zonotope). Use [`Containment::may_contain`] for the "not provably
    /// outside" reading. `O(p³)`. A non-finite `p` is `Undecided`.
    pub fn contains_point(&self, p: &Vector3<f64>) -> Containment {
        if !all_finite(p) {
            return Containment::Undecided;
        }
        classify_3d(&offset_iv(p, self.center()), self.generators())
    }

    /// A sound lower bound of the signed Euclidean distance from `p` to the
    /// zonotope (m for Cartesian sets): positive ⇒ `p` is at least that far
    /// outside; when `p` is inside, at most minus its distance to the boundary.
    pub fn point_signed_distance_lower_bound(&self, p: &Vector3<f64>) -> f64 {
        if !all_finite(p) {
            return f64::NEG_INFINITY;
        }
        signed_distance_3d(&offset_iv(p, self.center()), self.generators())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Zonotope<3> {
        Zonotope::from_intervals(&[Interval::UNIT; 3]).unwrap()
    }

    #[test]
    fn zonotope_contains_cube_points() {
        let c = cube();
        assert_eq!(
            c.contains_point(&Vector3::new(0.5, -0.5, 0.9)),
            Containment::Inside
        );
        assert_eq!(
            c.contains_point(&Vector3::new(1.0, 1.0, 1.0)),
            Containment::Inside
        );
        assert_eq!(
            c.contains_point(&Vector3::new(1.0, 1.0, 1.5)),
            Containment::Outside
        );
        assert_eq!(
            c.contains_point(&Vector3::new(1.0 + 1e-15, 0.0, 0.0)),
            Containment::Outside
        );
        let d = c.point_signed_distance_lower_bound(&Vector3::new(3.0, 0.0, 0.0));
        assert!(d <= 2.0 && d > 2.0 - 1e-12);
        let d = c.point_signed_distance_lower_bound(&Vector3::new(0.5, 0.0, 0.0));
        assert!(d <= -0.5 && d > -0.5 - 1e-12);
    }

    #[test]
    fn zonotope_contains_degenerate() {
        // A segment from (0,0,0) to (2,2,2): its midpoint may be contained (not
        // provable for a flat set), an off-line point is outside.
        let s = Zonotope::new(
            Vector3::new(1.0, 1.0, 1.0),
            vec![Vector3::new(1.0, 1.0, 1.0)],
        )
        .unwrap();
        assert!(s.contains_point(&Vector3::new(0.5, 0.5, 0.5)).may_contain());
        assert_eq!(
            s.contains_point(&Vector3::new(0.5, 0.5, 0.6)),
            Containment::Outside
        );
        assert_eq!(
            s.contains_point(&Vector3::new(2.5, 2.5, 2.5)),
            Containment::Outside
        );
        // A square in the plane z = 1.
        let q = Zonotope::new(
            Vector3::new(0.0, 0.0, 1.0),
            vec![Vector3::new(1.0, 1.0, 0.0), Vector3::new(1.0, -1.0, 0.0)],
        )
        .unwrap();
        assert!(q.contains_point(&Vector3::new(1.9, 0.0, 1.0)).may_contain());
        assert_eq!(
            q.contains_point(&Vector3::new(1.5, 1.0, 1.0)),
            Containment::Outside
        );
        assert_eq!(
            q.contains_point(&Vector3::new(0.0, 0.0, 1.001)),
            Containment::Outside
        );
        // A point.
        let p = Zonotope::from_point(Vector3::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(
            p.contains_point(&Vector3::new(1.0, 2.0, 3.0)),
            Containment::Inside
        );
        assert_eq!(
            p.contains_point(&Vector3::new(1.0, 2.0, 3.1)),
            Containment::Outside
        );
    }

    #[test]
    fn zonotope_contains_2d() {
        // Hexagon-like zonogon: generators (1,0), (0,1), (1,1) around 0.
        let z = Zonotope::new(
            Vector2::new(0.0, 0.0),
            vec![
                Vector2::new(1.0, 0.0),
                Vector2::new(0.0, 1.0),
                Vector2::new(1.0, 1.0),
            ],
        )
        .unwrap();
        assert_eq!(
            z.contains_point(&Vector2::new(2.0, 2.0)),
            Containment::Inside
        );
        assert_eq!(
            z.contains_point(&Vector2::new(2.0, 0.0)),
            Containment::Inside
        );
        assert_eq!(
            z.contains_point(&Vector2::new(2.0, -0.5)),
            Containment::Outside
        );
        assert_eq!(
            z.contains_point(&Vector2::new(-1.0, 1.0)),
            Containment::Inside
        );
        assert_eq!(
            z.contains_point(&Vector2::new(-1.1, 1.0)),
            Containment::Outside
        );
        let seg = Zonotope::new(Vector2::new(0.0, 0.0), vec![Vector2::new(1.0, 2.0)]).unwrap();
        assert!(seg.contains_point(&Vector2::new(0.5, 1.0)).may_contain());
        assert_eq!(
            seg.contains_point(&Vector2::new(1.5, 3.0)),
            Containment::Outside
        );
        assert_eq!(
            seg.contains_point(&Vector2::new(0.5, 1.1)),
            Containment::Outside
        );
    }
}
