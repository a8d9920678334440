//! The true nonlinear PUMA 560 under continuous computed-torque control, for
//! the Monte Carlo soundness tests: RK4 with a fine step, the control law
//! evaluated at every stage, a disturbance torque anywhere in `τ_ME`, and
//! checks of every sample against the verifier's sets.
#![allow(dead_code)]

use reachguard::robot::{Data, RobotModel, forward_dynamics, forward_kinematics, rnea};
use reachguard::trajectory::Trajectory;
use reachguard::verify::SetOut;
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
}

pub const DISTURBANCES: [Disturbance; 4] = [
    Disturbance::Constant,
    Disturbance::Switching,
    Disturbance::BangBang,
    Disturbance::Square,
];

struct DisturbanceState {
    kind: Disturbance,
    value: Vec<f64>,
    next_switch: f64,
    freq: Vec<f64>,
    phase: Vec<f64>,
    sign: f64,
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

    fn value(&self, t: f64, ed: &[f64], tau_me: &[f64], out: &mut [f64]) {
        for j in 0..out.len() {
            out[j] = match self.kind {
                Disturbance::Constant | Disturbance::Switching => self.value[j],
                Disturbance::BangBang => {
                    let s = if ed[j] >= 0.0 { 1.0 } else { -1.0 };
                    self.sign * s * tau_me[j]
                }
                Disturbance::Square => {
                    let s = (std::f64::consts::TAU * self.freq[j] * t + self.phase[j]).sin();
                    if s >= 0.0 { tau_me[j] } else { -tau_me[j] }
                }
            };
        }
    }
}

/// One sampled point of a simulated run.
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    /// The demanded (computed) torque at `t`.
    pub tau: Vec<f64>,
}

/// Simulates the plant from `(q0, qd0)` tracking `desired` (times relative to
/// its start) until `t_end` with RK4 steps of at most `h`, calling `observe` at
/// every step point (including t = 0).
///
/// The right-hand side must be smooth within a step for RK4 to be accurate:
/// steps end exactly at the desired trajectory's joins (where `q̈_des` may
/// jump), and the disturbance is held constant over each step (a
/// zero-order-hold input, still anywhere in `τ_ME`; bang-bang is decided from
/// the state at the step's start).
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    model: &RobotModel,
    desired: &Trajectory,
    q0: &[f64],
    qd0: &[f64],
    kind: Disturbance,
    h: f64,
    t_end: f64,
    rng: &mut Rng,
    mut observe: impl FnMut(&Sample),
) {
    let n = model.dof();
    let tau_me = model.controller.model_error.clone();
    let (kp, kv) = (&model.controller.kp, &model.controller.kv);
    let mut dist = DisturbanceState::new(kind, &tau_me, rng);
    let mut data = Data::<f64>::new(model);
    let t_max = desired.total_duration();
    // join times: RK4 steps must not straddle them
    let mut joins = Vec::new();
    let mut acc = 0.0;
    for p in &desired.pieces {
        acc += p.duration;
        joins.push(acc);
    }
    // the control law: τ_c = H ν + C q̇ + g with ν = q̈_des + Kp e + Kv ė,
    // evaluated on the piece active just after `t` (`piece_hint` breaks ties
    // at a join towards the step's own piece)
    let control =
        |data: &mut Data<f64>, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64], ed: &mut [f64]| {
            let s = desired
                .state_at(t.clamp(0.0, t_max))
                .expect("inside the trajectory");
            let mut nu = vec![0.0; n];
            for j in 0..n {
                let e = s.q[j] - q[j];
                ed[j] = s.qd[j] - qd[j];
                nu[j] = s.qdd[j] + kp[j] * e + kv[j] * ed[j];
            }
            rnea(model, data, q, qd, &nu, tau);
        };
    let accel = |data: &mut Data<f64>, d: &[f64], t: f64, q: &[f64], qd: &[f64]| -> Vec<f64> {
        let mut tau = vec![0.0; n];
        let mut ed = vec![0.0; n];
        control(data, t, q, qd, &mut tau, &mut ed);
        for j in 0..n {
            tau[j] += d[j];
        }
        forward_dynamics(model, data, q, qd, &tau)
            .expect("SPD inertia")
            .as_slice()
            .to_vec()
    };
    let (mut q, mut qd) = (q0.to_vec(), qd0.to_vec());
    let mut t = 0.0;
    let mut tau = vec![0.0; n];
    let mut ed = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut next_join = 0;
    loop {
        control(&mut data, t, &q, &qd, &mut tau, &mut ed);
        observe(&Sample {
            t,
            q: q.clone(),
            qd: qd.clone(),
            tau: tau.clone(),
        });
        if t >= t_end - 1e-12 {
            break;
        }
        while next_join < joins.len() && joins[next_join] <= t + 1e-12 {
            next_join += 1;
        }
        let mut t_next = ((t / h + 1e-9).floor() + 1.0) * h;
        if next_join < joins.len() && joins[next_join] < t_next {
            t_next = joins[next_join];
        }
        t_next = t_next.min(t_end);
        let step = t_next - t;
        // stages sit inside (t, t_next): nudge the first stage into the step's
        // own piece when t is a join
        let t_in = t + step * 1e-9;
        dist.advance(t, &tau_me, rng);
        dist.value(t, &ed, &tau_me, &mut d);
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        let a1 = accel(&mut data, &d, t_in, &q, &qd);
        let (q1, v1) = (add(&q, &qd, step / 2.0), add(&qd, &a1, step / 2.0));
        let a2 = accel(&mut data, &d, t + step / 2.0, &q1, &v1);
        let (q2, v2) = (add(&q, &v1, step / 2.0), add(&qd, &a2, step / 2.0));
        let a3 = accel(&mut data, &d, t + step / 2.0, &q2, &v2);
        let (q3, v3) = (add(&q, &v2, step), add(&qd, &a3, step));
        let a4 = accel(&mut data, &d, t_next - step * 1e-9, &q3, &v3);
        for j in 0..n {
            q[j] += step / 6.0 * (qd[j] + 2.0 * v1[j] + 2.0 * v2[j] + v3[j]);
            qd[j] += step / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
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
    pub first: Vec<String>,
}

impl Tally {
    pub fn escape(&mut self, what: String) {
        self.escapes += 1;
        if self.first.len() < 10 {
            self.first.push(what);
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

/// Checks one sample against the sets of the intervals that contain its time
/// (two at a grid point). `links` are the sets' link slabs, pre-built.
pub fn check_sample(
    model: &RobotModel,
    data: &mut Data<f64>,
    sets: &[SetOut],
    links: &[Vec<Slabs>],
    s: &Sample,
    tally: &mut Tally,
) {
    let holders: Vec<usize> = sets
        .iter()
        .enumerate()
        .filter(|(_, set)| set.t0 <= s.t && s.t <= set.t1)
        .map(|(i, _)| i)
        .collect();
    if holders.is_empty() {
        return;
    }
    tally.points += 1;
    let frames = forward_kinematics(model, data, &s.q).to_vec();
    for &i in &holders {
        let set = &sets[i];
        for j in 0..model.dof() {
            if !(set.q_lo[j] <= s.q[j] && s.q[j] <= set.q_hi[j]) {
                tally.escape(format!(
                    "t={} q[{j}]={} ∉ [{}, {}]",
                    s.t, s.q[j], set.q_lo[j], set.q_hi[j]
                ));
            }
            if !(set.qd_lo[j] <= s.qd[j] && s.qd[j] <= set.qd_hi[j]) {
                tally.escape(format!(
                    "t={} qd[{j}]={} ∉ [{}, {}]",
                    s.t, s.qd[j], set.qd_lo[j], set.qd_hi[j]
                ));
            }
            if let (Some(lo), Some(hi)) = (&set.tau_lo, &set.tau_hi) {
                if !(lo[j] <= s.tau[j] && s.tau[j] <= hi[j]) {
                    tally.escape(format!(
                        "t={} tau[{j}]={} ∉ [{}, {}]",
                        s.t, s.tau[j], lo[j], hi[j]
                    ));
                }
            }
        }
        // frame origins: link k's set holds O_{k-1} and O_k
        for (k, z) in links[i].iter().enumerate() {
            let prev = if k == 0 { [0.0; 3] } else { frames[k - 1].pos };
            for p in [prev, frames[k].pos] {
                if z.excludes(p) {
                    tally.escape(format!(
                        "t={} link {k} origin {p:?} outside its zonotope",
                        s.t
                    ));
                }
            }
        }
    }
}
