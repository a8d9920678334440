//! `H(q)` and `g(q)` in one recursive composite-rigid-body sweep in **link
//! coordinates**, over any [`Scalar`](crate::scalar::Scalar) — the cost centre of the cell table
//! (paper Sec. VI: the "inertia interval matrix" and the gravity part of the
//! remainder, evaluated over every cell).
//!
//! Why not `crate::robot::crba`: that CRBA works in base coordinates, where the
//! composite inertias are taken about the base origin and every link frame is
//! a product of several interval rotations; over a 0.2 rad cell its `H₁₁`
//! enclosure is about four times wider than the one computed here. In link
//! coordinates each step involves one joint angle only:
//! * link `i`'s own inertia about its frame origin, `J = I_c + m(|c|²E − c cᵀ)`,
//!   first moment `m c`, joint `i`'s axis `(0, sin α, cos α)` through `−p*_i`
//!   and the suffix mass `M_i = Σ_{k≥i} m_k` are constants;
//! * the composite of links `i+1..n` is shifted, in frame `i+1`, to frame `i`'s
//!   origin `−p*_{i+1}` (constants only) and then rotated by `Rz(θ) Rx(α)`:
//!   `Rx` of a right-angle twist is an exact signed permutation, and `Rz` acts
//!   on the xy block through `cos 2θ`, `sin 2θ` (each entry uses the angle
//!   once, which keeps the interval enclosure tight);
//! * the wrench of a unit acceleration of joint `i`, `F = u × h + M (p × u)`,
//!   `N = J u + h × (p × u)`, is carried down to frame `j < i` (shift by `p*`,
//!   rotate) and projected on joint `j`'s axis: `H_ji`;
//! * gravity, carried up the chain as `g⃗_i = R_iᵀ g⃗_{i−1}`, gives
//!   `g_i = u_i · (g⃗_i × (h_i + M_i p*_i))` from the same composites.
//!
//! Over [`MultiDual`](super::multidual::MultiDual)`<Interval, K>` the same sweep
//! encloses `∂H/∂q_k`, `∂g/∂q_k` for `K` joints at once. The tests check the
//! `f64` sweep against `crba` and `gravity_torque` of the robot module.

use super::multidual::MulParam;
use crate::interval::Interval;
use crate::robot::spatial::V3;
use crate::robot::{RobotModel, Twist};

/// A model constant: exact (multiplied with two products, free for 0, ±1) or
/// an enclosure.
#[derive(Clone, Copy, Debug)]
enum Coef {
    Exact(f64),
    Enclosed(Interval),
}

impl Coef {
    fn of(i: Interval) -> Coef {
        if i.is_point() {
            Coef::Exact(i.lo())
        } else {
            Coef::Enclosed(i)
        }
    }
    #[inline(always)]
    fn times<S: MulParam>(self, x: S) -> S {
        match self {
            Coef::Exact(k) => x.mul_f64(k),
            Coef::Enclosed(k) => x.mul_param(k),
        }
    }
    #[inline(always)]
    fn is_zero(self) -> bool {
        matches!(self, Coef::Exact(k) if k == 0.0)
    }
    #[inline(always)]
    fn value<S: MulParam>(self) -> S {
        match self {
            Coef::Exact(k) => S::cst(k),
            Coef::Enclosed(k) => S::param(k),
        }
    }
}

type CV = [Coef; 3];

/// `Σ k_i x_i`, skipping exact zero coefficients.
#[inline(always)]
fn cdot<S: MulParam>(k: &CV, x: V3<S>) -> S {
    let mut acc: Option<S> = None;
    for i in 0..3 {
        if !k[i].is_zero() {
            let t = k[i].times(x[i]);
            acc = Some(match acc {
                Some(a) => a + t,
                None => t,
            });
        }
    }
    acc.unwrap_or_else(S::zero)
}

/// `a·ka − b·kb` for constants, skipping zeros.
#[inline(always)]
fn lin<S: MulParam>(a: S, ka: Coef, b: S, kb: Coef) -> S {
    match (ka.is_zero(), kb.is_zero()) {
        (true, true) => S::zero(),
        (true, false) => -kb.times(b),
        (false, true) => ka.times(a),
        (false, false) => ka.times(a) - kb.times(b),
    }
}

/// `k × x` for a constant `k`.
#[inline(always)]
fn ccross<S: MulParam>(k: &CV, x: V3<S>) -> V3<S> {
    [
        lin(x[2], k[1], x[1], k[2]),
        lin(x[0], k[2], x[2], k[0]),
        lin(x[1], k[0], x[0], k[1]),
    ]
}

/// `x × k` for a constant `k`.
#[inline(always)]
fn crossc<S: MulParam>(x: V3<S>, k: &CV) -> V3<S> {
    [
        lin(x[1], k[2], x[2], k[1]),
        lin(x[2], k[0], x[0], k[2]),
        lin(x[0], k[1], x[1], k[0]),
    ]
}

#[inline(always)]
fn add3<S: MulParam>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
fn cross<S: MulParam>(a: V3<S>, b: V3<S>) -> V3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The twist rotation `Rx(α)` and its transpose.
#[derive(Clone, Copy, Debug)]
struct Rx {
    twist: Twist,
    sa: Interval,
    ca: Interval,
}

impl Rx {
    #[inline(always)]
    fn apply<S: MulParam>(&self, u: V3<S>) -> V3<S> {
        match self.twist {
            Twist::Zero => u,
            Twist::PlusQuarter => [u[0], -u[2], u[1]],
            Twist::MinusQuarter => [u[0], u[2], -u[1]],
            Twist::Half => [u[0], -u[1], -u[2]],
            Twist::General => {
                let (sa, ca) = (S::param(self.sa), S::param(self.ca));
                [u[0], ca * u[1] - sa * u[2], sa * u[1] + ca * u[2]]
            }
        }
    }
    #[inline(always)]
    fn apply_t<S: MulParam>(&self, u: V3<S>) -> V3<S> {
        match self.twist {
            Twist::Zero => u,
            Twist::PlusQuarter => [u[0], u[2], -u[1]],
            Twist::MinusQuarter => [u[0], -u[2], u[1]],
            Twist::Half => [u[0], -u[1], -u[2]],
            Twist::General => {
                let (sa, ca) = (S::param(self.sa), S::param(self.ca));
                [u[0], ca * u[1] + sa * u[2], ca * u[2] - sa * u[1]]
            }
        }
    }
}

/// The constants of one link, in its own frame.
#[derive(Clone, Debug)]
struct LinkConsts {
    rx: Rx,
    offset: f64,
    /// Whether link `i` has mass or inertia.
    has_body: bool,
    /// `m c`, kg·m.
    first: CV,
    /// `I_c + m(|c|²E − c cᵀ)`, kg·m² (about the frame origin).
    jo: [CV; 3],
    /// `p*` (origin of frame `i` seen from frame `i−1`'s, in frame `i`), m.
    pstar: CV,
    /// Joint `i`'s axis in frame `i`: `(0, sin α, cos α)`.
    axis: CV,
    /// `M_i · ((−p*) × axis)`: the `M (p × u)` of the unit-acceleration wrench, kg·m.
    mpxu: CV,
    /// `(−p*) × axis`, m.
    pxu: CV,
    /// `M_i p*`, kg·m.
    mps: CV,
    /// `M_i (|p*|² E − p* p*ᵀ)`, kg·m².
    mpp: [CV; 3],
    /// Rotor inertia `Jm G²`, kg·m².
    rotor: f64,
}

impl LinkConsts {
    fn all(model: &RobotModel) -> Vec<LinkConsts> {
        let n = model.dof();
        let mut suffix = Interval::ZERO;
        let mut out = Vec::with_capacity(n);
        for link in model.links.iter().rev() {
            let dh = &link.dh;
            let m = Interval::point(link.mass);
            suffix += m;
            let c = link.com.map(Interval::point);
            let cc = c[0].sqr() + c[1].sqr() + c[2].sqr();
            let first = c.map(|x| Coef::of(m * x));
            let jo = [0, 1, 2].map(|a| {
                [0, 1, 2].map(|b| {
                    let mut v = Interval::point(link.inertia[a][b]) - m * (c[a] * c[b]);
                    if a == b {
                        v += m * cc;
                    }
                    Coef::of(v)
                })
            });
            let ps = match dh.pstar_point {
                Some(p) => p.map(Interval::point),
                None => dh.pstar,
            };
            let pn = ps[0].sqr() + ps[1].sqr() + ps[2].sqr();
            let mpp = [0, 1, 2].map(|a| {
                [0, 1, 2].map(|b| {
                    let mut v = -(ps[a] * ps[b]);
                    if a == b {
                        v += pn;
                    }
                    Coef::of(suffix * v)
                })
            });
            let axis_i = [Interval::ZERO, dh.sin_alpha, dh.cos_alpha];
            let r = ps.map(|x| -x);
            let pxu = [
                r[1] * axis_i[2] - r[2] * axis_i[1],
                r[2] * axis_i[0] - r[0] * axis_i[2],
                r[0] * axis_i[1] - r[1] * axis_i[0],
            ];
            let mo = &link.motor;
            out.push(LinkConsts {
                rx: Rx {
                    twist: dh.twist,
                    sa: dh.sin_alpha,
                    ca: dh.cos_alpha,
                },
                offset: dh.offset,
                has_body: link.mass != 0.0 || link.inertia.iter().flatten().any(|&v| v != 0.0),
                first,
                jo,
                pstar: ps.map(Coef::of),
                mps: ps.map(|x| Coef::of(suffix * x)),
                mpp,
                axis: axis_i.map(Coef::of),
                mpxu: pxu.map(|x| Coef::of(suffix * x)),
                pxu: pxu.map(Coef::of),
                rotor: mo.inertia * mo.gear_ratio * mo.gear_ratio,
            });
        }
        out.reverse();
        out
    }
}

/// Buffers and results of a sweep for one model and scalar.
#[derive(Clone, Debug)]
pub(crate) struct Sweep<S> {
    n: usize,
    consts: Vec<LinkConsts>,
    gravity: [f64; 3],
    /// `(sin θ, cos θ, sin 2θ, cos 2θ)` per joint.
    trig: Vec<(S, S, S, S)>,
    /// Gravity in each link frame.
    grav: Vec<V3<S>>,
    /// `H`, row-major `n×n`, kg·m².
    pub h: Vec<S>,
    /// `g`, N·m.
    pub g: Vec<S>,
}

impl<S: MulParam> Sweep<S> {
    /// Buffers and constants for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        Sweep {
            n,
            consts: LinkConsts::all(model),
            gravity: model.gravity,
            trig: vec![(S::zero(), S::one(), S::zero(), S::one()); n],
            grav: vec![[S::zero(); 3]; n],
            h: vec![S::zero(); n * n],
            g: vec![S::zero(); n],
        }
    }

    /// `R v = Rz(θ_l) Rx(α_l) v`: frame `l` coordinates to frame `l−1`.
    #[inline(always)]
    fn rot(&self, l: usize, v: V3<S>) -> V3<S> {
        let (s, c, _, _) = self.trig[l];
        let u = self.consts[l].rx.apply(v);
        [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]
    }

    /// `Rᵀ v`: frame `l−1` coordinates to frame `l`.
    #[inline(always)]
    fn rot_t(&self, l: usize, v: V3<S>) -> V3<S> {
        let (s, c, _, _) = self.trig[l];
        self.consts[l]
            .rx
            .apply_t([c * v[0] + s * v[1], c * v[1] - s * v[0], v[2]])
    }

    /// `R J Rᵀ` for a symmetric `J`, frame `l` to frame `l−1`.
    #[inline(always)]
    fn rot_inertia(&self, l: usize, j: &[[S; 3]; 3]) -> [[S; 3]; 3] {
        let rx = &self.consts[l].rx;
        // P = Rx J Rxᵀ: Rx on every column, then on every row
        let cols = [0, 1, 2].map(|b| rx.apply([j[0][b], j[1][b], j[2][b]]));
        let m = [0, 1, 2].map(|a| [cols[0][a], cols[1][a], cols[2][a]]);
        let p = [0, 1, 2].map(|a| rx.apply(m[a]));
        let (s, c, s2, c2) = self.trig[l];
        let (a, e, b, d, f, k) = (p[0][0], p[1][1], p[0][1], p[0][2], p[1][2], p[2][2]);
        let sum = (a + e).mul_f64(0.5);
        let diff = (a - e).mul_f64(0.5);
        let dc = diff * c2;
        let bs = b * s2;
        let xx = sum + dc - bs;
        let yy = sum - dc + bs;
        let xy = diff * s2 + b * c2;
        let xz = c * d - s * f;
        let yz = s * d + c * f;
        [[xx, xy, xz], [xy, yy, yz], [xz, yz, k]]
    }

    /// Evaluates `H` and `g` at `q` (rad; over intervals: over the box).
    #[allow(clippy::needless_range_loop)] // parallel arrays indexed by joint
    pub fn run(&mut self, q: &[S]) {
        let n = self.n;
        assert_eq!(q.len(), n, "sweep: q has the wrong length");
        let mut gv: V3<S> = self.gravity.map(S::cst);
        for i in 0..n {
            let lc = &self.consts[i];
            let th = if lc.offset == 0.0 {
                q[i]
            } else {
                q[i] + S::cst(lc.offset)
            };
            let (s, c) = th.sin_cos();
            let (s2, c2) = th.mul_f64(2.0).sin_cos();
            self.trig[i] = (s, c, s2, c2);
            gv = self.rot_t(i, gv);
            self.grav[i] = gv;
        }
        // composite of links i..n in frame i: first moment h, inertia j
        let mut h: V3<S> = [S::zero(); 3];
        let mut j: [[S; 3]; 3] = [[S::zero(); 3]; 3];
        for i in (0..n).rev() {
            if i + 1 < n {
                // shift the composite of i+1..n to frame i's origin (−p* in frame
                // i+1), then rotate into frame i
                let lc = &self.consts[i + 1];
                let ps = &lc.pstar;
                let ph = cdot(ps, h);
                let mut jv = j;
                for a in 0..3 {
                    for b in a..3 {
                        let mut v = jv[a][b] + lc.mpp[a][b].value::<S>()
                            - ps[a].times(h[b])
                            - ps[b].times(h[a]);
                        if a == b {
                            v += ph.mul_f64(2.0);
                        }
                        jv[a][b] = v;
                        jv[b][a] = v;
                    }
                }
                let hv = [0, 1, 2].map(|a| h[a] + lc.mps[a].value::<S>());
                h = self.rot(i + 1, hv);
                j = self.rot_inertia(i + 1, &jv);
            } else {
                h = [S::zero(); 3];
                j = [[S::zero(); 3]; 3];
            }
            let lc = &self.consts[i];
            if lc.has_body {
                for a in 0..3 {
                    h[a] += lc.first[a].value::<S>();
                    for b in 0..3 {
                        j[a][b] += lc.jo[a][b].value::<S>();
                    }
                }
            }
            // unit acceleration of joint i: axis u through p = −p*_i
            let u = &lc.axis;
            let mut force = add3(ccross(u, h), lc.mpxu.map(|k| k.value::<S>()));
            let ju = [0, 1, 2].map(|a| cdot(u, j[a]));
            let mut moment = add3(ju, crossc(h, &lc.pxu));
            // torque about joint i's axis: u · (N + p* × F)
            let hii = cdot(u, add3(moment, ccross(&lc.pstar, force)));
            self.h[i * n + i] = hii + S::cst(lc.rotor);
            for l in (1..=i).rev() {
                // carry the wrench from frame l to frame l−1
                let ll = &self.consts[l];
                let shifted = add3(moment, ccross(&ll.pstar, force));
                force = self.rot(l, force);
                moment = self.rot(l, shifted);
                let lp = &self.consts[l - 1];
                let v = cdot(&lp.axis, add3(moment, ccross(&lp.pstar, force)));
                self.h[(l - 1) * n + i] = v;
                self.h[i * n + (l - 1)] = v;
            }
            // gravity: u · (g⃗ × (h + M p*))
            let r = [0, 1, 2].map(|a| h[a] + lc.mps[a].value::<S>());
            self.g[i] = cdot(u, cross(self.grav[i], r));
        }
    }
}
