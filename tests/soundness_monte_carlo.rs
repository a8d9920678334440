//! Monte Carlo containment (issue #3, item 7): simulate the true nonlinear
//! PUMA 560 (RK4 at 1 ms, continuous computed-torque law, disturbance torque
//! anywhere in `τ_ME` — constant, switching, bang-bang — from initial states
//! anywhere in the initial set) along committed + candidate + the verifier's
//! stop, and assert that every sampled `q`, `q̇`, every link's frame origins and
//! the demanded torque lie inside what the verifier returned for that time
//! interval. Zero escapes is the only pass.
//!
//! `cargo test --test soundness_monte_carlo` runs a few thousand runs over
//! varied trajectories; `cargo test --release --test soundness_monte_carlo --
//! --ignored` runs ≥ 100 000.

mod common;

use std::sync::Mutex;

use common::Rng;
use common::plant::{DISTURBANCES, Slabs, Tally, check_sample, simulate};
use common::scenario::master;
use rayon::prelude::*;
use reachguard::interval::Interval;
use reachguard::reach::{CartesianModel, link_enclosures};
use reachguard::robot::{Data, RobotModel};
use reachguard::trajectory::Trajectory;
use reachguard::verify::{
    CandidateIn, HumanIn, LightCurtainIn, OptionsIn, StateIn, UncertaintyIn, Verifier,
    VerifierConfig, VerifyRequest,
};
use reachguard::zonotope::Zonotope;

fn verifier() -> Verifier {
    common::puma_verifier(VerifierConfig::default())
}

/// A random request: a quintic master between random configurations inside
/// the limits (speeds within 90 % of the limit), a random point along it, an
/// initial tracking error, and a random curtain (none, far, near).
fn random_request(model: &RobotModel, rng: &mut Rng) -> VerifyRequest {
    let n = model.dof();
    let inside = |l: &reachguard::robot::Link, x: f64| {
        let m = 0.1 * (l.limits.q_max - l.limits.q_min);
        x.clamp(l.limits.q_min + m, l.limits.q_max - m)
    };
    let a: Vec<f64> = model
        .links
        .iter()
        .map(|l| inside(l, rng.uniform(l.limits.q_min, l.limits.q_max)))
        .collect();
    let b: Vec<f64> = model
        .links
        .iter()
        .zip(&a)
        .map(|(l, &x)| inside(l, x + rng.uniform(-0.8, 0.8)))
        .collect();
    let dmax = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let t_m = (1.875 * dmax / (0.9 * std::f64::consts::FRAC_PI_2)).max(0.6) * rng.uniform(1.0, 1.6);
    let m = master(&a, &b, t_m);
    let cycle = [0.08, 0.1][(rng.next_u64() % 2) as usize];
    let t0 = rng.uniform(0.0, (t_m - 2.0 * cycle).max(0.0));
    let s = m.state_at(t0).unwrap();
    let committed = m.slice(t0, t0 + cycle).unwrap();
    let follow = m.slice(t0 + cycle, t0 + 2.0 * cycle).unwrap();
    let uq = rng.uniform(0.0, 2e-4);
    let uqd = rng.uniform(0.0, 2e-3);
    let curtains = match rng.next_u64() % 3 {
        0 => vec![],
        k => {
            let dirs = [
                [1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, -1.0, 0.0],
            ];
            vec![LightCurtainIn {
                normal: dirs[(rng.next_u64() % 4) as usize],
                offset: if k == 1 { 2.5 } else { rng.uniform(1.0, 1.8) },
                since_clear: if rng.unit() < 0.3 {
                    rng.uniform(0.0, 0.1)
                } else {
                    0.0
                },
            }]
        }
    };
    VerifyRequest {
        state: StateIn {
            // the measured state: the desired one plus a tracking error
            q: (0..n).map(|j| s.q[j] + rng.uniform(-1e-3, 1e-3)).collect(),
            qd: (0..n).map(|j| s.qd[j] + rng.uniform(-5e-3, 5e-3)).collect(),
            integral: None,
        },
        state_uncertainty: Some(UncertaintyIn {
            q: vec![uq; n],
            qd: vec![uqd; n],
        }),
        committed,
        candidates: vec![
            CandidateIn {
                name: "follow".into(),
                trajectory: Some(follow),
                stop: false,
            },
            CandidateIn {
                name: "stop".into(),
                trajectory: None,
                stop: true,
            },
        ],
        human: HumanIn {
            light_curtains: curtains,
            v_max: None,
            response_time: None,
        },
        options: OptionsIn { include_sets: true },
    }
}

/// Runs `scenarios` random requests and `runs` simulations per verdict.
fn monte_carlo(seed: u64, scenarios: usize, runs: usize) -> Tally {
    let v = verifier();
    let model = v.model().clone();
    let total = Mutex::new(Tally::default());
    let mut verdicts_seen = [0usize; 2];
    for sc in 0..scenarios {
        let mut rng = Rng::new(seed ^ (sc as u64).wrapping_mul(0x9E37_79B9));
        let req = random_request(&model, &mut rng);
        let resp = v.verify(&req).expect("a valid request");
        for (ci, verdict) in resp.verdicts.iter().enumerate() {
            verdicts_seen[verdict.safe as usize] += 1;
            let sets = verdict.sets.as_ref().unwrap();
            if sets.is_empty() {
                continue;
            }
            let mut desired: Trajectory = req.committed.clone();
            if let Some(t) = &req.candidates[ci].trajectory {
                desired.append(t);
            }
            if let Some(stop) = &verdict.stop {
                desired.append(stop);
            }
            let t_end = sets.last().unwrap().t1.min(desired.total_duration());
            let links: Vec<Vec<Slabs>> = sets
                .iter()
                .map(|s| {
                    s.links
                        .iter()
                        .map(|l| {
                            Slabs::new(
                                &Zonotope::new(
                                    l.center.into(),
                                    l.generators.iter().map(|g| (*g).into()).collect(),
                                )
                                .unwrap(),
                            )
                        })
                        .collect()
                })
                .collect();
            let n = model.dof();
            let uq = &req.state_uncertainty.as_ref().unwrap().q;
            let uqd = &req.state_uncertainty.as_ref().unwrap().qd;
            (0..runs).into_par_iter().for_each(|run| {
                let mut rng = Rng::new(
                    seed ^ ((sc * 1000 + ci * 100 + run) as u64)
                        .wrapping_mul(0xD1B5_4A32_D192_ED03),
                );
                let corner = run % 4 == 0;
                let pick = |rng: &mut Rng, c: f64, r: f64| {
                    if corner {
                        if rng.unit() < 0.5 { c - r } else { c + r }
                    } else {
                        rng.uniform(c - r, c + r)
                    }
                };
                let q0: Vec<f64> = (0..n)
                    .map(|j| pick(&mut rng, req.state.q[j], uq[j]))
                    .collect();
                let qd0: Vec<f64> = (0..n)
                    .map(|j| pick(&mut rng, req.state.qd[j], uqd[j]))
                    .collect();
                let kind = DISTURBANCES[run % DISTURBANCES.len()];
                let mut tally = Tally::default();
                let mut data = Data::<f64>::new(&model);
                simulate(
                    &model,
                    &desired,
                    &q0,
                    &qd0,
                    kind,
                    1e-3,
                    t_end,
                    &mut rng,
                    |s| check_sample(&model, &mut data, sets, &links, s, &mut tally),
                );
                let mut t = total.lock().unwrap();
                t.runs += 1;
                t.points += tally.points;
                for e in tally.first {
                    if t.first.len() < 10 {
                        t.first.push(format!(
                            "scenario {sc} candidate {ci} run {run} ({kind:?}): {e}"
                        ));
                    }
                }
                t.escapes += tally.escapes;
            });
        }
    }
    let t = total.into_inner().unwrap();
    eprintln!(
        "Monte Carlo: {} runs, {} sampled points, {} escapes; verdicts safe/unsafe {}/{}",
        t.runs, t.points, t.escapes, verdicts_seen[1], verdicts_seen[0]
    );
    t
}

#[test]
fn sampled_plant_stays_inside_the_verified_sets() {
    let env = |k: &str, d: usize| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let t = monte_carlo(0x5EED, env("MC_SCENARIOS", 16), env("MC_RUNS", 64));
    assert!(
        t.runs >= 2000 || std::env::var("MC_SCENARIOS").is_ok(),
        "only {} runs",
        t.runs
    );
    assert_eq!(t.escapes, 0, "escapes: {:#?}", t.first);
}

#[test]
#[ignore = "long: ≥ 100 000 runs; run with --release -- --ignored"]
fn sampled_plant_stays_inside_the_verified_sets_long() {
    let t = monte_carlo(0xC0FFEE, 400, 128);
    assert!(t.runs >= 100_000, "only {} runs", t.runs);
    assert_eq!(t.escapes, 0, "escapes: {:#?}", t.first);
}

/// Per interval and quantity: sampled extremes, to compare with the set.
#[derive(Clone)]
struct Extent {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Extent {
    fn new(n: usize) -> Self {
        Extent {
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::NEG_INFINITY; n],
        }
    }
    fn add(&mut self, v: &[f64]) {
        for (i, &x) in v.iter().enumerate() {
            self.lo[i] = self.lo[i].min(x);
            self.hi[i] = self.hi[i].max(x);
        }
    }
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Tightness report (issue #3, item 8): computed width / sampled width of
/// `q`, `q̇`, the demanded torque and the link frame origins (x, y, z) per
/// time interval, over Monte Carlo runs; written to
/// `target/tightness-report.md` and printed.
#[test]
#[ignore = "report: cargo test --release --test soundness_monte_carlo -- --ignored tightness_report"]
fn tightness_report() {
    // TIGHTNESS_ENGINE = table (default) | direct | intersection,
    // TIGHTNESS_GRID = paper (default) | default | a grid spec
    let v = {
        use reachguard::cells::{CellTable, GridSpec, TorqueEngine, w_bound};
        let (model, paper) = common::puma_table();
        let table = match std::env::var("TIGHTNESS_GRID") {
            Ok(g) if g != "paper" => std::sync::Arc::new(
                CellTable::build(&model, &GridSpec::parse(&g, &model).unwrap(), |_, _| {}).unwrap(),
            ),
            _ => paper,
        };
        let w = w_bound(&table, &model).unwrap();
        let engine = match std::env::var("TIGHTNESS_ENGINE").as_deref() {
            Ok("direct") => TorqueEngine::Direct,
            Ok("intersection") => TorqueEngine::intersection(table, &model).unwrap(),
            _ => TorqueEngine::table(table, &model).unwrap(),
        };
        Verifier::new(model, &w, engine, VerifierConfig::default()).unwrap()
    };
    let model = v.model().clone();
    let n = model.dof();
    // ratios per quantity: q, qd, tau, origin
    let mut ratios: [Vec<f64>; 4] = Default::default();
    let names = [
        "q (rad)",
        "q̇ (rad/s)",
        "τ (N·m)",
        "frame origins, per axis (m)",
    ];
    let geometry = CartesianModel::new(&model);
    for sc in 0..24 {
        let mut rng = Rng::new(0x7157 ^ (sc as u64).wrapping_mul(0x9E37_79B9));
        let req = random_request(&model, &mut rng);
        let resp = v.verify(&req).unwrap();
        for (ci, verdict) in resp.verdicts.iter().enumerate() {
            let sets = verdict.sets.as_ref().unwrap();
            if sets.is_empty() {
                continue;
            }
            let mut desired: Trajectory = req.committed.clone();
            if let Some(t) = &req.candidates[ci].trajectory {
                desired.append(t);
            }
            if let Some(stop) = &verdict.stop {
                desired.append(stop);
            }
            let t_end = sets.last().unwrap().t1.min(desired.total_duration());
            let uq = &req.state_uncertainty.as_ref().unwrap().q;
            let uqd = &req.state_uncertainty.as_ref().unwrap().qd;
            let mut ext: Vec<[Extent; 4]> = sets
                .iter()
                .map(|_| {
                    [
                        Extent::new(n),
                        Extent::new(n),
                        Extent::new(n),
                        Extent::new(3 * n),
                    ]
                })
                .collect();
            let mut data = Data::<f64>::new(&model);
            for run in 0..64 {
                let mut rng = Rng::new((sc * 1000 + ci * 100 + run) as u64);
                let corner = run % 2 == 0;
                let pick = |rng: &mut Rng, c: f64, r: f64| {
                    if corner {
                        if rng.unit() < 0.5 { c - r } else { c + r }
                    } else {
                        rng.uniform(c - r, c + r)
                    }
                };
                let q0: Vec<f64> = (0..n)
                    .map(|j| pick(&mut rng, req.state.q[j], uq[j]))
                    .collect();
                let qd0: Vec<f64> = (0..n)
                    .map(|j| pick(&mut rng, req.state.qd[j], uqd[j]))
                    .collect();
                let kind = DISTURBANCES[run % DISTURBANCES.len()];
                simulate(
                    &model,
                    &desired,
                    &q0,
                    &qd0,
                    kind,
                    1e-3,
                    t_end,
                    &mut rng,
                    |s| {
                        let frames =
                            reachguard::robot::forward_kinematics(&model, &mut data, &s.q).to_vec();
                        let origins: Vec<f64> = frames.iter().flat_map(|f| f.pos).collect();
                        for (i, set) in sets.iter().enumerate() {
                            if set.t0 <= s.t && s.t <= set.t1 {
                                ext[i][0].add(&s.q);
                                ext[i][1].add(&s.qd);
                                ext[i][2].add(&s.tau);
                                ext[i][3].add(&origins);
                            }
                        }
                    },
                );
            }
            for (set, e) in sets.iter().zip(&ext) {
                let mut push = |k: usize, computed: f64, sampled: f64| {
                    if sampled > 1e-9 && computed.is_finite() {
                        ratios[k].push(computed / sampled);
                    }
                };
                for j in 0..n {
                    push(0, set.q_hi[j] - set.q_lo[j], e[0].hi[j] - e[0].lo[j]);
                    push(1, set.qd_hi[j] - set.qd_lo[j], e[1].hi[j] - e[1].lo[j]);
                    if let (Some(lo), Some(hi)) = (&set.tau_lo, &set.tau_hi) {
                        push(2, hi[j] - lo[j], e[2].hi[j] - e[2].lo[j]);
                    }
                }
                // the enclosure of frame origin O_k (the link point without its
                // capsule radius) over the set's joint box, per axis
                let qb: Vec<Interval> = (0..n)
                    .map(|j| Interval::new(set.q_lo[j], set.q_hi[j]).unwrap())
                    .collect();
                let mut idata = Data::<Interval>::new(&model);
                let enc = link_enclosures(&model, &geometry, &mut idata, &qb);
                for (k, l) in enc.iter().enumerate() {
                    let mid = [0, 1, 2].map(|a| 0.5 * (e[3].lo[3 * k + a] + e[3].hi[3 * k + a]));
                    let origin = l
                        .ends
                        .iter()
                        .min_by(|x, y| {
                            let d = |p: &reachguard::reach::PointEnclosure| {
                                (0..3)
                                    .map(|a| (p.center[a].mid() - mid[a]).powi(2))
                                    .sum::<f64>()
                            };
                            d(x).total_cmp(&d(y))
                        })
                        .unwrap();
                    let hull = origin.zonotope().unwrap().interval_hull();
                    for a in 0..3 {
                        push(3, hull[a].width(), e[3].hi[3 * k + a] - e[3].lo[3 * k + a]);
                    }
                }
            }
        }
    }
    let mut report =
        String::from("| quantity | intervals | median | p90 | max |\n|---|---|---|---|---|\n");
    for (k, name) in names.iter().enumerate() {
        let r = &mut ratios[k];
        if r.is_empty() {
            continue;
        }
        let count = r.len();
        let (med, p90) = (percentile(r, 0.5), percentile(r, 0.9));
        let max = r.iter().cloned().fold(0.0, f64::max);
        report.push_str(&format!(
            "| {name} | {count} | {med:.2} | {p90:.2} | {max:.1} |\n"
        ));
    }
    println!("{report}");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/target/tightness-report.md");
    std::fs::write(path, &report).unwrap();
}
