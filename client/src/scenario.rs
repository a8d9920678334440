//! Scenario files (`config/scenarios/*.toml`): the trajectory pairs, the
//! person scripts, the cell's curtains, the plant's disturbance and sensor,
//! and the runs (major cycle, candidates, sequential or parallel requests).
//! Loading refuses unknown keys and bad values, naming the field.

use serde::{Deserialize, Serialize};

use crate::person::Script;
use reachguard::sim::{DisturbanceKind, Noise};

/// The built-in scenario: the paper's Table I set-up.
pub const PAPER: &str = include_str!("../../config/scenarios/paper.toml");

/// A whole scenario file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name for reports.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// Seed of every random choice (disturbance, noise).
    pub seed: u64,
    /// The plant.
    pub plant: PlantSettings,
    /// The cell's sensors and what it tells the verifier about the person.
    pub cell: CellSettings,
    /// Person scripts, referred to by name.
    pub script: Vec<Script>,
    /// Trajectory pairs: `a → b`, then `b → a`.
    pub pair: Vec<Pair>,
    /// The runs of `table1`.
    pub run: Vec<RunSettings>,
}

/// The true plant's deviations from the drive's model.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSettings {
    /// The disturbance torque inside `τ_ME`.
    pub disturbance: DisturbanceKind,
    /// The measurement noise inside `controller.measurement_error`.
    pub noise: Noise,
    /// Encoder resolution, rad (0: none); at most twice the measurement error.
    pub encoder_resolution: f64,
    /// Parametric error of the true plant: masses and inertias off by up to
    /// this fraction (0.01 = 1 %). Reported against `τ_ME`.
    #[serde(default)]
    pub parametric_error: f64,
    /// RK4 step, s (at most 0.5 ms; a divisor of the drive's sample time).
    pub step: f64,
}

/// One light curtain.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurtainSettings {
    /// Unit normal from the robot towards the person (horizontal).
    pub normal: [f64; 3],
    /// Plane offset, m.
    pub offset: f64,
}

/// The cell's curtains and assumptions about the person.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSettings {
    /// The curtains (the person scripts walk along the first one's normal).
    pub curtains: Vec<CurtainSettings>,
    /// Human speed bound sent to the verifier, m/s; every script respects it.
    pub v_max: f64,
    /// Curtain response time, s (the simulated curtain takes all of it).
    pub response_time: f64,
    /// The zone must be clear this long before a reset, s.
    pub reset_after: f64,
}

/// A pair of master trajectories.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pair {
    /// Name for reports.
    pub name: String,
    /// Why these poses.
    #[serde(default)]
    pub why: String,
    /// Start of the first (goal of the second), degrees per joint.
    pub a_deg: Vec<f64>,
    /// Goal of the first (start of the second), degrees per joint.
    pub b_deg: Vec<f64>,
    /// Duration of the rest-to-rest quintic, s.
    pub duration: f64,
    /// The person scripts of `a → b` and `b → a`.
    pub scripts: [String; 2],
}

/// A candidate kind.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CandidateKind {
    /// Keep the current path speed.
    Follow,
    /// Back to the master's own speed (only while slower).
    Restore,
    /// Multiply the path speed by `factor` (only while above `min_speed`).
    Reduce {
        /// Speed factor, in (0, 1).
        factor: f64,
    },
    /// Brake from the end of the committed motion.
    Stop,
}

/// How the candidates of one major cycle are sent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Order {
    /// All in one request, verified in parallel; the first safe is taken.
    Parallel,
    /// One request per candidate in preference order until one is safe
    /// (the paper's "computed only when needed").
    Sequential,
}

/// One run of `table1`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Name (A, B, …).
    pub name: String,
    /// What the paper calls it.
    #[serde(default)]
    pub description: String,
    /// Major cycle, s (a whole number of the drive's sample time).
    pub cycle: f64,
    /// Candidate kinds in preference order.
    pub candidates: Vec<CandidateKind>,
    /// Sequential or parallel requests.
    pub order: Order,
    /// Slowest path speed a reduce may go to.
    #[serde(default = "default_min_speed")]
    pub min_speed: f64,
    /// The most a restore may raise the path speed in one cycle (absent:
    /// straight back to 1, as the paper's *restore original speed*). Short
    /// cycles need a ramp: a path-speed change `Δσ` over a cycle `Δ` costs a
    /// joint acceleration of about `|q_m'| Δσ / Δ`.
    #[serde(default)]
    pub restore_step: Option<f64>,
    /// The paper's Table I column to compare with, if any.
    #[serde(default)]
    pub paper: Option<PaperColumn>,
}

fn default_min_speed() -> f64 {
    0.2
}

/// The paper's Table I numbers for one run.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperColumn {
    /// Average increase in trajectory duration, %.
    pub duration_increase_pct: f64,
    /// Mean computation time per major step, ms.
    pub mean_ms: f64,
    /// Its standard deviation, ms.
    pub std_ms: f64,
    /// Master trajectories completed, of 16.
    pub completed: usize,
}

/// Why a scenario was refused.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML does not parse or does not fit the format.
    #[error("{origin}: {message}")]
    Parse {
        /// File or `built-in`.
        origin: String,
        /// The parser's message (with the key).
        message: String,
    },
    /// A value is out of range.
    #[error("{origin}: {field}: {message}")]
    Invalid {
        /// File or `built-in`.
        origin: String,
        /// The field, e.g. `pair[3].duration`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl Scenario {
    /// The built-in paper scenario.
    pub fn paper() -> Scenario {
        Scenario::from_toml(PAPER, "built-in paper scenario")
            .expect("the built-in scenario is valid")
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &str) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.into(),
            source,
        })?;
        Scenario::from_toml(&text, path)
    }

    /// Parses and validates a scenario; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let s: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            origin: origin.into(),
            message: e.to_string(),
        })?;
        s.validate()
            .map_err(|(field, message)| ScenarioError::Invalid {
                origin: origin.into(),
                field,
                message,
            })?;
        Ok(s)
    }

    /// The script named `name`.
    pub fn script(&self, name: &str) -> Option<&Script> {
        self.script.iter().find(|s| s.name == name)
    }

    /// The same scenario with every trajectory's person replaced by the
    /// script `name` (both directions of every pair). `nobody` gives the
    /// paper's scene as its eq. (7) defines it: the curtain's set of a person
    /// who may be at the plane, every cycle, and nobody crossing. Fails with
    /// the names there are when the scenario has no such script.
    pub fn with_person(mut self, name: &str) -> Result<Scenario, String> {
        if self.script(name).is_none() {
            let names: Vec<&str> = self.script.iter().map(|s| s.name.as_str()).collect();
            return Err(format!(
                "no person script named {name:?} (the scenario has {})",
                names.join(", ")
            ));
        }
        for p in &mut self.pair {
            p.scripts = [name.to_string(), name.to_string()];
        }
        Ok(self)
    }

    /// The run named `name`.
    pub fn run_named(&self, name: &str) -> Option<&RunSettings> {
        self.run.iter().find(|r| r.name.eq_ignore_ascii_case(name))
    }

    /// Checks every part in the order of the file; the first bad value is
    /// refused as `(field, what is wrong)`.
    fn validate(&self) -> Result<(), Invalid> {
        self.plant.validate()?;
        self.cell.validate()?;
        for (i, s) in self.script.iter().enumerate() {
            s.validate(self.cell.v_max, &format!("script[{i}]"))
                .map_err(|e| (e.field, e.message))?;
        }
        self.validate_pairs()?;
        if self.run.is_empty() {
            return bad("run".into(), "needs at least one run".into());
        }
        for (i, r) in self.run.iter().enumerate() {
            r.validate(i)?;
        }
        Ok(())
    }

    /// At least one pair; finite durations and poses; scripts that exist.
    fn validate_pairs(&self) -> Result<(), Invalid> {
        if self.pair.is_empty() {
            return bad("pair".into(), "needs at least one trajectory pair".into());
        }
        for (i, pr) in self.pair.iter().enumerate() {
            if !(pr.duration.is_finite() && pr.duration > 0.0) {
                return bad(
                    format!("pair[{i}].duration"),
                    "must be finite and > 0 s".into(),
                );
            }
            for (v, f) in [(&pr.a_deg, "a_deg"), (&pr.b_deg, "b_deg")] {
                if !v.iter().all(|x| x.is_finite()) {
                    return bad(format!("pair[{i}].{f}"), "must be finite".into());
                }
            }
            for (k, name) in pr.scripts.iter().enumerate() {
                if self.script(name).is_none() {
                    return bad(
                        format!("pair[{i}].scripts[{k}]"),
                        format!("no script named {name:?}"),
                    );
                }
            }
        }
        Ok(())
    }
}

/// A refused value: the field (`pair[3].duration`) and what is wrong.
type Invalid = (String, String);

/// Refuses field `f` for `m`.
fn bad(f: String, m: String) -> Result<(), Invalid> {
    Err((f, m))
}

impl PlantSettings {
    /// The encoder resolution, the parametric error and the RK4 step in
    /// range.
    fn validate(&self) -> Result<(), Invalid> {
        let p = self;
        if !(p.encoder_resolution.is_finite() && p.encoder_resolution >= 0.0) {
            return bad(
                "plant.encoder_resolution".into(),
                "must be finite and >= 0 rad".into(),
            );
        }
        if !(p.parametric_error.is_finite() && (0.0..0.5).contains(&p.parametric_error)) {
            return bad(
                "plant.parametric_error".into(),
                "must be in [0, 0.5)".into(),
            );
        }
        if !(p.step.is_finite() && p.step > 0.0 && p.step <= 5e-4 + 1e-12) {
            return bad(
                "plant.step".into(),
                format!("must be in (0, 0.0005] s, got {}", p.step),
            );
        }
        Ok(())
    }
}

impl CellSettings {
    /// At least one curtain, each with a horizontal unit normal and a
    /// finite offset; the speed bound and the times finite and >= 0.
    fn validate(&self) -> Result<(), Invalid> {
        let c = self;
        if c.curtains.is_empty() {
            return bad("cell.curtains".into(), "needs at least one curtain".into());
        }
        for (i, k) in c.curtains.iter().enumerate() {
            let n = k.normal;
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if !((len - 1.0).abs() < 1e-9 && n[2].abs() < 1e-12 && k.offset.is_finite()) {
                return bad(
                    format!("cell.curtains[{i}]"),
                    "the normal must be a horizontal unit vector and the offset finite".into(),
                );
            }
        }
        for (v, f) in [
            (c.v_max, "cell.v_max"),
            (c.response_time, "cell.response_time"),
            (c.reset_after, "cell.reset_after"),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(f.into(), format!("must be finite and >= 0, got {v}"));
            }
        }
        Ok(())
    }
}

impl RunSettings {
    /// Run `i`: a positive cycle, candidates that include the stop, reduce
    /// factors in (0, 1), a positive restore step, a minimum speed in
    /// (0, 1].
    fn validate(&self, i: usize) -> Result<(), Invalid> {
        let r = self;
        if !(r.cycle.is_finite() && r.cycle > 0.0) {
            return bad(format!("run[{i}].cycle"), "must be finite and > 0 s".into());
        }
        if r.candidates.is_empty() {
            return bad(format!("run[{i}].candidates"), "needs at least one".into());
        }
        if !r.candidates.contains(&CandidateKind::Stop) {
            return bad(
                format!("run[{i}].candidates"),
                "must include stop: a cell that cannot brake has nothing to fall back on".into(),
            );
        }
        for (k, c) in r.candidates.iter().enumerate() {
            if let CandidateKind::Reduce { factor } = c
                && !(factor.is_finite() && *factor > 0.0 && *factor < 1.0)
            {
                return bad(
                    format!("run[{i}].candidates[{k}].factor"),
                    "must be in (0, 1)".into(),
                );
            }
        }
        if let Some(step) = r.restore_step
            && !(step.is_finite() && step > 0.0)
        {
            return bad(
                format!("run[{i}].restore_step"),
                "must be finite and > 0".into(),
            );
        }
        if !(r.min_speed.is_finite() && r.min_speed > 0.0 && r.min_speed <= 1.0) {
            return bad(format!("run[{i}].min_speed"), "must be in (0, 1]".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_scenario_is_the_papers_set_up() {
        let s = Scenario::paper();
        assert_eq!(s.pair.len(), 8, "8 pairs = 16 trajectories");
        assert_eq!(s.cell.curtains[0].normal, [1.0, 0.0, 0.0]);
        assert_eq!(s.cell.curtains[0].offset, 0.95);
        assert_eq!((s.cell.v_max, s.cell.response_time), (2.0, 0.05));
        let cycles: Vec<f64> = ["A", "B", "C", "D"]
            .iter()
            .map(|n| s.run_named(n).unwrap().cycle)
            .collect();
        assert_eq!(cycles, [0.1, 0.1, 0.08, 0.08]);
        assert_eq!(s.run_named("A").unwrap().candidates.len(), 2);
        assert_eq!(s.run_named("D").unwrap().candidates.len(), 4);
        assert!(s.run_named("E").unwrap().cycle <= 0.02);
    }

    #[test]
    fn one_person_for_every_trajectory_replaces_the_pairs_scripts() {
        let s = Scenario::paper().with_person("nobody").unwrap();
        assert!(s.pair.iter().all(|p| p.scripts == ["nobody", "nobody"]));
        assert_eq!(s.pair.len(), 8, "the trajectories stay");
        let e = Scenario::paper().with_person("dancer").unwrap_err();
        assert!(
            e.contains("no person script named \"dancer\"") && e.contains("nobody, "),
            "{e}"
        );
    }

    #[test]
    fn bad_files_name_the_field() {
        let base = PAPER.to_string();
        let cases = [
            (
                base.replacen("step = 0.0005", "step = 0.002", 1),
                "plant.step",
            ),
            (
                base.replacen("offset = 0.95", "offset = nan", 1),
                "cell.curtains[0]",
            ),
            (base.replacen("v_max = 2.0", "v_max = 0.5", 1), "script["),
            (base.replacen("seed = ", "sed = ", 1), "unknown field `sed`"),
        ];
        for (text, field) in cases {
            let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
    }

    #[test]
    fn every_part_is_checked_and_the_first_bad_value_in_the_files_order_is_named() {
        let base = PAPER.to_string();
        let cases = [
            (
                "encoder_resolution = 1e-5",
                "encoder_resolution = -1e-5",
                "plant.encoder_resolution:",
            ),
            (
                "parametric_error = 0.0",
                "parametric_error = 0.5",
                "plant.parametric_error:",
            ),
            (
                "reset_after = 1.0",
                "reset_after = -1.0",
                "cell.reset_after:",
            ),
            ("duration = 2.0", "duration = 0.0", "pair[0].duration:"),
            (
                "scripts = [\"nobody\", \"reach\"]",
                "scripts = [\"nobody\", \"dancer\"]",
                "pair[0].scripts[1]:",
            ),
            ("cycle = 0.1", "cycle = 0.0", "run[0].cycle:"),
            (
                "candidates = [\"follow\", \"stop\"]",
                "candidates = [\"follow\"]",
                "run[0].candidates: must include stop",
            ),
            (
                "factor = 0.95",
                "factor = 1.5",
                "run[6].candidates[2].factor:",
            ),
            (
                "restore_step = 0.05",
                "restore_step = 0.0",
                "run[6].restore_step:",
            ),
        ];
        for (from, to, field) in cases {
            assert!(base.contains(from), "{from}");
            let e = Scenario::from_toml(&base.replacen(from, to, 1), "t")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(&format!("t: {field}")), "{field}: {e}");
        }
        // a bad run and a bad plant: the plant comes first in the file
        let both = base.replacen("cycle = 0.1", "cycle = 0.0", 1).replacen(
            "step = 0.0005",
            "step = 0.002",
            1,
        );
        let e = Scenario::from_toml(&both, "t").unwrap_err().to_string();
        assert!(e.starts_with("t: plant.step:"), "{e}");
    }
}
