// The verifier as the service builds it, for the benchmarks (included with
// `include!`): `W` and torques from a cell table built once before timing.
// BENCH_GRID = paper (default) | default | <spec>; BENCH_ENGINE = table
// (default) | direct | intersection; BENCH_CONTROLLER = sampled (default: the
// robot file's, the drive's 4 ms minor cycle with encoder noise) | continuous
// (the idealised law of the paper, for the cost of the sampled-data bound).
#[allow(dead_code)]
pub fn verifier(
    model: std::sync::Arc<reachguard::robot::RobotModel>,
    config: reachguard::verify::VerifierConfig,
) -> reachguard::verify::Verifier {
    use reachguard::cells::{CellTable, GridSpec, JointDependence, TorqueEngine};
    let spec = match std::env::var("BENCH_GRID") {
        Ok(g) => GridSpec::parse(&g, &model).expect("a grid spec"),
        Err(_) => GridSpec::paper(&JointDependence::analyse(&model)),
    };
    let table = std::sync::Arc::new(CellTable::build(&model, &spec, |_, _| {}).expect("the grid builds"));
    let inertia = reachguard::verify::DynamicsBounds::from_table(&table, &model).expect("the table fits");
    let engine = match std::env::var("BENCH_ENGINE").as_deref() {
        Ok("direct") => TorqueEngine::Direct,
        Ok("intersection") => TorqueEngine::intersection(table, &model).unwrap(),
        _ => TorqueEngine::table(table, &model).unwrap(),
    };
    // the same arm and table, another controller
    let controlled = match std::env::var("BENCH_CONTROLLER").as_deref() {
        Ok("continuous") => {
            let mut m = (*model).clone();
            m.controller.sample_time = 0.0;
            m.controller.measurement_error.q.iter_mut().for_each(|x| *x = 0.0);
            m.controller.measurement_error.qd.iter_mut().for_each(|x| *x = 0.0);
            std::sync::Arc::new(m)
        }
        _ => model,
    };
    println!(
        "bench verifier: grid {spec}, engine {}, minor cycle {} s",
        engine.name(),
        controlled.controller.sample_time
    );
    reachguard::verify::Verifier::new(controlled, &inertia, engine, config).expect("a valid verifier")
}
