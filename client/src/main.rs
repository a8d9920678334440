//! `reachguard-sim`: the PUMA 560 cell driving a reachguard service.
//!
//! * `reachguard-sim table1 --serve` — the paper's Table I, ours beside it;
//! * `reachguard-sim run --run D --trajectory 3 --serve --plot DIR` — one
//!   trajectory, its report as JSON, SVG plots;
//! * `reachguard-sim loadtest --addr HOST:PORT --rate 500 --duration 60` —
//!   verify latency under load with the recorded mix (`config/loadtest/`);
//! * `reachguard-sim record-mix --serve --out config/loadtest` — records
//!   that mix again from simulator runs.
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
use reachguard_sim::loadtest::{self, Load, LoadReport, LoadRun, LoadSettings, Transport};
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
    /// Load-tests a service with a recorded request mix: gRPC unary, one
    /// stream per controller, REST; open loop at a fixed rate or closed
    /// loop; HDR percentiles as a table and JSON.
    Loadtest(LoadtestArgs),
    /// Records the request mix of `loadtest` from simulator runs (the
    /// scenario's trajectories with 2 and 4 candidates, its curtain and one
    /// farther away), sorted into classes, into `--out`.
    RecordMix(RecordMixArgs),
}

#[derive(Args)]
struct LoadtestArgs {
    #[command(flatten)]
    service: ServiceArgs,
    /// Transports to run, one after the other: `stream`, `unary`, `rest`.
    #[arg(long, value_delimiter = ',', default_value = "stream")]
    transport: Vec<Transport>,
    /// Open loop: requests per second over all controllers (default 100
    /// unless --closed).
    #[arg(long, conflicts_with = "closed")]
    rate: Option<f64>,
    /// Closed loop: each controller sends its next request when the last
    /// one returned.
    #[arg(long)]
    closed: bool,
    /// Simulated cell controllers (connections; one stream each).
    #[arg(long, default_value_t = 4)]
    controllers: usize,
    /// Measured seconds per transport.
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    /// Seconds sent before measuring.
    #[arg(long, default_value_t = 1.0)]
    warmup: f64,
    /// A reply later than this many seconds counts as an error.
    #[arg(long, default_value_t = 2.0)]
    timeout: f64,
    /// Mix files or directories of `*.jsonl` (default: the built-in mix,
    /// config/loadtest/).
    #[arg(long)]
    mix: Vec<String>,
    /// Only these classes of the mix: `near-4`, or `near` for 2 and 4.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Write the report as JSON here.
    #[arg(long)]
    json: Option<String>,
    /// Write the Markdown table here (also printed).
    #[arg(long)]
    markdown: Option<String>,
    /// Exit non-zero when any transport's p99 exceeds this many ms or any
    /// request failed.
    #[arg(long)]
    check_p99: Option<f64>,
}

#[derive(Args)]
struct RecordMixArgs {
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

/// Which service: started in-process on loopback, or a running one at an
/// address given explicitly (there is no default address).
#[derive(Args)]
struct ServiceArgs {
    /// Start the service in-process on 127.0.0.1:0.
    #[arg(long, conflicts_with = "addr")]
    serve: bool,
    /// A running service's gRPC address.
    #[arg(long)]
    addr: Option<SocketAddr>,
    /// `key=value` settings for the in-process service (as `reachguard serve --set`).
    #[arg(long = "set", requires = "serve")]
    set: Vec<String>,
}

#[derive(Args)]
struct Target {
    #[command(flatten)]
    service: ServiceArgs,
    /// Scenario file (default: the built-in paper scenario, config/scenarios/paper.toml).
    #[arg(long)]
    scenario: Option<String>,
    /// Give every trajectory this person script instead of its pair's (e.g.
    /// `nobody`: the paper's scene as its eq. 7 defines it, the curtain's set
    /// of a person who may be at the plane every cycle and nobody crossing).
    #[arg(long)]
    person: Option<String>,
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
        Command::Loadtest(a) => loadtest(&rt, a),
        Command::RecordMix(a) => record_mix(&rt, a),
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

/// A service to talk to, ready, running the simulator's robot.
struct Connected {
    service: Option<InProcess>,
    addr: SocketAddr,
    info: reachguard::service::proto::v1::RobotInfo,
}

fn connect(
    rt: &tokio::runtime::Runtime,
    t: &ServiceArgs,
    model: &RobotModel,
) -> Result<Connected, String> {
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
    Ok(Connected {
        service,
        addr,
        info,
    })
}

fn session(rt: &tokio::runtime::Runtime, t: &Target) -> Result<Session, String> {
    let scenario = match &t.scenario {
        Some(p) => Scenario::load(p).map_err(|e| e.to_string())?,
        None => Scenario::paper(),
    };
    let scenario = match &t.person {
        Some(name) => scenario
            .with_person(name)
            .map_err(|e| format!("--person: {e}"))?,
        None => scenario,
    };
    let model = Arc::new(RobotModel::puma560());
    let faults = match &t.faults {
        Some(spec) => parse_faults(spec)?,
        None => Vec::new(),
    };
    if !t.service.serve
        && faults
            .iter()
            .any(|f| matches!(f.kind, FaultKind::Kill | FaultKind::Restart))
    {
        return Err("--faults: kill and restart need the in-process service (--serve)".into());
    }
    let Connected {
        service,
        addr,
        info,
    } = connect(rt, &t.service, &model)?;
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
    let mut foot = machine();
    if let Some(p) = &a.target.person {
        foot = format!(
            "People: the script {p:?} on every trajectory (`--person`), not the pairs' own.\n{foot}"
        );
    }
    let md = markdown(&reports, &foot);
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

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

fn seconds(field: &str, v: f64) -> Result<Duration, String> {
    if v.is_finite() && (0.0..=1e6).contains(&v) {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(format!(
            "{field}: must be a number of seconds in [0, 1e6], got {v}"
        ))
    }
}

fn loadtest(rt: &tokio::runtime::Runtime, a: LoadtestArgs) -> Result<ExitCode, String> {
    if let Some(p) = a.check_p99
        && !(p.is_finite() && p > 0.0)
    {
        return Err(format!(
            "--check-p99: must be a positive number of ms, got {p}"
        ));
    }
    let mix = loadtest::load_mix(&a.mix, &a.only).map_err(|e| e.to_string())?;
    let counts = loadtest::classes(&mix);
    let mix = Arc::new(mix);
    let load = if a.closed {
        Load::Closed
    } else {
        Load::Open {
            rate: a.rate.unwrap_or(100.0),
        }
    };
    let (duration, warmup, timeout) = (
        seconds("--duration", a.duration)?,
        seconds("--warmup", a.warmup)?,
        seconds("--timeout", a.timeout)?,
    );
    if a.transport.is_empty() {
        return Err("--transport: give at least one of stream, unary, rest".into());
    }
    // every setting is checked before the service is started or asked
    let mut plan: Vec<LoadSettings> = a
        .transport
        .iter()
        .map(|&transport| LoadSettings {
            addr: a.service.addr.unwrap_or(([127, 0, 0, 1], 0).into()),
            transport,
            load,
            controllers: a.controllers,
            duration,
            warmup,
            timeout,
        })
        .collect();
    for s in &plan {
        s.validate().map_err(|e| e.to_string())?;
    }
    let model = RobotModel::puma560();
    let c = connect(rt, &a.service, &model)?;
    for s in &mut plan {
        s.addr = c.addr;
    }
    let load_before = load_average();
    let mut runs = Vec::new();
    for settings in &plan {
        let what = match load {
            Load::Open { rate } => format!("open loop at {rate} requests/s"),
            Load::Closed => "closed loop".to_string(),
        };
        eprintln!(
            "{}: {what}, {} controllers, {:.1} s warm-up + {:.1} s measured",
            settings.transport,
            settings.controllers,
            warmup.as_secs_f64(),
            duration.as_secs_f64()
        );
        let started = Instant::now();
        let total = (warmup + duration).as_secs_f64();
        let ticker = rt.spawn(async move {
            loop {
                tokio::time::sleep(Duration::from_secs(1)).await;
                eprint!(
                    "\r  {:.0} / {total:.0} s",
                    started.elapsed().as_secs_f64().min(total)
                );
                let _ = std::io::stderr().flush();
            }
        });
        let tally = rt.block_on(loadtest::run(settings, mix.clone()));
        ticker.abort();
        let tally = tally.map_err(|e| e.to_string())?;
        let r = LoadRun::new(settings, &tally);
        eprintln!(
            "\r  {} answered, {} failed, {:.0} verifies/s, p50 {:.2} ms, p99 {:.2} ms",
            r.completed,
            r.failed(),
            r.throughput,
            r.latency_ms.p50,
            r.latency_ms.p99
        );
        runs.push(r);
    }
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let machine = format!(
        "Machine: {cores} cores, load average {load_before} before and {} after; service {} (table {}), the load generator on the same machine.",
        load_average(),
        if c.service.is_some() {
            format!("in-process on {}", c.addr)
        } else {
            format!("at {}", c.addr)
        },
        c.info
            .table
            .as_ref()
            .map_or("?".to_string(), |t| format!("{} cells", t.cells))
    );
    let report = LoadReport {
        machine,
        mix: counts,
        runs,
    };
    let md = loadtest::markdown(&report);
    println!("{md}");
    if let Some(p) = &a.markdown {
        std::fs::write(p, &md).map_err(|e| format!("--markdown {p}: {e}"))?;
    }
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        std::fs::write(p, text).map_err(|e| format!("--json {p}: {e}"))?;
    }
    if let Some(limit) = a.check_p99 {
        let missed = loadtest::check_p99(&report, limit);
        if !missed.is_empty() {
            for m in &missed {
                eprintln!("check failed: {m}");
            }
            return Ok(ExitCode::from(3));
        }
        eprintln!("check passed: every p99 within {limit} ms, no failed request");
    }
    Ok(ExitCode::SUCCESS)
}

fn record_mix(rt: &tokio::runtime::Runtime, a: RecordMixArgs) -> Result<ExitCode, String> {
    use reachguard_sim::scenario::{CandidateKind, Order, RunSettings};
    if a.per_class == 0 {
        return Err("--per-class: must be at least 1".into());
    }
    if !(a.far_offset.is_finite() && a.far_offset > 0.0) {
        return Err(format!(
            "--far-offset: must be a positive distance in m, got {}",
            a.far_offset
        ));
    }
    let near = match &a.scenario {
        Some(p) => Scenario::load(p).map_err(|e| e.to_string())?,
        None => Scenario::paper(),
    };
    let mut far = near.clone();
    let Some(curtain) = far.cell.curtains.first_mut() else {
        return Err("--scenario: the scenario has no light curtain".into());
    };
    let near_offset = curtain.offset;
    curtain.offset = a.far_offset;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("--out {}: {e}", a.out))?;
    let model = Arc::new(RobotModel::puma560());
    let c = connect(rt, &a.service, &model)?;
    let stationary_speed = c
        .info
        .verifier
        .as_ref()
        .map(|v| v.stationary_speed)
        .ok_or("the service's robot description has no verifier settings")?;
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
    let runs = [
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
    ];
    let tmp = std::env::temp_dir().join(format!(
        "reachguard-record-mix-{}.jsonl",
        std::process::id()
    ));
    let started = Instant::now();
    for (variant, scenario) in [("near", &near), ("far", &far)] {
        for r in &runs {
            let file = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&tmp)
                .map_err(|e| format!("{}: {e}", tmp.display()))?;
            let mut link = Link::new(rt.handle().clone(), &c.addr.to_string())?;
            link.record_to(Box::new(std::io::BufWriter::new(file)));
            let setup = CellSetup {
                scenario,
                run: r,
                model: model.clone(),
                stationary_speed,
                patience_factor: 4.0,
                patience_s: 10.0,
                trace: false,
            };
            let mut all = TrajectorySpec::all(scenario);
            if let Some(n) = a.trajectories {
                all.truncate(n);
            }
            let label = format!("{variant}/{}", r.name);
            for (i, spec) in all.iter().enumerate() {
                progress(&label, i, all.len(), started);
                drive_trajectory(
                    &setup,
                    spec,
                    &mut link,
                    &mut reachguard_sim::faults::NoFaults,
                )
                .map_err(|e| format!("{label}, {}: {e}", spec.name))?;
            }
            progress(&label, all.len(), all.len(), started);
            eprintln!();
        }
    }
    let text = std::fs::read_to_string(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let _ = std::fs::remove_file(&tmp);
    let records: Vec<loadtest::Recorded> = text
        .lines()
        .enumerate()
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("recorded line {}: {e}", i + 1)))
        .collect::<Result<_, _>>()?;
    let total = records.len();
    let mut found: std::collections::BTreeMap<String, usize> = Default::default();
    for r in &records {
        if let Some(c) = loadtest::classify(r) {
            *found.entry(c).or_insert(0) += 1;
        }
    }
    let kept = loadtest::sample(records, a.per_class);
    for class in loadtest::CLASSES {
        for n in loadtest::CANDIDATE_COUNTS {
            let name = format!("{class}-{n}");
            let rows = kept.get(&name).map_or(&[][..], Vec::as_slice);
            let path = Path::new(&a.out).join(format!("{name}.jsonl"));
            let mut out = format!(
                "# {name}: {} of {} recorded requests of this class, evenly spaced over the recording.\n\
                 # Recorded by `reachguard-sim record-mix`: every trajectory of scenario {:?} with 2 (follow, stop) and\n\
                 # 4 (follow, reduce 0.75, reduce 0.5, stop) candidates at an 80 ms major cycle, its curtain at\n\
                 # {near_offset} m (near) and at {} m (far); service table: {} cells.\n",
                rows.len(),
                found.get(&name).copied().unwrap_or(0),
                near.name,
                a.far_offset,
                c.info.table.as_ref().map_or(0, |t| t.cells),
            );
            for r in rows {
                out.push_str(&serde_json::to_string(r).map_err(|e| e.to_string())?);
                out.push('\n');
            }
            std::fs::write(&path, out).map_err(|e| format!("{}: {e}", path.display()))?;
            if rows.len() < a.per_class {
                eprintln!(
                    "warning: {name}: only {} requests (wanted {})",
                    rows.len(),
                    a.per_class
                );
            }
        }
    }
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
