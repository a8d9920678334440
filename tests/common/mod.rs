//! Shared helpers for the integration tests: a small deterministic RNG and
//! random states inside the PUMA 560's limits.
#![allow(dead_code)]

pub mod plant;
pub mod scenario;
pub mod service;

use reachguard::robot::RobotModel;

/// The library's SplitMix64 (`reachguard::sim::Rng`): deterministic, seedable.
pub use reachguard::sim::Rng;

/// A random configuration inside the joint limits.
pub fn random_q(model: &RobotModel, rng: &mut Rng) -> Vec<f64> {
    model
        .links
        .iter()
        .map(|l| rng.uniform(l.limits.q_min, l.limits.q_max))
        .collect()
}

/// A random velocity inside the velocity limits.
pub fn random_qd(model: &RobotModel, rng: &mut Rng) -> Vec<f64> {
    model
        .links
        .iter()
        .map(|l| rng.uniform(-l.limits.qd_max, l.limits.qd_max))
        .collect()
}

/// A random acceleration in ±`amax` rad/s².
pub fn random_qdd(model: &RobotModel, rng: &mut Rng, amax: f64) -> Vec<f64> {
    (0..model.dof()).map(|_| rng.uniform(-amax, amax)).collect()
}

/// The PUMA 560 and its `paper`-grid cell table, built once per test binary.
pub fn puma_table() -> (
    std::sync::Arc<RobotModel>,
    std::sync::Arc<reachguard::cells::CellTable>,
) {
    use reachguard::cells::{CellTable, GridSpec, JointDependence};
    use std::sync::{Arc, OnceLock};
    static TABLE: OnceLock<(Arc<RobotModel>, Arc<CellTable>)> = OnceLock::new();
    TABLE
        .get_or_init(|| {
            let model = Arc::new(RobotModel::puma560());
            let spec = GridSpec::paper(&JointDependence::analyse(&model));
            let table = CellTable::build(&model, &spec, |_, _| {}).expect("the paper grid builds");
            (model, Arc::new(table))
        })
        .clone()
}

/// The verifier as the service builds it: `W` and torques from the cell table.
pub fn puma_verifier(config: reachguard::verify::VerifierConfig) -> reachguard::verify::Verifier {
    let (model, table) = puma_table();
    reachguard::verify::Verifier::with_table(model, table, false, config).expect("a valid verifier")
}
