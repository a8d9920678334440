//! Sampled-data computed torque: the bound `W` of the error dynamics for the
//! loop as it really runs (`docs/maths.md` §3 has the derivation and proof).
//!
//! The drive samples at `t_k + i·T_s` (`T_s` = the robot file's
//! `controller.sample_time`; the request's `t_k` is a sample), measures
//! `q̃ = q + η_q`, `q̃̇ = q̇ + η_q̇` (`|η| ≤ ε`, `controller.measurement_error`),
//! evaluates `ν_i = q̈_des(s_i) + Kp ẽ_i + Kv ẽ̇_i + Ki z_i` and
//! `τ_i = H(q̃)ν_i + C(q̃, q̃̇)q̃̇ + F(q̃̇) + g(q̃)`, and holds `τ_i` until the next
//! sample. The true arm obeys `H(q)q̈ + n(q, q̇) = τ_i + d(t)`, `|d| ≤ τ_ME`.
//! Against the continuous law the error then obeys
//! `ë = −Kp e − Kv ė − Ki ∫e − w` with
//!
//! ```text
//! w = [q̈_des(s_i) − q̈_des(t)] + [fb(s_i) − fb(t)] − Kp η_q − Kv η_q̇ + Ki (z_i − ∫e)
//!     + H(q)⁻¹ (Δτ + d),      Δτ = τ_id(x̃_i, ν_i) − τ_id(x(t), ν_i)
//! ```
//!
//! (`fb = Kp e + Kv ė + Ki ∫e`, `τ_id(x, ν) = H(q)ν + n(x)`). Each term is bounded
//! from a priori bounds on `|e|`, `|ė|`, `|fb|` (which the sets computed with the
//! resulting `W` then confirm: a fixed point, certified), the trajectory's
//! speeds, accelerations and jerks, the noise, and slopes of the inverse
//! dynamics precomputed here over the joint limits. A join of the desired
//! trajectory inside a hold contributes a *pulse* (its jumps of `q̈_des`, and of
//! `Kp q_des`, `Kv q̇_des`), bounded separately with the kernels of
//! [`crate::reach::JointErrorReach::pulse`]. Everything is divided by
//! `1 − Kv T_s` because `ė(s_i) − ė(t)` contains `w` itself.
//!
//! With `T_s = 0` and no noise this is exactly the paper's `W = H⁻¹ τ_ME`.

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

use std::sync::{Arc, Mutex, OnceLock};

use rayon::prelude::*;

use crate::cells::JointDependence;
use crate::interval::Interval;
use crate::robot::{ControlLaw, Data, MAX_DOF, RobotModel, Terms, rnea_terms};
use crate::scalar::{Dual, Scalar};

/// Sub-boxes per gridded joint for the first derivatives of the dynamics.
const SPLITS_FIRST: usize = 6;
/// Sub-boxes per gridded joint for the second derivatives of `H`.
const SPLITS_SECOND: usize = 3;

/// Relative and absolute margins of the a priori bounds over the values the
/// sets confirm (strict inequalities for the continuity argument).
const A_PRIORI_REL: f64 = 1e-9;
const A_PRIORI_ABS: f64 = 1e-300;

/// Fixed-point iterations before giving up.
const MAX_ITERATIONS: usize = 60;

/// The factor that turns a plain `f64` evaluation of a sum of products of
/// non-negative numbers into an upper bound of its exact value (see
/// `SampledControl::step`).
const ROUND_UP: f64 = 1.0 + 1e-9;

/// Sup-norm bounds of the parts of the inverse dynamics
/// `τ_id(q, q̇, ν) = H(q)ν + Σ_ab Γ_kab(q) q̇_a q̇_b + F(q̇) + g(q)` and their
/// slopes over the joint limits (widened by a margin), from which the
/// slopes of `τ_id` follow for any speed and acceleration bound:
/// `|∂τ_k/∂q_m| ≤ dg_km + Σ_l dh_klm |ν_l| + Σ_ab dgam_kabm |q̇_a||q̇_b|`,
/// `|∂τ_k/∂q̇_m| ≤ 2 Σ_a gam_kam |q̇_a| + viscous_k [k = m]`.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsSlopes {
    /// Joints.
    pub n: usize,
    /// `dg[k·n + m] ≥ |∂g_k / ∂q_m|`, N·m/rad.
    pub dg: Vec<f64>,
    /// `dh[(k·n + l)·n + m] ≥ |∂H_kl / ∂q_m|`, kg·m²/rad.
    pub dh: Vec<f64>,
    /// `gam[(k·n + a)·n + b] ≥ |Γ_kab|` (Christoffel symbols of the first
    /// kind, from `dh`), kg·m².
    pub gam: Vec<f64>,
    /// `dgam[((k·n + a)·n + b)·n + m] ≥ |∂Γ_kab / ∂q_m|`, kg·m²/rad.
    pub dgam: Vec<f64>,
    /// Viscous friction `B G²` per joint (friction switched on), N·m·s/rad.
    pub viscous: Vec<f64>,
    /// The jump of the Coulomb friction torque `|G|(Tc⁺ − Tc⁻)` per joint
    /// (friction switched on), N·m: the measured speed may have the other sign.
    pub coulomb: Vec<f64>,
    /// Whether any slope along `q_m` is nonzero (the dynamics depend on `q_m`).
    pub active: Vec<bool>,
}

/// The sub-boxes of the joint space: every gridded joint's range
/// `[q_min − margin, q_max + margin]` split into `splits` overlapping pieces,
/// the other joints held at 0 (the dynamics provably do not depend on them).
fn sub_boxes(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
    splits: usize,
) -> Vec<Vec<Interval>> {
    let n = model.dof();
    let ranges: Vec<Vec<Interval>> = (0..n)
        .map(|j| {
            if !gridded.contains(&j) {
                return vec![Interval::ZERO];
            }
            let l = &model.links[j].limits;
            let lo = (Interval::point(l.q_min) - Interval::point(margin_q[j])).lo();
            let hi = (Interval::point(l.q_max) + Interval::point(margin_q[j])).hi();
            let step = (hi - lo) / splits as f64;
            (0..splits)
                .map(|s| {
                    let a = if s == 0 { lo } else { lo + step * s as f64 };
                    let b = if s + 1 == splits {
                        hi
                    } else {
                        lo + step * (s + 1) as f64
                    };
                    // neighbours overlap by an ulp: the boxes cover the range
                    Interval::new(a.next_down(), b.next_up()).expect("ordered")
                })
                .collect()
        })
        .collect();
    let count: usize = ranges.iter().map(Vec::len).product();
    (0..count)
        .map(|idx| {
            let mut rest = idx;
            ranges
                .iter()
                .map(|r| {
                    let v = r[rest % r.len()];
                    rest /= r.len();
                    v
                })
                .collect()
        })
        .collect()
}

/// Elementwise maximum of `b` into `a`.
fn max_into(a: &mut [f64], b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x = x.max(*y);
    }
}

impl DynamicsSlopes {
    /// The bounds over `q ∈ [q_min − margin_q, q_max + margin_q]` (rad), by
    /// interval dual numbers over sub-boxes (joints the dynamics provably
    /// ignore are held at 0: their slopes are exactly zero). `table`: the
    /// cell table's `(|∂H/∂q|, |∂g/∂q|)` over the joint limits
    /// ([`crate::cells::CellTable::slope_bounds`]; much tighter, from small
    /// cells), extended over the margin by the second derivatives.
    pub fn new(model: &RobotModel, margin_q: &[f64], table: Option<(&[f64], &[f64])>) -> Self {
        let n = model.dof();
        let dep = JointDependence::analyse(model);
        let gridded: Vec<usize> = (0..n).filter(|&j| dep.joints[j].needs_grid()).collect();
        let second = second_derivatives_shared(model, margin_q, &gridded);
        let (ddh, ddg) = (&second.0, &second.1);
        let (dg, dh) = match table {
            Some((th, tg)) => {
                // over the margin: |f'(q')| ≤ |f'(q)| + Σ_b sup|∂_b f'| |q'_b − q_b|
                let ext = |f: &dyn Fn(usize) -> f64| -> Interval {
                    (0..n)
                        .map(|b| Interval::point(f(b)) * Interval::point(margin_q[b]))
                        .sum()
                };
                let mut dh = vec![0.0; n * n * n];
                let mut dg = vec![0.0; n * n];
                for k in 0..n {
                    for m in 0..n {
                        for l in 0..n {
                            let e = ext(&|b| ddh[((k * n + l) * n + m) * n + b]);
                            dh[(k * n + l) * n + m] =
                                (Interval::point(th[(k * n + l) * n + m]) + e).hi();
                        }
                        let e = ext(&|b| ddg[(k * n + m) * n + b]);
                        dg[k * n + m] = (Interval::point(tg[k * n + m]) + e).hi();
                    }
                }
                (dg, dh)
            }
            None => first_derivatives(model, margin_q, &gridded),
        };
        // Γ_kab = ½ (∂H_ka/∂q_b + ∂H_kb/∂q_a − ∂H_ab/∂q_k)
        let half = |x: f64, y: f64, z: f64| {
            ((Interval::point(x) + Interval::point(y) + Interval::point(z)) * Interval::point(0.5))
                .hi()
        };
        let h3 = |k: usize, l: usize, m: usize| dh[(k * n + l) * n + m];
        let h4 = |k: usize, l: usize, b: usize, m: usize| ddh[((k * n + l) * n + b) * n + m];
        let mut gam = vec![0.0; n * n * n];
        let mut dgam = vec![0.0; n * n * n * n];
        for k in 0..n {
            for a in 0..n {
                for b in 0..n {
                    gam[(k * n + a) * n + b] = half(h3(k, a, b), h3(k, b, a), h3(a, b, k));
                    for m in 0..n {
                        dgam[((k * n + a) * n + b) * n + m] =
                            half(h4(k, a, b, m), h4(k, b, a, m), h4(a, b, k, m));
                    }
                }
            }
        }
        let (viscous, coulomb) = model
            .links
            .iter()
            .map(|l| {
                if !model.friction {
                    return (0.0, 0.0);
                }
                let m = &l.motor;
                let g = Interval::point(m.gear_ratio);
                (
                    (Interval::point(m.viscous) * g.sqr()).hi(),
                    (Interval::point(m.gear_ratio.abs())
                        * (Interval::point(m.coulomb[0]) - Interval::point(m.coulomb[1])))
                    .hi(),
                )
            })
            .unzip();
        let active = (0..n).map(|m| gridded.contains(&m)).collect();
        DynamicsSlopes {
            n,
            dg,
            dh,
            gam,
            dgam,
            viscous,
            coulomb,
            active,
        }
    }

    /// All zero (a continuous law at exact measurements needs none).
    pub fn zero(n: usize) -> Self {
        DynamicsSlopes {
            n,
            dg: vec![0.0; n * n],
            dh: vec![0.0; n * n * n],
            gam: vec![0.0; n * n * n],
            dgam: vec![0.0; n * n * n * n],
            viscous: vec![0.0; n],
            coulomb: vec![0.0; n],
            active: vec![false; n],
        }
    }
}

/// `(dg, dh)`: `|∂g_k/∂q_m|` and `|∂H_kl/∂q_m|` over sub-boxes of the widened
/// limits, by interval dual numbers (without a cell table).
fn first_derivatives(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
) -> (Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let gravity = Terms {
        gravity: true,
        friction: false,
    };
    let boxes = sub_boxes(model, margin_q, gridded, SPLITS_FIRST);
    boxes
        .par_iter()
        .fold(
            || {
                (
                    vec![0.0f64; n * n],
                    vec![0.0f64; n * n * n],
                    Data::<Dual<Interval>>::new(model),
                )
            },
            |(mut dg, mut dh, mut data), q| {
                let qc: Vec<Dual<Interval>> = q.iter().map(|&x| Dual::constant(x)).collect();
                let zeros = vec![Dual::constant(Interval::ZERO); n];
                let mut tau = zeros.clone();
                for &m in gridded {
                    let mut qv = qc.clone();
                    qv[m] = Dual::var(q[m]);
                    rnea_terms(model, &mut data, &qv, &zeros, &zeros, gravity, &mut tau);
                    for k in 0..n {
                        dg[k * n + m] = dg[k * n + m].max(tau[k].du.mag());
                    }
                    for l in 0..n {
                        let mut e = zeros.clone();
                        e[l] = Dual::constant(Interval::ONE);
                        rnea_terms(model, &mut data, &qv, &zeros, &e, Terms::INERTIAL, &mut tau);
                        for k in 0..n {
                            let s = &mut dh[(k * n + l) * n + m];
                            *s = s.max(tau[k].du.mag());
                        }
                    }
                }
                (dg, dh, data)
            },
        )
        .map(|(a, b, _)| (a, b))
        .reduce(
            || (vec![0.0; n * n], vec![0.0; n * n * n]),
            |(mut a, mut b), (c, d)| {
                max_into(&mut a, &c);
                max_into(&mut b, &d);
                (a, b)
            },
        )
}

/// `(ddh, ddg)`: `|∂²H_kl/∂q_b∂q_m|` at `((k·n + l)·n + b)·n + m` and
/// `|∂²g_k/∂q_b∂q_m|` at `(k·n + b)·n + m` over coarse sub-boxes of the
/// widened limits, by nested interval dual numbers.
/// The second derivatives computed so far, by model, margin and gridded
/// joints: a pure function of immutable inputs (≈ 0.5 s for the PUMA 560 on
/// two cores), so a service can compute it while it loads its cell table
/// ([`SampledControl::prepare`]) and every verifier for an equal model shares
/// it. A few entries at most.
type SecondDerivatives = (Vec<f64>, Vec<f64>);

struct SecondEntry {
    model: RobotModel,
    margin_q: Vec<f64>,
    gridded: Vec<usize>,
    value: Arc<OnceLock<Arc<SecondDerivatives>>>,
}

static SECOND_DERIVATIVES: Mutex<Vec<SecondEntry>> = Mutex::new(Vec::new());

/// Entries kept (tests build many perturbed models; a service one).
const SECOND_DERIVATIVES_KEPT: usize = 8;

/// [`second_derivatives`], computed once per equal input; a second caller
/// while the first computes waits for its result.
fn second_derivatives_shared(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
) -> Arc<SecondDerivatives> {
    let cell = {
        // a poisoned lock only means another thread panicked mid-lookup:
        // the entries themselves are always whole
        let mut cache = SECOND_DERIVATIVES.lock().unwrap_or_else(|e| e.into_inner());
        match cache
            .iter()
            .find(|e| e.model == *model && e.margin_q == margin_q && e.gridded == gridded)
        {
            Some(e) => e.value.clone(),
            None => {
                if cache.len() >= SECOND_DERIVATIVES_KEPT {
                    cache.remove(0);
                }
                let value = Arc::new(OnceLock::new());
                cache.push(SecondEntry {
                    model: model.clone(),
                    margin_q: margin_q.to_vec(),
                    gridded: gridded.to_vec(),
                    value: value.clone(),
                });
                value
            }
        }
    };
    cell.get_or_init(|| Arc::new(second_derivatives(model, margin_q, gridded)))
        .clone()
}

fn second_derivatives(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
) -> (Vec<f64>, Vec<f64>) {
    type D2 = Dual<Dual<Interval>>;
    let n = model.dof();
    let gravity = Terms {
        gravity: true,
        friction: false,
    };
    let boxes = sub_boxes(model, margin_q, gridded, SPLITS_SECOND);
    let pairs: Vec<(usize, usize)> = gridded
        .iter()
        .flat_map(|&b| {
            gridded
                .iter()
                .filter(move |&&m| m >= b)
                .map(move |&m| (b, m))
        })
        .collect();
    boxes
        .par_iter()
        .fold(
            || {
                (
                    vec![0.0f64; n * n * n * n],
                    vec![0.0f64; n * n * n],
                    Data::<D2>::new(model),
                )
            },
            |(mut ddh, mut ddg, mut data), q| {
                let zeros: Vec<D2> = vec![D2::cst(0.0); n];
                let mut tau = zeros.clone();
                for &(b, m) in &pairs {
                    let qv: Vec<D2> = (0..n)
                        .map(|j| Dual {
                            re: Dual {
                                re: q[j],
                                du: if j == m {
                                    Interval::ONE
                                } else {
                                    Interval::ZERO
                                },
                            },
                            du: Dual {
                                re: if j == b {
                                    Interval::ONE
                                } else {
                                    Interval::ZERO
                                },
                                du: Interval::ZERO,
                            },
                        })
                        .collect();
                    for l in 0..n {
                        let mut e = zeros.clone();
                        e[l] = D2::cst(1.0);
                        rnea_terms(model, &mut data, &qv, &zeros, &e, Terms::INERTIAL, &mut tau);
                        for k in 0..n {
                            let v = tau[k].du.du.mag();
                            for (x, y) in [(b, m), (m, b)] {
                                let s = &mut ddh[((k * n + l) * n + x) * n + y];
                                *s = s.max(v);
                            }
                        }
                    }
                    rnea_terms(model, &mut data, &qv, &zeros, &zeros, gravity, &mut tau);
                    for k in 0..n {
                        let v = tau[k].du.du.mag();
                        for (x, y) in [(b, m), (m, b)] {
                            let s = &mut ddg[(k * n + x) * n + y];
                            *s = s.max(v);
                        }
                    }
                }
                (ddh, ddg, data)
            },
        )
        .map(|(a, b, _)| (a, b))
        .reduce(
            || (vec![0.0; n * n * n * n], vec![0.0; n * n * n]),
            |(mut a, mut b), (c, d)| {
                max_into(&mut a, &c);
                max_into(&mut b, &d);
                (a, b)
            },
        )
}

/// Bounds of the desired motion over a phase, per joint (rad/s, rad/s², rad/s³).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionBounds {
    /// `max |q̇_des|`.
    pub qd: Vec<f64>,
    /// `max |q̈_des|` (every piece a sample could evaluate).
    pub qdd: Vec<f64>,
    /// `max |q⃛_des|` inside pieces.
    pub jerk: Vec<f64>,
}

impl MotionBounds {
    /// All zero for `n` joints.
    pub fn zero(n: usize) -> Self {
        MotionBounds {
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            jerk: vec![0.0; n],
        }
    }

    /// The componentwise maximum with `o`.
    pub fn max(&self, o: &MotionBounds) -> MotionBounds {
        let m = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x.max(*y)).collect();
        MotionBounds {
            qd: m(&self.qd, &o.qd),
            qdd: m(&self.qdd, &o.qdd),
            jerk: m(&self.jerk, &o.jerk),
        }
    }
}

/// What the sets computed with a disturbance bound `w_j` give for joint `j`
/// over the whole horizon: `sup |x_d| ≤ base[d] + slope[d]·w_j` for
/// `d = e, ė, feedback`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorEnvelope {
    /// From the initial box, the joins and the pulses, (rad, rad/s, rad/s²).
    pub base: [f64; 3],
    /// Per unit `W` (s², s, 1).
    pub slope: [f64; 3],
}

impl ErrorEnvelope {
    /// The a priori bound of direction `d` for `w` (strictly above the value
    /// the sets confirm; the relative margin also covers the rounding).
    fn a_priori(&self, d: usize, w: f64) -> f64 {
        (self.base[d] + self.slope[d] * w) * (1.0 + A_PRIORI_REL) + A_PRIORI_ABS
    }
}

/// The sampled-data controller model of one robot: immutable, shared.
#[derive(Clone, Debug)]
pub struct SampledControl {
    /// Minor cycle `T_s`, s (0: the law is evaluated continuously).
    pub sample_time: f64,
    /// Feedback measurement error of the positions, rad (half-widths).
    pub eps_q: Vec<f64>,
    /// Feedback measurement error of the velocities, rad/s.
    pub eps_qd: Vec<f64>,
    kp: Vec<f64>,
    kv: Vec<f64>,
    ki: Vec<f64>,
    /// The paper's `W = H⁻¹(Q_limits) τ_ME`, rad/s².
    w_me: Vec<f64>,
    /// `hinv[j·n + k] ≥ |H⁻¹(q)_jk|` over the joint limits.
    hinv: Vec<f64>,
    slopes: DynamicsSlopes,
    /// The longest time an integral drift can accumulate, s (the horizon).
    horizon: f64,
    /// Largest jump of `q_des` at a join a sample may see (the continuity
    /// tolerance), rad.
    join_tolerance: f64,
    pid: bool,
}

/// The result of [`SampledControl::disturbance`].
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    /// `W_j`, rad/s² (certified: the a priori bounds it rests on are confirmed
    /// by the sets computed with it).
    pub w: Vec<f64>,
    /// The held `ν_i` differs from the continuous law's `q̈_des + fb` at the
    /// sample by at most this (noise and the integrator's drift), rad/s².
    pub nu_noise: Vec<f64>,
}

/// Why the sampled-data bound failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SampledError {
    /// The fixed point does not converge: the motion is too fast for the
    /// minor cycle to be bounded.
    #[error("the sampled-data deviation cannot be bounded for this motion")]
    Diverges,
}

/// The margin of `q` around the joint limits the slopes hold over, rad: the
/// segment between the true state (strictly inside the limits: checked) and
/// the measured one stays within the limits widened by the noise, plus a
/// little for the rounding.
fn slope_margin(model: &RobotModel) -> Vec<f64> {
    let c = &model.controller;
    c.measurement_error.q.iter().map(|&e| e + 1e-6).collect()
}

/// Whether the controller samples or measures with noise (then the slopes
/// of the inverse dynamics enter the bound).
fn noisy(model: &RobotModel) -> bool {
    let c = &model.controller;
    c.sample_time > 0.0
        || c.measurement_error
            .q
            .iter()
            .chain(&c.measurement_error.qd)
            .any(|&e| e > 0.0)
}

impl SampledControl {
    /// Computes ahead of [`SampledControl::new`] the part of its set-up that
    /// depends on the model alone — the second derivatives of `H` and `g`
    /// over the joint limits, by dual numbers over sub-boxes (≈ 0.5 s for the
    /// PUMA 560) — so a service can do it while it loads its cell table.
    /// `new` for an equal model then reuses the result (or waits for it if
    /// it is still being computed). Nothing to do for a model whose
    /// controller is neither sampled nor noisy.
    pub fn prepare(model: &RobotModel) {
        if noisy(model) {
            let dep = JointDependence::analyse(model);
            let gridded: Vec<usize> = (0..model.dof())
                .filter(|&j| dep.joints[j].needs_grid())
                .collect();
            second_derivatives_shared(model, &slope_margin(model), &gridded);
        }
    }

    /// The model for `model`'s controller with the paper's `w_me = H⁻¹ τ_ME`
    /// (rad/s² per joint), `hinv` (`n×n` row-major, `≥ |H⁻¹_jk|` over the
    /// joint limits), a cell table's slopes (see [`DynamicsSlopes::new`]), the
    /// horizon (s) and the join tolerance of the desired trajectories (rad).
    pub fn new(
        model: &RobotModel,
        w_me: Vec<f64>,
        hinv: Vec<f64>,
        table_slopes: Option<&(Vec<f64>, Vec<f64>)>,
        horizon: f64,
        join_tolerance: f64,
    ) -> Self {
        let n = model.dof();
        let c = &model.controller;
        let ts = c.sample_time;
        // the segment between the true state (strictly inside the limits:
        // checked) and the measured one stays within the limits widened by
        // the noise (plus a little for the rounding)
        let margin_q = slope_margin(model);
        let slopes = if noisy(model) {
            let mut s = DynamicsSlopes::new(
                model,
                &margin_q,
                table_slopes.map(|(h, g)| (h.as_slice(), g.as_slice())),
            );
            // with exact speeds evaluated continuously the friction
            // compensation sees the true sign: no Coulomb jump
            if ts == 0.0 && c.measurement_error.qd.iter().all(|&e| e == 0.0) {
                s.coulomb.iter_mut().for_each(|c| *c = 0.0);
            }
            s
        } else {
            DynamicsSlopes::zero(n)
        };
        SampledControl {
            sample_time: ts,
            eps_q: c.measurement_error.q.clone(),
            eps_qd: c.measurement_error.qd.clone(),
            kp: c.kp.clone(),
            kv: c.kv.clone(),
            ki: c.ki.clone(),
            w_me,
            hinv,

            slopes,
            horizon,
            join_tolerance,
            pid: c.law == ControlLaw::Pid,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.kp.len()
    }

    /// The slopes of the inverse dynamics in use.
    pub fn slopes(&self) -> &DynamicsSlopes {
        &self.slopes
    }

    /// The paper's `W = H⁻¹ τ_ME` (no sampling, no noise), rad/s².
    pub fn model_error_bound(&self) -> Vec<f64> {
        self.w_me.clone()
    }

    /// The parts of the bound map that do not change while iterating: the
    /// Coriolis and gravity slopes along `q` and the slopes along `q̇` for the
    /// speeds `speed` (rad/s per joint, bounding `|q̇|` along the segment
    /// between the true and the measured state), rounded up.
    fn fixed_slopes(&self, speed: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.dof();
        let s = &self.slopes;
        let mut base_q = vec![0.0; n * n];
        let mut slope_v = vec![0.0; n * n];
        for k in 0..n {
            for m in 0..n {
                let mut v = if k == m { s.viscous[k] } else { 0.0 };
                for a in 0..n {
                    v += 2.0 * s.gam[(k * n + a) * n + m] * speed[a];
                }
                slope_v[k * n + m] = v * ROUND_UP;
                if !s.active[m] {
                    continue;
                }
                let mut q = s.dg[k * n + m];
                for a in 0..n {
                    let row = ((k * n + a) * n) * n;
                    let mut c = 0.0;
                    for b in 0..n {
                        c += s.dgam[row + b * n + m] * speed[b];
                    }
                    q += c * speed[a];
                }
                base_q[k * n + m] = q * ROUND_UP;
            }
        }
        (base_q, slope_v)
    }

    /// One application of the bound map: the disturbance bound implied by the
    /// a priori bound `w` (and `we`, the bound of `H⁻¹(Δτ + d)`), with the
    /// fixed slopes of [`SampledControl::fixed_slopes`]. Returns
    /// `(w', we', nu_noise)`.
    ///
    /// Plain `f64`, and still an upper bound once multiplied by
    /// [`ROUND_UP`]: every input is a non-negative upper bound and every
    /// operation a sum or product of non-negative numbers, so each result is
    /// within a factor `1 ± γ_d` of its exact value, `d` the number of
    /// roundings along the longest path (`d < 10⁴` for 16 joints, `γ_d < 2·10⁻¹²`).
    fn step(
        &self,
        motion: &MotionBounds,
        env: &[ErrorEnvelope],
        fixed: &(Vec<f64>, Vec<f64>),
        w: &[f64],
        we: &[f64],
    ) -> (PerJoint, PerJoint, PerJoint) {
        let n = self.dof();
        let ts = self.sample_time;
        let (base_q, slope_v) = fixed;
        let mut nu = [0.0; MAX_DOF];
        let mut nu_noise = [0.0; MAX_DOF];
        let mut dq = [0.0; MAX_DOF];
        let mut dqd = [0.0; MAX_DOF];
        for j in 0..n {
            let e_d = env[j].a_priori(1, w[j]);
            let f = env[j].a_priori(2, w[j]);
            // the controller's integral drifts from ∫e by the rectangle rule
            // and the noise (and a join's position jump) per sample
            let z = if self.pid {
                self.horizon * (ts * e_d * 0.5 + self.eps_q[j] + self.join_tolerance)
            } else {
                0.0
            };
            nu_noise[j] = self.kp[j] * self.eps_q[j] + self.kv[j] * self.eps_qd[j] + self.ki[j] * z;
            nu[j] = motion.qdd[j] + f + nu_noise[j];
            // |q̃ − q(t)| ≤ ε_q + T_s |q̇|, |q̃̇ − q̇(t)| ≤ ε_q̇ + T_s |q̈|
            dq[j] = self.eps_q[j] + ts * (motion.qd[j] + e_d);
            dqd[j] = self.eps_qd[j] + ts * (nu[j] + we[j]);
        }
        let s = &self.slopes;
        let mut w_new = [0.0; MAX_DOF];
        let mut we_new = [0.0; MAX_DOF];
        let mut dtau = [0.0; MAX_DOF];
        for (k, dt) in dtau[..n].iter_mut().enumerate() {
            let mut t = s.coulomb[k];
            for m in 0..n {
                let mut slope_q = base_q[k * n + m];
                if s.active[m] {
                    for (l, nu_l) in nu[..n].iter().enumerate() {
                        slope_q += s.dh[(k * n + l) * n + m] * nu_l;
                    }
                }
                t += slope_q * dq[m] + slope_v[k * n + m] * dqd[m];
            }
            *dt = t;
        }
        for j in 0..n {
            let mut we_j = self.w_me[j];
            for (k, dt) in dtau[..n].iter().enumerate() {
                we_j += self.hinv[j * n + k] * dt;
            }
            we_new[j] = we_j * ROUND_UP;
            // the held q̈_des lags the current one by at most T_s · max|q⃛_des|
            // inside a piece (joins are pulses)
            w_new[j] = (ts * motion.jerk[j] + nu_noise[j] + we_j) * ROUND_UP;
            nu_noise[j] *= ROUND_UP;
        }
        (w_new, we_new, nu_noise)
    }

    /// The certified disturbance bound for a phase with desired motion
    /// `motion` and error envelopes `env` (per joint), at least `floor`
    /// (a previous phase's bound, per joint) when given.
    pub fn disturbance(
        &self,
        motion: &MotionBounds,
        env: &[ErrorEnvelope],
        floor: Option<&[f64]>,
    ) -> Result<Disturbance, SampledError> {
        let n = self.dof();
        // the speeds along the segment rest on a cap of w, checked at the end
        let clamp = |v: &mut PerJoint| {
            if let Some(fl) = floor {
                for (x, f) in v.iter_mut().zip(fl) {
                    *x = x.max(*f);
                }
            }
        };
        let joints = |v: &[f64]| -> PerJoint {
            let mut a = [0.0; MAX_DOF];
            a[..n].copy_from_slice(v);
            a
        };
        // the speeds along the segment rest on a cap of w, checked at the end;
        // w ends above a floor (a stop after its prefix), so a floor at or
        // above the usual cap starts it at twice the floor (a cap at the
        // floor itself is always exceeded and redone)
        let mut cap = joints(&self.w_me);
        for c in &mut cap[..n] {
            *c = 4.0 * *c + 1e-9;
        }
        if let Some(fl) = floor {
            for (c, &f) in cap.iter_mut().zip(fl) {
                if f >= *c {
                    *c = 2.0 * f;
                }
            }
        }
        for _ in 0..8 {
            let speed: Vec<f64> = (0..n)
                .map(|a| (motion.qd[a] + env[a].a_priori(1, cap[a]) + self.eps_qd[a]) * ROUND_UP)
                .collect();
            let fixed = self.fixed_slopes(&speed);
            let mut w = joints(&self.w_me);
            clamp(&mut w);
            let mut we = joints(&self.w_me);
            let mut converged = false;
            for _ in 0..MAX_ITERATIONS {
                let (mut w2, we2, _) = self.step(motion, env, &fixed, &w, &we);
                clamp(&mut w2);
                if w2[..n].iter().chain(&we2[..n]).any(|x| !x.is_finite()) {
                    return Err(SampledError::Diverges);
                }
                converged = (0..n).all(|j| {
                    w2[j] <= w[j] * (1.0 + 1e-7) + 1e-300 && we2[j] <= we[j] * (1.0 + 1e-7) + 1e-300
                });
                w = w2;
                we = we2;
                if converged {
                    break;
                }
            }
            if !converged {
                return Err(SampledError::Diverges);
            }
            // certify a point slightly above: Φ(w*) ≤ w* (all coefficients are
            // non-negative, so the map is monotone and this bounds the true |w|)
            let up = |v: &PerJoint| -> PerJoint { v.map(|x| x * (1.0 + 1e-4) + 1e-12) };
            let (w_star, we_star) = (up(&w), up(&we));
            if (0..n).any(|j| w_star[j] > cap[j]) {
                // the speeds assumed a smaller w: widen the cap and redo
                cap = w_star.map(|x| 2.0 * x);
                continue;
            }
            let (mut w_chk, we_chk, nu_noise) = self.step(motion, env, &fixed, &w_star, &we_star);
            clamp(&mut w_chk);
            if (0..n).all(|j| w_chk[j] <= w_star[j] && we_chk[j] <= we_star[j]) {
                return Ok(Disturbance {
                    w: w_star[..n].to_vec(),
                    nu_noise: nu_noise[..n].to_vec(),
                });
            }
            return Err(SampledError::Diverges);
        }
        Err(SampledError::Diverges)
    }
}

/// One value per joint on the stack (the first `dof` are used).
type PerJoint = [f64; MAX_DOF];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_second_derivatives_are_the_computed_ones_and_computed_once() {
        // a model of its own (another controller noise) so no other test's
        // entry is found
        let mut model = RobotModel::puma560();
        model.controller.measurement_error.q[0] *= 1.5;
        let gridded = [1usize, 2];
        let margin = slope_margin(&model);
        let direct = second_derivatives(&model, &margin, &gridded);
        let a = second_derivatives_shared(&model, &margin, &gridded);
        let b = second_derivatives_shared(&model, &margin, &gridded);
        assert_eq!(*a, direct, "the memo returns exactly what is computed");
        assert!(Arc::ptr_eq(&a, &b), "computed once");
        // another margin is another entry
        let wider: Vec<f64> = margin.iter().map(|m| m * 2.0).collect();
        let c = second_derivatives_shared(&model, &wider, &gridded);
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(*c, second_derivatives(&model, &wider, &gridded));
    }

    #[test]
    fn prepare_leaves_new_with_the_slopes_it_would_compute() {
        let mut model = RobotModel::puma560();
        model.controller.measurement_error.qd[0] *= 1.25;
        let n = model.dof();
        let fresh = DynamicsSlopes::new(&model, &slope_margin(&model), None);
        SampledControl::prepare(&model);
        let s = SampledControl::new(&model, vec![1.0; n], vec![1.0; n * n], None, 1.0, 1e-9);
        assert_eq!(*s.slopes(), fresh);
    }
}
