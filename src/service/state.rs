//! The shared state of a running service (the "model" of Pinocchio's split:
//! immutable once ready, shared by every request through `Arc`): the robot,
//! the compute pool, the concurrency limiter and — once the cell table is
//! loaded or built — the verifier.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use tokio::sync::Semaphore;

use super::robot_info::{RobotInfo, TableSource, TableSummary};
use crate::cells::{CellTable, GridSpec, TorqueEngine};
use crate::config::{EngineKind, ServiceConfig};
use crate::robot::RobotModel;
use crate::verify::DynamicsBounds;
use crate::verify::Verifier;

/// What requests need once the service is ready.
pub(crate) struct Engine {
    /// The verifier (model, error-dynamics tables, torque engine).
    pub verifier: Verifier,
    /// The cell table.
    pub table: Arc<CellTable>,
    /// `GET /v1/robot`.
    pub info: RobotInfo,
}

/// The service's shared state.
pub(crate) struct AppState {
    /// The configuration it was started with.
    pub config: ServiceConfig,
    /// The robot.
    pub model: Arc<RobotModel>,
    /// Where every computation runs (never on the async runtime's threads).
    pub pool: rayon::ThreadPool,
    /// One permit per verification in flight.
    pub limiter: Arc<Semaphore>,
    /// Set once the table is ready.
    engine: OnceLock<Arc<Engine>>,
    /// Why loading failed, if it did.
    pub load_error: Mutex<Option<String>>,
    /// Table build progress: cells done, cells in all.
    pub progress: (AtomicUsize, AtomicUsize),
}

impl AppState {
    /// The state before the table is ready.
    pub fn new(
        config: ServiceConfig,
        model: Arc<RobotModel>,
    ) -> Result<AppState, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(config.server.worker_threads)
            .thread_name(|i| format!("reachguard-compute-{i}"))
            .build()?;
        Ok(AppState {
            limiter: Arc::new(Semaphore::new(config.server.concurrency_limit)),
            config,
            model,
            pool,
            engine: OnceLock::new(),
            load_error: Mutex::new(None),
            progress: (AtomicUsize::new(0), AtomicUsize::new(0)),
        })
    }

    /// The engine, once ready.
    pub fn engine(&self) -> Option<&Arc<Engine>> {
        self.engine.get()
    }

    /// Builds the verifier over `table` and marks the service ready.
    pub fn set_ready(
        &self,
        table: Arc<CellTable>,
        mut summary: TableSummary,
    ) -> Result<(), String> {
        let model = &self.model;
        let inertia =
            DynamicsBounds::from_table(&table, model).map_err(|e| format!("table: {e}"))?;
        let w = inertia.w.clone();
        let engine = match self.config.table.engine {
            EngineKind::Table => TorqueEngine::table(table.clone(), model),
            EngineKind::Direct => Ok(TorqueEngine::Direct),
            EngineKind::Intersection => TorqueEngine::intersection(table.clone(), model),
        }
        .map_err(|e| format!("table.engine: {e}"))?;
        summary.engine = engine.name().to_string();
        let verifier = Verifier::new(
            model.clone(),
            &inertia,
            engine,
            self.config.verifier.clone(),
        )
        .map_err(|e| format!("verifier.{e}"))?;
        let info = RobotInfo::new(model, &self.config.verifier, &w, Some(summary));
        self.engine
            .set(Arc::new(Engine {
                verifier,
                table,
                info,
            }))
            .map_err(|_| "the service was already ready".to_string())?;
        metrics::gauge!(super::metrics::TABLE_READY).set(1.0);
        Ok(())
    }
}

/// Loads the cell table at `path` or builds it over `grid` (saving it to
/// `path`), logging progress. Runs on the calling thread (a blocking one).
pub(crate) fn load_or_build_table(
    model: &RobotModel,
    path: Option<&Path>,
    grid: &str,
    progress: &(AtomicUsize, AtomicUsize),
) -> Result<(CellTable, TableSummary), String> {
    let started = Instant::now();
    if let Some(p) = path.filter(|p| p.exists()) {
        tracing::info!(path = %p.display(), "loading the cell table");
        let table = CellTable::load(p, model).map_err(|e| format!("table.path: {e}"))?;
        let secs = started.elapsed().as_secs_f64();
        tracing::info!(
            cells = table.cell_count(),
            grid = %table.spec(),
            seconds = secs,
            "cell table loaded"
        );
        let summary = summary(&table, TableSource::Loaded, secs, Some(p));
        return Ok((table, summary));
    }
    let spec = GridSpec::parse(grid, model).map_err(|e| format!("table.grid: {e}"))?;
    let total = spec.total_cells();
    tracing::info!(cells = total, grid = %spec, "building the cell table");
    progress.1.store(total, Ordering::Relaxed);
    let logged = AtomicUsize::new(0);
    let table = CellTable::build(model, &spec, |done, total| {
        progress.0.store(done, Ordering::Relaxed);
        let tenth = done * 10 / total.max(1);
        if logged.fetch_max(tenth, Ordering::Relaxed) < tenth {
            tracing::info!(
                done,
                total,
                seconds = started.elapsed().as_secs_f64(),
                "building the cell table"
            );
        }
    })
    .map_err(|e| format!("table: {e}"))?;
    let secs = started.elapsed().as_secs_f64();
    tracing::info!(
        cells = table.cell_count(),
        seconds = secs,
        "cell table built"
    );
    if let Some(p) = path {
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("table.path: cannot create {}: {e}", dir.display()))?;
        }
        let bytes = table
            .save(p)
            .map_err(|e| format!("table.path: cannot save: {e}"))?;
        tracing::info!(path = %p.display(), bytes, "cell table saved");
    }
    let summary = summary(&table, TableSource::Built, secs, path);
    Ok((table, summary))
}

/// The table part of `GET /v1/robot`.
pub(crate) fn summary(
    table: &CellTable,
    source: TableSource,
    seconds: f64,
    path: Option<&Path>,
) -> TableSummary {
    TableSummary {
        grid: table.spec().to_string(),
        cells: table.cell_count(),
        memory_bytes: table.memory_bytes(),
        engine: String::new(),
        source,
        build_seconds: Some(seconds),
        path: path.map(|p| p.display().to_string()),
    }
}
