//! Bounds of the parts of the inverse dynamics and of their slopes over the
//! joint limits widened by the noise margin (`docs/maths.md` §3.3, "The drift
//! of the state under a held torque"): from the cell table's derivative
//! maxima extended over the margin by second derivatives, or, without a
//! table, by interval dual numbers over sub-boxes; the Christoffel symbols
//! and their slopes follow from `∂H/∂q`.

use rayon::prelude::*;

use super::second_derivatives::second_derivatives_shared;
use crate::cells::JointDependence;
use crate::interval::Interval;
use crate::robot::{Data, RobotModel, Terms, rnea_terms};
use crate::scalar::Dual;

/// Sub-boxes per gridded joint for the first derivatives of the dynamics.
const SPLITS_FIRST: usize = 6;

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
pub(super) fn sub_boxes(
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
pub(super) fn max_into(a: &mut [f64], b: &[f64]) {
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
        let (gam, dgam) = christoffel_bounds(n, &dh, ddh);
        let (viscous, coulomb) = friction_bounds(model);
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

/// `(gam, dgam)`: bounds of the Christoffel symbols of the first kind and of
/// their slopes, `gam[(k·n + a)·n + b] ≥ |Γ_kab|` from `dh ≥ |∂H/∂q|` and
/// `dgam[((k·n + a)·n + b)·n + m] ≥ |∂Γ_kab/∂q_m|` from `ddh ≥ |∂²H/∂q∂q|`
/// (indexed as [`DynamicsSlopes`]' fields and the second derivatives).
fn christoffel_bounds(n: usize, dh: &[f64], ddh: &[f64]) -> (Vec<f64>, Vec<f64>) {
    // Γ_kab = ½ (∂H_ka/∂q_b + ∂H_kb/∂q_a − ∂H_ab/∂q_k)
    let half = |x: f64, y: f64, z: f64| {
        ((Interval::point(x) + Interval::point(y) + Interval::point(z)) * Interval::point(0.5)).hi()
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
    (gam, dgam)
}

/// `(viscous, coulomb)` per joint: the viscous friction `B G²` (N·m·s/rad)
/// and the Coulomb jump `|G|(Tc⁺ − Tc⁻)` (N·m), zero with friction off.
fn friction_bounds(model: &RobotModel) -> (Vec<f64>, Vec<f64>) {
    model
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
        .unzip()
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
