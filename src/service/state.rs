//! The shared state of a running service (the "model" of Pinocchio's split:
//! immutable once ready, shared by every request through `Arc`): the robot,
//! the compute pool, the concurrency limiter and — once the cell table is
//! loaded or built — the verifier.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use tokio::sync::Semaphore;

use super::config::ServiceConfig;
use super::robot_info::{RobotInfo, TableSource, TableSummary};
use crate::cells::{CellTable, OpenTableError, TableEvent, TableSpec, load_or_build};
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

/// The pool's start handler for `server.pin_workers`: thread `i` pins itself
/// to `cores[i % cores.len()]` (`cores`: those the process may run on, read
/// before the pool starts). Pinning is a latency measure, never needed for a
/// correct answer: where it is not possible the thread runs unpinned and
/// says so in the log.
fn pin_worker(cores: Option<Vec<core_affinity::CoreId>>) -> impl Fn(usize) + Send + Sync {
    move |i| {
        let pinned = cores
            .as_deref()
            .filter(|c| !c.is_empty())
            .map(|c| c[i % c.len()])
            .filter(|&core| core_affinity::set_for_current(core));
        match pinned {
            Some(core) => tracing::debug!(thread = i, core = core.id, "compute thread pinned"),
            None => tracing::warn!(
                thread = i,
                "server.pin_workers: could not pin the compute thread; it runs unpinned"
            ),
        }
    }
}

impl AppState {
    /// The state before the table is ready.
    pub fn new(
        config: ServiceConfig,
        model: Arc<RobotModel>,
    ) -> Result<AppState, rayon::ThreadPoolBuildError> {
        let mut builder = rayon::ThreadPoolBuilder::new()
            .num_threads(config.server.worker_threads)
            .thread_name(|i| format!("reachguard-compute-{i}"));
        if config.server.pin_workers {
            builder = builder.start_handler(pin_worker(core_affinity::get_core_ids()));
        }
        let pool = builder.build()?;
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
        let engine = self
            .config
            .table
            .engine
            .torque_engine(table.clone(), model)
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
/// `path`, creating its directory), logging progress and counting the cells
/// built in `progress`; errors name `table.path` or `table.grid`. Runs on
/// the calling thread (a blocking one).
pub(crate) fn load_or_build_table(
    model: &RobotModel,
    path: Option<&Path>,
    grid: &str,
    progress: &(AtomicUsize, AtomicUsize),
) -> Result<(CellTable, TableSummary), String> {
    let started = Instant::now();
    let logged = AtomicUsize::new(0);
    let source = TableSpec {
        path,
        grid,
        create_dirs: true,
    };
    let opened = load_or_build(model, source, |event| match event {
        TableEvent::Loading { path } => {
            tracing::info!(path = %path.display(), "loading the cell table");
        }
        TableEvent::Loaded { table, seconds } => tracing::info!(
            cells = table.cell_count(),
            grid = %table.spec(),
            seconds,
            "cell table loaded"
        ),
        TableEvent::Building { spec } => {
            let total = spec.total_cells();
            tracing::info!(cells = total, grid = %spec, "building the cell table");
            progress.1.store(total, Ordering::Relaxed);
        }
        TableEvent::Progress { done, total } => {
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
        }
        TableEvent::Built { table, seconds } => {
            tracing::info!(cells = table.cell_count(), seconds, "cell table built")
        }
        TableEvent::Saved { path, bytes } => {
            tracing::info!(path = %path.display(), bytes, "cell table saved");
        }
    })
    .map_err(|e| match e {
        OpenTableError::Load(e) => format!("table.path: {e}"),
        OpenTableError::Grid(e) => format!("table.grid: {e}"),
        OpenTableError::Build(e) => format!("table: {e}"),
        e @ OpenTableError::CreateDir { .. } => format!("table.path: {e}"),
        OpenTableError::Save(e) => format!("table.path: cannot save: {e}"),
    })?;
    let source = TableSource::from(opened.origin);
    let summary = summary(&opened.table, source, opened.seconds, path);
    Ok((opened.table, summary))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The cores each compute thread may run on, one entry per thread.
    fn allowed_per_thread(pin: bool, threads: usize) -> Vec<Vec<usize>> {
        let mut config = ServiceConfig::default();
        config.server.worker_threads = threads;
        config.server.pin_workers = pin;
        let state = AppState::new(config, Arc::new(RobotModel::puma560())).unwrap();
        state.pool.broadcast(|_| {
            let mut ids: Vec<usize> = core_affinity::get_core_ids()
                .expect("the allowed cores can be read")
                .iter()
                .map(|c| c.id)
                .collect();
            ids.sort_unstable();
            ids
        })
    }

    #[test]
    fn pinned_compute_threads_each_run_on_one_core_in_turn() {
        let mut process: Vec<usize> = core_affinity::get_core_ids()
            .unwrap()
            .iter()
            .map(|c| c.id)
            .collect();
        process.sort_unstable();
        // more threads than cores: they wrap around the allowed cores
        let threads = process.len() + 1;
        let pinned = allowed_per_thread(true, threads);
        for (i, cores) in pinned.iter().enumerate() {
            assert_eq!(cores, &vec![process[i % process.len()]], "thread {i}");
        }
        for (i, cores) in allowed_per_thread(false, 2).iter().enumerate() {
            assert_eq!(cores, &process, "unpinned thread {i}");
        }
    }
}
