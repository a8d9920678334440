//! Why a trajectory could not be simulated ([`CellError`]): a broken set-up
//! (a cycle that is not a whole number of drive samples, a sensor outside the
//! drive's error bound, a planning or dynamics failure), never a verdict.

use reachguard::trajectory::TrajectoryError;

/// Why a trajectory could not be simulated (not a verdict: a broken set-up).
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The run's cycle is not a whole number of drive samples.
    #[error(
        "run {run}: cycle {cycle} s is not a whole number of the drive's sample time {sample} s"
    )]
    Cycle {
        /// Run name.
        run: String,
        /// Its cycle, s.
        cycle: f64,
        /// The drive's, s.
        sample: f64,
    },
    /// Planning failed.
    #[error("{0}")]
    Trajectory(#[from] TrajectoryError),
    /// The sensor does not fit the drive's error bound.
    #[error("{0}")]
    Sensor(#[from] reachguard::sim::SensorError),
    /// The plant's dynamics failed.
    #[error("the plant's dynamics: {0}")]
    Dynamics(#[from] reachguard::robot::DynamicsError),
}
