//! The `reachguard` binary: thin — parse arguments, call the library, print.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use reachguard::robot::{DynamicsReport, RobotModel};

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
}

/// Parses a comma-separated list of numbers given for `flag`.
fn parse_list(flag: &str, text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, s)| {
            let s = s.trim();
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(v) => Err(format!("{flag}: value {} must be finite, got {v}", i + 1)),
                Err(_) => Err(format!("{flag}: value {} is not a number: {s:?}", i + 1)),
            }
        })
        .collect()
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
    let q = parse_list("--q", q)?;
    let zeros = vec![0.0; n];
    let qd = qd.map_or(Ok(zeros.clone()), |s| parse_list("--qd", s))?;
    let qdd = qdd.map_or(Ok(zeros), |s| parse_list("--qdd", s))?;
    let report =
        DynamicsReport::compute(&model, &q, &qd, &qdd).map_err(|e| format!("--{e}"))?;
    serde_json::to_string(&report).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Dynamics { q, qd, qdd, robot } => {
            dynamics(q, qd.as_deref(), qdd.as_deref(), robot.as_ref())
        }
    };
    match result {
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
