//! reachguard — online formal safety verification of serial robot arms under
//! computed-torque control, after Pereira & Althoff, *Safety Control of Robots
//! under Computed Torque Control Using Reachable Sets* (ICRA 2015).
//!
//! The numeric core, bottom up:
//! * [`interval`] — outward-rounded interval arithmetic, the base of every bound;
//! * [`scalar`] — the scalar abstraction the robot model is written over once
//!   (`f64`, [`interval::Interval`], and dual numbers over either for derivatives);
//! * [`zonotope`] — zonotopes of any dimension and the set operations on them;
//! * [`robot`] — the robot file, kinematics and rigid-body dynamics;
//! * [`trajectory`] — piecewise polynomials with sound ranges, quintics,
//!   reduce/restore speed, category-2 stops;
//! * [`reach`] — reachable sets of the error dynamics under computed torque,
//!   and their image in Cartesian space;
//! * [`human`] — reachable sets of the human (light curtains);
//! * [`verify`] — the verifier: Def. 3 for every candidate with its stop.
//!
//! The service around it: [`service`] (gRPC and REST adapters, and
//! [`service::config`], the service configuration); [`list`] parses the lists of
//! numbers that the command line and query strings give. [`sim`] is the
//! simulated cell (true plant, drive, disturbance) the tests and the
//! simulator client drive the verifier with.
#![warn(missing_docs)]

pub mod cells;
pub mod human;
pub mod interval;
pub mod list;
pub mod reach;
pub mod robot;
pub mod scalar;
pub mod schema;
pub mod service;
pub mod sim;
pub mod trajectory;
pub mod verify;
pub mod zonotope;
