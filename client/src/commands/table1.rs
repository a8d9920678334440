//! `reachguard-sim table1`: every run of the scenario over its trajectories
//! (one verify stream per run), summarised as the paper's Table I beside
//! ours by `reachguard_sim::table1`, printed as Markdown and written as
//! Markdown and JSON; exit code 2 if the robot touched the person while it
//! moved (`docs/design.md` §6).

use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use reachguard_sim::cell::{TrajectorySpec, drive_trajectory};
use reachguard_sim::faults::Injector;
use reachguard_sim::link::Link;
use reachguard_sim::scenario::{RunSettings, Scenario};
use reachguard_sim::service::InProcess;
use reachguard_sim::table1::{RunReport, Summary, candidate_names, markdown, summarise};

use super::output::{cores, load_average, print_and_write, progress};
use super::session::{Session, Target};

#[derive(Args)]
pub struct Table1Args {
    #[command(flatten)]
    target: Target,
    /// Runs to do, by name (default: all of the scenario's).
    #[arg(long, value_delimiter = ',')]
    runs: Vec<String>,
    /// Only the first N trajectories (default: all).
    #[arg(long)]
    trajectories: Option<usize>,
    /// Write the Markdown table here (also printed).
    #[arg(long)]
    markdown: Option<String>,
    /// Write the full report as JSON here.
    #[arg(long)]
    json: Option<String>,
}

/// Runs `table1`: exit code 0, or 2 after a contact while moving.
pub fn run(rt: &tokio::runtime::Runtime, a: Table1Args) -> Result<ExitCode, String> {
    let mut s = Session::open(rt, &a.target)?;
    let service = s.service.take();
    let mut trajectories = TrajectorySpec::all(&s.scenario);
    if let Some(n) = a.trajectories {
        trajectories.truncate(n);
    }
    let runs = selected_runs(&s.scenario, &a.runs)?;
    let mut table = TableRuns {
        rt,
        session: &s,
        service,
        target: &a.target,
        trajectories,
        started: Instant::now(),
    };
    let mut reports = Vec::new();
    for run in runs {
        reports.push(table.drive(run)?);
    }
    summarise(&mut reports);
    let md = markdown(&reports, &foot(a.target.person.as_deref()));
    print_and_write(&md, a.markdown.as_deref(), a.json.as_deref(), &reports)?;
    let contacts: usize = reports.iter().map(|r| r.summary.contacts_moving).sum();
    if contacts > 0 {
        eprintln!("error: {contacts} contacts with the person while the robot moved");
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}

/// The runs `--runs` names, in its order (all of the scenario's if none).
fn selected_runs<'a>(
    scenario: &'a Scenario,
    names: &[String],
) -> Result<Vec<&'a RunSettings>, String> {
    if names.is_empty() {
        return Ok(scenario.run.iter().collect());
    }
    names
        .iter()
        .map(|n| {
            scenario
                .run_named(n)
                .ok_or(format!("--runs: the scenario has no run {n:?}"))
        })
        .collect()
}

/// What every run of the table shares.
struct TableRuns<'a> {
    rt: &'a tokio::runtime::Runtime,
    session: &'a Session,
    /// The in-process service, for the faults that kill and restart it.
    service: Option<InProcess>,
    target: &'a Target,
    /// The trajectories of every run.
    trajectories: Vec<TrajectorySpec>,
    /// When the first run started (for the progress bar).
    started: Instant,
}

impl TableRuns<'_> {
    /// Drives every trajectory of `run` over one new verify stream; the
    /// report's summary is left to [`summarise`].
    fn drive(&mut self, run: &RunSettings) -> Result<RunReport, String> {
        let s = self.session;
        let mut link = Link::new(self.rt.handle().clone(), &s.addr.to_string())?;
        self.target.recorder(&mut link)?;
        let cell = s.cell(run, false);
        let all = &self.trajectories;
        let mut trajectories = Vec::new();
        for (i, spec) in all.iter().enumerate() {
            progress(&run.name, i, all.len(), self.started);
            let mut faults = Injector::new(
                s.faults.clone(),
                self.service.as_mut(),
                self.rt.handle().clone(),
            );
            trajectories.push(
                drive_trajectory(&cell, spec, &mut link, &mut faults)
                    .map_err(|e| format!("{}: {e}", spec.name))?,
            );
        }
        progress(&run.name, all.len(), all.len(), self.started);
        eprintln!();
        Ok(RunReport {
            name: run.name.clone(),
            description: run.description.clone(),
            cycle: run.cycle,
            candidates: candidate_names(run),
            order: run.order,
            paper: run.paper,
            trajectories,
            link: link.stats.clone(),
            summary: Summary::default(),
        })
    }
}

/// The table's foot: the people if `--person` replaced them, the machine.
fn foot(person: Option<&str>) -> String {
    let mut foot = machine();
    if let Some(p) = person {
        foot = format!(
            "People: the script {p:?} on every trajectory (`--person`), not the pairs' own.\n{foot}"
        );
    }
    foot
}

/// The machine the table was measured on.
fn machine() -> String {
    let cores = cores();
    let load = load_average();
    format!(
        "Machine: {cores} cores, load average {load} at the end; service and simulator on the same machine, one gRPC stream (loopback)."
    )
}
