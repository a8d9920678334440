//! Opening the cell table a program runs with: the file at a path when it
//! exists, else a build over a grid, saved to that path ([`load_or_build`]).
//!
//! The CLI (`reachguard verify --table --grid`) and the service
//! (`table.path`, `table.grid`) both open their table here. Each reports the
//! work its own way from the [`TableEvent`]s, and names its own flag or key
//! in the errors: an [`OpenTableError`] says which input failed, not what
//! the caller called it.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{CellError, CellTable, GridSpec, TableFileError};
use crate::robot::RobotModel;

/// Where [`load_or_build`] takes the table from.
#[derive(Clone, Copy, Debug)]
pub struct TableSpec<'a> {
    /// The table file: loaded when it exists, else written after the build
    /// (`None`: built in memory only).
    pub path: Option<&'a Path>,
    /// The grid to build over when there is no file ([`GridSpec::parse`]).
    pub grid: &'a str,
    /// Create the missing parent directories of `path` before saving (else
    /// saving into a missing directory fails).
    pub create_dirs: bool,
}

/// Where an opened table came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableOrigin {
    /// Loaded from the file.
    Loaded,
    /// Built over the grid (and saved when a path was given).
    Built,
}

/// A table opened by [`load_or_build`].
#[derive(Debug)]
pub struct OpenedTable {
    /// The table.
    pub table: CellTable,
    /// Where it came from.
    pub origin: TableOrigin,
    /// Seconds spent loading or building it (saving excluded).
    pub seconds: f64,
}

/// What [`load_or_build`] reports while it works, in this order: `Loading`,
/// `Loaded`; or `Building`, any number of `Progress`, `Built`, and `Saved`
/// when there is a path.
#[derive(Debug)]
pub enum TableEvent<'a> {
    /// The file at `path` is being loaded.
    Loading {
        /// The file.
        path: &'a Path,
    },
    /// The table was loaded.
    Loaded {
        /// The table.
        table: &'a CellTable,
        /// Seconds since [`load_or_build`] was called.
        seconds: f64,
    },
    /// The table is being built over `spec` (no file at the path, or no
    /// path).
    Building {
        /// The grid.
        spec: &'a GridSpec,
    },
    /// `done` of `total` cells are built (from the build's worker threads).
    Progress {
        /// Cells built.
        done: usize,
        /// Cells in all.
        total: usize,
    },
    /// The table was built.
    Built {
        /// The table.
        table: &'a CellTable,
        /// Seconds since [`load_or_build`] was called.
        seconds: f64,
    },
    /// The built table was saved.
    Saved {
        /// The file.
        path: &'a Path,
        /// Bytes written.
        bytes: u64,
    },
}

/// Why [`load_or_build`] failed, by the input at fault: the path (`Load`,
/// `CreateDir`, `Save`), the grid (`Grid`) or neither (`Build`).
#[derive(Debug, thiserror::Error)]
pub enum OpenTableError {
    /// The file at the path could not be read or is not this robot's table.
    #[error(transparent)]
    Load(TableFileError),
    /// The grid text is not a valid grid for the robot.
    #[error(transparent)]
    Grid(CellError),
    /// The build over the grid failed.
    #[error(transparent)]
    Build(CellError),
    /// A parent directory of the path could not be created.
    #[error("cannot create {}: {source}", dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The built table could not be saved to the path.
    #[error(transparent)]
    Save(TableFileError),
}

/// Loads the cell table of `model` from `source.path` when that file exists,
/// else builds it over `source.grid` and saves it to `source.path` (when
/// given; atomically, see [`CellTable::save`]). Runs on the calling thread
/// and the current rayon pool; `on` hears every [`TableEvent`], from the
/// pool's threads too.
pub fn load_or_build(
    model: &RobotModel,
    source: TableSpec<'_>,
    on: impl Fn(TableEvent<'_>) + Sync,
) -> Result<OpenedTable, OpenTableError> {
    let started = Instant::now();
    if let Some(path) = source.path.filter(|p| p.exists()) {
        on(TableEvent::Loading { path });
        let table = CellTable::load(path, model).map_err(OpenTableError::Load)?;
        let seconds = started.elapsed().as_secs_f64();
        on(TableEvent::Loaded {
            table: &table,
            seconds,
        });
        return Ok(OpenedTable {
            table,
            origin: TableOrigin::Loaded,
            seconds,
        });
    }
    let spec = GridSpec::parse(source.grid, model).map_err(OpenTableError::Grid)?;
    on(TableEvent::Building { spec: &spec });
    let table = CellTable::build(model, &spec, |done, total| {
        on(TableEvent::Progress { done, total })
    })
    .map_err(OpenTableError::Build)?;
    let seconds = started.elapsed().as_secs_f64();
    on(TableEvent::Built {
        table: &table,
        seconds,
    });
    if let Some(path) = source.path {
        if source.create_dirs
            && let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        {
            std::fs::create_dir_all(dir).map_err(|source| OpenTableError::CreateDir {
                dir: dir.to_path_buf(),
                source,
            })?;
        }
        let bytes = table.save(path).map_err(OpenTableError::Save)?;
        on(TableEvent::Saved { path, bytes });
    }
    Ok(OpenedTable {
        table,
        origin: TableOrigin::Built,
        seconds,
    })
}
