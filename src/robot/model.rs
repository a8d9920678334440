//! The robot model: immutable, shared (`Arc`) by every computation.
//!
//! A serial arm of revolute joints in standard Denavit–Hartenberg form (frame
//! `i` is attached to link `i`; joint `i` rotates about `z_{i-1}`), with the
//! rigid-body parameters of each link, motor inertia and gear ratio (rotor
//! inertia enters the joint-space inertia as `Jm·G²` on the diagonal), optional
//! friction, joint / velocity / torque limits, the computed-torque controller
//! gains and model error `τ_ME` (paper eqs. 2–4), and the collision geometry of
//! each link (capsules: segments inflated by a radius, anywhere in the link frame). Built by [`crate::robot::RobotModel::from_toml_str`]
//! and friends, which validate every field.

use super::drive::{Measurement, TorqueFilter};
use crate::interval::Interval;

/// The link twist `α`, with the right angles that make `Rx(α)` a signed
/// permutation singled out: their products are exact and cost nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Twist {
    /// `α = 0`.
    Zero,
    /// `α = +90°`.
    PlusQuarter,
    /// `α = −90°`.
    MinusQuarter,
    /// `α = 180°`.
    Half,
    /// Any other angle (uses the enclosures `sin_alpha`, `cos_alpha`).
    General,
}

/// Denavit–Hartenberg parameters of one link (standard convention).
#[derive(Clone, Debug, PartialEq)]
pub struct Dh {
    /// Link offset along `z_{i-1}`, m.
    pub d: f64,
    /// Link length along `x_i`, m.
    pub a: f64,
    /// Link twist about `x_i`, rad.
    pub alpha: f64,
    /// Joint angle offset added to `q_i`, rad.
    pub offset: f64,
    /// Enclosure of `sin α` (exact for multiples of 90°).
    pub sin_alpha: Interval,
    /// Enclosure of `cos α` (exact for multiples of 90°).
    pub cos_alpha: Interval,
    /// `α` classified.
    pub twist: Twist,
    /// Enclosure of the origin of frame `i` seen from frame `i-1`'s origin,
    /// expressed in frame `i`: `p* = (a, d sin α, d cos α)`, m. Independent of `q`.
    pub pstar: [Interval; 3],
    /// `p*` when it is exactly representable (always for right-angle twists).
    pub pstar_point: Option<[f64; 3]>,
}

/// The motor and transmission of one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Motor {
    /// Rotor inertia `Jm`, kg·m² (motor side).
    pub inertia: f64,
    /// Gear ratio `G` (motor angle / joint angle); its sign is the direction.
    pub gear_ratio: f64,
    /// Viscous friction `B`, N·m·s/rad (motor side); joint torque `B·G²·q̇`.
    pub viscous: f64,
    /// Coulomb friction `(Tc+, Tc−)`, N·m (motor side), for positive and
    /// negative motor speed; joint torque `G·Tc(sign(G q̇))`.
    pub coulomb: [f64; 2],
}

/// Limits of one joint (the sets `Q_limits`, `V_limits`, `T_acceptable` of Def. 3).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest joint position, rad.
    pub q_min: f64,
    /// Highest joint position, rad.
    pub q_max: f64,
    /// Largest joint speed `|q̇|`, rad/s.
    pub qd_max: f64,
    /// Largest joint torque `|τ|`, N·m.
    pub tau_max: f64,
}

/// A capsule: the segment `a–b` inflated by `radius` (a ball swept along
/// it), m. As a collision body of a link (`Link::collision`) it is in the
/// link's frame and the link's volume is the union of its capsules; the
/// simulator also places capsules in the base frame (the true robot's links,
/// a person's body parts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// First end of the segment, m (the link's frame for a link's capsule).
    pub a: [f64; 3],
    /// Second end of the segment, m (in the same frame as `a`).
    pub b: [f64; 3],
    /// Radius, m.
    pub radius: f64,
}

/// One link of the arm with the joint that moves it.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Human-readable name.
    pub name: String,
    /// Kinematics.
    pub dh: Dh,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, link frame axes, kg·m² (symmetric).
    pub inertia: [[f64; 3]; 3],
    /// Motor and gear.
    pub motor: Motor,
    /// Limits.
    pub limits: JointLimits,
    /// Collision geometry: capsules in the link's frame whose union encloses
    /// the physical link (empty: the link has no body of its own).
    pub collision: Vec<Capsule>,
}

/// The computed-torque control law the low-level controller runs (paper Sec. III).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum ControlLaw {
    /// `ν = q̈_des + Kp e + Kv ė`.
    Pd,
    /// `ν = q̈_des + Kp e + Kv ė + Ki ∫e`.
    Pid,
}

/// The drive's controller: the law, its gains (diagonal), the model error
/// and the drive's timing and measurement (`docs/contract.md` "What the
/// drive must do").
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    /// PD or PID.
    pub law: ControlLaw,
    /// Position gains `Kp`, 1/s².
    pub kp: Vec<f64>,
    /// Velocity gains `Kv`, 1/s.
    pub kv: Vec<f64>,
    /// Integral gains `Ki`, 1/s³ (zeros for PD).
    pub ki: Vec<f64>,
    /// Model error `τ_ME`: the computed torque differs from the true one by at
    /// most this much per joint, N·m (half-width of a zero-centred box).
    pub model_error: Vec<f64>,
    /// The minor cycle `T_s`, s: the drive evaluates the law every `T_s` from
    /// the measured state and holds the torque in between (0: evaluated
    /// continuously, an idealisation).
    pub sample_time: f64,
    /// Whole samples between the measurement at `s_i` and the application
    /// of the torque computed from it (0: applied at `s_i`; 1: at `s_{i+1}`).
    pub delay: u32,
    /// Whether the drive samples at `t_k + i·T_s` in every major cycle (its
    /// clock aligned with the cell controller's); otherwise a request states
    /// its `state.sample_phase`.
    pub synchronised: bool,
    /// The filter between the computed torque and the motor.
    pub filter: TorqueFilter,
    /// How the drive measures the state its law is evaluated at.
    pub measurement: Measurement,
    /// Half-widths of the error of the state the drive's law is evaluated
    /// at, derived from [`Controller::measurement`]: `q` one encoder count,
    /// `qd` the declared velocity bound — for a backward-difference estimate
    /// only its quantisation `2r/T_s` (its lag depends on the motion; the
    /// verifier refuses such a drive until it bounds it).
    pub measurement_error: StateUncertainty,
}

/// Half-widths of the error of a measured joint state: the robot file's
/// default for a request's state, the drive's measurement error, and the
/// `state_uncertainty` of a verify request (one type on every side of the
/// contract).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StateUncertainty {
    /// Joint positions, rad (each finite and ≥ 0).
    #[schema(value_type = crate::schema::JointVector)]
    pub q: Vec<f64>,
    /// Joint velocities, rad/s (each finite and ≥ 0).
    #[schema(value_type = crate::schema::JointVector)]
    pub qd: Vec<f64>,
}

/// A validated serial-arm model.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    /// Human-readable name.
    pub name: String,
    /// The links, base to tip.
    pub links: Vec<Link>,
    /// Gravity acceleration in the base frame, m/s² (PUMA 560: `(0, 0, −9.81)`).
    pub gravity: [f64; 3],
    /// Whether the dynamics include viscous and Coulomb friction.
    pub friction: bool,
    /// The controller.
    pub controller: Controller,
    /// Default state uncertainty.
    pub state_uncertainty: StateUncertainty,
    /// FNV-1a hash of the robot file's bytes (binds cell tables to the file).
    pub source_hash: u64,
}

impl RobotModel {
    /// Number of joints (degrees of freedom).
    #[inline]
    pub fn dof(&self) -> usize {
        self.links.len()
    }
}

/// FNV-1a, 64 bit: a stable fingerprint of a file's bytes.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a64::new();
    h.update(bytes);
    h.finish()
}

/// [`fnv1a64`] over bytes that come in parts (a file read in chunks): the
/// same value as over their concatenation.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a64(u64);

impl Fnv1a64 {
    /// The hash of no bytes.
    pub fn new() -> Self {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }

    /// Appends `bytes`.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash of every byte appended so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv1a64 {
    fn default() -> Self {
        Fnv1a64::new()
    }
}
