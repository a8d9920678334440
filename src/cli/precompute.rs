//! `reachguard precompute`: build the cell table (paper Sec. VI,
//! `docs/maths.md` §6) for a robot and save it; progress on stderr, a
//! one-line summary (cells, seconds, bytes) on stdout.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use reachguard::cells::{CellTable, GridSpec};

use super::robot::load_robot;

/// The arguments of `precompute`.
#[derive(clap::Args)]
pub struct Args {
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
}

/// `reachguard precompute`: build the cell table for a robot and save it.
pub fn run(args: &Args) -> Result<String, String> {
    let Args { robot, grid, out } = args;
    let model = load_robot(robot.as_ref())?;
    let spec = GridSpec::parse(grid, &model).map_err(|e| format!("--grid: {e}"))?;
    eprintln!("precompute: {} cells over {spec}", spec.total_cells());
    let start = Instant::now();
    let reported = AtomicUsize::new(0);
    let table = CellTable::build(&model, &spec, |done, total| {
        // one line per tenth of the cells
        let tenth = done * 10 / total.max(1);
        if reported.fetch_max(tenth, Ordering::Relaxed) < tenth {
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
