//! What the commands show and write besides their reports' contents: the
//! progress bar on stderr, the machine's cores and load average (for the
//! report's foot), and a report printed as Markdown and written to
//! `--markdown` and `--json`.

use std::io::Write;
use std::time::Instant;

use serde::Serialize;

/// Draws the progress bar of `run` on stderr: `done` of `total`
/// trajectories, the seconds since `started`.
pub fn progress(run: &str, done: usize, total: usize, started: Instant) {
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

/// The machine's cores (0 if unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(0, |n| n.get())
}

/// The 1-minute load average (`?` if unknown).
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

/// Prints the Markdown `md` and writes it to `markdown`, and `report` as
/// JSON to `json`, where given (the options `--markdown` and `--json`).
pub fn print_and_write<T: Serialize + ?Sized>(
    md: &str,
    markdown: Option<&str>,
    json: Option<&str>,
    report: &T,
) -> Result<(), String> {
    println!("{md}");
    if let Some(p) = markdown {
        std::fs::write(p, md).map_err(|e| format!("--markdown {p}: {e}"))?;
    }
    if let Some(p) = json {
        let text = serde_json::to_string_pretty(report).map_err(|e| e.to_string())?;
        std::fs::write(p, text).map_err(|e| format!("--json {p}: {e}"))?;
    }
    Ok(())
}
