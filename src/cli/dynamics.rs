//! `reachguard dynamics`: inertia matrix, gravity torque, RNEA torque and
//! link frames at one state, as one JSON object (SI units): the robot
//! model's point dynamics (`docs/design.md` §3, `src/robot/`), the object
//! `POST /v1/dynamics` answers too.

use std::path::PathBuf;

use reachguard::list::parse_finite_list;
use reachguard::robot::DynamicsReport;

use super::robot::load_robot;

/// The arguments of `dynamics`.
#[derive(clap::Args)]
pub struct Args {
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
}

/// `reachguard dynamics`: the report at `--q`, `--qd` and `--qdd` (zeros
/// when absent) as JSON; errors name the flag.
pub fn run(args: &Args) -> Result<String, String> {
    let model = load_robot(args.robot.as_ref())?;
    let n = model.dof();
    let list = |flag: &str, text: &str| parse_finite_list(flag, text).map_err(|e| e.to_string());
    let q = list("--q", &args.q)?;
    let zeros = vec![0.0; n];
    let qd = args
        .qd
        .as_deref()
        .map_or(Ok(zeros.clone()), |s| list("--qd", s))?;
    let qdd = args
        .qdd
        .as_deref()
        .map_or(Ok(zeros), |s| list("--qdd", s))?;
    let report = DynamicsReport::compute(&model, &q, &qd, &qdd).map_err(|e| format!("--{e}"))?;
    serde_json::to_string(&report).map_err(|e| e.to_string())
}
