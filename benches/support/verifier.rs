// The verifier as the service builds it, for the benchmarks (included with
// `include!`): `W` and torques from the `paper`-grid cell table, built once.
#[allow(dead_code)]
pub fn verifier(
    model: std::sync::Arc<reachguard::robot::RobotModel>,
    config: reachguard::verify::VerifierConfig,
) -> reachguard::verify::Verifier {
    use reachguard::cells::{CellTable, GridSpec, JointDependence};
    let spec = GridSpec::paper(&JointDependence::analyse(&model));
    let table = CellTable::build(&model, &spec, |_, _| {}).expect("the paper grid builds");
    reachguard::verify::Verifier::with_table(model, std::sync::Arc::new(table), false, config)
        .expect("a valid verifier")
}
