//! Benchmarks of the cell table (paper Sec. VI): building the paper grid
//! (11025 cells), `lookup` + `torque_bounds` per call, and the direct engine
//! (interval RNEA over the box) per call. Before the timings it prints the
//! torque-bound widths of both engines for typical boxes of a PUMA motion
//! (one 4 ms time interval: `q` boxes 5 mrad wide, `q̇` boxes 0.02 rad/s).
//! Target: the paper grid builds in ≤ 5 s on two cores.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};

use reachguard::cells::{CellTable, GridSpec, TorqueEngine, direct_torque_bounds, torque_bounds};
use reachguard::interval::Interval;
use reachguard::robot::{Data, RobotModel};

/// States along a PUMA motion: `(q, q̇, q̈_des)` at a few instants of a
/// quintic from a folded pose to a reaching pose (rad, rad/s, rad/s²).
fn motion_states() -> Vec<([f64; 6], [f64; 6], [f64; 6])> {
    let a = [0.0, 0.2, -2.6, 0.0, 0.4, 0.0];
    let b = [1.2, 1.4, -1.2, 0.8, -0.6, 1.0];
    let t_end = 2.0;
    (1..=7)
        .map(|k| {
            let s = k as f64 / 8.0;
            // quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives
            let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let v = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_end;
            let acc = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_end * t_end);
            let mut q = [0.0; 6];
            let mut qd = [0.0; 6];
            let mut qdd = [0.0; 6];
            for j in 0..6 {
                q[j] = a[j] + (b[j] - a[j]) * p;
                qd[j] = (b[j] - a[j]) * v;
                qdd[j] = (b[j] - a[j]) * acc;
            }
            (q, qd, qdd)
        })
        .collect()
}

/// The boxes of one 4 ms time interval around a state.
fn boxes(s: &([f64; 6], [f64; 6], [f64; 6])) -> (Vec<Interval>, Vec<Interval>, Vec<Interval>) {
    let (q, qd, qdd) = s;
    (
        q.iter().map(|&x| Interval::centered(x, 0.0025)).collect(),
        qd.iter().map(|&x| Interval::centered(x, 0.01)).collect(),
        qdd.iter().map(|&x| Interval::centered(x, 0.05)).collect(),
    )
}

/// A torque engine over `(q, q̇, ν)` boxes.
type Engine<'a> = dyn FnMut(&[Interval], &[Interval], &[Interval]) -> Vec<Interval> + 'a;

fn widths(label: &str, f: &mut Engine<'_>) {
    let states = motion_states();
    let mut sum = [0.0; 6];
    for s in &states {
        let (q, qd, nu) = boxes(s);
        let t = f(&q, &qd, &nu);
        for j in 0..6 {
            sum[j] += t[j].width();
        }
    }
    let mean: Vec<String> = sum
        .iter()
        .map(|w| format!("{:.3}", w / states.len() as f64))
        .collect();
    eprintln!("width {label:>16}: {}", mean.join(" | "));
}

fn bench_cells(c: &mut Criterion) {
    let model = RobotModel::puma560();
    let paper = GridSpec::parse("paper", &model).unwrap();
    let default = GridSpec::parse("default", &model).unwrap();

    let t0 = Instant::now();
    let table = CellTable::build(&model, &paper, |_, _| {}).unwrap();
    eprintln!(
        "paper grid: {} cells built in {:.2} s, {} bytes ({:.1} MiB)",
        table.cell_count(),
        t0.elapsed().as_secs_f64(),
        table.memory_bytes(),
        table.memory_bytes() as f64 / (1024.0 * 1024.0)
    );
    let t0 = Instant::now();
    let table_default = CellTable::build(&model, &default, |_, _| {}).unwrap();
    eprintln!(
        "default grid ({default}): {} cells built in {:.2} s, {} bytes ({:.1} MiB)",
        table_default.cell_count(),
        t0.elapsed().as_secs_f64(),
        table_default.memory_bytes(),
        table_default.memory_bytes() as f64 / (1024.0 * 1024.0)
    );

    let mut data = Data::<Interval>::new(&model);
    eprintln!(
        "mean torque-bound width (N·m) per joint over {} states of a motion:",
        motion_states().len()
    );
    widths("table (paper)", &mut |q, qd, nu| {
        torque_bounds(&table, q, qd, nu).unwrap()
    });
    widths("table (default)", &mut |q, qd, nu| {
        torque_bounds(&table_default, q, qd, nu).unwrap()
    });
    widths("direct", &mut |q, qd, nu| {
        direct_torque_bounds(&model, &mut data, q, qd, nu).unwrap()
    });
    let both = TorqueEngine::intersection(Arc::new(table_default.clone()), &model).unwrap();
    widths("both (default)", &mut |q, qd, nu| {
        both.torque_bounds(&model, &mut data, q, qd, nu).unwrap()
    });

    let states = motion_states();
    let (q, qd, nu) = boxes(&states[3]);

    let mut g = c.benchmark_group("cells");
    g.sample_size(10);
    g.bench_function("build_paper_11025", |b| {
        b.iter(|| black_box(CellTable::build(&model, &paper, |_, _| {}).unwrap()))
    });
    g.finish();

    c.bench_function("cells/lookup_paper", |b| {
        b.iter(|| black_box(table.lookup(black_box(&q)).unwrap()))
    });
    c.bench_function("cells/torque_bounds_paper", |b| {
        b.iter(|| {
            black_box(torque_bounds(&table, black_box(&q), black_box(&qd), black_box(&nu)).unwrap())
        })
    });
    c.bench_function("cells/torque_bounds_default", |b| {
        b.iter(|| {
            black_box(
                torque_bounds(
                    &table_default,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&nu),
                )
                .unwrap(),
            )
        })
    });
    c.bench_function("cells/direct_torque_bounds", |b| {
        b.iter(|| {
            black_box(
                direct_torque_bounds(
                    &model,
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&nu),
                )
                .unwrap(),
            )
        })
    });
}

criterion_group!(benches, bench_cells);
criterion_main!(benches);
