//! The simulated cell's physical side, shared by the Monte Carlo soundness
//! tests and the simulator client (`reachguard-sim`); each is exactly the loop
//! the verifier's model covers (`docs/design.md` §7); nothing here is used by
//! the verifier itself.
//!
//! * `plant.rs` — the true robot ([`Plant`], RK4 on the rigid-body dynamics,
//!   optionally with parametric model error: [`perturbed`]);
//! * `disturbance.rs` — the disturbance torque inside `τ_ME`
//!   ([`DisturbanceKind`], [`DisturbanceSource`]);
//! * `drive.rs` — the low-level drive that samples, measures and holds
//!   ([`Drive`], [`Sensor`], [`Noise`]);
//! * `closed_loop.rs` — the minor-cycle loop of plant, drive, disturbance and
//!   noise, written once for both users ([`ClosedLoop`], [`Schedule`],
//!   [`Randomness`], [`StepPoint`]), and a drive timing the verifier is not
//!   told about, for the mutation checks ([`DriveTiming`]: sample phase,
//!   delay);
//! * `rng.rs` — a small deterministic RNG ([`Rng`]).

mod closed_loop;
mod disturbance;
mod drive;
mod plant;
mod rng;

pub use closed_loop::{ClosedLoop, DriveTiming, Randomness, Schedule, StepPoint};
pub use disturbance::{DISTURBANCES, DisturbanceKind, DisturbanceSource};
pub use drive::{Drive, Noise, Sensor, SensorError, desired_at};
pub use plant::{Plant, perturbed};
pub use rng::Rng;
