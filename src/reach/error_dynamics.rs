//! The closed-loop error dynamics of computed-torque control (paper eq. 4),
//! one small linear system per joint, and its reachable sets by superposition.
//!
//! With `e = q_des − q`, PD or PID computed torque and model error `τ_ME`,
//! `ë = −Kp e − Kv ė − Ki ∫e − w`, `w ∈ W = H⁻¹(Q_limits)·τ_ME`, a zero-centred
//! box. Gains are diagonal, so the 12-D (18-D) system splits into one 3-D
//! system per joint on `x = (∫e, e, ė)` (PD: `Ki = 0`, the integral is carried
//! along and never read) with one scalar input `|w_j| ≤ W_j`.
//!
//! Superposition: `x(t) ∈ Φ(t) X₀ ⊕ P(t)`, where `P(t)` — the input part —
//! depends only on the gains, `W` and the time step. Everything a request
//! needs is a support value in a few fixed directions `d` (`e`, `ė`, and
//! `ℓ = (Ki, Kp, Kv)` for the exact range of `ν − q̈_des = Kp e + Kv ė + Ki ∫e`),
//! so the constructor precomputes, for every time interval `[t_k, t_{k+1}]`:
//! * `Φ_kᵀ d`, `Φ_{k+1}ᵀ d` and `(F Φ_k)ᵀ d` (interval vectors): the support of the
//!   homogeneous part `conv{Φ_k X₀, Φ_{k+1} X₀} ⊕ F Φ_k X₀` (CORA 'standard') of
//!   a box `X₀ = m ± r` is `max_{i=0,1} (sup(a_iᵀ m) + rᵀ|a_i|) + sup(a_Fᵀ m) + rᵀ|a_F|`;
//! * the support of `P(t_{k+1})`, which contains `P(t)` for every `t ≤ t_{k+1}`
//!   (`0 ∈ W`, so the input part grows monotonically), as the exact sum
//!   `Σ_{j≤k} h_{P(δ)}(Φ_jᵀ d)` of the one-step input set's support — no order
//!   reduction, no wrapping.
//!
//! A request then costs a few dot products per joint and time step, each
//! evaluated in plain floating point and widened once by a bound on its
//! rounding error (`SupportForm::box_support`). The precomputed quantities are
//! outward-rounded intervals; `Φ_k` is the interval product `Φ(δ)^k` of the
//! enclosure `Φ(δ) ∋ e^{Aδ}`.

use nalgebra::{SMatrix, SVector};

use super::expm::{ExpmError, Taylor};
use crate::interval::{Interval, TINY, round_down, round_up};

/// State dimension of one joint's error system: `(∫e, e, ė)`.
pub const ERR_DIM: usize = 3;

type Vec3 = SVector<f64, ERR_DIM>;
type IVec3 = SVector<Interval, ERR_DIM>;
type IMat3 = SMatrix<Interval, ERR_DIM, ERR_DIM>;

/// The directions whose supports are precomputed, in this order.
const DIRECTIONS: usize = 3;

/// One precomputed direction at one time interval.
#[derive(Clone, Copy, Debug)]
struct DirectionStep {
    /// `Φ_kᵀ d`.
    a0: SupportForm,
    /// `Φ_{k+1}ᵀ d`.
    a1: SupportForm,
    /// `(F Φ_k)ᵀ d`.
    af: SupportForm,
    /// Upper bound of `max_{p ∈ P(t_{k+1})} dᵀp` (= the bound for `−d`, P is symmetric).
    input: f64,
}

/// An interval vector `a` kept as the data of its box supports: every
/// `a' ∈ a` lies in `mid ± rad` and has `|a'_i| ≤ mag_i`.
#[derive(Clone, Copy, Debug)]
struct SupportForm {
    mid: [f64; ERR_DIM],
    rad: [f64; ERR_DIM],
    mag: [f64; ERR_DIM],
}

impl SupportForm {
    fn new(a: &IVec3) -> Self {
        SupportForm {
            mid: std::array::from_fn(|i| a[i].mid()),
            rad: std::array::from_fn(|i| a[i].rad()),
            mag: std::array::from_fn(|i| a[i].mag()),
        }
    }

    /// `(hi, lo)`: `hi ≥ max aᵀx` and `lo ≤ min aᵀx` over every `a` of the
    /// form and every `x` in the box `m ± r` (`r ≥ 0`).
    ///
    /// The exact bounds are the sums of nine products,
    /// `Σ mid_i m_i ± Σ (rad_i |m_i| + mag_i r_i)`. They are evaluated in plain
    /// round-to-nearest arithmetic and widened once: every term passes at
    /// most 9 roundings, so the error is at most `γ₉ Σ|terms|` (γ₉ = 9u/(1−9u),
    /// u = 2⁻⁵³; Higham, *Accuracy and Stability*, §3.1) plus `9·2⁻¹⁰⁷⁵` for
    /// products in the subnormal range. The widening `2⁻⁴⁸·A + 2·TINY`, with
    /// `A` the computed absolute sum (within a factor `1 ± γ₁₀` of the exact
    /// one), covers both with room; the final sums round outward. Five times
    /// cheaper than an outward-rounded interval operation per term.
    #[inline]
    fn box_support(&self, m: &[f64; ERR_DIM], r: &[f64; ERR_DIM]) -> (f64, f64) {
        let mut centre = 0.0;
        let mut abs_centre = 0.0;
        let mut spread = 0.0;
        for i in 0..ERR_DIM {
            let c = self.mid[i] * m[i];
            centre += c;
            abs_centre += c.abs();
            spread += self.rad[i] * m[i].abs() + self.mag[i] * r[i];
        }
        let err = (abs_centre + spread) * SUPPORT_ERR + 2.0 * TINY;
        (
            round_up(centre + spread + err),
            round_down(centre - spread - err),
        )
    }
}

/// The relative widening of [`SupportForm::box_support`], `2⁻⁴⁸` (≥ 2γ₁₀).
const SUPPORT_ERR: f64 = 3.552713678800501e-15;

/// The precomputed reachable-set data of one joint.
#[derive(Clone, Debug)]
pub struct JointErrorReach {
    /// `Kp, Kv, Ki` and `W` of this joint.
    pub kp: f64,
    /// Velocity gain, 1/s.
    pub kv: f64,
    /// Integral gain, 1/s³.
    pub ki: f64,
    /// Disturbance bound `W_j`, rad/s².
    pub w: f64,
    /// `max_k Σ_i |(Φ_kᵀ d)_i|` per direction: how much a jump of the error
    /// state (at most 1 in every component) can move each bound later.
    pub jump_gain: [f64; DIRECTIONS],
    steps: Vec<[DirectionStep; DIRECTIONS]>,
}

/// The error-dynamics reachable sets of every joint over a uniform time grid.
#[derive(Clone, Debug)]
pub struct ErrorReach {
    /// Time step `δ`, s.
    pub dt: f64,
    /// Number of time intervals precomputed.
    pub steps: usize,
    /// Per joint.
    pub joints: Vec<JointErrorReach>,
}

/// The initial error set of one joint: the box `center ± radius` on `(∫e, e, ė)`.
#[derive(Clone, Copy, Debug)]
pub struct InitialError {
    /// Enclosure of the centre: `(∫e, q_des(0) − q, q̇_des(0) − q̇)` at the measured state.
    pub center: [Interval; ERR_DIM],
    /// Half-widths (measurement uncertainty), ≥ 0.
    pub radius: [f64; ERR_DIM],
}

/// Bounds of one joint over one time interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorInterval {
    /// `e = q_des − q`, rad.
    pub e: Interval,
    /// `ė`, rad/s.
    pub ed: Interval,
    /// `Kp e + Kv ė + Ki ∫e` (= `ν − q̈_des`), rad/s².
    pub feedback: Interval,
}

/// Why the reachable-set tables could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReachError {
    /// The Taylor enclosure failed.
    #[error(transparent)]
    Expm(#[from] ExpmError),
    /// Gains and disturbance lists disagree with the number of joints.
    #[error("{what}: expected {expected} values, got {got}")]
    Length {
        /// Which list.
        what: &'static str,
        /// Joints.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// A disturbance bound is negative or not finite.
    #[error("disturbance bound W[{joint}] must be finite and >= 0, got {value}")]
    BadDisturbance {
        /// Joint index.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// The grid is empty.
    #[error("the time grid needs at least one step")]
    NoSteps,
}

fn mat_t_vec(m: &IMat3, d: &IVec3) -> IVec3 {
    m.transpose() * d
}

impl JointErrorReach {
    fn new(kp: f64, kv: f64, ki: f64, w: f64, dt: f64, steps: usize) -> Result<Self, ReachError> {
        let a = SMatrix::<f64, ERR_DIM, ERR_DIM>::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -ki, -kp, -kv);
        let b = Vec3::new(0.0, 0.0, 1.0);
        let taylor = Taylor::new(&a, &b, dt)?;
        let dirs: [IVec3; DIRECTIONS] = [
            Vec3::new(0.0, 1.0, 0.0).map(Interval::point),
            Vec3::new(0.0, 0.0, 1.0).map(Interval::point),
            Vec3::new(ki, kp, kv).map(Interval::point),
        ];
        let wi = Interval::point(w);
        // one-step input set P(δ) = ⊕ᵢ gᵢ·[−W, W] ⊕ box(ρ_u W): its support along v
        let input_support = |v: &IVec3| -> Interval {
            let mut h = Interval::ZERO;
            for g in &taylor.input_terms {
                h += Interval::point(v.dot(g).mag());
            }
            let l1: Interval = v.iter().map(|x| Interval::point(x.mag())).sum();
            (h + l1 * Interval::point(taylor.input_remainder)) * wi
        };
        let mut phi = IMat3::identity();
        let mut input_acc = [Interval::ZERO; DIRECTIONS];
        let mut jump_gain = [0.0f64; DIRECTIONS];
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            let next = phi * taylor.phi;
            let fphi = taylor.correction * phi;
            let zero = SupportForm::new(&IVec3::zeros());
            let mut row = [DirectionStep {
                a0: zero,
                a1: zero,
                af: zero,
                input: 0.0,
            }; DIRECTIONS];
            for (k, d) in dirs.iter().enumerate() {
                let a0 = mat_t_vec(&phi, d);
                input_acc[k] += input_support(&a0); // j = current step: Φ_kᵀ d
                let a1 = mat_t_vec(&next, d);
                let af = mat_t_vec(&fphi, d);
                // sup over t ∈ [t_k, t_k+1] of Σ|(Φ(t)ᵀd)_i| ≤ max(|a0|, |a1|) + |af|
                let l1 = |v: &IVec3| v.iter().map(|x| Interval::point(x.mag())).sum::<Interval>();
                let gain = (Interval::point(l1(&a0).hi().max(l1(&a1).hi())) + l1(&af)).hi();
                jump_gain[k] = jump_gain[k].max(gain);
                row[k] = DirectionStep {
                    a0: SupportForm::new(&a0),
                    a1: SupportForm::new(&a1),
                    af: SupportForm::new(&af),
                    input: input_acc[k].hi(),
                };
            }
            out.push(row);
            phi = next;
        }
        Ok(JointErrorReach {
            kp,
            kv,
            ki,
            w,
            jump_gain,
            steps: out,
        })
    }

    /// Bounds of `e`, `ė` and the feedback over time interval `k`
    /// (`[kδ, (k+1)δ]` after the initial time) from the initial error box.
    pub fn interval(&self, x0: &InitialError, k: usize) -> ErrorInterval {
        let mut out = [ErrorInterval {
            e: Interval::ZERO,
            ed: Interval::ZERO,
            feedback: Interval::ZERO,
        }];
        self.intervals(x0, k, &mut out);
        out[0]
    }

    /// Bounds over the consecutive intervals `k .. k + out.len()` (faster than
    /// one by one: the time-point supports are shared by neighbours).
    pub fn intervals(&self, x0: &InitialError, k: usize, out: &mut [ErrorInterval]) {
        // the box m ± r with a point centre: the centre enclosure's radius
        // joins the box radius
        let mut m = [0.0; ERR_DIM];
        let mut r = x0.radius;
        for i in 0..ERR_DIM {
            let (c, rad) = x0.center[i].mid_rad();
            m[i] = c;
            if rad > 0.0 {
                r[i] = (Interval::point(r[i]) + Interval::point(rad)).hi();
            }
        }
        let count = out.len();
        // time-point supports at k, k+1, …: Φ_jᵀd = a0 of step j = a1 of step j−1
        let point = |j: usize, dir: usize| -> (f64, f64) {
            if j < self.steps.len() {
                self.steps[j][dir].a0.box_support(&m, &r)
            } else {
                self.steps[j - 1][dir].a1.box_support(&m, &r)
            }
        };
        let mut prev: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(k, d));
        for (i, slot) in out.iter_mut().enumerate() {
            let step = &self.steps[k + i];
            let next: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(k + i + 1, d));
            let eval = |d: usize| -> Interval {
                let (h0, l0) = prev[d];
                let (h1, l1) = next[d];
                let (hf, lf) = step[d].af.box_support(&m, &r);
                let input = step[d].input;
                let hi = round_up(round_up(h0.max(h1) + hf) + input);
                let lo = round_down(round_down(l0.min(l1) + lf) - input);
                Interval::new(lo, hi).unwrap_or(Interval::ENTIRE)
            };
            *slot = ErrorInterval {
                e: eval(0),
                ed: eval(1),
                feedback: eval(2),
            };
            prev = next;
        }
        debug_assert_eq!(count, out.len());
    }

    /// Number of precomputed intervals.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// Whether no interval is precomputed.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

impl ErrorReach {
    /// Precomputes the tables for gains `kp, kv, ki` (per joint; `ki = 0` for
    /// PD), disturbance bounds `w` (rad/s², per joint), step `dt` (s) and
    /// `steps` intervals.
    pub fn new(
        kp: &[f64],
        kv: &[f64],
        ki: &[f64],
        w: &[f64],
        dt: f64,
        steps: usize,
    ) -> Result<Self, ReachError> {
        let n = kp.len();
        for (what, v) in [("kv", kv), ("ki", ki), ("w", w)] {
            if v.len() != n {
                return Err(ReachError::Length {
                    what,
                    expected: n,
                    got: v.len(),
                });
            }
        }
        if steps == 0 {
            return Err(ReachError::NoSteps);
        }
        if let Some(j) = w.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(ReachError::BadDisturbance {
                joint: j,
                value: w[j],
            });
        }
        let joints = (0..n)
            .map(|j| JointErrorReach::new(kp[j], kv[j], ki[j], w[j], dt, steps))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ErrorReach { dt, steps, joints })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simulates one joint's error system exactly enough (RK4, 50 µs) with a
    /// disturbance `w(t)` and returns samples `(t, e, ė, feedback)`.
    fn simulate(
        j: &JointErrorReach,
        x0: [f64; 3],
        w: impl Fn(f64) -> f64,
        t_end: f64,
    ) -> Vec<(f64, f64, f64, f64)> {
        let h = 5e-5;
        let f = |t: f64, x: [f64; 3]| -> [f64; 3] {
            [x[1], x[2], -j.ki * x[0] - j.kp * x[1] - j.kv * x[2] - w(t)]
        };
        let mut x = x0;
        let mut t = 0.0;
        let mut out = vec![(0.0, x[1], x[2], j.ki * x[0] + j.kp * x[1] + j.kv * x[2])];
        while t < t_end - 1e-12 {
            let add = |a: [f64; 3], b: [f64; 3], s: f64| {
                [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
            };
            let k1 = f(t, x);
            let k2 = f(t + h / 2.0, add(x, k1, h / 2.0));
            let k3 = f(t + h / 2.0, add(x, k2, h / 2.0));
            let k4 = f(t + h, add(x, k3, h));
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += h;
            out.push((t, x[1], x[2], j.ki * x[0] + j.kp * x[1] + j.kv * x[2]));
        }
        out
    }

    fn check(reach: &ErrorReach, x0c: [f64; 3], r: [f64; 3], w_max: f64) {
        let j = &reach.joints[0];
        let init = InitialError {
            center: x0c.map(Interval::point),
            radius: r,
        };
        let bounds: Vec<ErrorInterval> = (0..reach.steps).map(|k| j.interval(&init, k)).collect();
        let t_end = reach.dt * reach.steps as f64;
        // corners of the initial box, disturbances: zero, constant ±W, switching, bang-bang
        let ws: Vec<Box<dyn Fn(f64) -> f64>> = vec![
            Box::new(|_| 0.0),
            Box::new(move |_| w_max),
            Box::new(move |_| -w_max),
            Box::new(move |t| {
                if (t / 0.013) as i64 % 2 == 0 {
                    w_max
                } else {
                    -w_max
                }
            }),
            Box::new(move |t| if t < 0.05 { -w_max } else { w_max }),
        ];
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for w in &ws {
                    let x0 = [x0c[0], x0c[1] + sx * r[1], x0c[2] + sy * r[2]];
                    for (t, e, ed, fb) in simulate(j, x0, w, t_end) {
                        let k = ((t / reach.dt) as usize).min(reach.steps - 1);
                        // a sample at a grid point belongs to both neighbouring intervals
                        let b = &bounds[k];
                        let slack = 1e-9; // the RK4 reference is not exact
                        assert!(b.e.inflate(slack).contains(e), "t={t}: e {e} ∉ {:?}", b.e);
                        assert!(
                            b.ed.inflate(slack).contains(ed),
                            "t={t}: ė {ed} ∉ {:?}",
                            b.ed
                        );
                        assert!(
                            b.feedback.inflate(slack).contains(fb),
                            "t={t}: ν {fb} ∉ {:?}",
                            b.feedback
                        );
                    }
                }
            }
        }
        // and the bounds are not absurdly loose: the width of e after 0.2 s
        let k = (0.2 / reach.dt) as usize;
        assert!(bounds[k].e.width() < 0.1, "{:?}", bounds[k].e);
    }

    /// The sign of the exact sum of `terms` (Shewchuk's grow-expansion with
    /// TwoSum: exact barring overflow).
    fn exact_sign(terms: &[f64]) -> f64 {
        let mut e: Vec<f64> = Vec::new();
        for &x in terms {
            let mut q = x;
            let mut h = Vec::with_capacity(e.len() + 1);
            for &ei in &e {
                let s = q + ei;
                let bb = s - q;
                let err = (q - (s - bb)) + (ei - bb);
                if err != 0.0 {
                    h.push(err);
                }
                q = s;
            }
            h.push(q);
            e = h;
        }
        e.iter()
            .rev()
            .find(|x| **x != 0.0)
            .map_or(0.0, |x| x.signum())
    }

    /// The one-widening box support bounds the exact value of `aᵀx` at every
    /// corner (`a_i` at an end, `x_i = m_i ± r_i`; exact by FMA products and
    /// an expansion sum), over directions and boxes of mixed scales, signs
    /// and zeros.
    #[test]
    fn box_support_bounds_every_corner() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let value = |rnd: &mut dyn FnMut() -> f64| -> f64 {
            let mag = 10f64.powf(rnd() * 24.0 - 16.0);
            match (rnd() * 6.0) as u32 {
                0 => 0.0,
                1 => -mag,
                _ => mag * (2.0 * rnd() - 1.0),
            }
        };
        let mut checked = 0;
        for _ in 0..20_000 {
            let a: IVec3 = IVec3::from_fn(|_, _| {
                let c = value(&mut rnd);
                Interval::hull_of(c, c + c.abs() * 1e-9 * rnd())
            });
            let m: [f64; 3] = std::array::from_fn(|_| value(&mut rnd));
            let r: [f64; 3] = std::array::from_fn(|_| value(&mut rnd).abs() * rnd());
            let (hi, lo) = SupportForm::new(&a).box_support(&m, &r);
            for corner in 0..64u32 {
                // hi − Σ a_i (m_i + s_i r_i) ≥ 0 and lo − Σ … ≤ 0, exactly
                let mut terms = Vec::with_capacity(13);
                for i in 0..3 {
                    let ai = if corner >> i & 1 == 0 {
                        a[i].lo()
                    } else {
                        a[i].hi()
                    };
                    let s = if corner >> (i + 3) & 1 == 0 {
                        -1.0
                    } else {
                        1.0
                    };
                    for x in [m[i], s * r[i]] {
                        let p = ai * x;
                        terms.push(-p);
                        terms.push(-ai.mul_add(x, -p));
                    }
                }
                terms.push(hi);
                assert!(
                    exact_sign(&terms) >= 0.0,
                    "a={a:?} m={m:?} r={r:?}: hi {hi:e}"
                );
                *terms.last_mut().unwrap() = lo;
                assert!(
                    exact_sign(&terms) <= 0.0,
                    "a={a:?} m={m:?} r={r:?}: lo {lo:e}"
                );
                checked += 1;
            }
            // and the bounds are tight: within 1e-12 relative of the interval sums
            let width = hi - lo;
            let spread: f64 = (0..3)
                .map(|i| a[i].rad() * m[i].abs() + a[i].mag() * r[i])
                .sum();
            let scale: f64 = (0..3).map(|i| a[i].mag() * (m[i].abs() + r[i])).sum();
            assert!(
                width <= 2.0 * spread + 1e-12 * scale + 1e-150,
                "{width:e} vs {spread:e}"
            );
        }
        assert_eq!(checked, 20_000 * 64);
    }

    #[test]
    fn pd_error_sets_contain_simulated_errors() {
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], &[0.5], 4e-3, 100).unwrap();
        check(&reach, [0.0, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 0.5);
        // stiffer gains, complex poles
        let reach = ErrorReach::new(&[400.0], &[20.0], &[0.0], &[2.0], 4e-3, 100).unwrap();
        check(&reach, [0.0, -1e-3, 0.05], [0.0, 1e-5, 1e-4], 2.0);
    }

    #[test]
    fn pid_error_sets_contain_simulated_errors() {
        let reach = ErrorReach::new(&[100.0], &[20.0], &[50.0], &[1.0], 4e-3, 100).unwrap();
        check(&reach, [1e-3, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 1.0);
    }

    #[test]
    fn without_disturbance_and_uncertainty_the_sets_are_thin() {
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], &[0.0], 4e-3, 50).unwrap();
        let init = InitialError {
            center: [0.0, 1e-3, 0.0].map(Interval::point),
            radius: [0.0; 3],
        };
        let b = reach.joints[0].interval(&init, 10);
        // e moves by at most |ė|·δ over an interval, ė is O(e·Kp·δ)
        assert!(b.e.width() < 1e-5, "{:?}", b.e);
        assert!(b.e.contains(1e-3 * 0.99) || b.e.lo() < 1e-3);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0], &[0.0], &[-1.0], 4e-3, 10),
            Err(ReachError::BadDisturbance { .. })
        ));
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0], &[0.0], &[1.0], 4e-3, 0),
            Err(ReachError::NoSteps)
        ));
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0, 1.0], &[0.0], &[1.0], 4e-3, 10),
            Err(ReachError::Length { .. })
        ));
    }
}
