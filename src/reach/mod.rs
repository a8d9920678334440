//! Reachable sets of the robot under computed-torque control.
//!
//! Files and folders, one concept each (private modules, re-exported here):
//! * `expm` — sound Taylor enclosures of `e^{Aδ}`, the time-interval correction
//!   and the input integral;
//! * `error_dynamics/` — the per-joint error systems of paper eq. 4 and their
//!   reachable sets by superposition (precomputed once per gains, `W` and step):
//!   support forms, the sampled hold, input tables, their construction and
//!   the queries of a request;
//! * `sampled/` — the loop as it really runs: the drive's law evaluated every
//!   minor cycle from a noisy measurement and held, bounded as the
//!   disturbance `W` of the error dynamics (a certified fixed point): the
//!   slopes of the dynamics, the a priori bounds, the controller model and
//!   the fixed point;
//! * `frames` — the forward kinematics at a box centre as floats with
//!   rigorous radii;
//! * `cartesian/` — joint boxes to one enclosure per link in the base frame
//!   (paper eq. 6, with a remainder bounded over the actual box): the link
//!   geometry, the enclosures, the linearisation and its float supports.

mod cartesian;
mod error_dynamics;
mod expm;
mod frames;
mod sampled;

pub use cartesian::{
    CapsuleEnclosure, CapsuleGeometry, CartesianModel, Linearization, LinearizationBuffers,
    LinkEnclosure, LinkGeometry, PointEnclosure, link_enclosures,
};
pub use error_dynamics::{
    DIRECTIONS, ERR_DIM, ErrorInterval, ErrorReach, HOM_BLOCK, InitialError, InputPhases,
    JointErrorReach, ReachError,
};
pub use expm::{ExpmError, Taylor};
pub use sampled::{
    DisturbanceBound, DynamicsSlopes, ErrorEnvelope, MotionBounds, SampledControl, SampledError,
};
