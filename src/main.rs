//! The `reachguard` binary: thin — parse arguments, call the library, print.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use reachguard::cells::{CellTable, OpenTableError, TableEvent, TableSpec, load_or_build};
use reachguard::list::parse_finite_list;
use reachguard::robot::{DynamicsReport, RobotModel};
use reachguard::service::config::EngineKind;

/// reachguard — formal online safety verification for robot arms under
/// computed-torque control (Pereira & Althoff, ICRA 2015).
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Serve gRPC and REST (one port by default, 127.0.0.1:50051) with the
    /// built-in PUMA 560 and the default configuration; loads the cell table
    /// from `table.path` or builds and saves it there first. Every setting:
    /// the config file, `REACHGUARD_*` environment variables, `--set`.
    Serve {
        /// Configuration file (TOML; see config/reachguard.toml). Default:
        /// `$REACHGUARD_CONFIG`, else the built-in defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Override any key: `--set server.deadline_ms=50` (repeatable; wins
        /// over the file and the environment).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Shorthand for `--set server.listen=ADDR`.
        #[arg(long)]
        listen: Option<String>,
        /// Shorthand for `--set table.path=FILE`.
        #[arg(long)]
        table: Option<String>,
        /// Shorthand for `--set robot.file=FILE`.
        #[arg(long)]
        robot: Option<String>,
        /// Print the effective configuration as TOML and exit.
        #[arg(long)]
        print_config: bool,
    },
    /// Print inertia matrix, gravity torque, RNEA torque and link frames at one
    /// state, as one JSON object (SI units).
    Dynamics {
        /// Joint positions, rad, comma-separated (e.g. 0,0.78,-3.14,0,0.78,0).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// Joint velocities, rad/s, comma-separated (default: zeros).
        #[arg(long, allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations, rad/s², comma-separated (default: zeros).
        #[arg(long, allow_hyphen_values = true)]
        qdd: Option<String>,
        /// Robot file (TOML); default: the built-in PUMA 560.
        #[arg(long)]
        robot: Option<PathBuf>,
    },
    /// Build the cell table (paper Sec. VI) and write it to a file; progress
    /// on stderr, a one-line summary (cells, seconds, bytes) on stdout.
    Precompute {
        /// Robot file (TOML); default: the built-in PUMA 560.
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Grid: `paper` (11025 cells), `default`, `21x21x5x5` (cells per
        /// joint the dynamics depend on) or `q2=21,q3=21,q4=5,q5=5`.
        #[arg(long, default_value = "default")]
        grid: String,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Verify the candidates of one request (the wire contract's JSON) and
    /// print the response JSON.
    Verify {
        /// The request file (`-` for standard input).
        #[arg(long)]
        request: PathBuf,
        /// Robot file (TOML); default: the built-in PUMA 560.
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Cell table file: loaded when present, else built and saved there;
        /// without it the table is built in memory (progress on stderr).
        #[arg(long)]
        table: Option<PathBuf>,
        /// Grid of the table when it has to be built (see `precompute`).
        #[arg(long, default_value = "default")]
        grid: String,
        /// Torque engine: the cell table, interval RNEA over the box, or both
        /// intersected.
        #[arg(long, value_enum, default_value_t = Engine::Table)]
        engine: Engine,
        /// Pretty-print the response.
        #[arg(long)]
        pretty: bool,
    },
}

/// The torque engines of `verify`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Engine {
    Table,
    Direct,
    Intersection,
}

impl From<Engine> for EngineKind {
    fn from(e: Engine) -> Self {
        match e {
            Engine::Table => EngineKind::Table,
            Engine::Direct => EngineKind::Direct,
            Engine::Intersection => EngineKind::Intersection,
        }
    }
}

/// Loads the cell table at `path`, or builds it (and saves it to `path` when
/// given), as the service does; progress on stderr, errors naming the flags.
fn open_table(model: &RobotModel, path: Option<&PathBuf>, grid: &str) -> Result<CellTable, String> {
    let source = TableSpec {
        path: path.map(PathBuf::as_path),
        grid,
        create_dirs: false,
    };
    let opened = load_or_build(model, source, |event| match event {
        TableEvent::Building { spec } => eprintln!(
            "building the cell table: {} cells over {spec}",
            spec.total_cells()
        ),
        TableEvent::Built { seconds, .. } => eprintln!("built in {seconds:.2} s"),
        TableEvent::Saved { path, .. } => eprintln!("saved to {}", path.display()),
        TableEvent::Loading { .. } | TableEvent::Loaded { .. } | TableEvent::Progress { .. } => {}
    })
    .map_err(|e| match e {
        OpenTableError::Grid(e) => format!("--grid: {e}"),
        OpenTableError::Build(e) => e.to_string(),
        e @ (OpenTableError::Load(_)
        | OpenTableError::CreateDir { .. }
        | OpenTableError::Save(_)) => format!("--table: {e}"),
    })?;
    Ok(opened.table)
}

/// `reachguard verify`: one request in, the response out.
fn verify(
    request: &PathBuf,
    robot: Option<&PathBuf>,
    table: Option<&PathBuf>,
    grid: &str,
    engine: Engine,
    pretty: bool,
) -> Result<String, String> {
    use reachguard::verify::{Verifier, VerifierConfig, VerifyError, parse_request};
    use std::io::Read;
    use std::sync::Arc;
    let bytes = if request.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::stdin()
            .read_to_end(&mut b)
            .map_err(|e| format!("--request: {e}"))?;
        b
    } else {
        std::fs::read(request).map_err(|e| format!("--request {}: {e}", request.display()))?
    };
    let req = parse_request(&bytes).map_err(|e| format!("request: {e}"))?;
    let model = Arc::new(load_robot(robot)?);
    let table = Arc::new(open_table(&model, table, grid)?);
    let inertia = reachguard::verify::DynamicsBounds::from_table(&table, &model)
        .map_err(|e| e.to_string())?;
    let engine = EngineKind::from(engine)
        .torque_engine(table, &model)
        .map_err(|e| e.to_string())?;
    // the built-in verifier settings (the service's come from its configuration)
    let verifier = Verifier::new(model, &inertia, engine, VerifierConfig::default())
        .map_err(|e| e.to_string())?;
    let resp = verifier.verify(&req).map_err(|e| match e {
        VerifyError::Invalid(v) => format!("request: {v}"),
        other => other.to_string(),
    })?;
    if pretty {
        serde_json::to_string_pretty(&resp)
    } else {
        serde_json::to_string(&resp)
    }
    .map_err(|e| e.to_string())
}

fn load_robot(path: Option<&PathBuf>) -> Result<RobotModel, String> {
    match path {
        Some(p) => RobotModel::from_file(p).map_err(|e| e.to_string()),
        None => Ok(RobotModel::puma560()),
    }
}

fn dynamics(
    q: &str,
    qd: Option<&str>,
    qdd: Option<&str>,
    robot: Option<&PathBuf>,
) -> Result<String, String> {
    let model = load_robot(robot)?;
    let n = model.dof();
    let list = |flag: &str, text: &str| parse_finite_list(flag, text).map_err(|e| e.to_string());
    let q = list("--q", q)?;
    let zeros = vec![0.0; n];
    let qd = qd.map_or(Ok(zeros.clone()), |s| list("--qd", s))?;
    let qdd = qdd.map_or(Ok(zeros), |s| list("--qdd", s))?;
    let report = DynamicsReport::compute(&model, &q, &qd, &qdd).map_err(|e| format!("--{e}"))?;
    serde_json::to_string(&report).map_err(|e| e.to_string())
}

/// `reachguard precompute`: build the cell table for a robot and save it.
fn precompute(robot: Option<&PathBuf>, grid: &str, out: &PathBuf) -> Result<String, String> {
    use reachguard::cells::{CellTable, GridSpec};
    let model = load_robot(robot)?;
    let spec = GridSpec::parse(grid, &model).map_err(|e| format!("--grid: {e}"))?;
    eprintln!("precompute: {} cells over {spec}", spec.total_cells());
    let start = std::time::Instant::now();
    let reported = std::sync::atomic::AtomicUsize::new(0);
    let table = CellTable::build(&model, &spec, |done, total| {
        // one line per tenth of the cells
        let tenth = done * 10 / total.max(1);
        if reported.fetch_max(tenth, std::sync::atomic::Ordering::Relaxed) < tenth {
            eprintln!(
                "precompute: {done}/{total} cells ({:.1} s)",
                start.elapsed().as_secs_f64()
            );
        }
    })
    .map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let bytes = table.save(out).map_err(|e| e.to_string())?;
    Ok(format!(
        "precompute: cells={} grid={spec} seconds={seconds:.3} bytes={bytes} memory={} robot_hash={:#018x} out={}",
        table.cell_count(),
        table.memory_bytes(),
        table.robot_hash(),
        out.display()
    ))
}

/// `reachguard serve`: configuration, tracing, listeners, then the service
/// until SIGTERM or Ctrl-C.
fn serve(
    config: Option<&PathBuf>,
    set: &[String],
    shorthands: [(&str, Option<&String>); 3],
    print_config: bool,
) -> Result<String, String> {
    use reachguard::service::config::{LogFormat, ServiceConfig, parse_override};
    let mut overrides = Vec::new();
    for (key, v) in shorthands {
        if let Some(v) = v {
            overrides.push((key.to_string(), v.clone()));
        }
    }
    for s in set {
        overrides.push(parse_override(s).map_err(|e| format!("--set {e}"))?);
    }
    let file = config
        .cloned()
        .or_else(|| std::env::var_os("REACHGUARD_CONFIG").map(PathBuf::from));
    let cfg = ServiceConfig::load(file.as_deref(), std::env::vars(), &overrides)
        .map_err(|e| format!("configuration: {e}"))?;
    if print_config {
        return Ok(cfg.to_toml_string());
    }
    let filter = tracing_subscriber::EnvFilter::try_from_env("REACHGUARD_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    match cfg.server.log_format {
        LogFormat::Json => builder.json().init(),
        LogFormat::Text => builder.init(),
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("reachguard-io")
        .build()
        .map_err(|e| format!("cannot start the runtime: {e}"))?;
    let mut server = reachguard::service::Server::new(cfg.clone());
    server.check().map_err(|e| e.to_string())?;
    let served = runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(cfg.server.listen)
            .await
            .map_err(|e| format!("server.listen: cannot bind {}: {e}", cfg.server.listen))?;
        let rest = match cfg.server.rest_listen {
            Some(addr) => Some(
                tokio::net::TcpListener::bind(addr)
                    .await
                    .map_err(|e| format!("server.rest_listen: cannot bind {addr}: {e}"))?,
            ),
            None => None,
        };
        tracing::info!(
            listen = %cfg.server.listen,
            rest_listen = ?cfg.server.rest_listen,
            tls = cfg.tls.enabled(),
            mutual_tls = cfg.tls.mutual(),
            "reachguard {} serving",
            env!("CARGO_PKG_VERSION")
        );
        server
            .run(listener, rest, shutdown_signal())
            .await
            .map_err(|e| e.to_string())
    });
    // a table build still running (stopped during start-up) must not hold
    // the exit: it saves atomically, so abandoning it loses nothing
    runtime.shutdown_background();
    served?;
    Ok(String::new())
}

/// Completes on SIGTERM or Ctrl-C.
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => tracing::info!("Ctrl-C: shutting down"),
        _ = term => tracing::info!("SIGTERM: shutting down"),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Serve {
            config,
            set,
            listen,
            table,
            robot,
            print_config,
        } => serve(
            config.as_ref(),
            set,
            [
                ("server.listen", listen.as_ref()),
                ("table.path", table.as_ref()),
                ("robot.file", robot.as_ref()),
            ],
            *print_config,
        ),
        Command::Dynamics { q, qd, qdd, robot } => {
            dynamics(q, qd.as_deref(), qdd.as_deref(), robot.as_ref())
        }
        Command::Precompute { robot, grid, out } => precompute(robot.as_ref(), grid, out),
        Command::Verify {
            request,
            robot,
            table,
            grid,
            engine,
            pretty,
        } => verify(
            request,
            robot.as_ref(),
            table.as_ref(),
            grid,
            *engine,
            *pretty,
        ),
    };
    match result {
        Ok(out) if out.is_empty() => ExitCode::SUCCESS,
        Ok(out) => {
            println!("{out}");
            ExitCode::SUCCESS
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}
