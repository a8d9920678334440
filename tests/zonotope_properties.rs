//! Property tests of the zonotope module: every set operation contains the exact
//! image of sampled points, despite rounding; the decision procedures (support
//! bounds, half-space margins, point containment, zonotope intersection) are never
//! wrong and are tight.
//!
//! Two reference arithmetics, independent of the code under test:
//! * **double-double** (`Dd`, ~106 bits, error-free TwoSum/TwoProduct): sample
//!   points `c + Gβ`, their images and the support function of a result set are
//!   evaluated to ~1e-30 relative, so a result that misses the rounding of its
//!   own `f64` computation (~1e-16) is caught. The critical samples are the
//!   vertices of the exact image that maximise a direction `d` — they lie on the
//!   boundary of the exact set, where a missing rounding box shows;
//! * **dyadic data** (small multiples of powers of two), for which every sample
//!   point is exactly representable, so the exact 2-D/3-D point-containment and
//!   intersection tests can be asked about points on the boundary, and
//!   zonotopes that touch or are separated by a tiny exact gap can be built.
//!
//! The intersection test is also compared with an LP oracle (`microlp`):
//! `x ∈ Z(0, G)` iff `min { ‖β‖∞ : Gβ = x } <= 1`.

use std::cell::Cell;

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use nalgebra::{SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use reachguard::interval::Interval;
use reachguard::zonotope::{Containment, HalfSpace, Overlap, Zonotope};

// ---------------------------------------------------------------------------
// Double-double reference arithmetic.

#[derive(Clone, Copy, Debug, PartialEq)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    fn norm(s: f64, e: f64) -> Dd {
        let (hi, lo) = two_sum(s, e);
        Dd { hi, lo }
    }
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = two_sum(s, e + t);
        Dd::norm(s, e + f)
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul_f(self, k: f64) -> Dd {
        let (p, e) = two_prod(self.hi, k);
        Dd::norm(p, e + self.lo * k)
    }
    fn signum(self) -> f64 {
        if self.hi > 0.0 || (self.hi == 0.0 && self.lo > 0.0) {
            1.0
        } else if self.hi < 0.0 || (self.hi == 0.0 && self.lo < 0.0) {
            -1.0
        } else {
            0.0
        }
    }
    fn abs(self) -> Dd {
        if self.signum() < 0.0 {
            self.neg()
        } else {
            self
        }
    }
    fn approx(self) -> f64 {
        self.hi + self.lo
    }
}

type DdVec<const D: usize> = [Dd; D];

fn dd_vec<const D: usize>(v: &SVector<f64, D>) -> DdVec<D> {
    std::array::from_fn(|k| Dd::from(v[k]))
}

fn dd_add<const D: usize>(a: &DdVec<D>, b: &DdVec<D>) -> DdVec<D> {
    std::array::from_fn(|k| a[k].add(b[k]))
}

fn dd_scale<const D: usize>(a: &DdVec<D>, t: f64) -> DdVec<D> {
    std::array::from_fn(|k| a[k].mul_f(t))
}

fn dd_dot<const D: usize>(d: &SVector<f64, D>, x: &DdVec<D>) -> Dd {
    (0..D).fold(Dd::ZERO, |s, k| s.add(x[k].mul_f(d[k])))
}

/// The point as `f64` when it is exactly representable.
fn dd_exact<const D: usize>(x: &DdVec<D>) -> Option<SVector<f64, D>> {
    x.iter()
        .all(|v| v.lo == 0.0)
        .then(|| SVector::from_fn(|k, _| x[k].hi))
}

/// A zonotope in double-double: the exact (to ~1e-30) result of an operation.
#[derive(Clone, Debug)]
struct DdZono<const D: usize> {
    c: DdVec<D>,
    g: Vec<DdVec<D>>,
}

impl<const D: usize> DdZono<D> {
    fn of(z: &Zonotope<D>) -> Self {
        DdZono {
            c: dd_vec(z.center()),
            g: z.generators().iter().map(dd_vec).collect(),
        }
    }
    fn map<const E: usize>(&self, m: &SMatrix<f64, E, D>) -> DdZono<E> {
        let mv = |v: &DdVec<D>| -> DdVec<E> {
            std::array::from_fn(|i| (0..D).fold(Dd::ZERO, |s, j| s.add(v[j].mul_f(m[(i, j)]))))
        };
        DdZono {
            c: mv(&self.c),
            g: self.g.iter().map(mv).collect(),
        }
    }
    fn sum(&self, o: &Self) -> Self {
        let mut g = self.g.clone();
        g.extend_from_slice(&o.g);
        DdZono {
            c: dd_add(&self.c, &o.c),
            g,
        }
    }
    /// `c + Σ βᵢ gᵢ` (missing β are 0).
    fn point(&self, beta: &[f64]) -> DdVec<D> {
        let mut x = self.c;
        for (g, &b) in self.g.iter().zip(beta) {
            x = dd_add(&x, &dd_scale(g, b));
        }
        x
    }
    /// The vertex maximising `dᵀx`.
    fn vertex(&self, d: &SVector<f64, D>) -> DdVec<D> {
        let beta: Vec<f64> = self.g.iter().map(|g| dd_dot(d, g).signum()).collect();
        self.point(&beta)
    }
}

/// `h_Z(d)` in double-double, and the magnitude of its terms.
fn support_dd<const D: usize>(z: &Zonotope<D>, d: &SVector<f64, D>) -> (Dd, f64) {
    let c = dd_vec(z.center());
    let mut h = dd_dot(d, &c);
    let mut scale = d.abs().dot(&z.center().abs());
    for g in z.generators() {
        h = h.add(dd_dot(d, &dd_vec(g)).abs());
        scale += d.abs().dot(&g.abs());
    }
    (h, scale)
}

/// Relative tolerance of the double-double checks: far below `f64` rounding.
const DD_TOL: f64 = 1e-27;

/// The double-double support function of a computed set in the test
/// directions and the axis directions, computed once per set.
struct Supports<'a, const D: usize> {
    z: &'a Zonotope<D>,
    h: Vec<(SVector<f64, D>, Dd, f64)>,
}

impl<'a, const D: usize> Supports<'a, D> {
    fn new(z: &'a Zonotope<D>, dirs: &[SVector<f64, D>]) -> Self {
        let h = dirs
            .iter()
            .copied()
            .chain(axes_pm::<D>())
            .map(|d| {
                let (h, scale) = support_dd(z, &d);
                (d, h, scale)
            })
            .collect();
        Supports { z, h }
    }

    /// Falsification of `x ∈ z`: fails when `dᵀx > h_z(d)` beyond
    /// double-double noise in one of the directions.
    fn check(&self, x: &DdVec<D>, what: &str) -> Result<(), TestCaseError> {
        for (d, h, scale) in &self.h {
            let lhs = dd_dot(d, x);
            let excess = lhs.sub(*h).approx();
            let tol = DD_TOL * (1.0 + scale + lhs.approx().abs());
            prop_assert!(
                excess <= tol,
                "{what}: point escapes in direction {:?} by {excess:e} (tol {tol:e})\nz = {:?}\nx = {x:?}",
                d.as_slice(),
                self.z
            );
        }
        Ok(())
    }
}

fn axes_pm<const D: usize>() -> Vec<SVector<f64, D>> {
    (0..D)
        .flat_map(|k| {
            let mut e = SVector::<f64, D>::zeros();
            e[k] = 1.0;
            [e, -e]
        })
        .collect()
}

/// Exact point containment where the library has it (2-D, 3-D).
trait Exact<const D: usize> {
    fn exact(&self, p: &SVector<f64, D>) -> Option<Containment>;
}
impl Exact<2> for Zonotope<2> {
    fn exact(&self, p: &Vector2<f64>) -> Option<Containment> {
        Some(self.contains_point(p))
    }
}
impl Exact<3> for Zonotope<3> {
    fn exact(&self, p: &Vector3<f64>) -> Option<Containment> {
        Some(self.contains_point(p))
    }
}
impl Exact<12> for Zonotope<12> {
    fn exact(&self, _: &SVector<f64, 12>) -> Option<Containment> {
        None
    }
}

/// Every sample of the exact set `s` lies in the computed set `r`: the vertices of
/// `s` in every direction of `dirs` and the points for `betas`, checked by the
/// double-double support function in `dirs` and the axes, and, when the point is
/// exactly representable and the dimension has one, by the exact containment test.
fn check_samples<const D: usize>(
    r: &Zonotope<D>,
    s: &DdZono<D>,
    dirs: &[SVector<f64, D>],
    betas: &[Vec<f64>],
    what: &str,
) -> Result<(), TestCaseError>
where
    Zonotope<D>: Exact<D>,
{
    let sup = Supports::new(r, dirs);
    let mut pts: Vec<DdVec<D>> = dirs.iter().map(|d| s.vertex(d)).collect();
    pts.extend(betas.iter().map(|b| s.point(b)));
    for x in &pts {
        sup.check(x, what)?;
        if let Some(p) = dd_exact(x)
            && let Some(c) = r.exact(&p)
        {
            prop_assert!(
                c.may_contain(),
                "{what}: exact test says outside\nr = {r:?}\np = {p:?}"
            );
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Strategies.

/// A coordinate: mixed magnitudes, exact zeros, dyadic values.
fn coord() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => Just(0.0),
        2 => (-16i32..=16).prop_map(|k| k as f64 / 4.0),
        1 => -1e-3..1e-3f64,
        1 => -1e3..1e3f64,
    ]
}

/// A dyadic coordinate `k/8`, `|k| <= 16`.
fn dyadic() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        3 => (-16i32..=16).prop_map(|k| k as f64 / 8.0),
        1 => Just(0.0),
    ]
}

fn vec_of<const D: usize>(
    s: impl Strategy<Value = f64> + Clone,
) -> impl Strategy<Value = SVector<f64, D>> + Clone {
    proptest::array::uniform::<_, D>(s).prop_map(SVector::from)
}

fn zono_of<const D: usize>(
    s: impl Strategy<Value = f64> + Clone,
    max_gens: usize,
) -> impl Strategy<Value = Zonotope<D>> + Clone {
    (
        vec_of::<D>(s.clone()),
        proptest::collection::vec(vec_of::<D>(s), 0..=max_gens),
    )
        .prop_map(|(c, g)| Zonotope::new(c, g).unwrap())
}

fn zono<const D: usize>(max_gens: usize) -> impl Strategy<Value = Zonotope<D>> {
    zono_of::<D>(coord(), max_gens)
}

fn dyadic_zono<const D: usize>(max_gens: usize) -> impl Strategy<Value = Zonotope<D>> {
    zono_of::<D>(dyadic(), max_gens)
}

fn matrix_of<const E: usize, const D: usize>(
    s: impl Strategy<Value = f64>,
) -> impl Strategy<Value = SMatrix<f64, E, D>> {
    proptest::collection::vec(s, E * D).prop_map(|v| SMatrix::from_column_slice(&v))
}

/// A factor in `[-1, 1]`, often at the ends (boundary points).
fn beta() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        3 => -1.0..=1.0f64,
        1 => Just(1.0),
        1 => Just(-1.0),
        1 => Just(0.0),
    ]
}

/// A dyadic factor `k/4`.
fn dyadic_beta() -> impl Strategy<Value = f64> + Clone {
    (-4i32..=4).prop_map(|k| k as f64 / 4.0)
}

/// `n` factor vectors of length `len` (at least the number of generators).
fn betas(
    n: usize,
    len: usize,
    s: impl Strategy<Value = f64> + Clone,
) -> impl Strategy<Value = Vec<Vec<f64>>> {
    proptest::collection::vec(proptest::collection::vec(s, len), n)
}

fn dirs<const D: usize>(n: usize) -> impl Strategy<Value = Vec<SVector<f64, D>>> {
    proptest::collection::vec(vec_of::<D>(-1.0..1.0f64), n)
}

/// An interval matrix with random midpoints and radii (some exact points).
fn interval_matrix<const E: usize, const D: usize>(
    dyadic_only: bool,
) -> impl Strategy<Value = SMatrix<Interval, E, D>> {
    let entry = if dyadic_only {
        (dyadic(), (0i32..4).prop_map(|k| k as f64 / 16.0)).boxed()
    } else {
        (
            -3.0..3.0f64,
            prop_oneof![Just(0.0), 0.0..0.1f64, 0.0..1e-6f64],
        )
            .boxed()
    };
    proptest::collection::vec(entry, E * D).prop_map(|v| {
        SMatrix::from_iterator(
            v.into_iter()
                .map(|(m, r)| Interval::new(m - r, m + r).unwrap()),
        )
    })
}

/// Point matrices inside `[M]`: endpoints, midpoints and interior values.
fn members<const E: usize, const D: usize>(
    m: &SMatrix<Interval, E, D>,
    picks: &[(u8, f64)],
) -> SMatrix<f64, E, D> {
    let mut out = SMatrix::<f64, E, D>::zeros();
    for (i, (v, &(pick, t))) in m.iter().zip(picks.iter().cycle()).enumerate() {
        out[i] = match pick % 4 {
            0 => v.lo(),
            1 => v.hi(),
            2 => v.mid(),
            _ => (v.lo() + t * (v.hi() - v.lo())).clamp(v.lo(), v.hi()),
        };
    }
    out
}

// ---------------------------------------------------------------------------
// Linear maps, Minkowski sums, interval matrices.

fn linear_map_case<const D: usize, const E: usize>(
    z: &Zonotope<D>,
    m: &SMatrix<f64, E, D>,
    dirs: &[SVector<f64, E>],
    betas: &[Vec<f64>],
) -> Result<(), TestCaseError>
where
    Zonotope<E>: Exact<E>,
{
    let r = z.linear_map(m).unwrap();
    prop_assert!(r.num_generators() <= z.num_generators() + E);
    check_samples(&r, &DdZono::of(z).map(m), dirs, betas, "linear map")?;
    let b = SVector::<f64, E>::from_fn(|k, _| 0.1 * (k as f64 + 1.0));
    let a = z.affine_map(m, &b).unwrap();
    let mut s = DdZono::of(z).map(m);
    s.c = dd_add(&s.c, &dd_vec(&b));
    check_samples(&a, &s, dirs, betas, "affine map")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn linear_map_2d(z in zono::<2>(5), m in matrix_of::<2, 2>(coord()), d in dirs::<2>(4), b in betas(3, 16, beta())) {
        linear_map_case(&z, &m, &d, &b)?;
    }

    #[test]
    fn linear_map_3d(z in zono::<3>(6), m in matrix_of::<3, 3>(coord()), d in dirs::<3>(4), b in betas(3, 16, beta())) {
        linear_map_case(&z, &m, &d, &b)?;
    }

    #[test]
    fn linear_map_3d_to_2d_and_back(z in zono::<3>(5), m in matrix_of::<2, 3>(coord()),
                                    n in matrix_of::<3, 2>(coord()), d2 in dirs::<2>(3), d3 in dirs::<3>(3),
                                    b in betas(2, 16, beta())) {
        linear_map_case(&z, &m, &d2, &b)?;
        let w = z.linear_map(&m).unwrap();
        linear_map_case(&w, &n, &d3, &b)?;
    }

    #[test]
    fn linear_map_dyadic_exact(z in dyadic_zono::<3>(5), m in matrix_of::<3, 3>(dyadic()),
                               p in matrix_of::<2, 3>(dyadic()),
                               d in dirs::<3>(3), d2 in dirs::<2>(3), b in betas(3, 16, dyadic_beta())) {
        linear_map_case(&z, &m, &d, &b)?;
        linear_map_case(&z, &p, &d2, &b)?;
    }

    #[test]
    fn minkowski_sum_and_translate_2d_3d(a in zono::<3>(4), b in zono::<3>(4), v in vec_of::<3>(coord()),
                                         p in dyadic_zono::<2>(4), q in dyadic_zono::<2>(4),
                                         d in dirs::<3>(4), d2 in dirs::<2>(4), bs in betas(3, 16, beta()),
                                         bd in betas(3, 16, dyadic_beta())) {
        let s = a.minkowski_sum(&b).unwrap();
        prop_assert!(s.num_generators() <= a.num_generators() + b.num_generators() + 3);
        check_samples(&s, &DdZono::of(&a).sum(&DdZono::of(&b)), &d, &bs, "minkowski sum")?;
        let t = a.translate(&v).unwrap();
        let mut tv = DdZono::of(&a);
        tv.c = dd_add(&tv.c, &dd_vec(&v));
        check_samples(&t, &tv, &d, &bs, "translate")?;
        let n = a.negate();
        let mut nv = DdZono::of(&a);
        nv.c = nv.c.map(Dd::neg);
        check_samples(&n, &nv, &d, &bs, "negate")?;
        let s2 = p.minkowski_sum(&q).unwrap();
        check_samples(&s2, &DdZono::of(&p).sum(&DdZono::of(&q)), &d2, &bd, "dyadic minkowski sum")?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn linear_map_and_sum_12d(z in zono::<12>(20), w in zono::<12>(6), m in matrix_of::<12, 12>(coord()),
                              p in matrix_of::<3, 12>(coord()),
                              d in dirs::<12>(10), d3 in dirs::<3>(4), b in betas(3, 48, beta())) {
        linear_map_case(&z, &m, &d, &b)?;
        linear_map_case(&z, &p, &d3, &b)?;
        let s = z.minkowski_sum(&w).unwrap();
        check_samples(&s, &DdZono::of(&z).sum(&DdZono::of(&w)), &d, &b, "12-D minkowski sum")?;
    }

    #[test]
    fn interval_map_12d(z in zono::<12>(16), m in interval_matrix::<12, 12>(false),
                        picks in proptest::collection::vec((0u8..4, 0.0..=1.0f64), 1..40),
                        d in dirs::<12>(8), b in betas(2, 48, beta())) {
        let r = z.interval_map(&m).unwrap();
        prop_assert!(r.num_generators() <= z.num_generators() + 12);
        for shift in 0..3 {
            let ms = members(&m, &picks[shift.min(picks.len() - 1)..]);
            check_samples(&r, &DdZono::of(&z).map(&ms), &d, &b, "12-D interval map")?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn interval_map_2d_3d(z in zono::<3>(5), m in interval_matrix::<3, 3>(false),
                          m2 in interval_matrix::<2, 3>(false),
                          zd in dyadic_zono::<3>(4), md in interval_matrix::<3, 3>(true),
                          picks in proptest::collection::vec((0u8..4, 0.0..=1.0f64), 1..12),
                          d in dirs::<3>(4), d2 in dirs::<2>(4), b in betas(2, 16, beta()),
                          bd in betas(2, 16, dyadic_beta())) {
        let r = z.interval_map(&m).unwrap();
        let r2 = z.interval_map(&m2).unwrap();
        let rd = zd.interval_map(&md).unwrap();
        for shift in 0..3 {
            let sel = &picks[shift.min(picks.len() - 1)..];
            check_samples(&r, &DdZono::of(&z).map(&members(&m, sel)), &d, &b, "interval map")?;
            check_samples(&r2, &DdZono::of(&z).map(&members(&m2, sel)), &d2, &b, "interval map 3->2")?;
            // Dyadic: members at endpoints and midpoints are dyadic, the samples
            // exact, so the exact containment test is exercised on the boundary.
            check_samples(&rd, &DdZono::of(&zd).map(&members(&md, sel)), &d, &bd, "dyadic interval map")?;
        }
    }
}

// ---------------------------------------------------------------------------
// Reduction and enclosure.

fn reduce_case<const D: usize>(
    z: &Zonotope<D>,
    order: usize,
    dirs: &[SVector<f64, D>],
    betas: &[Vec<f64>],
) -> Result<(), TestCaseError>
where
    Zonotope<D>: Exact<D>,
{
    let r = z.reduce_girard(order).unwrap();
    prop_assert!(
        r.num_generators() <= order * D,
        "order {} not reached: {}",
        order,
        r.num_generators()
    );
    prop_assert_eq!(r.center(), z.center());
    check_samples(&r, &DdZono::of(z), dirs, betas, "reduction")
}

/// Samples of the convex hull: `λ x₁ + (1-λ) x₂` with `x₁ ∈ z1`, `x₂ ∈ z2` (the
/// vertices in each direction and the `betas` points), `1 - λ` exact.
fn enclose_case<const D: usize>(
    z1: &Zonotope<D>,
    z2: &Zonotope<D>,
    lambdas: &[f64],
    dirs: &[SVector<f64, D>],
    betas: &[Vec<f64>],
) -> Result<(), TestCaseError>
where
    Zonotope<D>: Exact<D>,
{
    let e = z1.enclose(z2).unwrap();
    prop_assert!(
        e.num_generators()
            <= z1.num_generators().max(z2.num_generators())
                + z1.num_generators().min(z2.num_generators())
                + 1
                + D
    );
    let (s1, s2) = (DdZono::of(z1), DdZono::of(z2));
    let sup = Supports::new(&e, dirs);
    let mut p1: Vec<DdVec<D>> = dirs.iter().map(|d| s1.vertex(d)).collect();
    let mut p2: Vec<DdVec<D>> = dirs.iter().map(|d| s2.vertex(d)).collect();
    p1.extend(betas.iter().map(|b| s1.point(b)));
    p2.extend(betas.iter().rev().map(|b| s2.point(b)));
    for (i, (x1, x2)) in p1.iter().zip(&p2).enumerate() {
        for (j, &t) in lambdas.iter().chain([1.0, 0.5].iter()).enumerate() {
            // t ∈ [0.5, 1] makes 1 - t exact (Sterbenz); alternate the roles.
            let (l1, l2) = if (i + j) % 2 == 0 {
                (t, 1.0 - t)
            } else {
                (1.0 - t, t)
            };
            let x = dd_add(&dd_scale(x1, l1), &dd_scale(x2, l2));
            sup.check(&x, "enclose")?;
            if let Some(p) = dd_exact(&x)
                && let Some(c) = e.exact(&p)
            {
                prop_assert!(
                    c.may_contain(),
                    "enclose: exact test says outside\ne = {e:?}\np = {p:?}"
                );
            }
        }
    }
    Ok(())
}

fn lambdas() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(prop_oneof![0.5..=1.0f64, Just(0.75), Just(0.625)], 3)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn reduce_2d_3d(z in zono::<3>(12), z2 in zono::<2>(10), zd in dyadic_zono::<3>(10),
                    order in 1usize..4, d in dirs::<3>(4), d2 in dirs::<2>(4),
                    b in betas(3, 16, beta()), bd in betas(3, 16, dyadic_beta())) {
        reduce_case(&z, order, &d, &b)?;
        reduce_case(&z2, order, &d2, &b)?;
        reduce_case(&zd, order, &d, &bd)?;
    }

    #[test]
    fn enclose_2d_3d(z1 in zono::<3>(5), z2 in zono::<3>(5), m in matrix_of::<3, 3>(coord()),
                     y1 in dyadic_zono::<2>(4), y2 in dyadic_zono::<2>(4),
                     l in lambdas(), d in dirs::<3>(3), d2 in dirs::<2>(3),
                     b in betas(2, 16, beta()), bd in betas(2, 16, dyadic_beta())) {
        enclose_case(&z1, &z2, &l, &d, &b)?;
        // The reachability use: a set and its linear image.
        let img = z1.linear_map(&m).unwrap();
        enclose_case(&z1, &img, &l, &d, &b)?;
        enclose_case(&y1, &y2, &l, &d2, &bd)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn reduce_and_enclose_12d(z in zono::<12>(40), w in zono::<12>(14), order in 1usize..4,
                              l in lambdas(), d in dirs::<12>(8), b in betas(2, 48, beta())) {
        reduce_case(&z, order, &d, &b)?;
        enclose_case(&z, &w, &l, &d, &b)?;
    }
}

// ---------------------------------------------------------------------------
// Interval hull and support function: contain the samples, and are tight.

fn hull_support_case<const D: usize>(
    z: &Zonotope<D>,
    dirs: &[SVector<f64, D>],
    betas: &[Vec<f64>],
) -> Result<(), TestCaseError> {
    let s = DdZono::of(z);
    let hull = z.interval_hull();
    for k in 0..D {
        // Exact hull endpoints c_k ± Σ|g_ik| in double-double.
        let r = z
            .generators()
            .iter()
            .fold(Dd::ZERO, |a, g| a.add(Dd::from(g[k].abs())));
        let c = Dd::from(z.center()[k]);
        let (hi, lo) = (c.add(r), c.sub(r));
        let scale = z.center()[k].abs() + r.approx();
        let tol = DD_TOL * (1.0 + scale);
        prop_assert!(
            Dd::from(hull[k].hi()).sub(hi).approx() >= -tol,
            "hull hi too small"
        );
        prop_assert!(
            Dd::from(hull[k].lo()).sub(lo).approx() <= tol,
            "hull lo too large"
        );
        // Tight: each of the p directed-rounding additions may add an ulp.
        let ulp =
            (z.num_generators() as f64 + 2.0) * 2.0 * f64::EPSILON * scale.max(f64::MIN_POSITIVE);
        prop_assert!(
            Dd::from(hull[k].hi()).sub(hi).approx() <= ulp,
            "hull hi loose: {:?} vs {:?}",
            hull[k],
            hi
        );
        prop_assert!(
            Dd::from(hull[k].lo()).sub(lo).approx() >= -ulp,
            "hull lo loose: {:?} vs {:?}",
            hull[k],
            lo
        );
    }
    for d in dirs {
        let h = z.support(d);
        let v = s.vertex(d);
        let hv = dd_dot(d, &v);
        let (hx, sc) = support_dd(z, d);
        let tol = DD_TOL * (1.0 + sc);
        // The vertex attains the support function.
        prop_assert!(hv.sub(hx).approx().abs() <= tol);
        // The enclosure contains the exact value and is tight.
        prop_assert!(
            Dd::from(h.hi()).sub(hx).approx() >= -tol,
            "support upper bound too small"
        );
        prop_assert!(
            Dd::from(h.lo()).sub(hx).approx() <= tol,
            "support lower bound too large"
        );
        prop_assert!(
            h.width() <= 1e-13 * (1.0 + sc),
            "support enclosure loose: {:?}",
            h
        );
        prop_assert_eq!(z.support_upper(d), h.hi());
        prop_assert_eq!(z.support_lower(d), h.lo());
        // The library's f64 vertex is (nearly) extremal.
        let lv = z.support_vertex(d);
        prop_assert!((d.dot(&lv) - hx.approx()).abs() <= 1e-12 * (1.0 + sc));
        // Every sample is bounded by the upper bound and lies in the hull.
        for b in betas {
            let x = s.point(b);
            prop_assert!(dd_dot(d, &x).sub(Dd::from(h.hi())).approx() <= tol);
            for k in 0..D {
                let t = DD_TOL * (1.0 + x[k].approx().abs());
                prop_assert!(
                    x[k].sub(Dd::from(hull[k].hi())).approx() <= t,
                    "sample above hull"
                );
                prop_assert!(
                    x[k].sub(Dd::from(hull[k].lo())).approx() >= -t,
                    "sample below hull"
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn hull_and_support(z2 in zono::<2>(6), z3 in zono::<3>(8), z12 in zono::<12>(20),
                        d2 in dirs::<2>(4), d3 in dirs::<3>(4), d12 in dirs::<12>(4),
                        b in betas(3, 24, beta())) {
        hull_support_case(&z2, &d2, &b)?;
        hull_support_case(&z3, &d3, &b)?;
        hull_support_case(&z12, &d12, &b)?;
    }
}

// ---------------------------------------------------------------------------
// Half-space margin.

fn halfspace_case<const D: usize>(
    z: &Zonotope<D>,
    n: &SVector<f64, D>,
    shift: f64,
    betas: &[Vec<f64>],
) -> Result<(), TestCaseError> {
    let s = DdZono::of(z);
    let (hmax, sc) = support_dd(z, n);
    // Offsets around the maximum: shifted, exactly touching (as far as f64 can
    // say), one ulp either side.
    let base = hmax.approx();
    for d in [
        base + shift * (1.0 + sc),
        base,
        base.next_up(),
        base.next_down(),
    ] {
        let hs = HalfSpace::new(*n, d).unwrap();
        let margin = hs_margin(z, &hs);
        let exact = Dd::from(d).sub(hmax); // d - max nᵀx
        let tol = DD_TOL * (1.0 + sc + d.abs());
        // A sound lower bound of the exact margin, and tight.
        prop_assert!(
            Dd::from(margin).sub(exact).approx() <= tol,
            "margin {margin:e} above exact {exact:?}"
        );
        prop_assert!(
            exact.sub(Dd::from(margin)).approx() <= 1e-13 * (1.0 + sc + d.abs()),
            "margin loose"
        );
        // Sign agrees: a clear gap is detected...
        if exact.approx() > 1e-12 * (1.0 + sc + d.abs()) {
            prop_assert!(margin > 0.0 && !z.may_intersect_halfspace(&hs));
            prop_assert_eq!(z.halfspace_overlap(&hs), Overlap::Disjoint);
            prop_assert!(z.halfspace_distance_lower_bound(&hs) > 0.0);
        }
        // ... and never positive when a sampled point lies in the half-space.
        let mut pts: Vec<DdVec<D>> = betas.iter().map(|b| s.point(b)).collect();
        pts.push(s.vertex(n));
        for x in &pts {
            let gap = Dd::from(d).sub(dd_dot(n, x)); // d - nᵀx
            prop_assert!(
                Dd::from(margin).sub(gap).approx() <= tol,
                "margin exceeds a sample's gap"
            );
            if gap.signum() <= 0.0 {
                prop_assert!(
                    margin <= 0.0 && z.may_intersect_halfspace(&hs),
                    "sampled point in the half-space"
                );
                prop_assert!(z.halfspace_distance_lower_bound(&hs) <= 0.0);
                prop_assert_ne!(z.halfspace_overlap(&hs), Overlap::Disjoint);
            }
        }
        if z.halfspace_overlap(&hs) == Overlap::Intersecting {
            prop_assert!(
                exact.signum() <= 0.0,
                "intersection claimed with a positive margin"
            );
        }
    }
    Ok(())
}

fn hs_margin<const D: usize>(z: &Zonotope<D>, h: &HalfSpace<D>) -> f64 {
    let m = z.halfspace_margin(h);
    assert!(m <= z.halfspace_margin_enclosure(h).hi());
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn halfspace_margin(z3 in zono::<3>(8), zd in dyadic_zono::<3>(6), z12 in zono::<12>(16),
                        n3 in vec_of::<3>(coord()), nd in vec_of::<3>(dyadic()), n12 in vec_of::<12>(-1.0..1.0f64),
                        shift in prop_oneof![-1.0..1.0f64, -1e-9..1e-9f64, Just(0.0)],
                        b in betas(4, 24, beta()), bd in betas(4, 24, dyadic_beta())) {
        halfspace_case(&z3, &n3, shift, &b)?;
        halfspace_case(&zd, &nd, shift, &bd)?;
        halfspace_case(&z12, &n12, shift, &b)?;
    }
}

// ---------------------------------------------------------------------------
// Exact 3-D intersection: LP oracle, shared points, near touching, degenerate.

/// `min { ‖β‖∞ : Gβ = x }` (the gauge of `x` in `Z(0, G)`), `None` when
/// infeasible; `x ∈ Z(0, G)` iff the gauge is `<= 1`.
fn lp_gauge<const D: usize>(gens: &[SVector<f64, D>], x: &SVector<f64, D>) -> Option<f64> {
    let mut pb = Problem::new(OptimizationDirection::Minimize);
    let s = pb.add_var(1.0, (0.0, f64::INFINITY));
    let b: Vec<_> = gens
        .iter()
        .map(|_| pb.add_var(0.0, (f64::NEG_INFINITY, f64::INFINITY)))
        .collect();
    for k in 0..D {
        let row: Vec<_> = b
            .iter()
            .zip(gens)
            .filter(|(_, g)| g[k] != 0.0)
            .map(|(&v, g)| (v, g[k]))
            .collect();
        if row.is_empty() {
            if x[k] != 0.0 {
                return None;
            }
            continue;
        }
        pb.add_constraint(row, ComparisonOp::Eq, x[k]);
    }
    for &v in &b {
        pb.add_constraint([(v, 1.0), (s, -1.0)], ComparisonOp::Le, 0.0);
        pb.add_constraint([(v, 1.0), (s, 1.0)], ComparisonOp::Ge, 0.0);
    }
    match pb.solve() {
        Ok(out) => Some(out.into_solution().expect("no limit set").objective()),
        Err(microlp::Error::Infeasible) => None,
        Err(e) => panic!("LP oracle failed: {e:?}"),
    }
}

/// The shape of a random degenerate or full zonotope: generators `a u + b v`.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Full,
    Flat,
    Line,
    Point,
}

fn shape() -> impl Strategy<Value = Shape> + Clone {
    prop_oneof![4 => Just(Shape::Full), 2 => Just(Shape::Flat), 1 => Just(Shape::Line), 1 => Just(Shape::Point)]
}

/// A small integer vector, nonzero.
fn int_vec() -> impl Strategy<Value = Vector3<f64>> + Clone {
    proptest::array::uniform3(-3i32..=3)
        .prop_filter("nonzero", |v| v.iter().any(|&x| x != 0))
        .prop_map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64))
}

/// A dyadic zonotope of the given shape; flat and line shapes use the common
/// plane `span(u, v)` / line `span(u)` so that joint generator sets degenerate too.
fn shaped(
    shape: Shape,
    c: Vector3<f64>,
    coeffs: &[(f64, f64)],
    full: &[Vector3<f64>],
    u: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Zonotope<3> {
    let g: Vec<Vector3<f64>> = match shape {
        Shape::Full => full.to_vec(),
        Shape::Flat => coeffs.iter().map(|&(a, b)| u * a + v * b).collect(),
        Shape::Line => coeffs.iter().map(|&(a, _)| u * a).collect(),
        Shape::Point => Vec::new(),
    };
    Zonotope::new(c, g).unwrap()
}

#[derive(Clone, Debug)]
struct DyadicPair {
    z1: Zonotope<3>,
    z2_gens: Vec<Vector3<f64>>,
    c1: Vector3<f64>,
    beta1: Vec<f64>,
    beta2: Vec<f64>,
    eps_exp: i32,
    w_choice: usize,
}

fn dyadic_pair() -> impl Strategy<Value = DyadicPair> {
    let coeffs = proptest::collection::vec(
        ((-8i32..=8), (-8i32..=8)).prop_map(|(a, b)| (a as f64 / 8.0, b as f64 / 8.0)),
        1..5,
    );
    let full = proptest::collection::vec(vec_of::<3>(dyadic()), 0..5);
    (
        (shape(), shape(), coeffs.clone(), coeffs, full.clone(), full),
        (
            int_vec(),
            int_vec(),
            vec_of::<3>(dyadic()),
            vec_of::<3>(dyadic()),
        ),
        (
            proptest::collection::vec(dyadic_beta(), 8),
            proptest::collection::vec(dyadic_beta(), 8),
            prop_oneof![Just(-100), Just(0), 2i32..=40],
            0usize..16,
        ),
    )
        .prop_map(
            |((s1, s2, k1, k2, f1, f2), (u, v, c1, _c2), (beta1, beta2, eps_exp, w_choice))| {
                let z1 = shaped(s1, c1, &k1, &f1, &u, &v);
                let z2 = shaped(s2, Vector3::zeros(), &k2, &f2, &u, &v);
                DyadicPair {
                    z1,
                    z2_gens: z2.generators().to_vec(),
                    c1,
                    beta1,
                    beta2,
                    eps_exp,
                    w_choice,
                }
            },
        )
}

fn dyadic_pair_case(p: &DyadicPair) -> Result<(), TestCaseError> {
    let z1 = &p.z1;
    let g1 = z1.generators();
    let g2 = &p.z2_gens;
    // (a) A shared point: c2 = c1 + G1β1 - G2β2 (exact).
    let mut c2 = p.c1;
    for (g, &b) in g1.iter().zip(&p.beta1) {
        c2 += g * b;
    }
    for (g, &b) in g2.iter().zip(&p.beta2) {
        c2 -= g * b;
    }
    let z2 = Zonotope::new(c2, g2.clone()).unwrap();
    let o = z1.overlap(&z2);
    prop_assert!(
        o.may_intersect(),
        "shared point but Disjoint\nz1 = {z1:?}\nz2 = {z2:?}"
    );
    prop_assert_eq!(z2.overlap(z1).may_intersect(), true);
    prop_assert!(z1.signed_distance_lower_bound(&z2) <= 0.0);
    let mut joint = g1.to_vec();
    joint.extend_from_slice(g2);
    let gauge = lp_gauge(&joint, &(c2 - p.c1));
    prop_assert!(
        gauge.is_some_and(|s| s <= 1.0 + 1e-7),
        "LP oracle disagrees with the construction: {gauge:?}"
    );
    // The shared point itself is not outside either set.
    let mut x = p.c1;
    for (g, &b) in g1.iter().zip(&p.beta1) {
        x += g * b;
    }
    prop_assert!(z1.contains_point(&x).may_contain());
    prop_assert!(z2.contains_point(&x).may_contain());

    // (b) Touching, then separated by an exact gap ε along a direction n: x on
    // the boundary of Z(0, [G1 G2]) where n is maximal, then x + ε w, nᵀw > 0.
    let mut normals: Vec<Vector3<f64>> = Vec::new();
    for i in 0..joint.len() {
        for j in (i + 1)..joint.len() {
            let n = joint[i].cross(&joint[j]);
            if n != Vector3::zeros() {
                normals.push(n);
            }
        }
    }
    normals.extend(joint.iter().copied().filter(|g| *g != Vector3::zeros()));
    normals.push(Vector3::new(1.0, 2.0, -3.0));
    let n = normals[p.w_choice % normals.len()];
    let v: Vector3<f64> = joint.iter().fold(Vector3::zeros(), |a, g| {
        a + g * n.dot(g).signum() * (n.dot(g) != 0.0) as i32 as f64
    });
    let touching = Zonotope::new(p.c1 + v, g2.clone()).unwrap();
    prop_assert!(
        z1.may_intersect(&touching),
        "touching sets reported Disjoint\nz1 = {z1:?}\nz2 = {touching:?}"
    );
    prop_assert!(z1.signed_distance_lower_bound(&touching) <= 0.0);
    if p.eps_exp > 0 {
        let eps = (2.0f64).powi(-p.eps_exp);
        let w = n.map(|c| c.signum() * (c != 0.0) as i32 as f64);
        let apart = Zonotope::new(p.c1 + v + w * eps, g2.clone()).unwrap();
        // Whatever the gap (down to 2^-40), an intersection is never claimed
        // and the offset point is never claimed inside Z(0, [G1 G2]).
        prop_assert_ne!(z1.overlap(&apart), Overlap::Intersecting);
        let zz = Zonotope::new(Vector3::zeros(), joint.clone()).unwrap();
        prop_assert_ne!(zz.contains_point(&(v + w * eps)), Containment::Inside);
        // Exact gap ε‖n‖₁/‖n‖ > 0: must be detected (the rounding error is ~1e-15).
        if p.eps_exp <= 30 {
            prop_assert_eq!(
                z1.overlap(&apart),
                Overlap::Disjoint,
                "gap 2^-{} not detected\nz1 = {:?}\nz2 = {:?}",
                p.eps_exp,
                z1,
                apart
            );
            let d = z1.signed_distance_lower_bound(&apart);
            prop_assert!(d > 0.0);
            // The distance bound does not exceed the distance between the
            // shared point's two copies, ε‖w‖ (the true distance is at most that).
            let apart_by = eps * w.norm();
            prop_assert!(
                d <= apart_by * (1.0 + 1e-12),
                "distance bound {d} above {apart_by}"
            );
        }
    } else if p.eps_exp == -100 {
        // Exactly touching point containment: the boundary point is not outside.
        let zz = Zonotope::new(Vector3::zeros(), joint.clone()).unwrap();
        prop_assert!(zz.contains_point(&v).may_contain());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn intersection_shared_touching_and_gapped(p in dyadic_pair()) {
        dyadic_pair_case(&p)?;
    }
}

/// A full random 3-D zonotope for the LP comparison (coefficients within the
/// LP's recommended range).
fn lp_zono() -> impl Strategy<Value = Zonotope<3>> {
    let c = prop_oneof![3 => -2.0..2.0f64, 1 => Just(0.0), 1 => (-8i32..=8).prop_map(|k| k as f64 / 4.0)];
    let g = prop_oneof![4 => -1.0..1.0f64, 1 => Just(0.0)];
    (
        vec_of::<3>(c),
        proptest::collection::vec(vec_of::<3>(g), 0..=5),
    )
        .prop_map(|(c, g)| Zonotope::new(c, g).unwrap())
}

/// Whether `G Gᵀ` is well conditioned (robustly full-dimensional joint set).
fn well_conditioned(gens: &[Vector3<f64>]) -> bool {
    let m = gens
        .iter()
        .fold(nalgebra::Matrix3::zeros(), |a, g| a + g * g.transpose());
    let e = m.symmetric_eigenvalues();
    let (lo, hi) = (e.min(), e.max());
    hi > 0.0 && lo > 1e-3 * hi
}

#[test]
fn intersection_agrees_with_lp_oracle() {
    let mut runner = TestRunner::new(Config {
        cases: 2000,
        ..Config::default()
    });
    let (disjoint, intersecting, proven, robust_inside) = (
        Cell::new(0usize),
        Cell::new(0usize),
        Cell::new(0usize),
        Cell::new(0usize),
    );
    let (pt_in, pt_in_proven) = (Cell::new(0usize), Cell::new(0usize));
    runner
        .run(
            &(lp_zono(), lp_zono(), vec_of::<3>(-1.5..1.5f64)),
            |(z1, z2, p)| {
                let mut joint = z1.generators().to_vec();
                joint.extend_from_slice(z2.generators());
                let x = z2.center() - z1.center();
                let o = z1.overlap(&z2);
                prop_assert_eq!(o, z2.overlap(&z1), "the test is symmetric");
                let sd = z1.signed_distance_lower_bound(&z2);
                prop_assert_eq!(
                    o == Overlap::Disjoint,
                    sd > 0.0,
                    "distance sign and overlap agree"
                );
                match lp_gauge(&joint, &x) {
                    Some(s) if s < 1.0 - 1e-6 => {
                        intersecting.set(intersecting.get() + 1);
                        prop_assert!(
                            o.may_intersect(),
                            "LP finds a common point (gauge {s}) but Disjoint\n{z1:?}\n{z2:?}"
                        );
                        prop_assert!(sd <= 0.0);
                        if well_conditioned(&joint) {
                            robust_inside.set(robust_inside.get() + 1);
                            if o == Overlap::Intersecting {
                                proven.set(proven.get() + 1);
                            }
                        }
                    }
                    Some(s) if s <= 1.0 + 1e-6 => {} // too close to call for the LP
                    _ => {
                        disjoint.set(disjoint.get() + 1);
                        prop_assert_eq!(
                            o,
                            Overlap::Disjoint,
                            "LP says disjoint\n{:?}\n{:?}",
                            z1,
                            z2
                        );
                    }
                }
                // Point containment against the same oracle, near the center.
                let p = z1.center() + p;
                let c = z1.contains_point(&p);
                match lp_gauge(z1.generators(), &(p - z1.center())) {
                    Some(s) if s < 1.0 - 1e-6 => {
                        prop_assert!(c.may_contain(), "LP gauge {s} but Outside");
                        if well_conditioned(z1.generators()) {
                            pt_in.set(pt_in.get() + 1);
                            if c == Containment::Inside {
                                pt_in_proven.set(pt_in_proven.get() + 1);
                            }
                        }
                    }
                    Some(s) if s <= 1.0 + 1e-6 => {}
                    _ => prop_assert_eq!(c, Containment::Outside),
                }
                Ok(())
            },
        )
        .unwrap();
    let (d, i) = (disjoint.get(), intersecting.get());
    eprintln!(
        "LP oracle: {d} disjoint, {i} intersecting ({} of {} robust ones proven), \
         {} of {} robust inside points proven",
        proven.get(),
        robust_inside.get(),
        pt_in_proven.get(),
        pt_in.get()
    );
    assert!(
        d > 300 && i > 300,
        "both outcomes are exercised: {d} disjoint, {i} intersecting"
    );
    // Tightness of the three-valued answer: a robust intersection is proven.
    assert!(
        proven.get() * 100 >= robust_inside.get() * 95,
        "only {} of {} robust intersections proven",
        proven.get(),
        robust_inside.get()
    );
    assert!(
        pt_in_proven.get() * 100 >= pt_in.get() * 95 && pt_in.get() > 50,
        "only {} of {} robust inside points proven",
        pt_in_proven.get(),
        pt_in.get()
    );
}

#[test]
fn intersection_2d_agrees_with_lp_oracle() {
    let mut runner = TestRunner::new(Config {
        cases: 2000,
        ..Config::default()
    });
    let g = prop_oneof![4 => -1.0..1.0f64, 1 => Just(0.0), 1 => (-4i32..=4).prop_map(|k| k as f64 / 4.0)];
    let z = (
        vec_of::<2>(-2.0..2.0f64),
        proptest::collection::vec(vec_of::<2>(g), 0..=4),
    )
        .prop_map(|(c, g)| Zonotope::new(c, g).unwrap());
    runner
        .run(&(z.clone(), z), |(z1, z2)| {
            let mut joint = z1.generators().to_vec();
            joint.extend_from_slice(z2.generators());
            let o = z1.overlap(&z2);
            match lp_gauge(&joint, &(z2.center() - z1.center())) {
                Some(s) if s < 1.0 - 1e-6 => prop_assert!(o.may_intersect()),
                Some(s) if s <= 1.0 + 1e-6 => {}
                _ => prop_assert_eq!(o, Overlap::Disjoint),
            }
            Ok(())
        })
        .unwrap();
}

// ---------------------------------------------------------------------------
// Point containment right at the boundary, with inexact data: the exact answer
// is decided in double-double from the exact facet normals (cross products are
// exact in double-double), and the three-valued test must never contradict it.

fn dd_mul(a: Dd, b: Dd) -> Dd {
    let (p, e) = two_prod(a.hi, b.hi);
    Dd::norm(p, e + (a.hi * b.lo + a.lo * b.hi))
}

fn prod_dd(a: f64, b: f64) -> Dd {
    let (p, e) = two_prod(a, b);
    Dd { hi: p, lo: e }
}

/// The exact facet normals of a full-dimensional zonotope: `g⊥` in 2-D,
/// `gᵢ × gⱼ` (nonzero) in 3-D.
fn exact_normals<const D: usize>(gens: &[SVector<f64, D>]) -> Vec<DdVec<D>> {
    let mut out = Vec::new();
    if D == 2 {
        for g in gens {
            out.push(std::array::from_fn(|k| {
                Dd::from(if k == 0 { -g[1] } else { g[0] })
            }));
        }
    } else {
        for i in 0..gens.len() {
            for j in (i + 1)..gens.len() {
                let (a, b) = (&gens[i], &gens[j]);
                let n: DdVec<D> = std::array::from_fn(|k| {
                    let (p, q) = ((k + 1) % 3, (k + 2) % 3);
                    prod_dd(a[p], b[q]).sub(prod_dd(a[q], b[p]))
                });
                if n.iter().any(|c| c.signum() != 0.0) {
                    out.push(n);
                }
            }
        }
    }
    out
}

/// `max over facets (|nᵀx| - h(n)) / (‖n‖₁ (1 + Σ|g| + |x|))`: positive ⇒ outside,
/// negative ⇒ inside (for a full-dimensional zonotope), relative to its scale.
fn facet_excess<const D: usize>(gens: &[SVector<f64, D>], x: &DdVec<D>) -> f64 {
    let scale = 1.0
        + gens.iter().map(|g| g.abs().sum()).sum::<f64>()
        + x.iter().map(|v| v.approx().abs()).sum::<f64>();
    exact_normals(gens)
        .iter()
        .map(|n| {
            let dot = |v: &DdVec<D>| (0..D).fold(Dd::ZERO, |s, k| s.add(dd_mul(n[k], v[k])));
            let h = gens
                .iter()
                .fold(Dd::ZERO, |s, g| s.add(dot(&dd_vec(g)).abs()));
            let n1: f64 = n.iter().map(|c| c.approx().abs()).sum();
            dot(x).abs().sub(h).approx() / (n1 * scale)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn boundary_case<const D: usize>(
    z: &Zonotope<D>,
    pick: usize,
    delta: f64,
    contains: impl Fn(&Zonotope<D>, &SVector<f64, D>) -> Containment,
) -> Result<(), TestCaseError> {
    let gens = z.generators();
    let normals = exact_normals(gens);
    prop_assume!(!normals.is_empty());
    let n_dd = &normals[pick % normals.len()];
    let n = SVector::<f64, D>::from_fn(|k, _| n_dd[k].approx());
    let v = DdZono::of(z).vertex(&n);
    let step = delta * (1.0 + v.iter().map(|c| c.approx().abs()).sum::<f64>()) / n.norm();
    let p = SVector::<f64, D>::from_fn(|k, _| v[k].add(Dd::from(n[k] * step)).approx());
    let x: DdVec<D> = std::array::from_fn(|k| Dd::from(p[k]).sub(Dd::from(z.center()[k])));
    let excess = facet_excess(gens, &x);
    let c = contains(z, &p);
    if excess > 1e-25 {
        prop_assert_ne!(
            c,
            Containment::Inside,
            "outside by {:e} but Inside: {:?} {:?}",
            excess,
            z,
            p
        );
    }
    if excess < -1e-25 {
        prop_assert_ne!(
            c,
            Containment::Outside,
            "inside by {:e} but Outside: {:?} {:?}",
            -excess,
            z,
            p
        );
    }
    Ok(())
}

fn full_zono<const D: usize>(min: usize, max: usize) -> impl Strategy<Value = Zonotope<D>> {
    let g = prop_oneof![4 => -1.0..1.0f64, 1 => Just(0.0), 1 => -1e3..1e3f64];
    (
        vec_of::<D>(coord()),
        proptest::collection::vec(vec_of::<D>(g), min..=max),
    )
        .prop_map(|(c, g)| Zonotope::new(c, g).unwrap())
}

fn boundary_delta() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (-3i32..=3, 1.0..2.0f64).prop_map(|(e, m)| m * 10f64.powi(-16 + e)),
        (-3i32..=3, 1.0..2.0f64).prop_map(|(e, m)| -m * 10f64.powi(-16 + e)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn containment_at_the_boundary_never_wrong(z3 in full_zono::<3>(3, 6), z2 in full_zono::<2>(2, 5),
                                               pick in 0usize..64, delta in boundary_delta()) {
        boundary_case(&z3, pick, delta, |z, p| z.contains_point(&Vector3::new(p[0], p[1], p[2])))?;
        boundary_case(&z2, pick, delta, |z, p| z.contains_point(&Vector2::new(p[0], p[1])))?;
    }
}

// ---------------------------------------------------------------------------
// Focused cases with hand-computed answers.

#[test]
fn unit_cube_vs_translated_cube() {
    let cube = |x: f64, y: f64, z: f64| {
        Zonotope::from_intervals(&[
            Interval::new(x - 1.0, x + 1.0).unwrap(),
            Interval::new(y - 1.0, y + 1.0).unwrap(),
            Interval::new(z - 1.0, z + 1.0).unwrap(),
        ])
        .unwrap()
    };
    let a = cube(0.0, 0.0, 0.0);
    assert_eq!(a.overlap(&cube(1.5, -1.5, 0.5)), Overlap::Intersecting);
    assert_eq!(
        a.overlap(&cube(2.0, 0.0, 0.0)),
        Overlap::Intersecting,
        "face contact"
    );
    assert_eq!(
        a.overlap(&cube(2.0, -2.0, 2.0)),
        Overlap::Intersecting,
        "corner contact"
    );
    assert_eq!(
        a.overlap(&cube(2.0, 0.0, 2.0 + 2f64.powi(-40))),
        Overlap::Disjoint
    );
    assert_eq!(a.overlap(&cube(0.0, 3.0, 0.0)), Overlap::Disjoint);
    let d = a.signed_distance_lower_bound(&cube(0.0, 3.0, 0.0));
    assert!((d - 1.0).abs() < 1e-12 && d <= 1.0);
    // Penetration depth 1.5 for centres 0.5 apart.
    let d = a.signed_distance_lower_bound(&cube(0.5, 0.0, 0.0));
    assert!((d + 1.5).abs() < 1e-12 && d <= -1.5);
}

#[test]
fn segment_zonotope_vs_plane() {
    // The segment from (0, 0, 0) to (1, 2, 2): max of nᵀx for n = (0, 0, 1) is 2.
    let seg = Zonotope::new(
        Vector3::new(0.5, 1.0, 1.0),
        vec![Vector3::new(0.5, 1.0, 1.0)],
    )
    .unwrap();
    let n = Vector3::new(0.0, 0.0, 1.0);
    let curtain = HalfSpace::new(n, 2.5).unwrap();
    assert_eq!(seg.halfspace_margin(&curtain), 0.5);
    assert!(!seg.may_intersect_halfspace(&curtain));
    let touching = HalfSpace::new(n, 2.0).unwrap();
    assert_eq!(seg.halfspace_margin(&touching), 0.0);
    assert_eq!(seg.halfspace_overlap(&touching), Overlap::Intersecting);
    // Oblique unit normal (1, 2, 2)/3: max is 3 at (1, 2, 2); the plane at 4 is 1 away.
    let n = Vector3::new(1.0, 2.0, 2.0) / 3.0;
    let h = HalfSpace::new(n, 4.0).unwrap();
    let m = seg.halfspace_distance_lower_bound(&h);
    assert!(m <= 1.0 + 1e-15 && m > 1.0 - 1e-12, "{m}");
    // A segment crossing the plane z = 1 vs a segment above it.
    let other = Zonotope::new(
        Vector3::new(0.5, 1.0, 3.0),
        vec![Vector3::new(1.0, 0.0, 0.0)],
    )
    .unwrap();
    assert_eq!(seg.overlap(&other), Overlap::Disjoint);
    // Closest points (1, 2, 2) and (1, 1, 3): distance √2, attained on the facet
    // normal (0.5, 1, 1) × (1, 0, 0) = (0, 1, -1).
    let d = seg.signed_distance_lower_bound(&other);
    assert!(
        d <= std::f64::consts::SQRT_2 && d > std::f64::consts::SQRT_2 - 1e-12,
        "{d}"
    );
}

#[test]
fn rounding_boxes_are_added_only_when_needed() {
    // Exact data: no extra generators.
    let z = Zonotope::new(
        Vector3::new(1.0, 2.0, 3.0),
        vec![Vector3::new(0.5, 0.25, 0.0)],
    )
    .unwrap();
    let m = SMatrix::<f64, 3, 3>::new(2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -0.5);
    assert_eq!(z.linear_map(&m).unwrap().num_generators(), 1);
    assert_eq!(z.minkowski_sum(&z).unwrap().num_generators(), 2);
    // Inexact data: at most D extra generators, and the result still contains
    // the exact image of the center (0.1 · 3 is not a double).
    let w = Zonotope::new(Vector3::new(0.1, 0.0, 0.0), vec![]).unwrap();
    let m = SMatrix::<f64, 3, 3>::new(3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let r = w.linear_map(&m).unwrap();
    assert!(r.num_generators() >= 1 && r.num_generators() <= 3);
    let x = Dd::from(0.1).mul_f(3.0);
    let h = r.interval_hull()[0];
    assert!(Dd::from(h.lo()).sub(x).approx() <= 0.0 && Dd::from(h.hi()).sub(x).approx() >= 0.0);
    // Overflow is an error, not a wrong set.
    let big = Zonotope::new(
        Vector3::new(1e308, 0.0, 0.0),
        vec![Vector3::new(1e308, 0.0, 0.0)],
    )
    .unwrap();
    assert!(big.minkowski_sum(&big).is_err());
    assert!(big.reduce_girard(1).is_ok());
}
