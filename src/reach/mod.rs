//! Reachable sets of the robot under computed-torque control.
//!
//! * `expm` — sound Taylor enclosures of `e^{Aδ}`, the time-interval correction
//!   and the input integral;
//! * `error_dynamics` — the per-joint error systems of paper eq. 4 and their
//!   reachable sets by superposition (precomputed once per gains, `W` and step);
//! * `cartesian` — joint boxes to one enclosure per link in the base frame
//!   (paper eq. 6, with a remainder bounded over the actual box).

mod cartesian;
mod error_dynamics;
mod expm;

pub use cartesian::{
    CartesianModel, Linearization, LinkEnclosure, LinkGeometry, PointEnclosure, link_enclosures,
};
pub use error_dynamics::{
    ERR_DIM, ErrorInterval, ErrorReach, InitialError, JointErrorReach, ReachError,
};
pub use expm::{ExpmError, Taylor};
