//! `reachguard-sim run`: one trajectory of one run with a trace, its report
//! printed as JSON, and with `--plot DIR` the SVG plots of
//! `reachguard_sim::plot` (the sets asked again at the closest call); exit
//! code 2 if the robot touched the person while it moved
//! (`docs/design.md` §6).

use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use reachguard_sim::cell::{TrajectoryReport, TrajectorySpec, drive_trajectory};
use reachguard_sim::faults::Injector;
use reachguard_sim::link::{Answer, Link};
use reachguard_sim::plot;

use super::session::{Session, Target};

#[derive(Args)]
pub struct RunArgs {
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

/// Runs `run`: exit code 0, or 2 after a contact while moving.
pub fn run(rt: &tokio::runtime::Runtime, a: RunArgs) -> Result<ExitCode, String> {
    let mut s = Session::open(rt, &a.target)?;
    let mut service = s.service.take();
    let run = s
        .scenario
        .run_named(&a.run)
        .ok_or(format!("--run: the scenario has no run {:?}", a.run))?;
    let all = TrajectorySpec::all(&s.scenario);
    let spec = find_trajectory(&all, &a.trajectory)?;
    let mut link = Link::new(rt.handle().clone(), &s.addr.to_string())?;
    a.target.recorder(&mut link)?;
    let mut faults = Injector::new(s.faults.clone(), service.as_mut(), rt.handle().clone());
    let report = drive_trajectory(&s.cell(run, true), spec, &mut link, &mut faults)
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

/// The trajectory `--trajectory` names: by index (0-based), else by name.
fn find_trajectory<'a>(
    all: &'a [TrajectorySpec],
    trajectory: &str,
) -> Result<&'a TrajectorySpec, String> {
    match trajectory.parse::<usize>() {
        Ok(i) => all.get(i).ok_or(format!(
            "--trajectory: {i} is beyond the {} trajectories",
            all.len()
        )),
        Err(_) => all
            .iter()
            .find(|t| t.name == trajectory)
            .ok_or(format!("--trajectory: no trajectory named {trajectory:?}")),
    }
}

/// Writes the plots of `report` to `dir`: joints and modes, the times and,
/// if the run had a closest call, its sets (asked again on `link`).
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
