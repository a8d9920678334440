//! What one trajectory's closed loop is given (`docs/design.md` §6): the
//! trajectory to drive ([`TrajectorySpec`]: start, goal, the master's
//! duration, the person, the seed) and the set-up it runs under
//! ([`CellSetup`]: scenario, run, the drive's model, the patience).

use std::sync::Arc;

use reachguard::robot::RobotModel;

use crate::person::Script;
use crate::scenario::{RunSettings, Scenario};

/// One trajectory to drive.
#[derive(Clone, Debug)]
pub struct TrajectorySpec {
    /// Name for reports (`pair a→b`).
    pub name: String,
    /// Start, rad.
    pub start: Vec<f64>,
    /// Goal, rad.
    pub goal: Vec<f64>,
    /// The master's duration, s.
    pub duration: f64,
    /// The person.
    pub script: Script,
    /// Seed of the disturbance and noise.
    pub seed: u64,
}

impl TrajectorySpec {
    /// The scenario's trajectories: for each pair `a → b`, then `b → a`, with
    /// the pair's two person scripts; named `"{pair} a→b"` / `"{pair} b→a"`,
    /// seeded from the scenario's seed (the same in every run).
    pub fn all(s: &Scenario) -> Vec<TrajectorySpec> {
        let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<f64>>();
        let mut out = Vec::new();
        for (i, p) in s.pair.iter().enumerate() {
            let (a, b) = (rad(&p.a_deg), rad(&p.b_deg));
            for (dir, (from, to, label)) in [(a.clone(), b.clone(), "a→b"), (b, a, "b→a")]
                .into_iter()
                .enumerate()
            {
                let script = s.script(&p.scripts[dir]).expect("validated").clone();
                out.push(TrajectorySpec {
                    name: format!("{} {label}", p.name),
                    start: from,
                    goal: to,
                    duration: p.duration,
                    script,
                    seed: s.seed.wrapping_add((2 * i + dir) as u64),
                });
            }
        }
        out
    }
}

/// What the loop may use and must respect.
pub struct CellSetup<'a> {
    /// The scenario (plant, cell settings).
    pub scenario: &'a Scenario,
    /// The run (cycle, candidates, order).
    pub run: &'a RunSettings,
    /// The drive's (nominal) robot model: the robot file the service runs.
    pub model: Arc<RobotModel>,
    /// The verifier's stationary speed, rad/s (`verifier.stationary_speed`).
    pub stationary_speed: f64,
    /// The longest a trajectory may take before it counts as not completed,
    /// as a multiple of its nominal duration, plus `patience_s`.
    pub patience_factor: f64,
    /// See `patience_factor`, s.
    pub patience_s: f64,
    /// Keep a trace for plots.
    pub trace: bool,
}
