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
//! With `BENCH_VERIFY_GAP_US=G` as well, the calls are `G` µs apart (a sleep
//! between them, as a cell asking every major cycle leaves the service idle)
//! and each is timed alone: the median and p90 of the calls, the gaps
//! excluded, show what waking idle pool threads and cold caches cost.
//! `BENCH_VERIFY_PIN=1` pins rayon's thread `i` to core `i`, as the service
//! does by default (`server.pin_workers`).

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
    let gap = std::env::var("BENCH_VERIFY_GAP_US").ok().map(|g| {
        std::time::Duration::from_micros(g.parse().expect("BENCH_VERIFY_GAP_US: microseconds"))
    });
    for (name, req) in cases() {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        if let Some(gap) = gap {
            gapped_calls(&v, name, &req, n, gap);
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

/// `n` calls `gap` apart, each timed alone: median and p90, gaps excluded.
fn gapped_calls(v: &Verifier, name: &str, req: &VerifyRequest, n: usize, gap: std::time::Duration) {
    let mut us: Vec<f64> = (0..n)
        .map(|_| {
            std::thread::sleep(gap);
            let t = Instant::now();
            black_box(v.verify(black_box(req)).unwrap());
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    us.sort_by(f64::total_cmp);
    let p = |q: f64| {
        us.get(((us.len().max(1) - 1) as f64 * q).round() as usize)
            .copied()
            .unwrap_or(f64::NAN)
    };
    println!(
        "{name}: {n} calls {} µs apart, median {:.0} µs, p90 {:.0} µs per call",
        gap.as_micros(),
        p(0.5),
        p(0.9)
    );
}

criterion_group!(benches, bench_verify);

fn main() {
    if std::env::var("BENCH_VERIFY_PIN").is_ok_and(|p| p == "1") {
        let cores = core_affinity::get_core_ids().expect("BENCH_VERIFY_PIN: the allowed cores");
        rayon::ThreadPoolBuilder::new()
            .start_handler(move |i| {
                assert!(
                    core_affinity::set_for_current(cores[i % cores.len()]),
                    "pinning thread {i}"
                );
            })
            .build_global()
            .expect("the global pool is built once");
    }
    if let Ok(n) = std::env::var("BENCH_VERIFY_CALLS") {
        calls(n.parse().expect("BENCH_VERIFY_CALLS: a number of calls"));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
