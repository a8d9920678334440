//! One trajectory of the closed loop (paper Sec. II, Fig. 2–3): the true
//! plant and its drive, the simulated person and light curtain, and the cell
//! controller that, every major cycle `t_k`,
//!
//! 1. cuts the *committed* motion `[t_k, t_k + Δ]` from the last verified
//!    path and hands exactly those polynomials to the drive;
//! 2. takes the drive's measurement at the sample `t_k` as the request's
//!    state, and the latched curtain as the human;
//! 3. plans the candidates from the committed end (follow, restore, reduce,
//!    stop) and asks the service — in one parallel request or one after the
//!    other until one is safe;
//! 4. lets the plant run to `t_k + Δ` and switches there to the first
//!    verified candidate plus its planned stop — only if the answer arrived
//!    within `Δ` — else keeps the last verified path, which ends stationary.
//!
//! Everything the verifier assumes is what this loop does (`docs/design.md`
//! §7): samples every `T_s` from a measurement inside the drive's error
//! bound, held torque, a disturbance inside `τ_ME`, a person slower than
//! `v_max` who is seen by the curtain `t_r` late, a latch until the reset.
//! The monitor checks what matters against the *true* robot and person: the
//! distance between the robot's capsules and the person's body while the
//! robot moves, the joint, speed and demanded-torque limits.
//!
//! * `spec.rs` — what a trajectory is given: [`TrajectorySpec`],
//!   [`CellSetup`];
//! * `report.rs` — what it did: [`TrajectoryReport`], [`CycleRecord`],
//!   [`SampleRecord`], [`ClosestCall`]; `error.rs` — [`CellError`];
//! * `trajectory.rs` — [`drive_trajectory`], the major-cycle loop, and the
//!   cell's parts;
//!
//! the physical side:
//!
//! * `physics.rs` — the closed loop ([`reachguard::sim::ClosedLoop`]: plant,
//!   drive, disturbance, noise), the curtains, step 4 (the minor cycles of a
//!   major cycle) and the sample that becomes the request's state;
//! * `monitor.rs` — the monitor of the true robot and person at every plant
//!   step;
//!
//! the control side:
//!
//! * `control.rs` — the controller's state (verified path, master, path
//!   state) and steps 1–3 (the committed cut, the master, the proposals);
//! * `ask.rs` — the request and the decision (parallel or sequential, within
//!   the cycle), and its tally;
//! * `switch.rs` — step 5, switch or keep, and the stop tally;
//! * `watchdog.rs` — the category 1 stop when the answers stop
//!   ([`WATCHDOG_CYCLES`]);
//! * `tests.rs` — unit tests of the control decisions.

mod ask;
mod control;
mod error;
mod monitor;
mod physics;
mod report;
mod spec;
mod switch;
mod trajectory;
mod watchdog;

pub use error::CellError;
pub use report::{ClosestCall, CycleRecord, SampleRecord, TrajectoryReport};
pub use spec::{CellSetup, TrajectorySpec};
pub use trajectory::drive_trajectory;
pub use watchdog::WATCHDOG_CYCLES;

#[cfg(test)]
mod tests;
