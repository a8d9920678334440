//! Reachable sets of the robot under computed-torque control.
//!
//! * `expm` — sound Taylor enclosures of `e^{Aδ}`, the time-interval correction
//!   and the input integral;
//! * `error_dynamics` — the per-joint error systems of paper eq. 4 and their
//!   reachable sets by superposition (precomputed once per gains, `W` and step).

mod error_dynamics;
mod expm;

pub use error_dynamics::{
    ERR_DIM, ErrorInterval, ErrorReach, InitialError, JointErrorReach, ReachError,
};
pub use expm::{ExpmError, Taylor};
