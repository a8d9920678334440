//! The robot: its file format, kinematics and rigid-body dynamics.
//!
//! The model ([`RobotModel`]) is immutable and shared; every algorithm takes
//! it by reference together with its own scratch [`Data`] —
//! `algo(&model, &mut data, args)`. Kinematics and dynamics are written once,
//! generic over [`Scalar`](crate::scalar::Scalar): `f64` for simulation,
//! [`Interval`](crate::interval::Interval) for sound enclosures over a box of
//! states, [`Dual`](crate::scalar::Dual) for exact derivatives.
//!
//! Files, one concept each:
//! * `file/` — the robot file: [`RobotModel::from_file`] /
//!   [`RobotModel::puma560`] — load and validate, [`RobotFileError`];
//! * `model` — [`RobotModel`] and its parts (DH, inertia, motor, limits,
//!   controller, capsules);
//! * `drive` — [`TorqueFilter`], [`Measurement`] — the drive's filter and
//!   measurement as its data sheet states them;
//! * `data` — [`Data`], the scratch of every algorithm;
//! * `kinematics` — [`forward_kinematics`] — base → link frames (paper Sec.
//!   IV-B, `F(q)`);
//! * `rnea` — [`rnea`] and friends — `τ = H q̈ + C q̇ + F + g` (paper eq. 1);
//! * `crba` — [`crba`] / [`inertia_matrix`] — `H(q)`, independently of RNEA;
//! * `dynamics` — [`christoffel`] — `Γ_ijk`, so `C(q, q̇) q̇ = Σ Γ_ijk q̇_j q̇_k`;
//!   [`forward_dynamics`] — the plant's accelerations;
//! * `rk4` — [`rk4_step`] — the plant integrated, for simulation;
//! * [`spatial`] — 3-vectors, 3×3 matrices and rigid transforms over any scalar;
//! * `report` — [`DynamicsReport`] — the debugging object of `reachguard dynamics`.

mod crba;
mod data;
mod drive;
mod dynamics;
mod file;
mod kinematics;
mod model;
mod report;
mod rk4;
mod rnea;
pub mod spatial;

pub use crba::{crba, inertia_matrix};
pub use data::Data;
pub use drive::{Measurement, TorqueFilter, VelocityEstimate};
pub use dynamics::{
    DynamicsError, christoffel, coriolis_from_christoffel, forward_dynamics, mechanical_energy,
};
pub use file::{MAX_CAPSULES, MAX_DOF, PUMA560_TOML, RobotFileError};
pub use kinematics::{forward_kinematics, link_transform};
pub use model::{
    Capsule, ControlLaw, Controller, Dh, Fnv1a64, JointLimits, Link, Motor, RobotModel,
    StateUncertainty, Twist, fnv1a64,
};
pub use report::{DynamicsReport, InputError, MAX_DYNAMICS_INPUT, check_joint_vector};
pub use rk4::{TorqueLaw, rk4_step};
pub use rnea::{Terms, bias_torque, coriolis_torque, gravity_torque, rnea, rnea_terms};
