//! Benchmarks of a whole verification (issue #3): the PUMA 560 swinging
//! towards a light curtain, with 2 candidates (follow, stop) and 4 (follow,
//! reduce to 75 %, reduce to 50 %, stop), the braking search included, at a
//! far and a near curtain. Targets: p50 ≤ 1 ms, p99 ≤ 3 ms in-process.
//!
//! The torque engine and `W` are those the service uses (the cell table of
//! the `paper` grid, built once before timing). Percentiles over many single
//! calls are printed after criterion's runs (`verify percentiles`).
//!
//! `BENCH_VERIFY_CALLS=N` skips criterion and makes `N` calls of each case
//! (only `BENCH_VERIFY_CASE` when set), for `perf stat -e instructions` and
//! `perf record`: the difference of the counts at `N` and `0` calls is the
//! requests' work alone (run with `RAYON_NUM_THREADS=1` for exact counts).

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use criterion::{Criterion, criterion_group};
use reachguard::robot::RobotModel;
use reachguard::verify::{Verifier, VerifierConfig, VerifyRequest};

mod support {
    include!("support/verifier.rs");
}

mod requests {
    include!("support/requests.rs");
}
use requests::cases;

fn percentiles(v: &Verifier, name: &str, req: &VerifyRequest) {
    let mut us: Vec<f64> = (0..400)
        .map(|_| {
            let t = Instant::now();
            black_box(v.verify(black_box(req)).unwrap());
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    us.sort_by(f64::total_cmp);
    let p = |q: f64| us[((us.len() - 1) as f64 * q).round() as usize];
    println!(
        "verify percentiles {name}: p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs (400 calls)",
        p(0.5),
        p(0.9),
        p(0.99),
        us[us.len() - 1]
    );
}

fn bench_verify(c: &mut Criterion) {
    let model = Arc::new(RobotModel::puma560());
    let v = support::verifier(model, VerifierConfig::default());
    let cases = cases();
    for (name, req) in &cases {
        let r = v.verify(req).unwrap();
        let verdicts: Vec<String> = r
            .verdicts
            .iter()
            .map(|d| format!("{}={:?}/{:?}", d.name, d.reason, d.braking_time))
            .collect();
        println!("{name}: {}", verdicts.join(" "));
        c.bench_function(name, |b| {
            b.iter(|| black_box(v.verify(black_box(req)).unwrap()))
        });
    }
    for (name, req) in &cases {
        percentiles(&v, name, req);
    }
}

/// `N` calls of each case (or of `BENCH_VERIFY_CASE`), no timing.
fn calls(n: usize) {
    let model = Arc::new(RobotModel::puma560());
    let v = support::verifier(model, VerifierConfig::default());
    let only = std::env::var("BENCH_VERIFY_CASE").ok();
    for (name, req) in cases() {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let t = Instant::now();
        timed_calls(&v, &req, n);
        println!(
            "{name}: {n} calls, {:.0} µs per call",
            t.elapsed().as_secs_f64() * 1e6 / n.max(1) as f64
        );
    }
}

/// The calls alone (a function of its own, so that `valgrind --tool=callgrind
/// --zero-before='*timed_calls*'` counts the requests' instructions only).
#[inline(never)]
fn timed_calls(v: &Verifier, req: &VerifyRequest, n: usize) {
    for _ in 0..n {
        black_box(v.verify(black_box(req)).unwrap());
    }
}

criterion_group!(benches, bench_verify);

fn main() {
    if let Ok(n) = std::env::var("BENCH_VERIFY_CALLS") {
        calls(n.parse().expect("BENCH_VERIFY_CALLS: a number of calls"));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
