//! An independent reference implementation of the PUMA 560 rigid-body dynamics, and the
//! cross-check of the `reachguard dynamics` command against it.
//!
//! # Why this reference is independent of the library
//!
//! * Nothing is imported from `reachguard` (in particular not `reachguard::robot`): the
//!   parameter table of `reference/puma560.md` (Corke & Armstrong-Hélouvy 1994, standard
//!   DH) is hard-coded below, digit for digit, and the binary is run as a separate process.
//! * A different formulation is used. The library evaluates the dynamics recursively
//!   (spatial-algebra CRBA for `H`, RNEA for `τ` and `g`); here everything comes from the
//!   Lagrangian, in closed form:
//!   - forward kinematics as plain products of standard-DH 4×4 matrices
//!     `A_i = Rot_z(q_i)·Trans_z(d_i)·Trans_x(a_i)·Rot_x(α_i)`, with `sin`/`cos` of the
//!     twist angles (multiples of 90°) exact `0`/`±1`;
//!   - the joint-space inertia from the geometric Jacobians of every link's centre of mass,
//!     `H = Σ_k m_k J_v,kᵀ J_v,k + J_ω,kᵀ R_k I_k R_kᵀ J_ω,k + diag(Jm_i G_i²)`;
//!   - gravity `g(q) = −Σ_k J_v,kᵀ m_k g⃗`, `g⃗ = (0, 0, −9.81)` m/s² in the base frame;
//!   - Coriolis and centrifugal torques from the Lagrangian identity
//!     `C(q, q̇) q̇ = Ḣ q̇ − ½ ∂/∂q (q̇ᵀ H q̇)`, where the partial derivatives of `H` come from
//!     **complex-step differentiation** (`∂H/∂q_k = Im H(q + i h e_k) / h`, `h = 1e-30`),
//!     which has no subtractive cancellation and is exact to machine precision. The
//!     kinematics and the inertia are written once, generic over a tiny scalar trait that
//!     this file implements for `f64` and for its own complex type [`Cx`];
//!   - `τ = H(q) q̈ + C(q, q̇) q̇ + g(q)`, friction off.
//!
//! The reference validates itself first (symmetric positive definite `H`, independence of
//! `q1`, gravity as the gradient of the potential energy, the kinetic-energy power balance,
//! the Euler–Lagrange equations by plain finite differences, a hand derivation at `q = 0`,
//! and the Robotics Toolbox's published `gravload(qz)` and `inertia(qz)`), and only then is
//! it compared with the binary:
//! inertia, gravity, torque and all six frames, for random states inside the joint limits
//! and the example state, to `1e-9` (absolute, relative for entries larger than one).

// Index loops mirror the formulas (H_ij = Σ_k ...); the example state of the brief has
// q3 = -3.14, which is a joint angle, not an approximation of π.
#![allow(clippy::needless_range_loop, clippy::approx_constant)]

use std::f64::consts::PI;
use std::ops::{Add, Mul, Neg, Sub};
use std::process::{Command, Output};

// ---------------------------------------------------------------------------------------
// Scalars: f64 and a minimal complex number for complex-step differentiation.
// ---------------------------------------------------------------------------------------

/// The arithmetic the reference kinematics and inertia need.
trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn cst(x: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl Scalar for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
}

/// A complex number `re + i·im`, just enough for complex-step differentiation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    fn new(re: f64, im: f64) -> Self {
        Cx { re, im }
    }
}

impl Add for Cx {
    type Output = Cx;
    fn add(self, o: Cx) -> Cx {
        Cx::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Cx {
    type Output = Cx;
    fn sub(self, o: Cx) -> Cx {
        Cx::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for Cx {
    type Output = Cx;
    fn mul(self, o: Cx) -> Cx {
        Cx::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Neg for Cx {
    type Output = Cx;
    fn neg(self) -> Cx {
        Cx::new(-self.re, -self.im)
    }
}

impl Scalar for Cx {
    fn cst(x: f64) -> Self {
        Cx::new(x, 0.0)
    }
    // sin(a + ib) = sin a cosh b + i cos a sinh b
    fn sin(self) -> Self {
        Cx::new(
            self.re.sin() * self.im.cosh(),
            self.re.cos() * self.im.sinh(),
        )
    }
    // cos(a + ib) = cos a cosh b − i sin a sinh b
    fn cos(self) -> Self {
        Cx::new(
            self.re.cos() * self.im.cosh(),
            -(self.re.sin() * self.im.sinh()),
        )
    }
}

/// Complex step.
const CS_STEP: f64 = 1e-30;

// ---------------------------------------------------------------------------------------
// The published PUMA 560 parameters (reference/puma560.md), hard-coded.
// ---------------------------------------------------------------------------------------

struct Link {
    /// DH offset along z_{i−1} (m).
    d: f64,
    /// DH length along x_i (m).
    a: f64,
    /// DH twist (degrees, a multiple of 90).
    alpha_deg: i32,
    /// Mass (kg).
    m: f64,
    /// Centre of mass in link frame i (m).
    r: [f64; 3],
    /// Principal moments about the centre of mass, in link frame i (kg·m²).
    inertia: [f64; 3],
    /// Motor rotor inertia (kg·m²).
    jm: f64,
    /// Gear ratio.
    gear: f64,
}

const PUMA: [Link; 6] = [
    Link {
        d: 0.67183,
        a: 0.0,
        alpha_deg: 90,
        m: 0.0,
        r: [0.0, 0.0, 0.0],
        inertia: [0.0, 0.35, 0.0],
        jm: 200e-6,
        gear: -62.6111,
    },
    Link {
        d: 0.0,
        a: 0.4318,
        alpha_deg: 0,
        m: 17.4,
        r: [-0.3638, 0.006, 0.2275],
        inertia: [0.13, 0.524, 0.539],
        jm: 200e-6,
        gear: 107.815,
    },
    Link {
        d: 0.15005,
        a: 0.0203,
        alpha_deg: -90,
        m: 4.8,
        r: [-0.0203, -0.0141, 0.070],
        inertia: [0.066, 0.086, 0.0125],
        jm: 200e-6,
        gear: -53.7063,
    },
    Link {
        d: 0.4318,
        a: 0.0,
        alpha_deg: 90,
        m: 0.82,
        r: [0.0, 0.019, 0.0],
        inertia: [1.8e-3, 1.3e-3, 1.8e-3],
        jm: 33e-6,
        gear: 76.0364,
    },
    Link {
        d: 0.0,
        a: 0.0,
        alpha_deg: -90,
        m: 0.34,
        r: [0.0, 0.0, 0.0],
        inertia: [0.3e-3, 0.4e-3, 0.3e-3],
        jm: 33e-6,
        gear: 71.923,
    },
    Link {
        d: 0.0,
        a: 0.0,
        alpha_deg: 0,
        m: 0.09,
        r: [0.0, 0.0, 0.032],
        inertia: [0.15e-3, 0.15e-3, 0.04e-3],
        jm: 33e-6,
        gear: 76.686,
    },
];

/// Joint limits (degrees), from the table.
const LIMITS_DEG: [(f64, f64); 6] = [
    (-160.0, 160.0),
    (-45.0, 225.0),
    (-225.0, 45.0),
    (-110.0, 170.0),
    (-100.0, 100.0),
    (-266.0, 266.0),
];

/// Gravitational acceleration (m/s²), along −z of the base frame.
const G0: f64 = 9.81;

// ---------------------------------------------------------------------------------------
// The reference: kinematics, inertia, gravity, Coriolis, torque.
// ---------------------------------------------------------------------------------------

type V3<T> = [T; 3];
type M4<T> = [[T; 4]; 4];
type M6 = [[f64; 6]; 6];

/// Exact `(sin α, cos α)` for a multiple of 90°.
fn sin_cos_quarter(deg: i32) -> (f64, f64) {
    match deg.rem_euclid(360) {
        0 => (0.0, 1.0),
        90 => (1.0, 0.0),
        180 => (0.0, -1.0),
        270 => (-1.0, 0.0),
        _ => panic!("twist {deg}° is not a multiple of 90°"),
    }
}

/// `Rot_z(θ)·Trans_z(d)·Trans_x(a)·Rot_x(α)`.
fn dh<T: Scalar>(theta: T, link: &Link) -> M4<T> {
    let (sa, ca) = sin_cos_quarter(link.alpha_deg);
    let (st, ct) = (theta.sin(), theta.cos());
    let (z, one) = (T::cst(0.0), T::cst(1.0));
    [
        [ct, -(st * T::cst(ca)), st * T::cst(sa), ct * T::cst(link.a)],
        [st, ct * T::cst(ca), -(ct * T::cst(sa)), st * T::cst(link.a)],
        [z, T::cst(sa), T::cst(ca), T::cst(link.d)],
        [z, z, z, one],
    ]
}

fn mat4_mul<T: Scalar>(a: &M4<T>, b: &M4<T>) -> M4<T> {
    let mut c = [[T::cst(0.0); 4]; 4];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            let mut s = T::cst(0.0);
            for k in 0..4 {
                s = s + a[i][k] * b[k][j];
            }
            *cij = s;
        }
    }
    c
}

/// Base → link-i transforms `T_i = A_1 ⋯ A_i`, i = 1..6.
fn frames<T: Scalar>(q: &[T; 6]) -> [M4<T>; 6] {
    let mut out = [[[T::cst(0.0); 4]; 4]; 6];
    let mut t = dh(q[0], &PUMA[0]);
    out[0] = t;
    for i in 1..6 {
        t = mat4_mul(&t, &dh(q[i], &PUMA[i]));
        out[i] = t;
    }
    out
}

fn cross<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot<T: Scalar>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub3<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Everything the Jacobian formulation needs, for one configuration.
struct Kinematics<T> {
    /// Base → link-i frames.
    frames: [M4<T>; 6],
    /// Centre of mass of each link, in the base frame.
    coms: [V3<T>; 6],
    /// Geometric Jacobian of each link: linear velocity of its COM, per joint.
    jv: [[V3<T>; 6]; 6],
    /// Geometric Jacobian of each link: angular velocity, per joint.
    jw: [[V3<T>; 6]; 6],
}

fn kinematics<T: Scalar>(q: &[T; 6]) -> Kinematics<T> {
    let frames = frames(q);
    let zero = T::cst(0.0);
    // Joint j rotates about z_{j−1} through o_{j−1} (frame 0 = base).
    let mut axes = [[zero; 3]; 6];
    let mut origins = [[zero; 3]; 6];
    axes[0] = [zero, zero, T::cst(1.0)];
    for j in 1..6 {
        let f = &frames[j - 1];
        axes[j] = [f[0][2], f[1][2], f[2][2]];
        origins[j] = [f[0][3], f[1][3], f[2][3]];
    }
    let mut coms = [[zero; 3]; 6];
    let mut jv = [[[zero; 3]; 6]; 6];
    let mut jw = [[[zero; 3]; 6]; 6];
    for k in 0..6 {
        let f = &frames[k];
        let r = PUMA[k].r.map(T::cst);
        let mut c = [zero; 3];
        for (row, ci) in c.iter_mut().enumerate() {
            *ci = f[row][0] * r[0] + f[row][1] * r[1] + f[row][2] * r[2] + f[row][3];
        }
        coms[k] = c;
        // Link k (0-based) is moved by joints 0..=k.
        for j in 0..=k {
            jv[k][j] = cross(axes[j], sub3(c, origins[j]));
            jw[k][j] = axes[j];
        }
    }
    Kinematics {
        frames,
        coms,
        jv,
        jw,
    }
}

/// Joint-space inertia matrix `H(q)`, generic over the scalar.
fn inertia_generic<T: Scalar>(q: &[T; 6]) -> [[T; 6]; 6] {
    let kin = kinematics(q);
    let mut h = [[T::cst(0.0); 6]; 6];
    for k in 0..6 {
        let link = &PUMA[k];
        let f = &kin.frames[k];
        // I_world = R diag(I) Rᵀ
        let mut iw = [[T::cst(0.0); 3]; 3];
        for (r, row) in iw.iter_mut().enumerate() {
            for (c, e) in row.iter_mut().enumerate() {
                let mut s = T::cst(0.0);
                for a in 0..3 {
                    s = s + f[r][a] * T::cst(link.inertia[a]) * f[c][a];
                }
                *e = s;
            }
        }
        let m = T::cst(link.m);
        for i in 0..6 {
            for j in 0..6 {
                let lin = m * dot(kin.jv[k][i], kin.jv[k][j]);
                let wj = kin.jw[k][j];
                let iwj = [dot(iw[0], wj), dot(iw[1], wj), dot(iw[2], wj)];
                let ang = dot(kin.jw[k][i], iwj);
                h[i][j] = h[i][j] + lin + ang;
            }
        }
    }
    for (i, row) in h.iter_mut().enumerate() {
        row[i] = row[i] + T::cst(PUMA[i].jm * PUMA[i].gear * PUMA[i].gear);
    }
    h
}

fn inertia(q: &[f64; 6]) -> M6 {
    inertia_generic(q)
}

/// Gravity torque by the Jacobians: `g = −Σ_k J_v,kᵀ m_k g⃗`, `g⃗ = (0, 0, −G0)`.
fn gravity(q: &[f64; 6]) -> [f64; 6] {
    let kin = kinematics(q);
    let gvec = [0.0, 0.0, -G0];
    let mut g = [0.0; 6];
    for (j, gj) in g.iter_mut().enumerate() {
        for k in 0..6 {
            *gj -= PUMA[k].m * dot(kin.jv[k][j], gvec);
        }
    }
    g
}

/// Potential energy `U = −Σ_k m_k g⃗ᵀ c_k`, generic over the scalar.
fn potential<T: Scalar>(q: &[T; 6]) -> T {
    let kin = kinematics(q);
    let mut u = T::cst(0.0);
    for k in 0..6 {
        u = u + T::cst(PUMA[k].m * G0) * kin.coms[k][2];
    }
    u
}

/// `q + i h e_k` as complex numbers.
fn complex_step(q: &[f64; 6], k: usize) -> [Cx; 6] {
    let mut z = q.map(|x| Cx::new(x, 0.0));
    z[k].im = CS_STEP;
    z
}

/// `dh[k][i][j] = ∂H_ij/∂q_k`, by complex step.
fn inertia_partials(q: &[f64; 6]) -> [M6; 6] {
    let mut out = [[[0.0; 6]; 6]; 6];
    for (k, dk) in out.iter_mut().enumerate() {
        let hc = inertia_generic(&complex_step(q, k));
        for i in 0..6 {
            for j in 0..6 {
                dk[i][j] = hc[i][j].im / CS_STEP;
            }
        }
    }
    out
}

/// `C(q, q̇) q̇ = Ḣ q̇ − ½ ∂/∂q (q̇ᵀ H q̇)`.
fn coriolis(q: &[f64; 6], qd: &[f64; 6]) -> [f64; 6] {
    let dh = inertia_partials(q);
    let mut c = [0.0; 6];
    for (i, ci) in c.iter_mut().enumerate() {
        let mut s = 0.0;
        for k in 0..6 {
            for j in 0..6 {
                s += dh[k][i][j] * qd[k] * qd[j];
            }
        }
        let mut quad = 0.0;
        for j in 0..6 {
            for l in 0..6 {
                quad += dh[i][j][l] * qd[j] * qd[l];
            }
        }
        *ci = s - 0.5 * quad;
    }
    c
}

/// `τ = H q̈ + C q̇ + g` (friction off).
fn torque(q: &[f64; 6], qd: &[f64; 6], qdd: &[f64; 6]) -> [f64; 6] {
    let h = inertia(q);
    let c = coriolis(q, qd);
    let g = gravity(q);
    let mut tau = [0.0; 6];
    for i in 0..6 {
        tau[i] = c[i] + g[i];
        for j in 0..6 {
            tau[i] += h[i][j] * qdd[j];
        }
    }
    tau
}

// ---------------------------------------------------------------------------------------
// Helpers: RNG, random states, comparisons.
// ---------------------------------------------------------------------------------------

/// SplitMix64: a fixed-seed, dependency-free generator.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn q(&mut self) -> [f64; 6] {
        std::array::from_fn(|i| {
            let (lo, hi) = LIMITS_DEG[i];
            self.uniform(lo, hi).to_radians()
        })
    }
    fn vec(&mut self, bound: f64) -> [f64; 6] {
        std::array::from_fn(|_| self.uniform(-bound, bound))
    }
}

/// The comparison rule: absolute `tol`, relative for entries larger than one.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

fn assert_vec_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (&a, &b)) in got.iter().zip(want).enumerate() {
        assert!(
            close(a, b, tol),
            "{what}[{i}]: {a:e} vs {b:e} (diff {:e}, tol {tol:e})",
            (a - b).abs()
        );
    }
}

fn matvec(h: &M6, v: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| (0..6).map(|j| h[i][j] * v[j]).sum())
}

fn vdot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Cholesky pivots of a symmetric matrix (`None` if a pivot is not positive).
fn cholesky_pivots(h: &M6) -> Option<[f64; 6]> {
    let mut l = [[0.0; 6]; 6];
    let mut pivots = [0.0; 6];
    for j in 0..6 {
        let mut d = h[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        pivots[j] = d;
        l[j][j] = d.sqrt();
        for i in j + 1..6 {
            let mut s = h[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / l[j][j];
        }
    }
    Some(pivots)
}

/// Five-point central difference of `f` at `t`.
fn diff5<F: Fn(f64) -> f64>(f: F, t: f64, h: f64) -> f64 {
    (-f(t + 2.0 * h) + 8.0 * f(t + h) - 8.0 * f(t - h) + f(t - 2.0 * h)) / (12.0 * h)
}

/// A smooth joint trajectory `q(t)` with exact `q̇(t)`, `q̈(t)`.
struct Trajectory {
    q0: [f64; 6],
    amp: [f64; 6],
    omega: [f64; 6],
    phase: [f64; 6],
}

impl Trajectory {
    fn random(rng: &mut Rng) -> Self {
        Trajectory {
            q0: rng.q(),
            amp: std::array::from_fn(|_| rng.uniform(0.2, 1.0)),
            omega: std::array::from_fn(|_| rng.uniform(0.5, 2.0)),
            phase: std::array::from_fn(|_| rng.uniform(0.0, 2.0 * PI)),
        }
    }
    fn q(&self, t: f64) -> [f64; 6] {
        std::array::from_fn(|i| {
            self.q0[i] + self.amp[i] * (self.omega[i] * t + self.phase[i]).sin()
        })
    }
    fn qd(&self, t: f64) -> [f64; 6] {
        std::array::from_fn(|i| {
            self.amp[i] * self.omega[i] * (self.omega[i] * t + self.phase[i]).cos()
        })
    }
    fn qdd(&self, t: f64) -> [f64; 6] {
        std::array::from_fn(|i| {
            -self.amp[i] * self.omega[i] * self.omega[i] * (self.omega[i] * t + self.phase[i]).sin()
        })
    }
}

// ---------------------------------------------------------------------------------------
// Self-validation of the reference.
// ---------------------------------------------------------------------------------------

#[test]
fn reference_inertia_is_symmetric_positive_definite() {
    let mut rng = Rng(0x5EED_0001);
    for _ in 0..500 {
        let q = rng.q();
        let h = inertia(&q);
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (h[i][j] - h[j][i]).abs() <= 1e-14 * h[i][i].max(h[j][j]),
                    "H not symmetric at {q:?}: H[{i}][{j}] = {:e}, H[{j}][{i}] = {:e}",
                    h[i][j],
                    h[j][i]
                );
            }
        }
        let pivots = cholesky_pivots(&h).unwrap_or_else(|| panic!("H not SPD at {q:?}: {h:?}"));
        // Every pivot is at least the smallest rotor inertia Jm·G² (link inertia only adds
        // a positive semi-definite part), less rounding.
        let min_rotor = PUMA
            .iter()
            .map(|l| l.jm * l.gear * l.gear)
            .fold(f64::INFINITY, f64::min);
        for p in pivots {
            assert!(p >= min_rotor * (1.0 - 1e-12), "pivot {p} < {min_rotor}");
        }
    }
}

#[test]
fn reference_frames_are_rigid_motions() {
    let mut rng = Rng(0x5EED_0002);
    for _ in 0..200 {
        let q = rng.q();
        for (i, f) in frames(&q).iter().enumerate() {
            for r in 0..3 {
                for c in 0..3 {
                    let rrt: f64 = (0..3).map(|k| f[r][k] * f[c][k]).sum();
                    let want = if r == c { 1.0 } else { 0.0 };
                    assert!(
                        (rrt - want).abs() < 1e-14,
                        "frame {i}: R Rᵀ[{r}][{c}] = {rrt}"
                    );
                }
            }
            let det = f[0][0] * (f[1][1] * f[2][2] - f[1][2] * f[2][1])
                - f[0][1] * (f[1][0] * f[2][2] - f[1][2] * f[2][0])
                + f[0][2] * (f[1][0] * f[2][1] - f[1][1] * f[2][0]);
            assert!((det - 1.0).abs() < 1e-14, "frame {i}: det R = {det}");
            assert_eq!(f[3], [0.0, 0.0, 0.0, 1.0], "frame {i}: last row");
        }
    }
}

#[test]
fn reference_zero_configuration_matches_hand_derivation() {
    let q = [0.0; 6];
    let f = frames(&q);
    // At q = 0 the twists cancel (90 + 0 − 90 + 90 − 90 + 0): the tool frame is aligned
    // with the base, and sits at x = a2 + a3, y = −d3, z = d1 + d4.
    let t6 = f[5];
    let want = [
        [1.0, 0.0, 0.0, 0.4318 + 0.0203],
        [0.0, 1.0, 0.0, -0.15005],
        [0.0, 0.0, 1.0, 0.67183 + 0.4318],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for r in 0..4 {
        for c in 0..4 {
            assert!(
                (t6[r][c] - want[r][c]).abs() < 1e-15,
                "T6[{r}][{c}] = {} vs {}",
                t6[r][c],
                want[r][c]
            );
        }
    }
    // Frame 1: Rot_x(90°) at height d1: x1 = x0, y1 = z0, z1 = −y0.
    let t1 = f[0];
    assert_eq!(
        t1,
        [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0, 0.67183],
            [0.0, 0.0, 0.0, 1.0]
        ]
    );

    // Gravity at q = 0. Joints 1, 4, 5, 6 carry none: joint 1's axis is vertical, and the
    // wrist axes z3 = z5 = vertical, z4 = horizontal through COMs on its own axis.
    let g = gravity(&q);
    for i in [0, 3, 4, 5] {
        assert!(g[i].abs() < 1e-12, "g[{i}] = {:e} at q = 0", g[i]);
    }
    // By hand: joint 2's axis is −y0, lever arms are the COM x coordinates:
    // g2 = 9.81 (17.4·0.068 + 4.8·0.4318 + (0.82 + 0.34 + 0.09)·0.4521),
    // g3 = 9.81 (0.82 + 0.34 + 0.09)·0.0203.
    let g2 = G0 * (17.4 * (0.4318 - 0.3638) + 4.8 * 0.4318 + 1.25 * 0.4521);
    let g3 = G0 * 1.25 * 0.0203;
    assert!((g[1] - g2).abs() < 1e-12, "g2 = {} vs {g2}", g[1]);
    assert!((g[2] - g3).abs() < 1e-12, "g3 = {} vs {g3}", g[2]);
    // The published values (Robotics Toolbox, `p560.gravload(qz)`): 37.4837, 0.2489.
    assert!((g[1] - 37.4837).abs() < 5e-5, "g2 = {}", g[1]);
    assert!((g[2] - 0.2489).abs() < 5e-5, "g3 = {}", g[2]);
}

#[test]
fn reference_matches_published_inertia_at_zero() {
    // Robotics Toolbox for MATLAB, `p560.inertia(qz)` (the same parameter set), to the
    // four decimals it prints.
    let published: M6 = [
        [3.9611, -0.1627, -0.1389, 0.0016, -0.0004, 0.0000],
        [-0.1627, 4.4566, 0.3727, 0.0000, 0.0019, 0.0000],
        [-0.1389, 0.3727, 0.9387, 0.0000, 0.0019, 0.0000],
        [0.0016, 0.0000, 0.0000, 0.1924, 0.0000, 0.0000],
        [-0.0004, 0.0019, 0.0019, 0.0000, 0.1713, 0.0000],
        [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
    ];
    let h = inertia(&[0.0; 6]);
    for i in 0..6 {
        for j in 0..6 {
            assert!(
                (h[i][j] - published[i][j]).abs() <= 0.5e-4 + 1e-12,
                "H[{i}][{j}] = {:.6} vs published {:.4}",
                h[i][j],
                published[i][j]
            );
        }
    }
}

#[test]
fn reference_does_not_depend_on_joint_1_for_inertia_and_gravity() {
    let mut rng = Rng(0x5EED_0003);
    for _ in 0..100 {
        let q = rng.q();
        let mut q2 = q;
        q2[0] = rng.q()[0];
        let (h, h2) = (inertia(&q), inertia(&q2));
        let (g, g2) = (gravity(&q), gravity(&q2));
        for i in 0..6 {
            assert!(g[0].abs() < 1e-12, "joint 1 gravity {:e}", g[0]);
            assert!((g[i] - g2[i]).abs() < 1e-12, "g[{i}] depends on q1");
            for j in 0..6 {
                assert!(
                    (h[i][j] - h2[i][j]).abs() < 1e-12,
                    "H[{i}][{j}] depends on q1"
                );
            }
        }
        // And by complex step: ∂H/∂q1 = 0 to rounding.
        let dh = inertia_partials(&q);
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    dh[0][i][j].abs() < 1e-12,
                    "∂H[{i}][{j}]/∂q1 = {:e}",
                    dh[0][i][j]
                );
            }
        }
    }
}

#[test]
fn reference_gravity_is_the_gradient_of_the_potential() {
    let mut rng = Rng(0x5EED_0004);
    for _ in 0..200 {
        let q = rng.q();
        let g = gravity(&q);
        let grad: [f64; 6] = std::array::from_fn(|k| potential(&complex_step(&q, k)).im / CS_STEP);
        assert_vec_close("gravity vs ∂U/∂q", &g, &grad, 1e-13);
        // And the real part of the complex evaluation is the real potential.
        let u = potential(&q);
        assert!((potential(&complex_step(&q, 2)).re - u).abs() <= 1e-15 * u.abs().max(1.0));
    }
}

#[test]
fn reference_complex_step_agrees_with_finite_differences() {
    // The complex type and its sin/cos are exercised against a plain central difference.
    let mut rng = Rng(0x5EED_0005);
    for _ in 0..20 {
        let q = rng.q();
        let dh = inertia_partials(&q);
        for k in 0..6 {
            let step = 1e-5;
            let mut qp = q;
            let mut qm = q;
            qp[k] += step;
            qm[k] -= step;
            let (hp, hm) = (inertia(&qp), inertia(&qm));
            for i in 0..6 {
                for j in 0..6 {
                    let fd = (hp[i][j] - hm[i][j]) / (2.0 * step);
                    assert!(
                        (fd - dh[k][i][j]).abs() < 1e-8,
                        "∂H[{i}][{j}]/∂q{}: complex step {:e}, FD {fd:e}",
                        k + 1,
                        dh[k][i][j]
                    );
                }
            }
        }
    }
}

#[test]
fn reference_kinetic_energy_power_balance() {
    // d/dt (½ q̇ᵀ H q̇) = q̇ᵀ (τ − g) along any trajectory, with τ the inverse dynamics.
    let mut rng = Rng(0x5EED_0006);
    for _ in 0..20 {
        let traj = Trajectory::random(&mut rng);
        let energy = |t: f64| {
            let (q, qd) = (traj.q(t), traj.qd(t));
            0.5 * vdot(&qd, &matvec(&inertia(&q), &qd))
        };
        for s in 0..10 {
            let t = 0.37 * s as f64;
            let (q, qd, qdd) = (traj.q(t), traj.qd(t), traj.qdd(t));
            let tau = torque(&q, &qd, &qdd);
            let g = gravity(&q);
            let power: f64 = (0..6).map(|i| qd[i] * (tau[i] - g[i])).sum();
            let de = diff5(energy, t, 1e-3);
            let scale = (0..6).map(|i| (qd[i] * tau[i]).abs()).sum::<f64>().max(1.0);
            assert!(
                (de - power).abs() < 1e-8 * scale,
                "power balance at t = {t}: dE/dt = {de:e}, q̇ᵀ(τ − g) = {power:e}"
            );
        }
    }
}

#[test]
fn reference_satisfies_euler_lagrange_by_finite_differences() {
    // τ_i = d/dt (H q̇)_i − ∂T/∂q_i + g_i, with T = ½ q̇ᵀ H(q) q̇, every derivative by a
    // plain real five-point stencil: checks the whole vector C(q, q̇) q̇ independently of
    // the complex step.
    let mut rng = Rng(0x5EED_0007);
    for _ in 0..10 {
        let traj = Trajectory::random(&mut rng);
        for s in 0..5 {
            let t = 0.61 * s as f64;
            let (q, qd, qdd) = (traj.q(t), traj.qd(t), traj.qdd(t));
            let tau = torque(&q, &qd, &qdd);
            let g = gravity(&q);
            let el: [f64; 6] = std::array::from_fn(|i| {
                let momentum = |t: f64| matvec(&inertia(&traj.q(t)), &traj.qd(t))[i];
                let dt_momentum = diff5(momentum, t, 1e-3);
                let kinetic = |x: f64| {
                    let mut qq = q;
                    qq[i] = x;
                    0.5 * vdot(&qd, &matvec(&inertia(&qq), &qd))
                };
                let dq_kinetic = diff5(kinetic, q[i], 1e-3);
                dt_momentum - dq_kinetic + g[i]
            });
            assert_vec_close("τ vs Euler–Lagrange", &tau, &el, 1e-8);
            // The Coriolis part alone, too (τ − H q̈ − g).
            let c = coriolis(&q, &qd);
            let hq = matvec(&inertia(&q), &qdd);
            let c_el: [f64; 6] = std::array::from_fn(|i| el[i] - hq[i] - g[i]);
            assert_vec_close("C q̇ vs Euler–Lagrange", &c, &c_el, 1e-8);
        }
    }
}

#[test]
fn reference_coriolis_is_quadratic_in_velocity_and_zero_at_rest() {
    let mut rng = Rng(0x5EED_0008);
    for _ in 0..50 {
        let q = rng.q();
        let qd = rng.vec(PI / 2.0);
        let c = coriolis(&q, &qd);
        let c2 = coriolis(&q, &qd.map(|x| 2.0 * x));
        let cm = coriolis(&q, &qd.map(|x| -x));
        for i in 0..6 {
            assert!((c2[i] - 4.0 * c[i]).abs() < 1e-12 * c[i].abs().max(1.0));
            assert!((cm[i] - c[i]).abs() < 1e-12 * c[i].abs().max(1.0));
        }
        // Passivity: q̇ᵀ (Ḣ − 2C) q̇ = 0, i.e. q̇ᵀ C q̇ = ½ q̇ᵀ Ḣ q̇.
        let dh = inertia_partials(&q);
        let mut hdot = [[0.0; 6]; 6];
        for k in 0..6 {
            for i in 0..6 {
                for j in 0..6 {
                    hdot[i][j] += dh[k][i][j] * qd[k];
                }
            }
        }
        let lhs = vdot(&qd, &c);
        let rhs = 0.5 * vdot(&qd, &matvec(&hdot, &qd));
        assert!(
            (lhs - rhs).abs() < 1e-12 * rhs.abs().max(1.0),
            "{lhs} vs {rhs}"
        );
        let tau0 = torque(&q, &[0.0; 6], &[0.0; 6]);
        assert_vec_close("τ(q, 0, 0) = g(q)", &tau0, &gravity(&q), 0.0);
    }
}

// ---------------------------------------------------------------------------------------
// The cross-check against `reachguard dynamics`.
// ---------------------------------------------------------------------------------------

fn csv(v: &[f64; 6]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn run(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reachguard"))
        .args(args)
        .output()
        .expect("failed to start the reachguard binary")
}

/// What the command printed, parsed.
struct CliDynamics {
    inertia: M6,
    gravity: [f64; 6],
    torque: [f64; 6],
    frames: [M4<f64>; 6],
}

fn num_array<const N: usize>(v: &serde_json::Value, what: &str) -> [f64; N] {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"));
    assert_eq!(a.len(), N, "{what}: expected {N} entries, got {}", a.len());
    std::array::from_fn(|i| {
        a[i].as_f64()
            .unwrap_or_else(|| panic!("{what}[{i}]: not a number: {}", a[i]))
    })
}

fn parse_cli(stdout: &[u8]) -> CliDynamics {
    let text = std::str::from_utf8(stdout).expect("stdout is not UTF-8");
    let v: serde_json::Value = serde_json::from_str(text.trim())
        .unwrap_or_else(|e| panic!("stdout is not one JSON value ({e}): {text}"));
    assert!(v.is_object(), "stdout is not a JSON object: {text}");
    let field = |k: &str| {
        v.get(k)
            .unwrap_or_else(|| panic!("missing key {k:?} in {text}"))
    };
    let rows = |val: &serde_json::Value, n: usize, what: &str| -> Vec<serde_json::Value> {
        let a = val
            .as_array()
            .unwrap_or_else(|| panic!("{what}: not an array"));
        assert_eq!(a.len(), n, "{what}: expected {n} rows, got {}", a.len());
        a.clone()
    };
    let h = rows(field("inertia"), 6, "inertia");
    let inertia: M6 = std::array::from_fn(|i| num_array(&h[i], &format!("inertia[{i}]")));
    let fr = rows(field("frames"), 6, "frames");
    let frames: [M4<f64>; 6] = std::array::from_fn(|k| {
        let r = rows(&fr[k], 4, &format!("frames[{k}]"));
        std::array::from_fn(|i| num_array(&r[i], &format!("frames[{k}][{i}]")))
    });
    CliDynamics {
        inertia,
        gravity: num_array(field("gravity"), "gravity"),
        torque: num_array(field("torque"), "torque"),
        frames,
    }
}

fn cli_dynamics(q: &[f64; 6], qd: Option<&[f64; 6]>, qdd: Option<&[f64; 6]>) -> CliDynamics {
    let mut args = vec!["dynamics".to_string(), format!("--q={}", csv(q))];
    if let Some(qd) = qd {
        args.push(format!("--qd={}", csv(qd)));
    }
    if let Some(qdd) = qdd {
        args.push(format!("--qdd={}", csv(qdd)));
    }
    let out = run(&args);
    assert!(
        out.status.success(),
        "`reachguard {}` failed ({}): {}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    parse_cli(&out.stdout)
}

/// Largest discrepancy seen for one quantity, in the units of the comparison rule.
#[derive(Default)]
struct Worst {
    /// Largest `|got − want| / max(1, |want|)`.
    scaled: f64,
    /// Largest `|got − want|`.
    abs: f64,
    /// Where the largest scaled discrepancy was.
    at: String,
}

impl Worst {
    fn see(&mut self, got: f64, want: f64, at: impl FnOnce() -> String) {
        let d = (got - want).abs();
        let s = d / want.abs().max(1.0);
        self.abs = self.abs.max(d);
        if s > self.scaled || (s.is_nan() && !self.scaled.is_nan()) {
            self.scaled = s;
            self.at = at();
        }
    }
}

const CLI_TOL: f64 = 1e-9;

/// A labelled state `(label, q, qd, qdd)`.
type State = (String, [f64; 6], [f64; 6], [f64; 6]);

fn compare_state(
    label: &str,
    q: &[f64; 6],
    qd: &[f64; 6],
    qdd: &[f64; 6],
    cli: &CliDynamics,
    worst: &mut [Worst; 4],
    failures: &mut Vec<String>,
) {
    let h = inertia(q);
    let g = gravity(q);
    let tau = torque(q, qd, qdd);
    let f = frames(q);
    let mut check = |w: usize, what: String, got: f64, want: f64| {
        worst[w].see(got, want, || format!("{label} {what}"));
        if !close(got, want, CLI_TOL) {
            failures.push(format!(
                "{label} {what}: cli {got:e}, reference {want:e}, diff {:e}",
                (got - want).abs()
            ));
        }
    };
    for i in 0..6 {
        for j in 0..6 {
            check(0, format!("inertia[{i}][{j}]"), cli.inertia[i][j], h[i][j]);
        }
        check(1, format!("gravity[{i}]"), cli.gravity[i], g[i]);
        check(2, format!("torque[{i}]"), cli.torque[i], tau[i]);
    }
    for k in 0..6 {
        for r in 0..4 {
            for c in 0..4 {
                check(
                    3,
                    format!("frames[{k}][{r}][{c}]"),
                    cli.frames[k][r][c],
                    f[k][r][c],
                );
            }
        }
    }
}

#[test]
fn cli_dynamics_matches_reference() {
    let mut states: Vec<State> = vec![(
        "example".to_string(),
        [0.0, 0.78, -3.14, 0.0, 0.78, 0.0],
        [0.1, -0.2, 0.3, -0.4, 0.5, -0.6],
        [1.0, -2.0, 3.0, -4.0, 5.0, -0.5],
    )];
    let mut rng = Rng(0x5EED_CAFE);
    for n in 0..30 {
        states.push((
            format!("random#{n}"),
            rng.q(),
            rng.vec(PI / 2.0),
            rng.vec(5.0),
        ));
    }
    // The joint-limit corners stress the trigonometry.
    states.push((
        "limits-lo".to_string(),
        LIMITS_DEG.map(|(lo, _)| lo.to_radians()),
        [PI / 2.0; 6],
        [-5.0; 6],
    ));
    states.push((
        "limits-hi".to_string(),
        LIMITS_DEG.map(|(_, hi)| hi.to_radians()),
        [-PI / 2.0; 6],
        [5.0; 6],
    ));

    let mut worst: [Worst; 4] = Default::default();
    let mut failures = Vec::new();
    for (label, q, qd, qdd) in &states {
        let cli = cli_dynamics(q, Some(qd), Some(qdd));
        compare_state(label, q, qd, qdd, &cli, &mut worst, &mut failures);
    }
    for (name, w) in ["inertia", "gravity", "torque", "frames"]
        .iter()
        .zip(&worst)
    {
        println!(
            "largest discrepancy {name:8}: scaled {:.3e}, absolute {:.3e} at {}",
            w.scaled, w.abs, w.at
        );
    }
    assert!(
        failures.is_empty(),
        "{} entries disagree beyond {CLI_TOL:e}:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn cli_dynamics_example_command_line_and_defaults() {
    // The example of the brief, with the space-separated flag form.
    let q = [0.0, 0.78, -3.14, 0.0, 0.78, 0.0];
    let args: Vec<String> = ["dynamics", "--q", "0,0.78,-3.14,0,0.78,0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let out = run(&args);
    assert!(
        out.status.success(),
        "`reachguard dynamics --q 0,0.78,-3.14,0,0.78,0` failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli = parse_cli(&out.stdout);
    // qd and qdd default to zero: the torque is the gravity torque.
    let mut worst: [Worst; 4] = Default::default();
    let mut failures = Vec::new();
    compare_state(
        "defaults",
        &q,
        &[0.0; 6],
        &[0.0; 6],
        &cli,
        &mut worst,
        &mut failures,
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_vec_close("torque = gravity at rest", &cli.torque, &cli.gravity, 1e-12);

    // Only qd given: the torque is C(q, q̇) q̇ + g(q).
    let qd = [0.3, -0.7, 1.1, -1.5, 0.9, 1.2];
    let cli = cli_dynamics(&q, Some(&qd), None);
    compare_state(
        "qd-only",
        &q,
        &qd,
        &[0.0; 6],
        &cli,
        &mut worst,
        &mut failures,
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn cli_dynamics_accepts_negative_values_after_a_space() {
    // `--q -0.5,...` must be read as a value, not as an unknown flag.
    let q = [-0.5, 0.78, -1.0, 0.2, -0.3, 0.4];
    let args: Vec<String> = vec![
        "dynamics".into(),
        "--q".into(),
        csv(&q),
        "--qd".into(),
        "-0.1,0,0,0,0,0".into(),
    ];
    let out = run(&args);
    assert!(
        out.status.success(),
        "`reachguard {}` failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    let cli = parse_cli(&out.stdout);
    let mut worst: [Worst; 4] = Default::default();
    let mut failures = Vec::new();
    let qd = [-0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
    compare_state(
        "negative",
        &q,
        &qd,
        &[0.0; 6],
        &cli,
        &mut worst,
        &mut failures,
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Whether `text` mentions `flag` as a whole flag (`--q` but not as a prefix of `--qd`).
fn names_flag(text: &str, flag: &str) -> bool {
    text.match_indices(flag).any(|(i, _)| {
        text[i + flag.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
    })
}

#[test]
fn names_flag_distinguishes_prefixes() {
    assert!(names_flag("error: --q: expected 6 numbers", "--q"));
    assert!(names_flag("invalid value for '--q <Q>'", "--q"));
    assert!(!names_flag("invalid value for '--qd <QD>'", "--q"));
    assert!(names_flag("invalid value for '--qd <QD>'", "--qd"));
    assert!(!names_flag("invalid value for '--qdd <QDD>'", "--qd"));
}

#[test]
fn cli_dynamics_rejects_bad_input() {
    let ok = "0,0.78,-3.14,0,0.78,0";
    let cases: Vec<(&str, Vec<String>)> = vec![
        ("--q", vec!["--q=0,0.78,-3.14,0,0.78".into()]),
        ("--q", vec!["--q=0,0.78,-3.14,0,0.78,0,0".into()]),
        ("--q", vec!["--q=0,0.78,nan,0,0.78,0".into()]),
        ("--q", vec!["--q=0,0.78,inf,0,0.78,0".into()]),
        ("--q", vec!["--q=0,0.78,abc,0,0.78,0".into()]),
        ("--q", vec!["--q=".into()]),
        ("--q", vec!["--qd=0,0,0,0,0,0".into()]),
        (
            "--qd",
            vec![format!("--q={ok}"), "--qd=0.1,0.2,0.3,0.4,0.5".into()],
        ),
        (
            "--qd",
            vec![format!("--q={ok}"), "--qd=0.1,NaN,0,0,0,0".into()],
        ),
        (
            "--qdd",
            vec![format!("--q={ok}"), "--qdd=1,2,3,4,5,6,7".into()],
        ),
        (
            "--qdd",
            vec![format!("--q={ok}"), "--qdd=1,2,3,4,5,-inf".into()],
        ),
    ];
    let mut problems = Vec::new();
    for (flag, rest) in &cases {
        let mut args = vec!["dynamics".to_string()];
        args.extend(rest.iter().cloned());
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let cmd = format!("reachguard {}", args.join(" "));
        if out.status.success() {
            problems.push(format!("`{cmd}` exited 0 (stdout: {stdout})"));
            continue;
        }
        if !names_flag(&stderr, flag) {
            problems.push(format!("`{cmd}`: stderr does not name {flag}: {stderr:?}"));
        }
        if !stdout.trim().is_empty() {
            problems.push(format!(
                "`{cmd}`: printed on stdout despite failing: {stdout:?}"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "bad input handling:\n{}",
        problems.join("\n")
    );
}
