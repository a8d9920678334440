//! The closed-loop error dynamics of computed-torque control (paper eq. 4),
//! one small linear system per joint, and its reachable sets by superposition
//! — for the law evaluated continuously (the paper) or, as drives run it,
//! every minor cycle `T_s` and held (`docs/maths.md` §2–3).
//!
//! With `e = q_des − q`, `x = (∫e, e, ė)` per joint and `k = (Ki, Kp, Kv)`:
//! * continuous law: `ẋ = A x − b u` with `ë = −kᵀx − u`;
//! * sampled law (samples at `s_i = i·T_s`, the request's `t_k` is `s_0`): during
//!   a hold the feedback is the sample's, `ë(t) = −kᵀx(s_i) − u(t)`, so over
//!   `τ ∈ [0, T_s]` after a sample `x(s_i + τ) = M(τ) x(s_i) − ∫ e^{A₀(τ−σ)} b u`,
//!   `M(τ) = e^{A₀τ} − γ(τ) kᵀ` with the double integrator `A₀` (nilpotent:
//!   `e^{A₀τ}` is a polynomial) and `γ(τ) = (τ³/6, τ²/2, τ)`; `Ψ = M(T_s)`.
//!
//! `|u_j| ≤ W_j` is the disturbance: in the paper `W = H⁻¹(Q_limits)·τ_ME`;
//! here also what the drive's sampling and noise add beyond the exactly
//! modelled hold ([`crate::reach::SampledControl`]). `W` is chosen per request
//! and per phase of a candidate; the input part of the sets is linear in it.
//! Gains are diagonal, so the system splits into one 3-D system per joint
//! (PD: `Ki = 0`, the integral is carried along and never read).
//!
//! Everything a request needs is a support value in three fixed directions
//! `d` (`e`, `ė`, and `ℓ = k` for the feedback `Kp e + Kv ė + Ki ∫e = ν − q̈_des`
//! of the continuous law), so the constructor precomputes, for every
//! *segment* of time (an interval of the grid, or the part of it inside one
//! hold), the linear forms `a₀ = Φ_aᵀd`, `a₁ = Φ_bᵀd` (transition at the
//! segment's ends) and `a_F = (F Φ_a)ᵀd` (deviation from the chord: CORA's
//! correction for the continuous law; the exact chord error of the polynomial
//! `M(τ)` when sampled). The homogeneous support of a box `X₀ = m ± r` is
//! `max_{i=0,1} (sup(a_iᵀm) + rᵀ|a_i|) + sup(a_Fᵀm) + rᵀ|a_F|` per segment.
//!
//! The input part for `W = 1`: continuous, `U_k = Σ_{j≤k} h_{P(δ)}(Φ_jᵀd)`
//! (the support of `P(t_{k+1})`, containing `P(t)` for every earlier `t`);
//! sampled, the support over a segment of hold `h` is at most
//! `Σ_{lag<h} h_{P_hold}(Ψ^{lag ᵀ} M_segᵀ d) + Σ_i |d_i| c_i(τ_end)` with the
//! one-hold input set `P_hold ⊆ box(c(T_s))`, `c(τ) = (τ³/6, τ²/2, τ)`. A bound
//! `W₁` before a split time and `W₂ ≥ W₁` from it on splits the sum by lag.
//!
//! A join of the desired trajectory inside a hold acts as an input on at most
//! one sample time (the drive still uses the old piece's acceleration until
//! its next sample): its effect is a jump in `box(c(T_s))` at that sample,
//! whose response is tabulated per hold lag ([`JointErrorReach::pulse`]).
//!
//! A request then costs a few dot products per joint and segment, each
//! evaluated in plain floating point and widened once by a bound on its
//! rounding error (`SupportForm::box_support`). The precomputed quantities are
//! outward-rounded intervals; the transitions are interval products.

// Index loops mirror the formulas (joints, directions, components).
#![allow(clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};

use super::expm::{ExpmError, Taylor};
use crate::interval::{Interval, TINY, round_down, round_up};

/// State dimension of one joint's error system: `(∫e, e, ė)`.
pub const ERR_DIM: usize = 3;

/// The directions whose supports are precomputed: `e`, `ė` and the feedback
/// `ℓ = (Ki, Kp, Kv)`, in this order.
pub const DIRECTIONS: usize = 3;

type Vec3 = SVector<f64, ERR_DIM>;
type IVec3 = SVector<Interval, ERR_DIM>;
type IMat3 = SMatrix<Interval, ERR_DIM, ERR_DIM>;

/// The support forms of one direction over one segment.
#[derive(Clone, Copy, Debug)]
struct Forms {
    /// Transition at the segment's start, transposed, times `d`.
    a0: SupportForm,
    /// Transition at the segment's end, transposed, times `d`.
    a1: SupportForm,
    /// Deviation from the chord, transposed, times `d`.
    af: SupportForm,
}

impl Forms {
    fn new(a0: &IVec3, a1: &IVec3, af: &IVec3) -> Self {
        Forms {
            a0: SupportForm::new(a0),
            a1: SupportForm::new(a1),
            af: SupportForm::new(af),
        }
    }

    /// `max(|a0_i|, |a1_i|) + |af_i|` per component: the largest coefficient
    /// of component `i` at any time of the segment.
    fn peak(&self) -> [f64; ERR_DIM] {
        std::array::from_fn(|i| {
            (Interval::point(self.a0.mag[i].max(self.a1.mag[i])) + Interval::point(self.af.mag[i]))
                .hi()
        })
    }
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

impl SupportForm {
    /// A form holding every `a` of every form in `forms` (non-empty): the
    /// componentwise hull of their `mid ± rad` boxes, rounded outward, with
    /// the largest `mag`.
    fn hull<'f>(forms: impl IntoIterator<Item = &'f SupportForm>) -> SupportForm {
        let mut lo = [f64::INFINITY; ERR_DIM];
        let mut hi = [f64::NEG_INFINITY; ERR_DIM];
        let mut mag = [0.0f64; ERR_DIM];
        for f in forms {
            for i in 0..ERR_DIM {
                lo[i] = lo[i].min(round_down(f.mid[i] - f.rad[i]));
                hi[i] = hi[i].max(round_up(f.mid[i] + f.rad[i]));
                mag[i] = mag[i].max(f.mag[i]);
            }
        }
        let a: IVec3 =
            IVec3::from_fn(|i, _| Interval::new(lo[i], hi[i]).unwrap_or(Interval::ENTIRE));
        let mut h = SupportForm::new(&a);
        for i in 0..ERR_DIM {
            h.mag[i] = h.mag[i].max(mag[i]);
        }
        h
    }
}

/// The forms of a block of [`HOM_BLOCK`] intervals: every segment's
/// transition along a direction lies in `a ⊕ af` (the hull of the
/// segments' chords — their ends — plus the hull of their deviations).
#[derive(Clone, Copy, Debug)]
struct BlockForms {
    a: SupportForm,
    af: SupportForm,
}

/// Intervals per block of [`JointErrorReach::homogeneous_block`].
pub const HOM_BLOCK: usize = 8;

/// The relative widening of [`SupportForm::box_support`], `2⁻⁴⁸` (≥ 2γ₁₀).
const SUPPORT_ERR: f64 = 3.552713678800501e-15;

/// How the time grid of the sets sits against the drive's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Clock {
    /// The law is evaluated continuously.
    Continuous,
    /// `T_s = m·δ`: interval `k` is position `k mod m` of hold `k / m`.
    Fine { m: usize },
    /// `δ = m·T_s`: interval `k` covers the holds `k·m .. k·m + m`.
    Coarse { m: usize },
}

/// The tabulated input part (`W = 1`).
#[derive(Clone, Debug)]
enum InputTable {
    /// `acc[k][d] = U_k`.
    Continuous { acc: Vec<[Interval; DIRECTIONS]> },
    /// Per position class `p` within a hold: `ends[p][h][d]` and
    /// `ends[p + 1][h][d]` are the sums over the `h` completed holds seen
    /// through `M` at the class's two ends, `chord[p][h][d]` through its chord
    /// error, `tail[p][d]` the current hold's part.
    Sampled {
        ends: Vec<Vec<[Interval; DIRECTIONS]>>,
        chord: Vec<Vec<[Interval; DIRECTIONS]>>,
        tail: Vec<[f64; DIRECTIONS]>,
    },
}

impl InputTable {
    /// The sampled input part's support along direction `d` at any time of
    /// the segment of class `p` in hold `h`, for the phased bound `w`. The
    /// set there is `M(τ) P(s_h) ⊕ P_hold(τ)`, and `v ↦ h_{P(s_h)}(v)` is convex,
    /// so over `τ` it is at most its larger value at the class's two ends
    /// plus its value along the chord error (sublinearity), plus the current
    /// hold's part.
    ///
    /// A float sum with one widening (as [`SupportForm::box_support`]): the
    /// tabulated supports' upper ends, clamped at 0 (an upper bound stays one,
    /// the weights being `≥ 0`), times the phase bounds; the one difference,
    /// the holds before the split, rounded up on its own. At most 6 roundings
    /// per term, covered by [`SUPPORT_ERR`] `≥ 2γ₁₀`; a NaN reads as `+∞`.
    fn sampled_support(&self, p: usize, h: usize, d: usize, w: &InputPhases, ts: f64) -> f64 {
        let InputTable::Sampled { ends, chord, tail } = self else {
            unreachable!("a sampled table");
        };
        let split = (w.split / ts).floor();
        // a NaN split (never produced) counts as "no second phase"
        let one_phase = split.is_nan() || split < 0.0 || (h as f64) < split;
        let phased = |acc: &Vec<[Interval; DIRECTIONS]>| -> f64 {
            let u = |j: usize| acc[j.min(acc.len() - 1)][d];
            if one_phase {
                return u(h).hi().max(0.0) * w.before;
            }
            // the holds from the split on (lags < h − split) are in the second phase
            let late = u(h - split as usize);
            let early = round_up(u(h).hi() - late.lo()).max(0.0);
            late.hi().max(0.0) * w.after + early * w.before
        };
        let current = if one_phase { w.before } else { w.after };
        let a = phased(&ends[p]);
        let b = phased(&ends[p + 1]);
        let sum = a.max(b) + phased(&chord[p]) + tail[p][d].max(0.0) * current;
        if sum.is_nan() {
            return f64::INFINITY;
        }
        round_up(sum + sum * SUPPORT_ERR + 4.0 * TINY)
    }

    /// [`InputTable::sampled_support`] in outward-rounded interval
    /// arithmetic (the reference the float sum is tested against).
    #[cfg(test)]
    fn sampled_support_intervals(
        &self,
        p: usize,
        h: usize,
        d: usize,
        w: &InputPhases,
        ts: f64,
    ) -> f64 {
        let InputTable::Sampled { ends, chord, tail } = self else {
            unreachable!("a sampled table");
        };
        let iv = Interval::point;
        let split = (w.split / ts).floor();
        let phased = |acc: &Vec<[Interval; DIRECTIONS]>| -> Interval {
            let u = |j: usize| acc[j.min(acc.len() - 1)][d];
            if split.is_nan() || split < 0.0 || (h as f64) < split {
                return u(h) * iv(w.before);
            }
            let late = u(h - split as usize);
            let early = iv((u(h) - late).hi().max(0.0));
            late * iv(w.after) + early * iv(w.before)
        };
        let current = if split.is_nan() || split < 0.0 || (h as f64) < split {
            w.before
        } else {
            w.after
        };
        let a = phased(&ends[p]).hi();
        let b = phased(&ends[p + 1]).hi();
        (iv(a.max(b)) + phased(&chord[p]) + iv(tail[p][d]) * iv(current)).hi()
    }
}

/// The precomputed reachable-set data of one joint.
#[derive(Clone, Debug)]
pub struct JointErrorReach {
    /// Position gain, 1/s².
    pub kp: f64,
    /// Velocity gain, 1/s.
    pub kv: f64,
    /// Integral gain, 1/s³.
    pub ki: f64,
    /// How much a jump of the error state (at most 1 in every component) can
    /// move each direction's bound at any later time.
    pub jump_gain: [f64; DIRECTIONS],
    /// `gain[d][i]`: the homogeneous bound of direction `d` over the whole
    /// horizon is at most `Σ_i gain[d][i] (|m_i| + r_i)` for the box `m ± r`.
    pub state_gain: [[f64; ERR_DIM]; DIRECTIONS],
    /// The input part's bound over the whole horizon per unit `W`.
    pub input_gain: [f64; DIRECTIONS],
    /// Support forms per segment, in time order (`segments_per_interval` per
    /// grid interval).
    segments: Vec<[Forms; DIRECTIONS]>,
    /// Per block of [`HOM_BLOCK`] intervals, the hull of its segments' forms.
    blocks: Vec<[BlockForms; DIRECTIONS]>,
    segments_per_interval: usize,
    input: InputTable,
    /// Sampled law: `pulse[d][h]` bounds the response along `d`, at any time
    /// at least `h` holds after the sample that ends a late window, to an
    /// input of size at most 1 on that window (non-increasing in `h`).
    pulse: [Vec<f64>; DIRECTIONS],
    clock: Clock,
    dt: f64,
    sample_time: f64,
    steps: usize,
}

/// The error-dynamics reachable sets of every joint over a uniform time grid.
#[derive(Clone, Debug)]
pub struct ErrorReach {
    /// Time step `δ`, s.
    pub dt: f64,
    /// The drive's sample time `T_s`, s (0: continuous law).
    pub sample_time: f64,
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

impl InitialError {
    /// The box as a point centre `m` and radii `r` (the centre enclosure's
    /// radius joins the box radius).
    pub fn as_box(&self) -> ([f64; ERR_DIM], [f64; ERR_DIM]) {
        let mut m = [0.0; ERR_DIM];
        let mut r = self.radius;
        for i in 0..ERR_DIM {
            let (c, rad) = self.center[i].mid_rad();
            m[i] = c;
            if rad > 0.0 {
                r[i] = (Interval::point(r[i]) + Interval::point(rad)).hi();
            }
        }
        (m, r)
    }
}

/// Bounds of one joint over one time interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorInterval {
    /// `e = q_des − q`, rad.
    pub e: Interval,
    /// `ė`, rad/s.
    pub ed: Interval,
    /// `Kp e + Kv ė + Ki ∫e` (= `ν − q̈_des` of the continuous law), rad/s².
    pub feedback: Interval,
}

impl ErrorInterval {
    /// All zero.
    pub const ZERO: ErrorInterval = ErrorInterval {
        e: Interval::ZERO,
        ed: Interval::ZERO,
        feedback: Interval::ZERO,
    };

    /// The bound of direction `d` (0: `e`, 1: `ė`, 2: feedback).
    pub fn get(&self, d: usize) -> Interval {
        match d {
            0 => self.e,
            1 => self.ed,
            _ => self.feedback,
        }
    }

    /// Every bound inflated by `by[d]` (≥ 0) on both sides.
    pub fn inflate(&self, by: [f64; DIRECTIONS]) -> ErrorInterval {
        ErrorInterval {
            e: self.e.inflate(by[0]),
            ed: self.ed.inflate(by[1]),
            feedback: self.feedback.inflate(by[2]),
        }
    }

    /// The hull with `o`.
    pub fn hull(&self, o: &ErrorInterval) -> ErrorInterval {
        ErrorInterval {
            e: self.e.hull(o.e),
            ed: self.ed.hull(o.ed),
            feedback: self.feedback.hull(o.feedback),
        }
    }
}

/// A disturbance bound `W₁` before the time `split` and `W₂ ≥ W₁` from it
/// on (one phase: `split = ∞`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputPhases {
    /// `W₁`, rad/s².
    pub before: f64,
    /// `W₂ ≥ W₁`, rad/s².
    pub after: f64,
    /// When the second phase starts, s after `t_k`.
    pub split: f64,
}

impl InputPhases {
    /// One bound `w` (rad/s²) throughout.
    pub fn constant(w: f64) -> Self {
        InputPhases {
            before: w,
            after: w,
            split: f64::INFINITY,
        }
    }
}

/// Why the reachable-set tables could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReachError {
    /// The Taylor enclosure failed.
    #[error(transparent)]
    Expm(#[from] ExpmError),
    /// Gains lists disagree with the number of joints.
    #[error("{what}: expected {expected} values, got {got}")]
    Length {
        /// Which list.
        what: &'static str,
        /// Joints.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// The sample time is negative or not finite.
    #[error("sample time must be finite and >= 0 s, got {value}")]
    BadSampleTime {
        /// The value, s.
        value: f64,
    },
    /// Neither the time step nor the sample time is a whole multiple of the other.
    #[error(
        "the time step {dt} s and the sample time {sample_time} s must be commensurate \
         (one a whole multiple of the other)"
    )]
    NotCommensurate {
        /// Time step, s.
        dt: f64,
        /// Sample time, s.
        sample_time: f64,
    },
    /// The grid is empty.
    #[error("the time grid needs at least one step")]
    NoSteps,
}

fn l1(v: &IVec3) -> Interval {
    v.iter().map(|x| Interval::point(x.mag())).sum()
}

fn directions(kp: f64, kv: f64, ki: f64) -> [IVec3; DIRECTIONS] {
    [
        Vec3::new(0.0, 1.0, 0.0).map(Interval::point),
        Vec3::new(0.0, 0.0, 1.0).map(Interval::point),
        Vec3::new(ki, kp, kv).map(Interval::point),
    ]
}

/// `c(τ) = (τ³/6, τ²/2, τ)`, rounded up: the one-hold input set for `|u| ≤ 1`
/// over `[0, τ]` lies in `box(c(τ))`.
fn input_box(tau: f64) -> [f64; ERR_DIM] {
    let t = Interval::point(tau);
    [
        (t * t * t / Interval::point(6.0)).hi(),
        (t * t / Interval::point(2.0)).hi(),
        tau,
    ]
}

/// The hold transition `M(τ) = e^{A₀τ} − γ(τ)kᵀ` as polynomial coefficients
/// per entry: `coef[r][c][p]` of `τ^p`.
fn hold_polynomials(kp: f64, kv: f64, ki: f64) -> [[[f64; 4]; ERR_DIM]; ERR_DIM] {
    let k = [ki, kp, kv];
    // e^{A₀τ} = [[1, τ, τ²/2], [0, 1, τ], [0, 0, 1]]; γ = (τ³/6, τ²/2, τ)
    let mut c = [[[0.0; 4]; ERR_DIM]; ERR_DIM];
    for r in 0..ERR_DIM {
        c[r][r][0] = 1.0;
    }
    c[0][1][1] = 1.0;
    c[0][2][2] = 0.5;
    c[1][2][1] = 1.0;
    // − γ_r(τ) k_c: γ_0 = τ³/6, γ_1 = τ²/2, γ_2 = τ (the coefficients are exact
    // only for the τ term; 1/6 and 1/2 are handled as intervals below)
    for col in 0..ERR_DIM {
        c[0][col][3] -= k[col]; // × 1/6
        c[1][col][2] -= k[col]; // × 1/2
        c[2][col][1] -= k[col];
    }
    c
}

/// The divisor of coefficient `p` in row `r` of [`hold_polynomials`] (the
/// `1/6`, `1/2` of `γ` and of `e^{A₀τ}` kept exact).
fn hold_divisor(r: usize, p: usize) -> f64 {
    match (r, p) {
        (0, 3) => 6.0,
        (0, 2) | (1, 2) => 2.0,
        _ => 1.0,
    }
}

/// `M(τ)` enclosed at the point `τ`.
fn hold_at(poly: &[[[f64; 4]; ERR_DIM]; ERR_DIM], tau: f64) -> IMat3 {
    let t = Interval::point(tau);
    IMat3::from_fn(|r, c| {
        let mut acc = Interval::ZERO;
        let mut pw = Interval::ONE;
        for p in 0..4 {
            if poly[r][c][p] != 0.0 {
                acc += Interval::point(poly[r][c][p]) * pw / Interval::point(hold_divisor(r, p));
            }
            pw *= t;
        }
        acc
    })
}

/// Encloses `M(τ) − [(1−λ)M(τa) + λM(τb)]` over `τ ∈ [τa, τb]`, `λ = (τ−τa)/(τb−τa)`:
/// for `τ^p` (convex on `τ ≥ 0` for `p ≥ 2`) the chord error lies in
/// `[−(τb−τa)² p(p−1) τb^{p−2} / 8, 0]`; terms of degree ≤ 1 have none.
fn hold_chord_error(poly: &[[[f64; 4]; ERR_DIM]; ERR_DIM], ta: f64, tb: f64) -> IMat3 {
    let w = Interval::point(tb) - Interval::point(ta);
    let w2 = (w * w).hi();
    IMat3::from_fn(|r, c| {
        let mut acc = Interval::ZERO;
        for p in 2..4 {
            let coef = poly[r][c][p];
            if coef == 0.0 {
                continue;
            }
            let pp = (p * (p - 1)) as f64;
            let tpow = if p == 2 {
                Interval::ONE
            } else {
                Interval::point(tb)
            };
            let bound = Interval::point(w2) * Interval::point(pp) * tpow / Interval::point(8.0);
            let scaled = Interval::point(coef) / Interval::point(hold_divisor(r, p));
            acc += scaled * Interval::new(-bound.hi(), 0.0).expect("bound >= 0");
        }
        acc
    })
}

impl JointErrorReach {
    fn new(
        kp: f64,
        kv: f64,
        ki: f64,
        dt: f64,
        steps: usize,
        sample_time: f64,
    ) -> Result<Self, ReachError> {
        if sample_time == 0.0 {
            Self::continuous(kp, kv, ki, dt, steps)
        } else {
            Self::sampled(kp, kv, ki, dt, steps, sample_time)
        }
    }

    /// The continuous law: Taylor enclosures of `e^{Aδ}` (CORA 'standard').
    fn continuous(kp: f64, kv: f64, ki: f64, dt: f64, steps: usize) -> Result<Self, ReachError> {
        let a = SMatrix::<f64, ERR_DIM, ERR_DIM>::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -ki, -kp, -kv);
        let b = Vec3::new(0.0, 0.0, 1.0);
        let taylor = Taylor::new(&a, &b, dt)?;
        let dirs = directions(kp, kv, ki);
        // one-step input set P(δ) = ⊕ᵢ gᵢ·[−1, 1] ⊕ box(ρ_u): its support along v
        let input_support = |v: &IVec3| -> Interval {
            let mut h = Interval::ZERO;
            for g in &taylor.input_terms {
                h += Interval::point(v.dot(g).mag());
            }
            h + l1(v) * Interval::point(taylor.input_remainder)
        };
        let mut phi = IMat3::identity();
        let mut input_acc = [Interval::ZERO; DIRECTIONS];
        let mut acc = Vec::with_capacity(steps);
        let mut segments = Vec::with_capacity(steps);
        for _ in 0..steps {
            let next = phi * taylor.phi;
            let fphi = taylor.correction * phi;
            let forms: [Forms; DIRECTIONS] = std::array::from_fn(|k| {
                let d = &dirs[k];
                let a0 = phi.transpose() * d;
                input_acc[k] += input_support(&a0); // lag = current step: Φ_kᵀ d
                Forms::new(&a0, &(next.transpose() * d), &(fphi.transpose() * d))
            });
            acc.push(input_acc);
            segments.push(forms);
            phi = next;
        }
        let input_gain = std::array::from_fn(|d| input_acc[d].hi());
        Ok(Self::finish(
            kp,
            kv,
            ki,
            segments,
            1,
            InputTable::Continuous { acc },
            input_gain,
            std::array::from_fn(|_| vec![0.0]),
            Clock::Continuous,
            dt,
            0.0,
            steps,
        ))
    }

    /// The sampled law: the exact hold transition `M(τ)`.
    fn sampled(
        kp: f64,
        kv: f64,
        ki: f64,
        dt: f64,
        steps: usize,
        ts: f64,
    ) -> Result<Self, ReachError> {
        let whole = |a: f64, b: f64| -> Option<usize> {
            let m = (a / b).round();
            (m >= 1.0 && (m * b - a).abs() <= 1e-9 * a).then_some(m as usize)
        };
        let clock = if ts >= dt {
            whole(ts, dt).map(|m| Clock::Fine { m })
        } else {
            whole(dt, ts).map(|m| Clock::Coarse { m })
        }
        .ok_or(ReachError::NotCommensurate {
            dt,
            sample_time: ts,
        })?;
        // position classes within a hold: [τa, τb] and their count per hold
        let (classes, spi, holds): (Vec<(f64, f64)>, usize, usize) = match clock {
            Clock::Fine { m } => (
                (0..m)
                    .map(|p| {
                        let ta = if p == 0 {
                            0.0
                        } else {
                            (Interval::point(p as f64) * Interval::point(dt)).lo()
                        };
                        let tb = if p + 1 == m {
                            ts
                        } else {
                            (Interval::point((p + 1) as f64) * Interval::point(dt)).hi()
                        };
                        (ta, tb)
                    })
                    .collect(),
                1,
                steps.div_ceil(m),
            ),
            Clock::Coarse { m } => (vec![(0.0, ts)], m, steps * m),
            Clock::Continuous => unreachable!("sampled"),
        };
        let poly = hold_polynomials(kp, kv, ki);
        let class_mats: Vec<(IMat3, IMat3, IMat3)> = classes
            .iter()
            .map(|&(ta, tb)| {
                (
                    hold_at(&poly, ta),
                    hold_at(&poly, tb),
                    hold_chord_error(&poly, ta, tb),
                )
            })
            .collect();
        // the class ends: M(τ_p), p = 0 ..= classes (shared by neighbours)
        let mut boundaries: Vec<IMat3> = class_mats.iter().map(|c| c.0).collect();
        boundaries.push(class_mats.last().expect("a class").1);
        let psi = hold_at(&poly, ts);
        let dirs = directions(kp, kv, ki);
        let cs = input_box(ts);
        let weighted = |v: &IVec3, c: &[f64; ERR_DIM]| -> Interval {
            (0..ERR_DIM)
                .map(|i| Interval::point(v[i].mag()) * Interval::point(c[i]))
                .sum()
        };
        let zero = vec![[Interval::ZERO; DIRECTIONS]];
        let mut ends: Vec<Vec<[Interval; DIRECTIONS]>> = vec![zero.clone(); boundaries.len()];
        let mut chord: Vec<Vec<[Interval; DIRECTIONS]>> = vec![zero; classes.len()];
        let mut power = IMat3::identity(); // Ψ^h
        let mut segments = Vec::with_capacity(steps * spi);
        let mut pulse: [Vec<f64>; DIRECTIONS] = Default::default();
        // lag sums of the one-hold input set's support along (M Ψ^lag)ᵀ d
        let push = |acc: &mut Vec<[Interval; DIRECTIONS]>, m: &IMat3| {
            let last = *acc.last().expect("starts with zero");
            let next: [Interval; DIRECTIONS] =
                std::array::from_fn(|k| last[k] + weighted(&(m.transpose() * dirs[k]), &cs));
            acc.push(next);
        };
        for _ in 0..holds {
            for (b, acc) in boundaries.iter().zip(ends.iter_mut()) {
                push(acc, &(b * power));
            }
            let mut hold_peak = [0.0f64; DIRECTIONS];
            for (p, (ma, mb, dev)) in class_mats.iter().enumerate() {
                let (a_m, b_m, d_m) = (ma * power, mb * power, dev * power);
                push(&mut chord[p], &d_m);
                let forms: [Forms; DIRECTIONS] = std::array::from_fn(|k| {
                    let d = &dirs[k];
                    Forms::new(
                        &(a_m.transpose() * d),
                        &(b_m.transpose() * d),
                        &(d_m.transpose() * d),
                    )
                });
                for (k, f) in forms.iter().enumerate() {
                    let peak = f.peak();
                    let v = (0..ERR_DIM)
                        .map(|i| Interval::point(peak[i]) * Interval::point(cs[i]))
                        .sum::<Interval>()
                        .hi();
                    hold_peak[k] = hold_peak[k].max(v);
                }
                if segments.len() < steps * spi {
                    segments.push(forms);
                }
            }
            for k in 0..DIRECTIONS {
                pulse[k].push(hold_peak[k]);
            }
            power *= psi;
        }
        for p in pulse.iter_mut() {
            for h in (0..p.len().saturating_sub(1)).rev() {
                p[h] = p[h].max(p[h + 1]);
            }
        }
        let tail: Vec<[f64; DIRECTIONS]> = classes
            .iter()
            .map(|&(_, tb)| {
                let c = input_box(tb);
                std::array::from_fn(|k| weighted(&dirs[k], &c).hi())
            })
            .collect();
        let table = InputTable::Sampled { ends, chord, tail };
        let input_gain = std::array::from_fn(|k| {
            (0..classes.len())
                .map(|p| table.sampled_support(p, holds, k, &InputPhases::constant(1.0), ts))
                .fold(0.0, f64::max)
        });
        Ok(Self::finish(
            kp, kv, ki, segments, spi, table, input_gain, pulse, clock, dt, ts, steps,
        ))
    }

    /// Derives the gains from the segments and assembles the tables.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        kp: f64,
        kv: f64,
        ki: f64,
        segments: Vec<[Forms; DIRECTIONS]>,
        segments_per_interval: usize,
        input: InputTable,
        input_gain: [f64; DIRECTIONS],
        pulse: [Vec<f64>; DIRECTIONS],
        clock: Clock,
        dt: f64,
        sample_time: f64,
        steps: usize,
    ) -> Self {
        // a jump of the error state inside a hold moves open-loop until the
        // next sample: |e^{A₀σ}Δ|∞ ≤ (1 + σ + σ²/2)|Δ|∞, σ ≤ T_s
        let ts = Interval::point(sample_time);
        let open_loop = (Interval::ONE + ts + ts * ts * Interval::point(0.5)).hi();
        let mut state_gain = [[0.0f64; ERR_DIM]; DIRECTIONS];
        let mut jump_gain = [0.0f64; DIRECTIONS];
        for seg in &segments {
            for (k, f) in seg.iter().enumerate() {
                let peak = f.peak();
                let mut sum = Interval::ZERO;
                for i in 0..ERR_DIM {
                    state_gain[k][i] = state_gain[k][i].max(peak[i]);
                    sum += Interval::point(peak[i]);
                }
                jump_gain[k] = jump_gain[k].max((sum * Interval::point(open_loop)).hi());
            }
        }
        let blocks = Self::block_forms(&segments, segments_per_interval, steps);
        JointErrorReach {
            kp,
            kv,
            ki,
            jump_gain,
            state_gain,
            input_gain,
            segments,
            blocks,
            segments_per_interval,
            input,
            pulse,
            clock,
            dt,
            sample_time,
            steps,
        }
    }

    /// The hull forms of every block of [`HOM_BLOCK`] intervals. A block's
    /// intervals read the segment-start forms `a0` of their segments and of
    /// the segment after the block (or the last `a1`), the ends `a1` and the
    /// deviations `af`; the hull holds all of them.
    fn block_forms(
        segments: &[[Forms; DIRECTIONS]],
        spi: usize,
        steps: usize,
    ) -> Vec<[BlockForms; DIRECTIONS]> {
        (0..steps.div_ceil(HOM_BLOCK))
            .map(|b| {
                let g0 = b * HOM_BLOCK * spi;
                let g1 = ((b + 1) * HOM_BLOCK).min(steps) * spi;
                std::array::from_fn(|d| {
                    let ends = segments[g0..g1]
                        .iter()
                        .flat_map(|f| [&f[d].a0, &f[d].a1])
                        .chain(segments.get(g1).map(|f| &f[d].a0));
                    BlockForms {
                        a: SupportForm::hull(ends),
                        af: SupportForm::hull(segments[g0..g1].iter().map(|f| &f[d].af)),
                    }
                })
            })
            .collect()
    }

    /// Homogeneous bounds over the whole block `b` of [`HOM_BLOCK`]
    /// intervals (`b·HOM_BLOCK ..`, the last block possibly shorter): one
    /// pair of box supports per direction instead of two per interval. They
    /// hold the hull of [`JointErrorReach::homogeneous`] over the block's
    /// intervals, looser by how much the transition changes within it.
    pub fn homogeneous_block(&self, x0: &InitialError, b: usize) -> ErrorInterval {
        let (m, r) = x0.as_box();
        let blk = &self.blocks[b];
        let iv = |d: usize| {
            let (ha, la) = blk[d].a.box_support(&m, &r);
            let (hf, lf) = blk[d].af.box_support(&m, &r);
            Interval::new(round_down(la + lf), round_up(ha + hf)).unwrap_or(Interval::ENTIRE)
        };
        ErrorInterval {
            e: iv(0),
            ed: iv(1),
            feedback: iv(2),
        }
    }

    /// Number of blocks of [`HOM_BLOCK`] intervals.
    pub fn blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Homogeneous bounds (the response to the initial box alone, no input)
    /// of `e`, `ė` and the feedback over the consecutive intervals
    /// `k .. k + out.len()` (the supports at segment ends are shared by
    /// neighbours).
    pub fn homogeneous(&self, x0: &InitialError, k: usize, out: &mut [ErrorInterval]) {
        let (m, r) = x0.as_box();
        let spi = self.segments_per_interval;
        // supports at segment boundaries: a0 of segment g = a1 of g − 1
        let point = |g: usize, dir: usize| -> (f64, f64) {
            if g < self.segments.len() {
                self.segments[g][dir].a0.box_support(&m, &r)
            } else {
                self.segments[g - 1][dir].a1.box_support(&m, &r)
            }
        };
        let mut g = k * spi;
        let mut prev: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(g, d));
        for slot in out.iter_mut() {
            let mut hi = [f64::NEG_INFINITY; DIRECTIONS];
            let mut lo = [f64::INFINITY; DIRECTIONS];
            for _ in 0..spi {
                let seg = &self.segments[g];
                let next: [(f64, f64); DIRECTIONS] = std::array::from_fn(|d| point(g + 1, d));
                for d in 0..DIRECTIONS {
                    let (h0, l0) = prev[d];
                    let (h1, l1) = next[d];
                    let (hf, lf) = seg[d].af.box_support(&m, &r);
                    hi[d] = hi[d].max(round_up(h0.max(h1) + hf));
                    lo[d] = lo[d].min(round_down(l0.min(l1) + lf));
                }
                prev = next;
                g += 1;
            }
            let iv = |d: usize| Interval::new(lo[d], hi[d]).unwrap_or(Interval::ENTIRE);
            *slot = ErrorInterval {
                e: iv(0),
                ed: iv(1),
                feedback: iv(2),
            };
        }
    }

    /// Upper bound of the input part's support along direction `d` over
    /// interval `k` for the phased bound `w` (`w.after ≥ w.before`).
    pub fn input(&self, k: usize, d: usize, w: &InputPhases) -> f64 {
        let p = Interval::point;
        match &self.input {
            InputTable::Continuous { acc } => {
                let u = |j: usize| acc[j.min(acc.len() - 1)][d];
                let split = (w.split / self.dt).floor();
                // a NaN split (never produced) counts as "no second phase"
                if split.is_nan() || split < 0.0 || (k as f64) < split {
                    return (u(k) * p(w.before)).hi();
                }
                // lags 0 ..= k − split act in the second phase, the rest in the first
                let late = u(k - split as usize);
                let early = p((u(k) - late).hi().max(0.0));
                (late * p(w.after) + early * p(w.before)).hi()
            }
            InputTable::Sampled { .. } => {
                let (class, hold) = match self.clock {
                    Clock::Fine { m } => (k % m, k / m),
                    Clock::Coarse { m } => (0, k * m + m - 1),
                    Clock::Continuous => unreachable!("sampled table"),
                };
                self.input
                    .sampled_support(class, hold, d, w, self.sample_time)
            }
        }
    }

    /// Upper bound of the response along `d`, at any time from `t0` on (s),
    /// to an input of size at most 1 on a window of one sample time that a
    /// join at `t_join ≤ t0` (s, its latest possible time) opens (0 without
    /// sampling): the window ends at the next sample, at most `T_s` later.
    pub fn pulse(&self, t0: f64, t_join: f64, d: usize) -> f64 {
        if self.clock == Clock::Continuous {
            return 0.0;
        }
        let p = &self.pulse[d];
        let holds = ((t0 - t_join).max(0.0) / self.sample_time * (1.0 - 1e-12)).floor() - 1.0;
        let h = if holds > 0.0 { holds as usize } else { 0 };
        p[h.min(p.len() - 1)]
    }

    /// The pulse bound at its peak (any time).
    pub fn pulse_peak(&self, d: usize) -> f64 {
        self.pulse[d][0]
    }

    /// The homogeneous bound of each direction over the whole horizon for the
    /// initial box `x0` (`Σ_i gain[d][i] (|m_i| + r_i)`).
    pub fn state_bound(&self, x0: &InitialError) -> [f64; DIRECTIONS] {
        let (m, r) = x0.as_box();
        std::array::from_fn(|d| {
            (0..ERR_DIM)
                .map(|i| {
                    Interval::point(self.state_gain[d][i])
                        * (Interval::point(m[i].abs()) + Interval::point(r[i]))
                })
                .sum::<Interval>()
                .hi()
        })
    }

    /// Number of precomputed intervals.
    pub fn len(&self) -> usize {
        self.steps
    }

    /// Whether no interval is precomputed.
    pub fn is_empty(&self) -> bool {
        self.steps == 0
    }
}

impl ErrorReach {
    /// Precomputes the tables for gains `kp, kv, ki` (per joint; `ki = 0` for
    /// PD), step `dt` (s), `steps` intervals and the drive's sample time
    /// `sample_time` (s; 0 for a continuous law, otherwise a whole multiple
    /// or divisor of `dt`).
    pub fn new(
        kp: &[f64],
        kv: &[f64],
        ki: &[f64],
        dt: f64,
        steps: usize,
        sample_time: f64,
    ) -> Result<Self, ReachError> {
        let n = kp.len();
        for (what, v) in [("kv", kv), ("ki", ki)] {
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
        if !(sample_time.is_finite() && sample_time >= 0.0) {
            return Err(ReachError::BadSampleTime { value: sample_time });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ReachError::Expm(ExpmError::BadStep { dt }));
        }
        let joints = (0..n)
            .map(|j| JointErrorReach::new(kp[j], kv[j], ki[j], dt, steps, sample_time))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ErrorReach {
            dt,
            sample_time,
            steps,
            joints,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simulates one joint's error system (RK4, 25 µs) with a disturbance
    /// `u(t)`: continuous (`ts = 0`, `ë = −kᵀx − u`) or sampled every `ts`
    /// with the feedback held (`ë = −kᵀx(s_i) − u`). Returns samples
    /// `(t, e, ė, feedback)`.
    fn simulate(
        j: &JointErrorReach,
        ts: f64,
        x0: [f64; 3],
        u: impl Fn(f64) -> f64,
        t_end: f64,
    ) -> Vec<(f64, f64, f64, f64)> {
        let h: f64 = 2.5e-5;
        let fb = |x: &[f64; 3]| j.ki * x[0] + j.kp * x[1] + j.kv * x[2];
        let mut x = x0;
        let mut held = fb(&x);
        let mut next_sample = ts;
        let mut t = 0.0;
        let mut out = vec![(0.0, x[1], x[2], fb(&x))];
        while t < t_end - 1e-12 {
            let step = if ts > 0.0 { h.min(next_sample - t) } else { h };
            let law = |x: &[f64; 3]| if ts > 0.0 { held } else { fb(x) };
            let f = |s: f64, x: [f64; 3]| -> [f64; 3] { [x[1], x[2], -law(&x) - u(s)] };
            let add = |a: [f64; 3], b: [f64; 3], s: f64| {
                [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
            };
            // stages inside the step (the input may switch at its ends)
            let (ta, tb) = (t + step * 1e-9, t + step * (1.0 - 1e-9));
            let k1 = f(ta, x);
            let k2 = f(t + step / 2.0, add(x, k1, step / 2.0));
            let k3 = f(t + step / 2.0, add(x, k2, step / 2.0));
            let k4 = f(tb, add(x, k3, step));
            for i in 0..3 {
                x[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += step;
            if ts > 0.0 && t >= next_sample - 1e-12 {
                held = fb(&x);
                next_sample += ts;
            }
            out.push((t, x[1], x[2], fb(&x)));
        }
        out
    }

    /// The full bounds of every interval: homogeneous part plus the input
    /// part for the phased bound `w`.
    fn bounds(
        j: &JointErrorReach,
        init: &InitialError,
        w: &InputPhases,
        steps: usize,
    ) -> Vec<ErrorInterval> {
        let mut hom = vec![ErrorInterval::ZERO; steps];
        j.homogeneous(init, 0, &mut hom);
        hom.iter()
            .enumerate()
            .map(|(k, h)| h.inflate(std::array::from_fn(|d| j.input(k, d, w))))
            .collect()
    }

    /// Every sample lies in the bounds of the intervals holding its time
    /// (both, at a grid point).
    fn assert_inside(b: &[ErrorInterval], dt: f64, samples: &[(f64, f64, f64, f64)], what: &str) {
        let slack = 1e-9; // the RK4 reference is not exact
        for &(t, e, ed, fb) in samples {
            let k = ((t / dt) as usize).min(b.len() - 1);
            let mut ks = vec![k];
            if k > 0 && (t - k as f64 * dt).abs() < 1e-12 {
                ks.push(k - 1);
            }
            let ok = ks.iter().any(|&k| {
                b[k].e.inflate(slack).contains(e)
                    && b[k].ed.inflate(slack).contains(ed)
                    && b[k].feedback.inflate(slack).contains(fb)
            });
            assert!(
                ok,
                "{what}: t={t}: (e, ė, fb) = ({e}, {ed}, {fb}) ∉ {:?}",
                b[k]
            );
        }
    }

    /// Disturbances up to `w`: zero, constant ±W, switching, bang-bang.
    fn disturbances(w: f64) -> Vec<Box<dyn Fn(f64) -> f64>> {
        vec![
            Box::new(|_| 0.0),
            Box::new(move |_| w),
            Box::new(move |_| -w),
            Box::new(move |t| if (t / 0.0013) as i64 % 2 == 0 { w } else { -w }),
            Box::new(move |t| if t < 0.05 { -w } else { w }),
        ]
    }

    fn check(reach: &ErrorReach, x0c: [f64; 3], r: [f64; 3], w_max: f64) {
        let j = &reach.joints[0];
        let init = InitialError {
            center: x0c.map(Interval::point),
            radius: r,
        };
        let b = bounds(j, &init, &InputPhases::constant(w_max), reach.steps);
        let t_end = reach.dt * reach.steps as f64;
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for u in disturbances(w_max) {
                    let x0 = [x0c[0], x0c[1] + sx * r[1], x0c[2] + sy * r[2]];
                    let samples = simulate(j, reach.sample_time, x0, &u, t_end);
                    assert_inside(&b, reach.dt, &samples, "sets");
                }
            }
        }
        // and the bounds are not absurdly loose: the width of e after 0.2 s
        let k = (0.2 / reach.dt) as usize;
        assert!(b[k].e.width() < 0.1, "{:?}", b[k].e);
    }

    /// The clocks tried: continuous, samples on the grid, finer, coarser.
    const CLOCKS: [(f64, f64); 4] = [(4e-3, 0.0), (4e-3, 4e-3), (4e-3, 1e-3), (1e-3, 4e-3)];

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

    /// The float sampled input supports contain the outward-rounded interval
    /// evaluation of the same formula and are as tight to rounding: PD and
    /// PID gains, fine and coarse clocks, every class, hold and direction,
    /// one and two phases (the split before, inside and after the horizon).
    #[test]
    fn sampled_input_supports_agree_with_intervals() {
        let cases = [
            (&[5.0][..], &[60.0][..], &[0.0][..], 1e-3, 4e-3),
            (&[400.0], &[20.0], &[0.0], 4e-3, 4e-3),
            (&[100.0], &[20.0], &[50.0], 2e-3, 4e-3),
            (&[100.0], &[20.0], &[50.0], 8e-3, 4e-3),
        ];
        let mut checked = 0;
        for (kp, kv, ki, dt, ts) in cases {
            let reach = ErrorReach::new(kp, kv, ki, dt, 200, ts).unwrap();
            let jr = &reach.joints[0];
            let InputTable::Sampled { ends, .. } = &jr.input else {
                panic!("a sampled table for T_s = {ts}");
            };
            let holds = ends[0].len() + 3;
            for w in [
                InputPhases::constant(0.7),
                InputPhases::constant(0.0),
                InputPhases {
                    before: 0.3,
                    after: 2.5,
                    split: 0.0,
                },
                InputPhases {
                    before: 0.3,
                    after: 2.5,
                    split: 0.013,
                },
                InputPhases {
                    before: 1.0,
                    after: 40.0,
                    split: 0.1,
                },
                InputPhases {
                    before: 1.0,
                    after: 40.0,
                    split: 10.0,
                },
            ] {
                for p in 0..ends.len() - 1 {
                    for h in 0..holds {
                        for d in 0..DIRECTIONS {
                            let f = jr.input.sampled_support(p, h, d, &w, ts);
                            let i = jr.input.sampled_support_intervals(p, h, d, &w, ts);
                            assert!(
                                i <= f && f <= i * (1.0 + 1e-13) + 1e-150,
                                "class {p} hold {h} dir {d} {w:?}: float {f} vs intervals {i}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn pd_error_sets_contain_simulated_errors() {
        for (dt, ts) in CLOCKS {
            let steps = (0.4 / dt) as usize;
            let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
            check(&reach, [0.0, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 0.5);
            // stiffer gains, complex poles
            let reach = ErrorReach::new(&[400.0], &[20.0], &[0.0], dt, steps, ts).unwrap();
            check(&reach, [0.0, -1e-3, 0.05], [0.0, 1e-5, 1e-4], 2.0);
        }
    }

    #[test]
    fn pid_error_sets_contain_simulated_errors() {
        for (dt, ts) in CLOCKS {
            let steps = (0.4 / dt) as usize;
            let reach = ErrorReach::new(&[100.0], &[20.0], &[50.0], dt, steps, ts).unwrap();
            check(&reach, [1e-3, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 1.0);
        }
    }

    /// The sampled sets are not the continuous ones: holding the feedback
    /// lets the error run further between samples.
    #[test]
    fn sampling_widens_the_sets_only_a_little_for_small_gains() {
        let cont = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 100, 0.0).unwrap();
        let samp = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 100, 4e-3).unwrap();
        let init = InitialError {
            center: [0.0, 1e-3, -0.02].map(Interval::point),
            radius: [0.0, 1e-5, 1e-4],
        };
        let bc = bounds(&cont.joints[0], &init, &InputPhases::constant(0.1), 100);
        let bs = bounds(&samp.joints[0], &init, &InputPhases::constant(0.1), 100);
        // ė decays a little later sampled; never more than twice as wide
        for k in [1, 5, 20, 99] {
            assert!(bs[k].ed.width() <= 2.0 * bc[k].ed.width() + 1e-6, "k={k}");
        }
    }

    #[test]
    fn without_disturbance_and_uncertainty_the_sets_are_thin() {
        for (dt, ts) in CLOCKS {
            let steps = (0.2 / dt) as usize;
            let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
            let init = InitialError {
                center: [0.0, 1e-3, 0.0].map(Interval::point),
                radius: [0.0; 3],
            };
            let b = bounds(&reach.joints[0], &init, &InputPhases::constant(0.0), steps)[steps / 5];
            // e moves by at most |ė|·δ over an interval, ė is O(e·Kp·δ)
            assert!(b.e.width() < 1e-5, "{:?}", b.e);
            assert!(b.e.contains(1e-3 * 0.99) || b.e.lo() < 1e-3);
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, -1.0),
            Err(ReachError::BadSampleTime { .. })
        ));
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, 3e-3),
            Err(ReachError::NotCommensurate { .. })
        ));
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 0, 0.0),
            Err(ReachError::NoSteps)
        ));
        assert!(matches!(
            ErrorReach::new(&[5.0], &[60.0, 1.0], &[0.0], 4e-3, 10, 0.0),
            Err(ReachError::Length { .. })
        ));
    }

    /// Two phases: the bound `W₁` before the split and `W₂ ≥ W₁` after
    /// contain a disturbance that switches from one to the other there, and
    /// are tighter than the larger bound throughout.
    #[test]
    fn phased_bounds_contain_a_switching_disturbance() {
        for (dt, ts) in CLOCKS {
            let steps = (0.6 / dt) as usize;
            let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
            let j = &reach.joints[0];
            let init = InitialError {
                center: [0.0, 1e-3, -2e-3].map(Interval::point),
                radius: [0.0, 1e-5, 1e-4],
            };
            let split = 0.1606;
            let (w1, w2) = (0.2, 1.0);
            let phases = InputPhases {
                before: w1,
                after: w2,
                split,
            };
            let b = bounds(j, &init, &phases, steps);
            for sign in [-1.0, 1.0] {
                for flip in [false, true] {
                    let u = move |t: f64| {
                        let s = if flip && (t / 0.011) as i64 % 2 == 1 {
                            -sign
                        } else {
                            sign
                        };
                        s * if t < split { w1 } else { w2 }
                    };
                    for corner in [[-1.0, -1.0], [1.0, 1.0], [1.0, -1.0]] {
                        let x0 = [0.0, 1e-3 + corner[0] * 1e-5, -2e-3 + corner[1] * 1e-4];
                        let samples = simulate(j, ts, x0, u, 0.6);
                        assert_inside(&b, dt, &samples, "phases");
                    }
                }
            }
            let wide = bounds(j, &init, &InputPhases::constant(w2), steps);
            let k = (0.4 / dt) as usize;
            assert!(b[k].ed.width() < wide[k].ed.width(), "dt={dt} ts={ts}");
        }
    }

    /// The pulse bound holds the response to an input of size 1 on the
    /// window from a join (anywhere, not on the grid) to the next sample —
    /// or to the one after when a sample falls on the join and still sees
    /// the old piece — at every later time, and decays.
    #[test]
    fn pulse_bound_holds_a_late_window() {
        for (dt, ts) in CLOCKS.into_iter().filter(|c| c.1 > 0.0) {
            let steps = (0.5 / dt) as usize;
            let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
            let j = &reach.joints[0];
            for join in [0.0013, 0.0107, 0.05, 0.048] {
                // a join exactly on a sample (0.048) keeps the old piece for a whole hold
                let next = ((join / ts).floor() + 1.0) * ts;
                for sign in [-1.0f64, 1.0] {
                    let u = move |t: f64| if t >= join && t < next { sign } else { 0.0 };
                    for (t, e, ed, fb) in simulate(j, ts, [0.0; 3], u, 0.5) {
                        if t < join {
                            continue;
                        }
                        let bound = |d: usize| j.pulse(t, join, d) + 1e-12;
                        assert!(
                            e.abs() <= bound(0),
                            "dt={dt} ts={ts} join={join} t={t}: e={e} > {}",
                            bound(0)
                        );
                        assert!(
                            ed.abs() <= bound(1),
                            "dt={dt} ts={ts} join={join} t={t}: ė={ed}"
                        );
                        assert!(
                            fb.abs() <= bound(2),
                            "dt={dt} ts={ts} join={join} t={t}: fb={fb}"
                        );
                    }
                }
            }
            // the fast mode has decayed after 0.2 s: ė's bound is far below its peak
            assert!(
                j.pulse(0.25, 0.0, 1) < 0.01 * j.pulse_peak(1),
                "dt={dt} ts={ts}"
            );
        }
        let none = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, 0.0).unwrap();
        assert_eq!(none.joints[0].pulse(0.0, 0.0, 2), 0.0);
    }

    /// The horizon-wide gains bound every interval's bound.
    #[test]
    fn gains_bound_every_interval() {
        for (dt, ts) in CLOCKS {
            let steps = (1.0 / dt) as usize;
            let reach = ErrorReach::new(&[100.0], &[20.0], &[50.0], dt, steps, ts).unwrap();
            let j = &reach.joints[0];
            let init = InitialError {
                center: [1e-3, -2e-3, 0.01].map(Interval::point),
                radius: [0.0, 1e-5, 1e-4],
            };
            let sb = j.state_bound(&init);
            let b = bounds(j, &init, &InputPhases::constant(0.7), steps);
            for iv in &b {
                for d in 0..3 {
                    assert!(
                        iv.get(d).mag() <= sb[d] + 0.7 * j.input_gain[d] * (1.0 + 1e-12),
                        "dt={dt} ts={ts} d={d}"
                    );
                }
            }
        }
    }

    /// A block's bounds hold the hull of its intervals' bounds (every clock,
    /// PD and PID, boxes of every size and sign), and past the first
    /// blocks they are not much wider than that hull.
    #[test]
    fn block_bounds_hold_their_intervals() {
        let boxes = [
            ([0.0, 2e-3, -0.01], [0.0, 1e-4, 1e-3]),
            ([1e-3, -5e-2, 0.3], [1e-6, 1e-3, 0.02]),
            ([0.0, 0.0, 0.0], [0.0, 1e-6, 1e-5]),
        ];
        for (dt, ts) in CLOCKS {
            let steps = (1.0 / dt) as usize + 3; // a short last block
            for (kp, kv, ki) in [(5.0, 60.0, 0.0), (400.0, 20.0, 0.0), (100.0, 20.0, 50.0)] {
                let reach = ErrorReach::new(&[kp], &[kv], &[ki], dt, steps, ts).unwrap();
                let j = &reach.joints[0];
                assert_eq!(j.blocks(), steps.div_ceil(HOM_BLOCK));
                for (c, r) in boxes {
                    let init = InitialError {
                        center: c.map(Interval::point),
                        radius: r,
                    };
                    let mut hom = vec![ErrorInterval::ZERO; steps];
                    j.homogeneous(&init, 0, &mut hom);
                    for b in 0..j.blocks() {
                        let ks = b * HOM_BLOCK..((b + 1) * HOM_BLOCK).min(steps);
                        let exact = hom[ks.clone()]
                            .iter()
                            .skip(1)
                            .fold(hom[ks.start], |h, e| h.hull(e));
                        let blk = j.homogeneous_block(&init, b);
                        for d in 0..DIRECTIONS {
                            let (x, y) = (exact.get(d), blk.get(d));
                            let what = format!(
                                "dt={dt} ts={ts} k=({kp},{kv},{ki}) box={c:?} block {b} d={d}"
                            );
                            assert!(
                                y.lo() <= x.lo() && x.hi() <= y.hi(),
                                "{what}: {y:?} does not hold {x:?}"
                            );
                            // with the paper's gains (poles −0.08 and −60 /s) a
                            // block from 0.1 s on is at most 20 % (and 1e-12)
                            // wider than its intervals' hull; oscillating
                            // gains change more within a block
                            if kp == 5.0 && b as f64 * HOM_BLOCK as f64 * dt >= 0.1 {
                                assert!(
                                    y.width() <= 1.2 * x.width() + 1e-12,
                                    "{what}: {y:?} against {x:?}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}
