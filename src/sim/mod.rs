//! The simulated cell's physical side, shared by the Monte Carlo soundness
//! tests and the simulator client (`reachguard-sim`): the true robot
//! ([`Plant`], RK4 on the rigid-body dynamics, optionally with parametric
//! model error), the disturbance torque inside `τ_ME` ([`DisturbanceSource`]),
//! the low-level drive that samples, measures and holds ([`Drive`], [`Sensor`])
//! and a small deterministic RNG ([`Rng`]). Each is exactly the loop the
//! verifier's model covers (`docs/design.md` §7); nothing here is used by the
//! verifier itself.

mod disturbance;
mod drive;
mod plant;
mod rng;

pub use disturbance::{DISTURBANCES, Disturbance, DisturbanceSource};
pub use drive::{Drive, Noise, Sensor, SensorError, desired_at};
pub use plant::{Plant, perturbed};
pub use rng::Rng;
