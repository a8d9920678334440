//! `reachguard-sim loadtest`: every setting checked before the service is
//! started or asked, then one load run per transport with the recorded mix
//! (`reachguard_sim::loadtest`), a line of results after each, the report
//! printed as Markdown and written as Markdown and JSON; with `--check-p99`
//! a gate, exit code 3 when a p99 is over the limit or a request failed
//! (`docs/design.md` §6).

use std::io::Write;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Args;
use reachguard::robot::RobotModel;
use reachguard_sim::loadtest::{self, Load, LoadReport, LoadRun, LoadSettings, MixItem, Transport};

use super::connect::{Connected, ServiceArgs};
use super::output::{cores, load_average, print_and_write};

#[derive(Args)]
pub struct LoadtestArgs {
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

/// Runs `loadtest`: exit code 0, or 3 when `--check-p99` failed.
pub fn run(rt: &tokio::runtime::Runtime, a: LoadtestArgs) -> Result<ExitCode, String> {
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
    let mut plan = a.plan()?;
    let model = RobotModel::puma560();
    let c = a.service.connect(rt, &model)?;
    for s in &mut plan {
        s.addr = c.addr;
    }
    let load_before = load_average();
    let mut runs = Vec::new();
    for settings in &plan {
        runs.push(measure(rt, settings, mix.clone())?);
    }
    let report = LoadReport {
        machine: machine(&load_before, &c),
        mix: counts,
        runs,
    };
    let md = loadtest::markdown(&report);
    print_and_write(&md, a.markdown.as_deref(), a.json.as_deref(), &report)?;
    Ok(gate(&report, a.check_p99))
}

impl LoadtestArgs {
    /// The settings of one run per transport, every one checked (the
    /// service's address is filled in once it is known).
    fn plan(&self) -> Result<Vec<LoadSettings>, String> {
        let load = if self.closed {
            Load::Closed
        } else {
            Load::Open {
                rate: self.rate.unwrap_or(100.0),
            }
        };
        let (duration, warmup, timeout) = (
            seconds("--duration", self.duration)?,
            seconds("--warmup", self.warmup)?,
            seconds("--timeout", self.timeout)?,
        );
        if self.transport.is_empty() {
            return Err("--transport: give at least one of stream, unary, rest".into());
        }
        // every setting is checked before the service is started or asked
        let plan: Vec<LoadSettings> = self
            .transport
            .iter()
            .map(|&transport| LoadSettings {
                addr: self.service.addr.unwrap_or(([127, 0, 0, 1], 0).into()),
                transport,
                load,
                controllers: self.controllers,
                duration,
                warmup,
                timeout,
            })
            .collect();
        for s in &plan {
            s.validate().map_err(|e| e.to_string())?;
        }
        Ok(plan)
    }
}

/// `v` seconds as a duration, if in [0, 1e6]; `field` names the option.
fn seconds(field: &str, v: f64) -> Result<Duration, String> {
    if v.is_finite() && (0.0..=1e6).contains(&v) {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(format!(
            "{field}: must be a number of seconds in [0, 1e6], got {v}"
        ))
    }
}

/// One load run: what it does, a ticker of the seconds gone while it runs,
/// and a line of its results, all on stderr.
fn measure(
    rt: &tokio::runtime::Runtime,
    settings: &LoadSettings,
    mix: Arc<Vec<MixItem>>,
) -> Result<LoadRun, String> {
    let (warmup, duration) = (settings.warmup, settings.duration);
    let what = match settings.load {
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
    let tally = rt.block_on(loadtest::run(settings, mix));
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
    Ok(r)
}

/// The report's machine line: cores, the load average before and after,
/// where the service ran and its table.
fn machine(load_before: &str, c: &Connected) -> String {
    let cores = cores();
    format!(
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
    )
}

/// `--check-p99`: exit code 3 and what missed, or 0 and that it passed
/// (0 without a limit).
fn gate(report: &LoadReport, check_p99: Option<f64>) -> ExitCode {
    if let Some(limit) = check_p99 {
        let missed = loadtest::check_p99(report, limit);
        if !missed.is_empty() {
            for m in &missed {
                eprintln!("check failed: {m}");
            }
            return ExitCode::from(3);
        }
        eprintln!("check passed: every p99 within {limit} ms, no failed request");
    }
    ExitCode::SUCCESS
}
