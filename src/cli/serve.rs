//! `reachguard serve`: the configuration (built-in defaults < file <
//! `REACHGUARD_*` variables < `--set` and the shorthands), tracing in the
//! configured format, the listeners, then the service until SIGTERM or
//! Ctrl-C (`docs/design.md` §5, the service).
//!
//! Tracing is set up here rather than in `main`: its format is a setting
//! (`server.log_format`), and no other subcommand logs.

use std::path::PathBuf;

use reachguard::service::Server;
use reachguard::service::config::{LogFormat, ServiceConfig, parse_override};
use tokio::net::TcpListener;

/// The log target of the lines this module writes: the binary crate's root,
/// where they were written before the subcommands had modules (filters and
/// log readers see the same target).
const LOG_TARGET: &str = "reachguard";

/// The arguments of `serve`.
#[derive(clap::Args)]
pub struct Args {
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
}

/// `reachguard serve`: configuration, tracing, listeners, then the service
/// until SIGTERM or Ctrl-C; with `--print-config`, the effective
/// configuration as TOML instead.
pub fn run(args: &Args) -> Result<String, String> {
    let cfg = load_config(args)?;
    if args.print_config {
        return Ok(cfg.to_toml_string());
    }
    init_tracing(cfg.server.log_format);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("reachguard-io")
        .build()
        .map_err(|e| format!("cannot start the runtime: {e}"))?;
    let mut server = Server::new(cfg.clone());
    server.check().map_err(|e| e.to_string())?;
    let served = runtime.block_on(bind_and_serve(server, cfg));
    // a table build still running (stopped during start-up) must not hold
    // the exit: it saves atomically, so abandoning it loses nothing
    runtime.shutdown_background();
    served?;
    Ok(String::new())
}

/// The configuration: the file of `--config` (else `$REACHGUARD_CONFIG`),
/// the environment, then the shorthands and `--set` in that order.
fn load_config(args: &Args) -> Result<ServiceConfig, String> {
    let shorthands = [
        ("server.listen", args.listen.as_ref()),
        ("table.path", args.table.as_ref()),
        ("robot.file", args.robot.as_ref()),
    ];
    let mut overrides = Vec::new();
    for (key, v) in shorthands {
        if let Some(v) = v {
            overrides.push((key.to_string(), v.clone()));
        }
    }
    for s in &args.set {
        overrides.push(parse_override(s).map_err(|e| format!("--set {e}"))?);
    }
    let file = args
        .config
        .clone()
        .or_else(|| std::env::var_os("REACHGUARD_CONFIG").map(PathBuf::from));
    ServiceConfig::load(file.as_deref(), std::env::vars(), &overrides)
        .map_err(|e| format!("configuration: {e}"))
}

/// Log lines on stderr in `format`, filtered by `$REACHGUARD_LOG` (default
/// `info`), coloured only on a terminal.
fn init_tracing(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_env("REACHGUARD_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    match format {
        LogFormat::Json => builder.json().init(),
        LogFormat::Text => builder.init(),
    }
}

/// Binds `server.listen` (and `server.rest_listen`, when set), then serves
/// until SIGTERM or Ctrl-C; errors name the key.
async fn bind_and_serve(server: Server, cfg: ServiceConfig) -> Result<(), String> {
    let listener = TcpListener::bind(cfg.server.listen)
        .await
        .map_err(|e| format!("server.listen: cannot bind {}: {e}", cfg.server.listen))?;
    let rest = match cfg.server.rest_listen {
        Some(addr) => Some(
            TcpListener::bind(addr)
                .await
                .map_err(|e| format!("server.rest_listen: cannot bind {addr}: {e}"))?,
        ),
        None => None,
    };
    tracing::info!(
        target: LOG_TARGET,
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
        _ = ctrl_c => tracing::info!(target: LOG_TARGET, "Ctrl-C: shutting down"),
        _ = term => tracing::info!(target: LOG_TARGET, "SIGTERM: shutting down"),
    }
}
