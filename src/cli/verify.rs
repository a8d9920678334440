//! `reachguard verify`: the candidates of one request (the wire contract's
//! JSON, `docs/contract.md` §2) verified as the service verifies them
//! (Def. 3, `docs/maths.md` §8; the flow of `docs/design.md` §4), the
//! response JSON printed. The table is opened with the service's
//! `cells::load_or_build` and the torque engine picked with the service's
//! `EngineKind::torque_engine`; the verifier settings are the built-in ones.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use reachguard::cells::{CellTable, OpenTableError, TableEvent, TableSpec, load_or_build};
use reachguard::robot::RobotModel;
use reachguard::service::config::EngineKind;
use reachguard::verify::{DynamicsBounds, Verifier, VerifierConfig, VerifyError, parse_request};

use super::robot::load_robot;

/// The arguments of `verify`.
#[derive(clap::Args)]
pub struct Args {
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

/// `reachguard verify`: one request in, the response out.
pub fn run(args: &Args) -> Result<String, String> {
    let bytes = read_request(&args.request)?;
    let req = parse_request(&bytes).map_err(|e| format!("request: {e}"))?;
    let verifier = build_verifier(args)?;
    let resp = verifier.verify(&req).map_err(|e| match e {
        VerifyError::Invalid(v) => format!("request: {v}"),
        other => other.to_string(),
    })?;
    if args.pretty {
        serde_json::to_string_pretty(&resp)
    } else {
        serde_json::to_string(&resp)
    }
    .map_err(|e| e.to_string())
}

/// The bytes of the request file, or of standard input for `-`.
fn read_request(request: &Path) -> Result<Vec<u8>, String> {
    if request.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::stdin()
            .read_to_end(&mut b)
            .map_err(|e| format!("--request: {e}"))?;
        Ok(b)
    } else {
        std::fs::read(request).map_err(|e| format!("--request {}: {e}", request.display()))
    }
}

/// The verifier of `--robot` over the table of `--table`/`--grid` with the
/// torque engine of `--engine`.
fn build_verifier(args: &Args) -> Result<Verifier, String> {
    let model = Arc::new(load_robot(args.robot.as_ref())?);
    let table = Arc::new(open_table(&model, args.table.as_ref(), &args.grid)?);
    let inertia = DynamicsBounds::from_table(&table, &model).map_err(|e| e.to_string())?;
    let engine = EngineKind::from(args.engine)
        .torque_engine(table, &model)
        .map_err(|e| e.to_string())?;
    // the built-in verifier settings (the service's come from its configuration)
    Verifier::new(model, &inertia, engine, VerifierConfig::default()).map_err(|e| e.to_string())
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
