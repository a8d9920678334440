//! The true nonlinear PUMA 560 under computed-torque control as a drive runs
//! it, for the Monte Carlo soundness tests (the library's `reachguard::sim`
//! closed loop of plant, drive and disturbance): RK4 with a fine step, the law
//! evaluated every minor cycle (`controller.sample_time`; 0 = at every RK4
//! stage) from a noisy measurement and the torque held in between, a
//! disturbance torque anywhere in `τ_ME` (constant, switching, bang-bang,
//! worst case in acceleration space), and checks of every sample against the
//! verifier's sets: `q`, `q̇`, the held torque, points of the link capsules and
//! the links' centres of mass, and the true distance to the human set.
#![allow(dead_code)]

use std::sync::Arc;

use reachguard::interval::Interval;
use reachguard::robot::{Data, RobotModel, forward_kinematics};
use reachguard::sim::{ClosedLoop, Drive, DriveTiming, Plant, Randomness, Schedule, Sensor};
use reachguard::trajectory::Trajectory;
use reachguard::verify::ReachableSet;
use reachguard::zonotope::Zonotope;

// re-exported for the tests that use them (not every test binary does)
#[allow(unused_imports)]
pub use reachguard::sim::{DISTURBANCES, DisturbanceKind, Noise, desired_at};

use super::Rng;

/// One sampled point of a simulated run.
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// The torque the drive holds at `t` (computed at the last sample).
    pub tau: Vec<f64>,
}

/// The simulation settings of one run.
pub struct Run<'a> {
    pub model: &'a RobotModel,
    /// The desired trajectory (times relative to its start).
    pub desired: &'a Trajectory,
    pub q0: &'a [f64],
    pub qd0: &'a [f64],
    /// The controller's integral `∫e` at t = 0 (PID).
    pub integral0: Vec<f64>,
    pub disturbance: DisturbanceKind,
    pub noise: Noise,
    /// Largest RK4 step, s.
    pub h: f64,
    pub t_end: f64,
    /// The drive as the plant runs it: the verifier's model is the default;
    /// anything else is a mutation check.
    pub drive: TrueDrive,
}

/// Where the simulated drive differs from what the verifier is told (the
/// default: nowhere).
#[derive(Clone, Copy, Debug, Default)]
pub struct TrueDrive {
    /// When it samples and applies (`None`: as the robot file states,
    /// `DriveTiming::stated`).
    pub timing: Option<DriveTiming>,
    /// `Some(r)`: positions quantised to an encoder of resolution `r` (rad)
    /// and the velocity by backward difference of them; `None`: positions and
    /// velocities measured within the declared bound.
    pub encoder: Option<f64>,
}

/// Simulates `run`, calling `observe` at every step point (including t = 0):
/// the library's closed loop (`reachguard::sim::ClosedLoop`, the one the
/// simulator runs) on the drive's own clock, RK4 steps on the grid of
/// `run.h` ending at the samples (where the held torque changes), one random
/// stream for the measurement noise and the disturbance. `sample_time = 0`
/// evaluates the law at every RK4 stage (the paper's continuous
/// idealisation), which only these tests need.
pub fn simulate(run: &Run<'_>, rng: Rng, mut observe: impl FnMut(&Sample)) {
    let model = Arc::new(run.model.clone());
    let n = model.dof();
    let sensor = Sensor::new(
        run.noise,
        vec![run.drive.encoder.unwrap_or(0.0); n],
        model.controller.measurement_error.clone(),
    )
    .expect("a sensor inside the measurement error");
    let mut drive = Drive::new(model.clone(), sensor, run.desired.clone(), 0.0);
    if run.drive.encoder.is_some() {
        drive = drive.estimating_velocity();
    }
    drive.set_integral(&run.integral0);
    let plant = Plant::new(model, run.q0, run.qd0);
    let schedule = Schedule::Clocked {
        grid: run.h,
        end: run.t_end,
    };
    let mut closed_loop = ClosedLoop::new(
        plant,
        drive,
        run.disturbance,
        Randomness::Shared(rng),
        schedule,
    );
    if let Some(timing) = run.drive.timing {
        closed_loop = closed_loop.with_timing(timing);
    }
    closed_loop
        .run(|lp, point| {
            observe(&Sample {
                t: point.t,
                q: lp.plant().q.clone(),
                qd: lp.plant().qd.clone(),
                tau: lp.torque().to_vec(),
            })
        })
        .expect("SPD inertia");
}

/// What an escape check found.
#[derive(Default, Debug)]
pub struct EscapeTally {
    pub runs: usize,
    pub points: usize,
    pub escapes: usize,
    pub escapes_by: std::collections::BTreeMap<&'static str, usize>,
    pub first: Vec<String>,
}

impl EscapeTally {
    pub fn escape(&mut self, what: &'static str, detail: String) {
        self.escapes += 1;
        *self.escapes_by.entry(what).or_default() += 1;
        if self.first.len() < 10 {
            self.first.push(format!("{what}: {detail}"));
        }
    }

    pub fn merge(&mut self, o: EscapeTally, label: &str) {
        self.runs += o.runs;
        self.points += o.points;
        self.escapes += o.escapes;
        for (k, v) in o.escapes_by {
            *self.escapes_by.entry(k).or_default() += v;
        }
        for e in o.first {
            if self.first.len() < 10 {
                self.first.push(format!("{label}: {e}"));
            }
        }
    }
}

/// An outer polytope of a 3-D zonotope for fast escape tests: the slabs
/// `|nᵀ(x − c)| ≤ Σ|nᵀg|` for every generator cross product `n` and the axes.
/// Each slab contains the zonotope for *any* `n` (a support bound), and for the
/// facet normals their intersection is the zonotope itself, so a point outside
/// a slab (beyond a 1e-12 relative rounding margin) has escaped.
pub struct Slabs {
    center: [f64; 3],
    slabs: Vec<([f64; 3], f64)>,
}

impl Slabs {
    pub fn new(z: &Zonotope<3>) -> Self {
        let g: Vec<[f64; 3]> = z.generators().iter().map(|v| [v[0], v[1], v[2]]).collect();
        let mut normals = vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for i in 0..g.len() {
            for j in i + 1..g.len() {
                let (a, b) = (g[i], g[j]);
                let n = [
                    a[1] * b[2] - a[2] * b[1],
                    a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0],
                ];
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                if len > 1e-300 {
                    normals.push([n[0] / len, n[1] / len, n[2] / len]);
                }
            }
        }
        let slabs = normals
            .into_iter()
            .map(|n| {
                let h: f64 = g
                    .iter()
                    .map(|v| (n[0] * v[0] + n[1] * v[1] + n[2] * v[2]).abs())
                    .sum();
                (n, h)
            })
            .collect();
        let c = z.center();
        Slabs {
            center: [c[0], c[1], c[2]],
            slabs,
        }
    }

    /// Whether `p` is provably outside (beyond the rounding margin).
    pub fn excludes(&self, p: [f64; 3]) -> bool {
        let d = [
            p[0] - self.center[0],
            p[1] - self.center[1],
            p[2] - self.center[2],
        ];
        self.slabs.iter().any(|(n, h)| {
            let v = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]).abs();
            v > h * (1.0 + 1e-12) + 1e-14
        })
    }
}

/// The points checked on each capsule of each link: a segment point plus the
/// radius along a direction, in the link frame (fixed per run), and each
/// link's centre of mass.
pub struct LinkPoints {
    /// `(link, capsule, point in the link frame)`.
    pub surface: Vec<(usize, usize, [f64; 3])>,
    /// `(link, centre of mass)` for links with mass.
    pub coms: Vec<(usize, [f64; 3])>,
}

impl LinkPoints {
    /// `per_capsule` random surface points on every capsule (two of them the
    /// ends' outermost points along random directions) and every centre of mass.
    pub fn random(model: &RobotModel, per_capsule: usize, rng: &mut Rng) -> Self {
        let mut surface = Vec::new();
        for (k, l) in model.links.iter().enumerate() {
            for (c, cap) in l.collision.iter().enumerate() {
                for i in 0..per_capsule {
                    let s = match i {
                        0 => 0.0,
                        1 => 1.0,
                        _ => rng.unit(),
                    };
                    let u = unit(rng);
                    let x: [f64; 3] = std::array::from_fn(|a| {
                        cap.a[a] + s * (cap.b[a] - cap.a[a]) + cap.radius * u[a]
                    });
                    surface.push((k, c, x));
                }
            }
        }
        let coms = model
            .links
            .iter()
            .enumerate()
            .filter(|(_, l)| l.mass > 0.0)
            .map(|(k, l)| (k, l.com))
            .collect();
        LinkPoints { surface, coms }
    }
}

pub fn unit(rng: &mut Rng) -> [f64; 3] {
    loop {
        let v = [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n <= 1.0 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

/// The human side of a check: the curtains as the verifier saw them, the
/// verdict's clearance, and the time up to which it holds.
pub struct HumanCheck {
    /// `(unit normal, offset, latched time)` per curtain (normalised).
    pub curtains: Vec<([f64; 3], f64, f64)>,
    pub v_max: f64,
    pub response_time: f64,
    /// The verdict's clearance, m.
    pub clearance: f64,
}

impl HumanCheck {
    /// The true margin of a robot point `x` at time `t` to the human set:
    /// the least `d̂ − v (t_r + s + t) − n̂ᵀx` over the curtains.
    pub fn margin(&self, t: f64, x: [f64; 3]) -> f64 {
        self.curtains
            .iter()
            .map(|(n, d, s)| {
                d - self.v_max * (self.response_time + s + t)
                    - (n[0] * x[0] + n[1] * x[1] + n[2] * x[2])
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The sets of a verdict, prepared for fast checks.
pub struct Checked<'a> {
    pub sets: &'a [ReachableSet],
    /// Per set: per capsule zonotope, `(link, slabs)`.
    pub capsules: Vec<Vec<(usize, Slabs)>>,
}

impl<'a> Checked<'a> {
    pub fn new(sets: &'a [ReachableSet]) -> Self {
        let capsules = sets
            .iter()
            .map(|s| {
                s.links
                    .iter()
                    .map(|l| {
                        let z = Zonotope::new(
                            l.center.into(),
                            l.generators.iter().map(|g| (*g).into()).collect(),
                        )
                        .expect("a valid zonotope");
                        (l.link, Slabs::new(&z))
                    })
                    .collect()
            })
            .collect();
        Checked { sets, capsules }
    }
}

/// Checks one sample against the sets of the intervals that contain its time
/// (two at a grid point): `q`, `q̇`, the held torque, and — when `points` is
/// given — the link points in their capsules' zonotopes (a centre of mass in
/// any of its link's) and their true margin to the human set against the
/// verdict's clearance.
pub fn check_sample(
    model: &RobotModel,
    data: &mut Data<f64>,
    c: &Checked<'_>,
    s: &Sample,
    points: Option<&LinkPoints>,
    human: Option<&HumanCheck>,
    tally: &mut EscapeTally,
) {
    let holders: Vec<usize> = c
        .sets
        .iter()
        .enumerate()
        .filter(|(_, set)| set.t0 <= s.t && s.t <= set.t1)
        .map(|(i, _)| i)
        .collect();
    if holders.is_empty() {
        return;
    }
    tally.points += 1;
    let inside = |lo: f64, x: f64, hi: f64| lo <= x && x <= hi;
    let ok_any = |f: &dyn Fn(&ReachableSet) -> bool| holders.iter().any(|&i| f(&c.sets[i]));
    for j in 0..model.dof() {
        if !ok_any(&|set| inside(set.q_lo[j], s.q[j], set.q_hi[j])) {
            let set = &c.sets[holders[0]];
            tally.escape(
                "q",
                format!(
                    "t={} q[{j}]={} ∉ [{}, {}]",
                    s.t, s.q[j], set.q_lo[j], set.q_hi[j]
                ),
            );
        }
        if !ok_any(&|set| inside(set.qd_lo[j], s.qd[j], set.qd_hi[j])) {
            let set = &c.sets[holders[0]];
            tally.escape(
                "qd",
                format!(
                    "t={} qd[{j}]={} ∉ [{}, {}]",
                    s.t, s.qd[j], set.qd_lo[j], set.qd_hi[j]
                ),
            );
        }
        let with_tau: Vec<&ReachableSet> = holders
            .iter()
            .map(|&i| &c.sets[i])
            .filter(|set| set.tau_lo.is_some())
            .collect();
        if !with_tau.is_empty()
            && !with_tau.iter().any(|set| {
                inside(
                    set.tau_lo.as_ref().unwrap()[j],
                    s.tau[j],
                    set.tau_hi.as_ref().unwrap()[j],
                )
            })
        {
            let set = with_tau[0];
            tally.escape(
                "tau",
                format!(
                    "t={} tau[{j}]={} ∉ [{}, {}]",
                    s.t,
                    s.tau[j],
                    set.tau_lo.as_ref().unwrap()[j],
                    set.tau_hi.as_ref().unwrap()[j]
                ),
            );
        }
    }
    let Some(points) = points else {
        return;
    };
    let frames = forward_kinematics(model, data, &s.q).to_vec();
    for &(k, cap, x) in &points.surface {
        let p = frames[k].apply(x);
        let inside = holders.iter().any(|&i| {
            c.capsules[i]
                .iter()
                .filter(|(l, _)| *l == k)
                .nth(cap)
                .is_some_and(|(_, z)| !z.excludes(p))
        });
        if !inside {
            tally.escape(
                "capsule point",
                format!(
                    "t={} link {k} capsule {cap} point {p:?} outside its zonotope",
                    s.t
                ),
            );
        }
        if let Some(h) = human {
            let m = h.margin(s.t, p);
            if m < h.clearance - 1e-9 {
                tally.escape(
                    "clearance",
                    format!(
                        "t={} link {k} point {p:?}: true margin {m} < the verdict's clearance {}",
                        s.t, h.clearance
                    ),
                );
            }
        }
    }
    for &(k, com) in &points.coms {
        let p = frames[k].apply(com);
        let inside = holders
            .iter()
            .any(|&i| c.capsules[i].iter().any(|(l, z)| *l == k && !z.excludes(p)));
        if !inside {
            tally.escape(
                "centre of mass",
                format!(
                    "t={} link {k} centre of mass {p:?} outside its zonotopes",
                    s.t
                ),
            );
        }
    }
}

/// `|n|` and the normalised curtain as the verifier sees it.
pub fn normalised(n: [f64; 3], d: f64) -> ([f64; 3], f64) {
    let len =
        Interval::point(n[0]).sqr() + Interval::point(n[1]).sqr() + Interval::point(n[2]).sqr();
    let l = len.sqrt().mid();
    ([n[0] / l, n[1] / l, n[2] / l], d / l)
}
