//! `reachguard-sim record-mix`: the request mix of `loadtest` recorded
//! again from simulator runs — every trajectory of the scenario with 2 and
//! 4 candidates, its first curtain where the scenario has it (near) and
//! farther away (far) — sorted into classes, a few evenly spaced requests
//! of each class and candidate count kept, one file each in `--out`
//! (`config/loadtest/`, `docs/design.md` §6).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use clap::Args;
use reachguard::robot::RobotModel;
use reachguard_sim::cell::{TrajectorySpec, drive_trajectory};
use reachguard_sim::faults::NoFaults;
use reachguard_sim::link::Link;
use reachguard_sim::loadtest::{self, Recorded};
use reachguard_sim::scenario::{CandidateKind, Order, RunSettings, Scenario};

use super::connect::ServiceArgs;
use super::output::progress;
use super::session::{cell_setup, scenario_or_paper};

#[derive(Args)]
pub struct RecordMixArgs {
    #[command(flatten)]
    service: ServiceArgs,
    /// Base scenario (default: the built-in paper scenario).
    #[arg(long)]
    scenario: Option<String>,
    /// Where the far variant moves the first curtain, m (the far class).
    #[arg(long, default_value_t = 2.5)]
    far_offset: f64,
    /// Requests kept per class and candidate count.
    #[arg(long, default_value_t = 32)]
    per_class: usize,
    /// Directory for the mix files (`near-4.jsonl`, …).
    #[arg(long)]
    out: String,
    /// Only the first N trajectories of each variant (default: all).
    #[arg(long)]
    trajectories: Option<usize>,
}

/// Runs `record-mix`: exit code 0 (a class with too few requests is a
/// warning).
pub fn run(rt: &tokio::runtime::Runtime, a: RecordMixArgs) -> Result<ExitCode, String> {
    if a.per_class == 0 {
        return Err("--per-class: must be at least 1".into());
    }
    if !(a.far_offset.is_finite() && a.far_offset > 0.0) {
        return Err(format!(
            "--far-offset: must be a positive distance in m, got {}",
            a.far_offset
        ));
    }
    let near = scenario_or_paper(a.scenario.as_deref())?;
    let (far, near_offset) = far_variant(&near, a.far_offset)?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("--out {}: {e}", a.out))?;
    let model = Arc::new(RobotModel::puma560());
    let c = a.service.connect(rt, &model)?;
    let recording = Recording {
        rt,
        addr: c.addr.to_string(),
        model,
        stationary_speed: c.stationary_speed()?,
        trajectories: a.trajectories,
        file: std::env::temp_dir().join(format!(
            "reachguard-record-mix-{}.jsonl",
            std::process::id()
        )),
        started: Instant::now(),
    };
    let runs = mix_runs();
    for (variant, scenario) in [("near", &near), ("far", &far)] {
        for r in &runs {
            recording.record(variant, scenario, r)?;
        }
    }
    let records = recording.read()?;
    let total = records.len();
    let mut found: BTreeMap<String, usize> = Default::default();
    for r in &records {
        if let Some(c) = loadtest::classify(r) {
            *found.entry(c).or_insert(0) += 1;
        }
    }
    let files = MixFiles {
        out: Path::new(&a.out),
        per_class: a.per_class,
        found: &found,
        scenario: &near.name,
        near_offset,
        far_offset: a.far_offset,
        cells: c.info.table.as_ref().map_or(0, |t| t.cells),
    };
    files.write(loadtest::sample(records, a.per_class))?;
    eprintln!(
        "{total} requests recorded; by class: {}; wrote {}",
        found
            .iter()
            .map(|(c, n)| format!("{c} {n}"))
            .collect::<Vec<_>>()
            .join(", "),
        a.out
    );
    Ok(ExitCode::SUCCESS)
}

/// The far variant of `near`: its first curtain moved to `far_offset`, m;
/// and where `near` has that curtain, m.
fn far_variant(near: &Scenario, far_offset: f64) -> Result<(Scenario, f64), String> {
    let mut far = near.clone();
    let Some(curtain) = far.cell.curtains.first_mut() else {
        return Err("--scenario: the scenario has no light curtain".into());
    };
    let near_offset = curtain.offset;
    curtain.offset = far_offset;
    Ok((far, near_offset))
}

/// The two runs recorded: 2 candidates (follow, stop) and 4 (follow,
/// reduce 0.75, reduce 0.5, stop), all in one request, at an 80 ms major
/// cycle.
fn mix_runs() -> [RunSettings; 2] {
    let run = |name: &str, candidates: Vec<CandidateKind>| RunSettings {
        name: name.into(),
        description: String::new(),
        cycle: 0.08,
        candidates,
        order: Order::Parallel,
        min_speed: 0.2,
        restore_step: None,
        paper: None,
    };
    [
        run("two", vec![CandidateKind::Follow, CandidateKind::Stop]),
        run(
            "four",
            vec![
                CandidateKind::Follow,
                CandidateKind::Reduce { factor: 0.75 },
                CandidateKind::Reduce { factor: 0.5 },
                CandidateKind::Stop,
            ],
        ),
    ]
}

/// Every run of every variant recorded into one temporary file.
struct Recording<'a> {
    rt: &'a tokio::runtime::Runtime,
    /// The service's gRPC address.
    addr: String,
    model: Arc<RobotModel>,
    /// The service's stationary speed, rad/s.
    stationary_speed: f64,
    /// Only the first N trajectories of each variant.
    trajectories: Option<usize>,
    /// The recording, appended to run by run.
    file: PathBuf,
    /// When the first run started (for the progress bar).
    started: Instant,
}

impl Recording<'_> {
    /// Drives the trajectories of `scenario` (the variant `variant`) with
    /// `run` on a new verify stream that records every answered request.
    fn record(&self, variant: &str, scenario: &Scenario, run: &RunSettings) -> Result<(), String> {
        let tmp = &self.file;
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(tmp)
            .map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut link = Link::new(self.rt.handle().clone(), &self.addr)?;
        link.record_to(Box::new(std::io::BufWriter::new(file)));
        let setup = cell_setup(
            scenario,
            run,
            self.model.clone(),
            self.stationary_speed,
            false,
        );
        let mut all = TrajectorySpec::all(scenario);
        if let Some(n) = self.trajectories {
            all.truncate(n);
        }
        let label = format!("{variant}/{}", run.name);
        for (i, spec) in all.iter().enumerate() {
            progress(&label, i, all.len(), self.started);
            drive_trajectory(&setup, spec, &mut link, &mut NoFaults)
                .map_err(|e| format!("{label}, {}: {e}", spec.name))?;
        }
        progress(&label, all.len(), all.len(), self.started);
        eprintln!();
        Ok(())
    }

    /// The recorded requests (the temporary file is removed).
    fn read(&self) -> Result<Vec<Recorded>, String> {
        let tmp = &self.file;
        let text = std::fs::read_to_string(tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let _ = std::fs::remove_file(tmp);
        text.lines()
            .enumerate()
            .map(|(i, l)| {
                serde_json::from_str(l).map_err(|e| format!("recorded line {}: {e}", i + 1))
            })
            .collect()
    }
}

/// The mix files of `--out` and what their headers say.
struct MixFiles<'a> {
    out: &'a Path,
    /// Requests wanted per class and candidate count.
    per_class: usize,
    /// Requests recorded by class.
    found: &'a BTreeMap<String, usize>,
    /// The base scenario's name.
    scenario: &'a str,
    /// The first curtain's offset in the near and the far variant, m.
    near_offset: f64,
    far_offset: f64,
    /// The service's table, cells.
    cells: u64,
}

impl MixFiles<'_> {
    /// One file per class and candidate count (empty where nothing was
    /// recorded), a warning for each with fewer than `per_class` requests.
    fn write(&self, kept: BTreeMap<String, Vec<Recorded>>) -> Result<(), String> {
        for class in loadtest::CLASSES {
            for n in loadtest::CANDIDATE_COUNTS {
                let name = format!("{class}-{n}");
                let rows = kept.get(&name).map_or(&[][..], Vec::as_slice);
                let path = self.out.join(format!("{name}.jsonl"));
                std::fs::write(&path, self.text(&name, rows)?)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                if rows.len() < self.per_class {
                    eprintln!(
                        "warning: {name}: only {} requests (wanted {})",
                        rows.len(),
                        self.per_class
                    );
                }
            }
        }
        Ok(())
    }

    /// The file of class `name`: its header, then one request a line.
    fn text(&self, name: &str, rows: &[Recorded]) -> Result<String, String> {
        let near_offset = self.near_offset;
        let mut out = format!(
            "# {name}: {} of {} recorded requests of this class, evenly spaced over the recording.\n\
             # Recorded by `reachguard-sim record-mix`: every trajectory of scenario {:?} with 2 (follow, stop) and\n\
             # 4 (follow, reduce 0.75, reduce 0.5, stop) candidates at an 80 ms major cycle, its curtain at\n\
             # {near_offset} m (near) and at {} m (far); service table: {} cells.\n",
            rows.len(),
            self.found.get(name).copied().unwrap_or(0),
            self.scenario,
            self.far_offset,
            self.cells,
        );
        for r in rows {
            out.push_str(&serde_json::to_string(r).map_err(|e| e.to_string())?);
            out.push('\n');
        }
        Ok(out)
    }
}
