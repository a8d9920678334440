//! Desired trajectories: piecewise polynomials, the planners that make them,
//! and sound ranges of them over time intervals.
//!
//! Paper Sec. V ("Planning"): the master trajectory is a quintic per joint
//! between rest states (V-A); reduce and restore speed keep the master's
//! spatial path (V-A); every candidate ends in a category-2 controlled stop with
//! constant deceleration (V-B, Def. 4), whose braking time is searched on a grid
//! (Fig. 4). `docs/design.md` and `docs/contract.md`: trajectories travel as
//! piecewise polynomials of degree ≤ 7 and are exact in continuous time.
//!
//! * `polynomial/` — one joint on one piece: evaluation, derivatives, and sound
//!   interval ranges (Bernstein enclosure in outward-rounded arithmetic);
//! * `piece` — [`Piece`] (the JSON contract): one polynomial row per joint in
//!   local time, validation, local values and ranges;
//! * `piecewise` — [`Trajectory`] (the JSON contract), global time, ranges over
//!   several pieces ([`StateRanges`]), validation, slicing, time scaling
//!   (its unit tests in `piecewise/tests.rs`);
//! * `timeline` — [`Timeline`], the verifier's input: a trajectory located in
//!   global time and parsed once, ranges per piece ([`PieceRanges`]);
//! * `continuity` — [`ContinuityTolerance`], [`check_continuity`]: joins in
//!   position, velocity and acceleration;
//! * `state` — [`JointState`], position/velocity/acceleration of all joints;
//! * `quintic` — rest-to-rest and Hermite quintics (the master trajectory);
//! * `scaling` — reduce / restore speed along the master path, master tail;
//! * `stop` — the category-2 stop and the braking-time grid;
//! * `error` — [`TrajectoryError`], every bad input named by its field path;
//! * `fixtures` — (tests only) the trajectory the unit tests share.

mod continuity;
mod error;
#[cfg(test)]
mod fixtures;
mod piece;
mod piecewise;
mod polynomial;
mod quintic;
mod scaling;
mod state;
mod stop;
mod timeline;

pub use continuity::{ContinuityTolerance, check_continuity};
pub use error::{Quantity, TrajectoryError};
pub use piece::Piece;
pub use piecewise::{MIN_PIECE_DURATION, StateRanges, Trajectory};
pub use polynomial::{MAX_COEFFS, MAX_DEGREE, Polynomial, REFINEMENT_BUDGET};
pub use quintic::{hermite_quintic, quintic_piece, rest_to_rest, rest_to_rest_quintic};
pub use scaling::{
    PathState, Retimed, master_tail, path_profile, reduce_speed, restore_speed, retime,
    retime_from_state, smooth_end_parameter,
};
pub use state::JointState;
pub use stop::{
    BrakingGrid, MAX_GRID_POINTS, braking_deceleration, min_braking_time, stop_from_state,
    stop_trajectory, time_to_stationary,
};
pub use timeline::{PieceRanges, Timeline};
