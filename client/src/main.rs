//! `reachguard-sim`: the PUMA 560 cell driving a reachguard service.
//!
//! * `reachguard-sim table1 --serve` — the paper's Table I, ours beside it;
//! * `reachguard-sim run --run D --trajectory 3 --serve --plot DIR` — one
//!   trajectory, its report as JSON, SVG plots.
//!
//! `--serve` starts the real service in-process on `127.0.0.1:0`;
//! `--addr HOST:PORT` uses a running one.

use std::io::Write;
use std::net::SocketAddr;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand};
use reachguard::robot::RobotModel;
use reachguard_sim::cell::{CellSetup, TrajectoryReport, TrajectorySpec, drive_trajectory};
use reachguard_sim::faults::{Fault, FaultKind, Injector, parse_faults};
use reachguard_sim::link::{Answer, Link};
use reachguard_sim::plot;
use reachguard_sim::scenario::Scenario;
use reachguard_sim::service::{InProcess, serve, wait_ready};
use reachguard_sim::table1::{RunReport, Summary, candidate_names, markdown, summarise};

#[derive(Parser)]
#[command(
    name = "reachguard-sim",
    version,
    about = "PUMA 560 cell simulator driving a reachguard service"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs every run of the scenario (A–E) over its 16 trajectories and
    /// prints the paper's Table I beside ours.
    Table1(Table1Args),
    /// Runs one trajectory of one run and prints its report (JSON).
    Run(RunArgs),
}

#[derive(Args)]
struct Target {
    /// Start the service in-process on 127.0.0.1:0.
    #[arg(long, conflicts_with = "addr")]
    serve: bool,
    /// A running service's gRPC address.
    #[arg(long)]
    addr: Option<SocketAddr>,
    /// `key=value` settings for the in-process service (as `reachguard serve --set`).
    #[arg(long = "set", requires = "serve")]
    set: Vec<String>,
    /// Scenario file (default: the built-in paper scenario, config/scenarios/paper.toml).
    #[arg(long)]
    scenario: Option<String>,
    /// Append every answered request as a JSON line to this file (with its
    /// service time and verdicts): a recorded request mix.
    #[arg(long)]
    record: Option<String>,
    /// Faults in every trajectory, seconds after its start:
    /// `kill@T`, `restart@T` (both need --serve), `slow@T:DURATION`, `drop@T`.
    #[arg(long)]
    faults: Option<String>,
}

#[derive(Args)]
struct Table1Args {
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

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    target: Target,
    /// The run, by name.
    #[arg(long, default_value = "D")]
    run: String,
    /// The trajectory, by index (0-based) or name.
    #[arg(long, default_value = "0")]
    trajectory: String,
    /// Write SVG plots here: joints and modes, the sets at the closest
    /// call (two projections), computation-time histograms.
    #[arg(long)]
    plot: Option<String>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let result = match cli.command {
        Command::Table1(a) => table1(&rt, a),
        Command::Run(a) => run_one(&rt, a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The scenario, the service, the robot check: what both commands need.
struct Session {
    scenario: Scenario,
    model: Arc<RobotModel>,
    addr: SocketAddr,
    stationary_speed: f64,
    service: Option<InProcess>,
    faults: Vec<Fault>,
}

fn session(rt: &tokio::runtime::Runtime, t: &Target) -> Result<Session, String> {
    let scenario = match &t.scenario {
        Some(p) => Scenario::load(p).map_err(|e| e.to_string())?,
        None => Scenario::paper(),
    };
    let model = Arc::new(RobotModel::puma560());
    let faults = match &t.faults {
        Some(spec) => parse_faults(spec)?,
        None => Vec::new(),
    };
    if !t.serve
        && faults
            .iter()
            .any(|f| matches!(f.kind, FaultKind::Kill | FaultKind::Restart))
    {
        return Err("--faults: kill and restart need the in-process service (--serve)".into());
    }
    let (service, addr) = if t.serve {
        let s = rt.block_on(serve(&t.set))?;
        let a = s.addr;
        eprintln!("started the service in-process on {a}");
        (Some(s), a)
    } else {
        let a = t
            .addr
            .ok_or("give --serve (start the service in-process) or --addr HOST:PORT")?;
        (None, a)
    };
    // an in-process service may first have to build its cell table; a
    // running one should answer at once
    let patience = Duration::from_secs(if t.serve { 600 } else { 30 });
    eprintln!("waiting for the service at {addr} to be ready (at most {patience:?})");
    let info = rt.block_on(wait_ready(addr, patience))?;
    let ours = format!("0x{:016x}", model.source_hash);
    if info.robot_hash != ours {
        return Err(format!(
            "the service runs robot {:?} (file hash {}), the simulator plays the built-in PUMA 560 (hash {ours}): they must be the same robot file",
            info.name, info.robot_hash
        ));
    }
    let stationary_speed = info
        .verifier
        .as_ref()
        .map(|v| v.stationary_speed)
        .ok_or("the service's robot description has no verifier settings")?;
    Ok(Session {
        scenario,
        model,
        addr,
        stationary_speed,
        service,
        faults,
    })
}

fn setup<'a>(
    s: &'a Session,
    run: &'a reachguard_sim::scenario::RunSettings,
    trace: bool,
) -> CellSetup<'a> {
    CellSetup {
        scenario: &s.scenario,
        run,
        model: s.model.clone(),
        stationary_speed: s.stationary_speed,
        patience_factor: 4.0,
        patience_s: 10.0,
        trace,
    }
}

fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    format!(
        "Machine: {cores} cores, load average {load} at the end; service and simulator on the same machine, one gRPC stream (loopback)."
    )
}

fn table1(rt: &tokio::runtime::Runtime, a: Table1Args) -> Result<ExitCode, String> {
    let mut s = session(rt, &a.target)?;
    let mut service = s.service.take();
    let mut all = TrajectorySpec::all(&s.scenario);
    if let Some(n) = a.trajectories {
        all.truncate(n);
    }
    let runs: Vec<_> = if a.runs.is_empty() {
        s.scenario.run.iter().collect()
    } else {
        a.runs
            .iter()
            .map(|n| {
                s.scenario
                    .run_named(n)
                    .ok_or(format!("--runs: the scenario has no run {n:?}"))
            })
            .collect::<Result<_, _>>()?
    };
    let started = Instant::now();
    let mut reports = Vec::new();
    for run in runs {
        let mut link = Link::new(rt.handle().clone(), &s.addr.to_string())?;
        recorder(&mut link, &a.target)?;
        let cell = setup(&s, run, false);
        let mut trajectories = Vec::new();
        for (i, spec) in all.iter().enumerate() {
            progress(&run.name, i, all.len(), started);
            let mut faults = Injector::new(s.faults.clone(), service.as_mut(), rt.handle().clone());
            trajectories.push(
                drive_trajectory(&cell, spec, &mut link, &mut faults)
                    .map_err(|e| format!("{}: {e}", spec.name))?,
            );
        }
        progress(&run.name, all.len(), all.len(), started);
        eprintln!();
        reports.push(RunReport {
            name: run.name.clone(),
            description: run.description.clone(),
            cycle: run.cycle,
            candidates: candidate_names(run),
            order: run.order,
            paper: run.paper,
            trajectories,
            link: link.stats.clone(),
            summary: Summary::default(),
        });
    }
    summarise(&mut reports);
    let md = markdown(&reports, &machine());
    println!("{md}");
    if let Some(p) = &a.markdown {
        std::fs::write(p, &md).map_err(|e| format!("--markdown {p}: {e}"))?;
    }
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&reports).map_err(|e| e.to_string())?;
        std::fs::write(p, text).map_err(|e| format!("--json {p}: {e}"))?;
    }
    let contacts: usize = reports.iter().map(|r| r.summary.contacts_moving).sum();
    if contacts > 0 {
        eprintln!("error: {contacts} contacts with the person while the robot moved");
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}

fn plots(
    s: &Session,
    report: &TrajectoryReport,
    link: &mut Link,
    dir: &Path,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("--plot {}: {e}", dir.display()))?;
    let curtain = s.scenario.cell.curtains[0].offset;
    let file = |name: &str| dir.join(name);
    plot::joints(report, curtain, &file("joints.svg")).map_err(|e| format!("joints.svg: {e}"))?;
    plot::times(report, &file("times.svg")).map_err(|e| format!("times.svg: {e}"))?;
    let mut written = vec!["joints.svg", "times.svg"];
    if let Some(c) = &report.closest {
        let mut request = c.request.clone();
        request.options.include_sets = true;
        match link.verify(&request, Duration::from_secs(5)) {
            Answer::Verdicts { response, .. } => {
                let cell = &s.scenario.cell;
                let latched = request.human.light_curtains[0]
                    .since_interrupted
                    .unwrap_or(0.0);
                let boundary =
                    move |t: f64| curtain - cell.v_max * (cell.response_time + latched + t);
                let title = format!("{} at t = {:.2} s", report.name, c.t);
                plot::sets(&response.verdicts, &boundary, &title, &file("sets.svg"))
                    .map_err(|e| format!("sets.svg: {e}"))?;
                written.push("sets.svg");
            }
            other => eprintln!("warning: no sets for the plot: {other:?}"),
        }
    }
    eprintln!("wrote {} to {}", written.join(", "), dir.display());
    Ok(())
}

fn recorder(link: &mut Link, t: &Target) -> Result<(), String> {
    if let Some(p) = &t.record {
        let f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(p)
            .map_err(|e| format!("--record {p}: {e}"))?;
        link.record_to(Box::new(std::io::BufWriter::new(f)));
    }
    Ok(())
}

fn progress(run: &str, done: usize, total: usize, started: Instant) {
    let width = 32;
    let filled = (done * width)
        .checked_div(total)
        .unwrap_or(width)
        .min(width);
    eprint!(
        "\rrun {run:<3} [{}{}] {done}/{total} trajectories, {:.0} s",
        "#".repeat(filled),
        " ".repeat(width - filled),
        started.elapsed().as_secs_f64()
    );
    let _ = std::io::stderr().flush();
}

fn run_one(rt: &tokio::runtime::Runtime, a: RunArgs) -> Result<ExitCode, String> {
    let mut s = session(rt, &a.target)?;
    let mut service = s.service.take();
    let run = s
        .scenario
        .run_named(&a.run)
        .ok_or(format!("--run: the scenario has no run {:?}", a.run))?;
    let all = TrajectorySpec::all(&s.scenario);
    let spec = match a.trajectory.parse::<usize>() {
        Ok(i) => all.get(i).ok_or(format!(
            "--trajectory: {i} is beyond the {} trajectories",
            all.len()
        ))?,
        Err(_) => all.iter().find(|t| t.name == a.trajectory).ok_or(format!(
            "--trajectory: no trajectory named {:?}",
            a.trajectory
        ))?,
    };
    let mut link = Link::new(rt.handle().clone(), &s.addr.to_string())?;
    recorder(&mut link, &a.target)?;
    let mut faults = Injector::new(s.faults.clone(), service.as_mut(), rt.handle().clone());
    let report = drive_trajectory(&setup(&s, run, true), spec, &mut link, &mut faults)
        .map_err(|e| e.to_string())?;
    println!(
        "{}",
        serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
    );
    if let Some(dir) = &a.plot {
        plots(&s, &report, &mut link, Path::new(dir))?;
    }
    Ok(if report.contacts_moving > 0 {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}
