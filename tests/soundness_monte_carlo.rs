//! Monte Carlo containment: simulate the true nonlinear PUMA 560 under
//! computed torque as a drive runs it — the law evaluated every minor cycle
//! (4 ms and 1 ms, and continuously for reference) from a noisy measurement,
//! the torque held in between, PD and PID — with a disturbance torque
//! anywhere in `τ_ME` (constant, switching, bang-bang, and the worst case in
//! acceleration space), from initial states anywhere in the declared box,
//! along committed + candidate + the verifier's stop, and assert that every
//! sampled `q`, `q̇`, the held torque, points on every link capsule and every
//! link's centre of mass lie inside what the verifier returned for that time
//! interval, and that no robot point is closer to the human set than the
//! verdict's clearance. Zero escapes is the only pass.
//!
//! `cargo test --test soundness_monte_carlo` runs a few thousand runs over
//! varied trajectories; `cargo test --release --test soundness_monte_carlo --
//! --ignored` runs ≥ 100 000 and the tightness report.

mod common;

use std::sync::{Arc, Mutex};

use common::Rng;
use common::plant::{
    Checked, DISTURBANCES, EscapeTally, HumanCheck, LinkPoints, Noise, Run, TrueDrive,
    check_sample, normalised, simulate,
};
use common::scenario::master;
use rayon::prelude::*;
use reachguard::cells::TorqueEngine;
use reachguard::interval::Interval;
use reachguard::reach::{CartesianModel, Linearization};
use reachguard::robot::{Data, PUMA560_TOML, RobotModel};
use reachguard::sim::DriveTiming;
use reachguard::trajectory::Trajectory;
use reachguard::verify::{
    Candidate, DynamicsBounds, Human, LightCurtain, MeasuredState, Options, StateUncertainty,
    Verifier, VerifierConfig, VerifyRequest,
};

/// A controller of the PUMA 560 (same arm, same cell table).
#[derive(Clone, Copy, Debug)]
enum Variant {
    /// PD, the paper's 4 ms minor cycle, encoder noise.
    Pd4ms,
    /// PD at 1 ms (sets on the 4 ms grid: four samples per interval).
    Pd1ms,
    /// PID at 4 ms.
    Pid4ms,
    /// PD at 8 ms with ten times the encoder noise (1e-4 rad, 1e-3 rad/s):
    /// the drift under a held torque and the noise matter.
    Pd8msNoisy,
    /// PD evaluated continuously with exact measurements (the idealisation).
    Continuous,
    /// PD at 4 ms with exact measurements (the report's reference: what the
    /// hold alone costs).
    Pd4msExact,
}

const VARIANTS: [Variant; 5] = [
    Variant::Pd4ms,
    Variant::Pd1ms,
    Variant::Pid4ms,
    Variant::Pd8msNoisy,
    Variant::Continuous,
];

/// The PUMA file's drive measurement and state-uncertainty lines, edited by
/// the variants (each occurs once; `variant_model` checks the edit took).
const ENCODER: &str = "encoder_resolution = [1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5]";
const VELOCITY: &str = "velocity.declared.error = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]";
const FLOOR_Q: &str = "q = [1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5]    #";
const FLOOR_QD: &str = "qd = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   #";

/// `text` with an exact drive measurement (no encoder error, no velocity
/// error).
fn exact(text: String) -> String {
    text.replace(
        ENCODER,
        "encoder_resolution = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    )
    .replace(
        VELOCITY,
        "velocity.declared.error = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    )
}

fn variant_model(v: Variant) -> RobotModel {
    let text = match v {
        Variant::Pd4ms => PUMA560_TOML.to_string(),
        Variant::Pd1ms => PUMA560_TOML.replace("sample_time = 0.004", "sample_time = 0.001"),
        Variant::Pid4ms => PUMA560_TOML.replace(
            "law = \"pd\"",
            "law = \"pid\"\nki = [20.0, 20.0, 20.0, 20.0, 20.0, 20.0]",
        ),
        Variant::Pd8msNoisy => PUMA560_TOML
            .replace("sample_time = 0.004", "sample_time = 0.008")
            .replace(
                ENCODER,
                "encoder_resolution = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]",
            )
            .replace(
                VELOCITY,
                "velocity.declared.error = [1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3]",
            )
            // a request's state is no better than the drive's measurement
            .replace(FLOOR_Q, "q = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]    #")
            .replace(FLOOR_QD, "qd = [1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3]   #"),
        Variant::Pd4msExact => exact(PUMA560_TOML.to_string()),
        Variant::Continuous => {
            exact(PUMA560_TOML.replace("sample_time = 0.004", "sample_time = 0.0"))
        }
    };
    assert_ne!(text, "", "variant");
    let m = RobotModel::from_toml_str(&text, "<variant>").expect("a valid variant");
    match v {
        Variant::Pd1ms => assert_eq!(m.controller.sample_time, 0.001),
        Variant::Pid4ms => assert_eq!(m.controller.ki[0], 20.0),
        Variant::Continuous => assert_eq!(m.controller.measurement_error.qd[0], 0.0),
        Variant::Pd8msNoisy => {
            assert_eq!(m.controller.measurement_error.q[0], 1e-4);
            assert_eq!(m.controller.measurement_error.qd[0], 1e-3);
            assert_eq!(m.state_uncertainty.qd[5], 1e-3);
        }
        Variant::Pd4msExact => {
            assert_eq!(m.controller.measurement_error.q[0], 0.0);
            assert_eq!(m.controller.measurement_error.qd[0], 0.0);
        }
        Variant::Pd4ms => {}
    }
    m
}

/// The verifier of a variant: `W` and torques from the PUMA's cell table
/// (the dynamics are the same; only the controller differs).
fn verifier(v: Variant) -> Verifier {
    let (base, table) = common::puma_table();
    let inertia = DynamicsBounds::from_table(&table, &base).unwrap();
    let engine = TorqueEngine::table(table, &base).unwrap();
    Verifier::new(
        Arc::new(variant_model(v)),
        &inertia,
        engine,
        VerifierConfig::default(),
    )
    .expect("a valid verifier")
}

/// A random request: a quintic master between random configurations inside
/// the limits (speeds within 90 % of the limit), a random point along it, an
/// initial tracking error, the uncertainty at or above the floors, and a
/// random curtain (none, far, near, latched).
fn random_request(model: &RobotModel, rng: &mut Rng) -> VerifyRequest {
    random_request_with(model, rng, true)
}

/// [`random_request`], with major cycles off the sample grid or not.
fn random_request_with(model: &RobotModel, rng: &mut Rng, off_grid: bool) -> VerifyRequest {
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
    // major cycles on the sample grid (the usual case) and one that is not,
    // so that joins fall between samples (pulses)
    let pick = (rng.next_u64() % 3) as usize;
    let cycle = [0.08, 0.1, if off_grid { 0.0913 } else { 0.1 }][pick];
    let t0 = rng.uniform(0.0, (t_m - 2.0 * cycle).max(0.0));
    let s = m.state_at(t0).unwrap();
    let committed = m.slice(t0, t0 + cycle).unwrap();
    let follow = m.slice(t0 + cycle, t0 + 2.0 * cycle).unwrap();
    let floor = &model.state_uncertainty;
    let uq = rng.uniform(1.0, 20.0);
    let uqd = rng.uniform(1.0, 20.0);
    let curtains = match rng.next_u64() % 4 {
        0 => vec![],
        k => {
            let dirs = [
                [1.0, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, -1.0, 0.0],
            ];
            vec![LightCurtain {
                normal: dirs[(rng.next_u64() % 4) as usize],
                offset: if k == 1 { 2.5 } else { rng.uniform(0.5, 1.6) },
                since_interrupted: (k == 3).then(|| rng.uniform(0.0, 0.1)),
            }]
        }
    };
    let integral = (model.controller.law == reachguard::robot::ControlLaw::Pid)
        .then(|| (0..n).map(|_| rng.uniform(-1e-4, 1e-4)).collect());
    VerifyRequest {
        // the measured state: the desired one plus a tracking error
        state: MeasuredState::new(
            (0..n).map(|j| s.q[j] + rng.uniform(-1e-3, 1e-3)).collect(),
            (0..n).map(|j| s.qd[j] + rng.uniform(-5e-3, 5e-3)).collect(),
        )
        .with_integral(integral),
        state_uncertainty: Some(StateUncertainty {
            q: floor.q.iter().map(|x| x * uq).collect(),
            qd: floor.qd.iter().map(|x| x * uqd).collect(),
        }),
        committed,
        candidates: vec![Candidate::follow("follow", follow), Candidate::stop("stop")],
        human: Human {
            light_curtains: curtains,
            v_max: (rng.unit() < 0.5).then_some(2.0),
            response_time: None,
        },
        options: Options { include_sets: true },
    }
}

/// The desired trajectory of candidate `ci` of `req` with its verdict's stop.
fn desired(req: &VerifyRequest, ci: usize, stop: Option<&Trajectory>) -> Trajectory {
    let mut d: Trajectory = req.committed.clone();
    if let Some(t) = &req.candidates[ci].trajectory {
        d.append(t);
    }
    if let Some(stop) = stop {
        d.append(stop);
    }
    d
}

/// Counts of what a Monte Carlo campaign saw.
#[derive(Default)]
struct Campaign {
    tally: EscapeTally,
    verdicts: [usize; 2],
    reasons: std::collections::BTreeMap<String, usize>,
    clearance_checks: usize,
}

/// Runs `scenarios` random requests per variant and `runs` simulations per
/// verdict; link points and the clearance every fourth step point.
fn monte_carlo(seed: u64, scenarios: usize, runs: usize) -> Campaign {
    monte_carlo_of(&VARIANTS, TrueDrive::default(), seed, scenarios, runs)
}

/// [`monte_carlo`] over `variants`, the simulated drive running as `drive`
/// says while the verifier assumes the default.
fn monte_carlo_of(
    variants: &[Variant],
    drive: TrueDrive,
    seed: u64,
    scenarios: usize,
    runs: usize,
) -> Campaign {
    let total = Mutex::new(Campaign::default());
    for (vi, &variant) in variants.iter().enumerate() {
        let v = verifier(variant);
        let model = v.model().clone();
        let cfg = v.config().clone();
        for sc in 0..scenarios {
            let mut rng = Rng::new(seed ^ ((vi * 10_000 + sc) as u64).wrapping_mul(0x9E37_79B9));
            let req = random_request(&model, &mut rng);
            let resp = v.verify(&req).expect("a valid request");
            for (ci, verdict) in resp.verdicts.iter().enumerate() {
                {
                    let mut t = total.lock().unwrap();
                    t.verdicts[verdict.safe as usize] += 1;
                    *t.reasons
                        .entry(format!("{:?}", verdict.reason))
                        .or_default() += 1;
                }
                let sets = verdict.sets.as_ref().unwrap();
                if sets.is_empty() {
                    continue;
                }
                let desired = desired(&req, ci, verdict.stop.as_ref());
                let t_end = sets.last().unwrap().t1.min(desired.total_duration());
                let checked = Checked::new(sets);
                let human = verdict
                    .clearance
                    .filter(|_| !req.human.light_curtains.is_empty())
                    .map(|clearance| HumanCheck {
                        curtains: req
                            .human
                            .light_curtains
                            .iter()
                            .map(|c| {
                                let (n, d) = normalised(c.normal, c.offset);
                                (n, d, c.since_interrupted.unwrap_or(0.0))
                            })
                            .collect(),
                        v_max: req.human.v_max.unwrap_or(cfg.floors.v_max),
                        response_time: req.human.response_time.unwrap_or(cfg.floors.response_time),
                        clearance,
                    });
                let n = model.dof();
                let unc = req.state_uncertainty.as_ref().unwrap();
                (0..runs).into_par_iter().for_each(|run| {
                    let mut rng = Rng::new(
                        seed ^ ((vi * 10_000_000 + sc * 1000 + ci * 100 + run) as u64)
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
                    let q0: Vec<f64> = (0..n).map(|j| pick(&mut rng, req.state.q[j], unc.q[j])).collect();
                    let qd0: Vec<f64> =
                        (0..n).map(|j| pick(&mut rng, req.state.qd[j], unc.qd[j])).collect();
                    let kind = DISTURBANCES[run % DISTURBANCES.len()];
                    let noise = [Noise::Uniform, Noise::Corners, Noise::Adversarial][run % 3];
                    let points = LinkPoints::random(&model, 3, &mut rng);
                    let sim = Run {
                        model: &model,
                        desired: &desired,
                        q0: &q0,
                        qd0: &qd0,
                        integral0: req.state.integral.clone().unwrap_or_else(|| vec![0.0; n]),
                        disturbance: kind,
                        noise,
                        h: 5e-4,
                        t_end,
                        drive,
                    };
                    let mut tally = EscapeTally::default();
                    let mut data = Data::<f64>::new(&model);
                    let mut step = 0usize;
                    let mut clearance_checks = 0;
                    simulate(&sim, rng, |s| {
                        let with_points = step.is_multiple_of(4);
                        step += 1;
                        if with_points && human.is_some() {
                            clearance_checks += points.surface.len();
                        }
                        check_sample(
                            &model,
                            &mut data,
                            &checked,
                            s,
                            with_points.then_some(&points),
                            human.as_ref(),
                            &mut tally,
                        )
                    });
                    tally.runs = 1;
                    let mut t = total.lock().unwrap();
                    t.clearance_checks += clearance_checks;
                    t.tally.merge(
                        tally,
                        &format!("{variant:?} scenario {sc} candidate {ci} run {run} ({kind:?}, {noise:?})"),
                    );
                });
            }
        }
    }
    let c = total.into_inner().unwrap();
    eprintln!(
        "Monte Carlo: {} runs, {} sampled points, {} clearance checks, {} escapes {:?}; verdicts safe/unsafe {}/{} {:?}",
        c.tally.runs,
        c.tally.points,
        c.clearance_checks,
        c.tally.escapes,
        c.tally.escapes_by,
        c.verdicts[1],
        c.verdicts[0],
        c.reasons
    );
    c
}

#[test]
fn sampled_plant_stays_inside_the_verified_sets() {
    let env = |k: &str, d: usize| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let c = monte_carlo(0x5EED, env("MC_SCENARIOS", 4), env("MC_RUNS", 50));
    assert!(
        c.tally.runs >= 1500 || std::env::var("MC_SCENARIOS").is_ok(),
        "only {} runs",
        c.tally.runs
    );
    assert_eq!(c.tally.escapes, 0, "escapes: {:#?}", c.tally.first);
    assert!(
        c.verdicts[0] > 0 && c.verdicts[1] > 0,
        "both kinds of verdict are exercised"
    );
    assert!(c.clearance_checks > 0, "the clearance is exercised");
}

/// Mutation checks of the drive (issue #26): the verifier assumes samples at
/// `t_k + i·T_s`, each torque applied at its own sample, from a measurement
/// within `controller.measurement_error`. A drive whose samples fall 2 ms
/// later, one that applies each torque one sample after its measurement, and
/// one that estimates its velocity by backward difference of a 2e-5 rad
/// encoder (the PUMA file's 1e-5 rad position error is that encoder's half
/// step; its 1e-4 rad/s velocity error is 50× below the difference's
/// 5e-3 rad/s quantisation) each break an assumption, and the sampled plant
/// must then leave the sets somewhere — else these Monte Carlo runs could not
/// see the assumption at all. The same campaign with the drive the verifier
/// assumes is the control: no escape. (Until the robot file and the request
/// state the drive, these escapes are what an undeclared drive does; once
/// they do, the verifier told the truth must show none.)
#[test]
fn a_drive_off_the_assumed_one_leaves_the_sets() {
    let variants = [Variant::Pd4ms, Variant::Pid4ms];
    let (scenarios, runs) = (4, 24);
    let control = monte_carlo_of(&variants, TrueDrive::default(), 0xD21E, scenarios, runs);
    assert_eq!(
        control.tally.escapes, 0,
        "escapes: {:#?}",
        control.tally.first
    );
    let timing = |phase, delay| TrueDrive {
        timing: Some(DriveTiming { phase, delay }),
        encoder: None,
    };
    let estimator = TrueDrive {
        timing: None,
        encoder: Some(2e-5),
    };
    for (what, drive) in [
        ("samples 2 ms after t_k", timing(0.002, 0)),
        ("one sample of delay", timing(0.0, 1)),
        ("velocity by backward difference", estimator),
    ] {
        let c = monte_carlo_of(&variants, drive, 0xD21E, scenarios, runs);
        eprintln!(
            "{what}: {} escapes in {} points {:?}",
            c.tally.escapes, c.tally.points, c.tally.escapes_by
        );
        assert!(
            c.tally.escapes > 0,
            "{what}: no escape in {} points — the Monte Carlo cannot see this assumption",
            c.tally.points
        );
    }
}

#[test]
#[ignore = "long: ≥ 100 000 runs; run with --release -- --ignored"]
fn sampled_plant_stays_inside_the_verified_sets_long() {
    let c = monte_carlo(0xC0FFEE, 80, 128);
    assert!(c.tally.runs >= 100_000, "only {} runs", c.tally.runs);
    assert_eq!(c.tally.escapes, 0, "escapes: {:#?}", c.tally.first);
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

/// Tightness report: computed width / sampled width of `q`, `q̇`, the held
/// torque and the link frame origins (x, y, z) per time interval, over
/// Monte Carlo runs of the default controller (PD at 4 ms with noise, or
/// `TIGHTNESS_VARIANT=continuous` for the idealised loop); written to
/// `target/tightness-report.md` and printed.
#[test]
#[ignore = "report: cargo test --release --test soundness_monte_carlo -- --ignored tightness_report"]
fn tightness_report() {
    let variant = match std::env::var("TIGHTNESS_VARIANT").as_deref() {
        Ok("continuous") => Variant::Continuous,
        Ok("1ms") => Variant::Pd1ms,
        Ok("pid") => Variant::Pid4ms,
        Ok("noisy") => Variant::Pd8msNoisy,
        Ok("exact") => Variant::Pd4msExact,
        _ => Variant::Pd4ms,
    };
    let v = verifier(variant);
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
    let off_grid = std::env::var("TIGHTNESS_ON_GRID").is_err();
    for sc in 0..24 {
        let mut rng = Rng::new(0x7157 ^ (sc as u64).wrapping_mul(0x9E37_79B9));
        let req = random_request_with(&model, &mut rng, off_grid);
        let resp = v.verify(&req).unwrap();
        for (ci, verdict) in resp.verdicts.iter().enumerate() {
            let sets = verdict.sets.as_ref().unwrap();
            if sets.is_empty() {
                continue;
            }
            let desired = desired(&req, ci, verdict.stop.as_ref());
            let t_end = sets.last().unwrap().t1.min(desired.total_duration());
            let unc = req.state_uncertainty.as_ref().unwrap();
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
                    .map(|j| pick(&mut rng, req.state.q[j], unc.q[j]))
                    .collect();
                let qd0: Vec<f64> = (0..n)
                    .map(|j| pick(&mut rng, req.state.qd[j], unc.qd[j]))
                    .collect();
                let sim = Run {
                    model: &model,
                    desired: &desired,
                    q0: &q0,
                    qd0: &qd0,
                    integral0: req.state.integral.clone().unwrap_or_else(|| vec![0.0; n]),
                    disturbance: DISTURBANCES[run % DISTURBANCES.len()],
                    noise: [Noise::Uniform, Noise::Corners, Noise::Adversarial][run % 3],
                    h: 5e-4,
                    t_end,
                    drive: TrueDrive::default(),
                };
                simulate(&sim, rng, |s| {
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
                });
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
                // the enclosure of frame origin O_k over the set's joint box, per axis
                let qb: Vec<Interval> = (0..n)
                    .map(|j| Interval::new(set.q_lo[j], set.q_hi[j]).unwrap())
                    .collect();
                let lin = Linearization::new(&model, &geometry, &qb);
                for k in 0..n {
                    let Some(origin) = lin.origin(k) else {
                        continue;
                    };
                    let hull = origin.zonotope().unwrap().interval_hull();
                    for a in 0..3 {
                        push(3, hull[a].width(), e[3].hi[3 * k + a] - e[3].lo[3 * k + a]);
                    }
                }
            }
        }
    }
    let mut report = format!(
        "controller {variant:?}, joins off the sample grid: {off_grid}\n\n| quantity | intervals | median | p90 | max |\n|---|---|---|---|---|\n"
    );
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
