//! The public types of the error-dynamics sets: the precomputed tables of
//! one joint ([`JointErrorReach`]) and of every joint ([`ErrorReach`]), the
//! initial error box, the bounds of one interval in the three directions
//! `e`, `ė` and the feedback (`docs/maths.md` §1, "The three support
//! directions"), the two-phase disturbance bound (§2, "Two-phase `W`") and
//! why the tables could not be built.

use super::forms::{BlockForms, Forms};
use super::hold::Clock;
use super::input::InputTable;
use super::{DIRECTIONS, ERR_DIM};
use crate::interval::Interval;
use crate::reach::expm::ExpmError;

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
    pub(super) segments: Vec<[Forms; DIRECTIONS]>,
    /// Per block of [`HOM_BLOCK`](super::HOM_BLOCK) intervals, the hull of
    /// its segments' forms.
    pub(super) blocks: Vec<[BlockForms; DIRECTIONS]>,
    pub(super) segments_per_interval: usize,
    pub(super) input: InputTable,
    /// Sampled law: `pulse[d][h]` bounds the response along `d`, at any time
    /// at least `h` holds after the sample that ends a late window, to an
    /// input of size at most 1 on that window (non-increasing in `h`).
    pub(super) pulse: [Vec<f64>; DIRECTIONS],
    pub(super) clock: Clock,
    pub(super) dt: f64,
    pub(super) sample_time: f64,
    pub(super) steps: usize,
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
