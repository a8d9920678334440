//! The robot a subcommand works with: the robot file of `--robot`, or the
//! built-in PUMA 560 (`docs/design.md` §3, the thin binary).

use std::path::PathBuf;

use reachguard::robot::RobotModel;

/// The robot file at `path` (its error as the message), or the built-in
/// PUMA 560.
pub fn load_robot(path: Option<&PathBuf>) -> Result<RobotModel, String> {
    match path {
        Some(p) => RobotModel::from_file(p).map_err(|e| e.to_string()),
        None => Ok(RobotModel::puma560()),
    }
}
