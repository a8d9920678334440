//! Benchmarks of the PUMA 560 dynamics: point RNEA, the inertia matrix
//! (CRBA), interval RNEA over a joint box, and the Christoffel symbols.
//! Targets (issue #2): point RNEA ≤ 1 µs, interval RNEA ≤ 5 µs.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use reachguard::interval::Interval;
use reachguard::robot::{Data, RobotModel, christoffel, crba, inertia_matrix, rnea};
use reachguard::scalar::Dual;

fn bench_dynamics(c: &mut Criterion) {
    let model = RobotModel::puma560();
    let n = model.dof();
    #[allow(clippy::approx_constant)] // the paper's configuration, not π
    let q = [0.1, 0.78, -3.14, 0.2, 0.78, 0.3];
    let qd = [0.5, -0.4, 0.3, 1.0, -0.8, 0.6];
    let qdd = [1.0, 2.0, -1.5, 0.5, 3.0, -2.0];

    let mut data = Data::<f64>::new(&model);
    let mut tau = vec![0.0; n];
    c.bench_function("rnea_f64", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut data,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                &mut tau,
            );
            black_box(&tau);
        })
    });

    let mut hflat = vec![0.0; n * n];
    c.bench_function("crba_f64", |b| {
        b.iter(|| {
            crba(&model, &mut data, black_box(&q), &mut hflat);
            black_box(&hflat);
        })
    });
    c.bench_function("inertia_matrix_f64_dmatrix", |b| {
        b.iter(|| black_box(inertia_matrix(&model, &mut data, black_box(&q))))
    });

    let boxed = |v: &[f64], r: f64| -> Vec<Interval> {
        v.iter().map(|&x| Interval::centered(x, r)).collect()
    };
    let (qi, qdi, qddi) = (boxed(&q, 0.01), boxed(&qd, 0.01), boxed(&qdd, 0.01));
    let mut idata = Data::<Interval>::new(&model);
    let mut itau = vec![Interval::ZERO; n];
    c.bench_function("rnea_interval", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut idata,
                black_box(&qi),
                black_box(&qdi),
                black_box(&qddi),
                &mut itau,
            );
            black_box(&itau);
        })
    });
    let mut ih = vec![Interval::ZERO; n * n];
    c.bench_function("crba_interval", |b| {
        b.iter(|| {
            crba(&model, &mut idata, black_box(&qi), &mut ih);
            black_box(&ih);
        })
    });

    let mut ddata = Data::<Dual<Interval>>::new(&model);
    let mut gamma = vec![Interval::ZERO; n * n * n];
    c.bench_function("christoffel_interval", |b| {
        b.iter(|| {
            christoffel(&model, &mut ddata, black_box(&qi), &mut gamma);
            black_box(&gamma);
        })
    });
}

criterion_group!(benches, bench_dynamics);
criterion_main!(benches);
