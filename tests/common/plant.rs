//! The true nonlinear PUMA 560 under computed-torque control as a drive runs
//! it, for the Monte Carlo soundness tests: RK4 with a fine step, the law
//! evaluated every minor cycle (`controller.sample_time`; 0 = at every RK4
//! stage) from a noisy measurement and the torque held in between, a
//! disturbance torque anywhere in `τ_ME` (constant, switching, bang-bang,
//! worst case in acceleration space), and checks of every sample against the
//! verifier's sets: `q`, `q̇`, the held torque, points of the link capsules and
//! the links' centres of mass, and the true distance to the human set.
#![allow(dead_code)]

use reachguard::interval::Interval;
use reachguard::robot::{Data, RobotModel, forward_kinematics, inertia_matrix, rnea};
use reachguard::trajectory::{JointState, Trajectory};
use reachguard::verify::ReachableSet;
use reachguard::zonotope::Zonotope;

use super::Rng;

/// How the disturbance torque `d(t) ∈ [−τ_ME, τ_ME]` behaves.
#[derive(Clone, Copy, Debug)]
pub enum Disturbance {
    /// A constant, random corner or interior value.
    Constant,
    /// Piecewise constant, switching at random times (5–50 ms).
    Switching,
    /// Bang-bang against the tracking error velocity: `d = τ_ME·sign(ė)` or
    /// its negation, pushing the error outward.
    BangBang,
    /// Bang-bang at a random frequency.
    Square,
    /// The worst case in acceleration space for one joint `j`:
    /// `d = ±τ_ME ∘ sign(row j of H⁻¹(q))`, the sign following `ė_j` (outward)
    /// or fixed.
    AccelerationWorst,
}

pub const DISTURBANCES: [Disturbance; 5] = [
    Disturbance::Constant,
    Disturbance::Switching,
    Disturbance::BangBang,
    Disturbance::Square,
    Disturbance::AccelerationWorst,
];

struct DisturbanceState {
    kind: Disturbance,
    value: Vec<f64>,
    next_switch: f64,
    freq: Vec<f64>,
    phase: Vec<f64>,
    sign: f64,
    joint: usize,
    follow_error: bool,
}

impl DisturbanceState {
    fn new(kind: Disturbance, tau_me: &[f64], rng: &mut Rng) -> Self {
        let pick = |rng: &mut Rng, t: f64| match rng.next_u64() % 3 {
            0 => t,
            1 => -t,
            _ => rng.uniform(-t, t),
        };
        DisturbanceState {
            kind,
            value: tau_me.iter().map(|&t| pick(rng, t)).collect(),
            next_switch: rng.uniform(0.005, 0.05),
            freq: tau_me.iter().map(|_| rng.uniform(2.0, 40.0)).collect(),
            phase: tau_me.iter().map(|_| rng.uniform(0.0, 6.3)).collect(),
            sign: if rng.unit() < 0.5 { 1.0 } else { -1.0 },
            joint: (rng.next_u64() % tau_me.len() as u64) as usize,
            follow_error: rng.unit() < 0.7,
        }
    }

    /// Advances the switching state to time `t` (between RK4 steps only, so the
    /// disturbance is constant within a step for the piecewise kinds).
    fn advance(&mut self, t: f64, tau_me: &[f64], rng: &mut Rng) {
        if let Disturbance::Switching = self.kind {
            while t >= self.next_switch {
                for (v, &m) in self.value.iter_mut().zip(tau_me) {
                    *v = if rng.unit() < 0.5 { m } else { -m };
                }
                self.next_switch += rng.uniform(0.005, 0.05);
            }
        }
    }

    /// The disturbance over the step starting at `t` with tracking error
    /// velocity `ed`; `hinv()` gives `H⁻¹` at the true state.
    fn value(
        &self,
        t: f64,
        hinv: impl FnOnce() -> nalgebra::DMatrix<f64>,
        ed: &[f64],
        tau_me: &[f64],
        out: &mut [f64],
    ) {
        let n = out.len();
        match self.kind {
            Disturbance::Constant | Disturbance::Switching => out.copy_from_slice(&self.value),
            Disturbance::BangBang => {
                for j in 0..n {
                    let s = if ed[j] >= 0.0 { 1.0 } else { -1.0 };
                    out[j] = self.sign * s * tau_me[j];
                }
            }
            Disturbance::Square => {
                for j in 0..n {
                    let s = (std::f64::consts::TAU * self.freq[j] * t + self.phase[j]).sin();
                    out[j] = if s >= 0.0 { tau_me[j] } else { -tau_me[j] };
                }
            }
            Disturbance::AccelerationWorst => {
                let hinv = hinv();
                let j = self.joint;
                // ë_j = … − (H⁻¹ d)_j: push the error outward (or one way)
                let s = if self.follow_error {
                    if ed[j] >= 0.0 { -1.0 } else { 1.0 }
                } else {
                    self.sign
                };
                for k in 0..n {
                    let r = hinv[(j, k)];
                    out[k] = s * if r >= 0.0 { tau_me[k] } else { -tau_me[k] };
                }
            }
        }
    }
}

/// How the drive's measurement error behaves (half-widths from the robot
/// file's `controller.measurement_error`).
#[derive(Clone, Copy, Debug)]
pub enum Noise {
    /// Exact measurements.
    None,
    /// Uniform in the box, fresh every sample.
    Uniform,
    /// A corner of the box, fresh every sample.
    Corners,
    /// Against the tracking error (the measurement reads the error smaller).
    Adversarial,
}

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
    pub disturbance: Disturbance,
    pub noise: Noise,
    /// Largest RK4 step, s.
    pub h: f64,
    pub t_end: f64,
}

/// The desired state at `t`, from the piece that starts at or before `t`:
/// a sample at a join (within 1e-9 s) takes the new piece, as the contract
/// says (`old`: the piece that ends there, for tests of a drive that breaks it).
pub fn desired_at(traj: &Trajectory, t: f64, old: bool) -> JointState {
    let mut start = 0.0;
    let last = traj.pieces.len() - 1;
    for (i, p) in traj.pieces.iter().enumerate() {
        let end = start + p.duration;
        let at_join = (t - end).abs() < 1e-9;
        if i == last || t < end - 1e-9 || (at_join && old) {
            let tau = (t - start).clamp(0.0, p.duration);
            return p.state_at(tau);
        }
        start = end;
    }
    unreachable!("a piece")
}

/// Simulates `run`, calling `observe` at every step point (including t = 0).
/// The right-hand side is smooth within a step: steps end at the samples
/// (where the held torque changes) and the disturbance is held over a step
/// (a zero-order-hold input, still anywhere in `τ_ME`; the state-dependent
/// kinds are decided from the state at the step's start).
pub fn simulate(run: &Run<'_>, rng: &mut Rng, mut observe: impl FnMut(&Sample)) {
    let model = run.model;
    let n = model.dof();
    let ctl = &model.controller;
    let tau_me = ctl.model_error.clone();
    let ts = ctl.sample_time;
    let mut dist = DisturbanceState::new(run.disturbance, &tau_me, rng);
    let mut data = Data::<f64>::new(model);
    let mut ddata = Data::<f64>::new(model);
    let (mut q, mut qd) = (run.q0.to_vec(), run.qd0.to_vec());
    let mut z = run.integral0.clone();
    // the drive's law at the measured state, with the sample's desired state
    let law = |data: &mut Data<f64>,
               rng: &mut Rng,
               t: f64,
               old: bool,
               q: &[f64],
               qd: &[f64],
               z: &[f64],
               tau: &mut [f64],
               err: &mut [f64]| {
        let s = desired_at(run.desired, t, old);
        let mut qm = q.to_vec();
        let mut qdm = qd.to_vec();
        for j in 0..n {
            let (eq, ev) = (ctl.measurement_error.q[j], ctl.measurement_error.qd[j]);
            let (a, b) = match run.noise {
                Noise::None => (0.0, 0.0),
                Noise::Uniform => (rng.uniform(-eq, eq), rng.uniform(-ev, ev)),
                Noise::Corners => (
                    if rng.unit() < 0.5 { eq } else { -eq },
                    if rng.unit() < 0.5 { ev } else { -ev },
                ),
                // read the error smaller: q̃ − q towards q_des − q
                Noise::Adversarial => {
                    let e = s.q[j] - q[j];
                    let ed = s.qd[j] - qd[j];
                    (eq * e.signum(), ev * ed.signum())
                }
            };
            qm[j] += a;
            qdm[j] += b;
        }
        let mut nu = vec![0.0; n];
        for j in 0..n {
            err[j] = s.q[j] - qm[j];
            nu[j] =
                s.qdd[j] + ctl.kp[j] * err[j] + ctl.kv[j] * (s.qd[j] - qdm[j]) + ctl.ki[j] * z[j];
        }
        rnea(model, data, &qm, &qdm, &nu, tau);
    };
    let accel = |data: &mut Data<f64>, q: &[f64], qd: &[f64], tau: &[f64], d: &[f64]| -> Vec<f64> {
        let total: Vec<f64> = tau.iter().zip(d).map(|(a, b)| a + b).collect();
        reachguard::robot::forward_dynamics(model, data, q, qd, &total)
            .expect("SPD inertia")
            .as_slice()
            .to_vec()
    };
    let mut t = 0.0;
    let mut tau = vec![0.0; n];
    let mut err = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut next_sample = 0.0;
    // the continuous law sees q̈_des jump at joins: RK4 steps must not
    // straddle them (the held torque of a sampled law does not change there)
    let mut joins = Vec::new();
    let mut acc = 0.0;
    for p in &run.desired.pieces {
        acc += p.duration;
        joins.push(acc);
    }
    let mut next_join = 0;
    loop {
        if ts > 0.0 && t >= next_sample - 1e-12 {
            law(&mut data, rng, t, false, &q, &qd, &z, &mut tau, &mut err);
            // rectangle rule on the measured error
            for j in 0..n {
                z[j] += ts * err[j];
            }
            next_sample += ts;
        } else if ts == 0.0 {
            law(&mut data, rng, t, false, &q, &qd, &z, &mut tau, &mut err);
        }
        observe(&Sample {
            t,
            q: q.clone(),
            qd: qd.clone(),
            tau: tau.clone(),
        });
        if t >= run.t_end - 1e-12 {
            break;
        }
        let mut t_next = ((t / run.h + 1e-9).floor() + 1.0) * run.h;
        if ts > 0.0 {
            t_next = t_next.min(next_sample);
        } else {
            while next_join < joins.len() && joins[next_join] <= t + 1e-12 {
                next_join += 1;
            }
            if next_join < joins.len() {
                t_next = t_next.min(joins[next_join]);
            }
        }
        t_next = t_next.min(run.t_end);
        let step = t_next - t;
        dist.advance(t, &tau_me, rng);
        let s = desired_at(run.desired, t, false);
        let ed: Vec<f64> = (0..n).map(|j| s.qd[j] - qd[j]).collect();
        let hinv = || {
            inertia_matrix(model, &mut ddata, &q)
                .try_inverse()
                .expect("SPD inertia")
        };
        dist.value(t, hinv, &ed, &tau_me, &mut d);
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        if ts > 0.0 {
            // the torque is held: only the state moves
            let a1 = accel(&mut data, &q, &qd, &tau, &d);
            let (q1, v1) = (add(&q, &qd, step / 2.0), add(&qd, &a1, step / 2.0));
            let a2 = accel(&mut data, &q1, &v1, &tau, &d);
            let (q2, v2) = (add(&q, &v1, step / 2.0), add(&qd, &a2, step / 2.0));
            let a3 = accel(&mut data, &q2, &v2, &tau, &d);
            let (q3, v3) = (add(&q, &v2, step), add(&qd, &a3, step));
            let a4 = accel(&mut data, &q3, &v3, &tau, &d);
            for j in 0..n {
                q[j] += step / 6.0 * (qd[j] + 2.0 * v1[j] + 2.0 * v2[j] + v3[j]);
                qd[j] += step / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
            }
        } else {
            // the law at every stage (its noise drawn per stage)
            // the stages belong to the step's own piece: at a join that ends the
            // step the last stage takes the old piece
            let stage = |data: &mut Data<f64>,
                         rng: &mut Rng,
                         ts_: f64,
                         old: bool,
                         q: &[f64],
                         qd: &[f64]| {
                let mut tq = vec![0.0; n];
                let mut e = vec![0.0; n];
                law(data, rng, ts_, old, q, qd, &z, &mut tq, &mut e);
                accel(data, q, qd, &tq, &d)
            };
            let a1 = stage(&mut data, rng, t, false, &q, &qd);
            let (q1, v1) = (add(&q, &qd, step / 2.0), add(&qd, &a1, step / 2.0));
            let a2 = stage(&mut data, rng, t + step / 2.0, false, &q1, &v1);
            let (q2, v2) = (add(&q, &v1, step / 2.0), add(&qd, &a2, step / 2.0));
            let a3 = stage(&mut data, rng, t + step / 2.0, false, &q2, &v2);
            let (q3, v3) = (add(&q, &v2, step), add(&qd, &a3, step));
            let a4 = stage(&mut data, rng, t_next, true, &q3, &v3);
            for j in 0..n {
                q[j] += step / 6.0 * (qd[j] + 2.0 * v1[j] + 2.0 * v2[j] + v3[j]);
                qd[j] += step / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
            }
            // the continuous integral of the error (Euler is enough here)
            let s = desired_at(run.desired, t, false);
            for j in 0..n {
                z[j] += step * (s.q[j] - q[j]);
            }
        }
        t = t_next;
    }
}

/// What an escape check found.
#[derive(Default, Debug)]
pub struct Tally {
    pub runs: usize,
    pub points: usize,
    pub escapes: usize,
    pub escapes_by: std::collections::BTreeMap<&'static str, usize>,
    pub first: Vec<String>,
}

impl Tally {
    pub fn escape(&mut self, what: &'static str, detail: String) {
        self.escapes += 1;
        *self.escapes_by.entry(what).or_default() += 1;
        if self.first.len() < 10 {
            self.first.push(format!("{what}: {detail}"));
        }
    }

    pub fn merge(&mut self, o: Tally, label: &str) {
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
    tally: &mut Tally,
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
