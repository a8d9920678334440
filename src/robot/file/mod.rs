//! The robot file: a TOML description of a serial arm (`config/robots/`),
//! parsed and validated into a [`RobotModel`](crate::robot::RobotModel);
//! every refusal names its field, e.g. `link[2].mass: must be finite and >= 0,
//! got -1`.
//!
//! Files (private modules, re-exported here):
//! * `load` — [`RobotModel::from_toml_str`](crate::robot::RobotModel::from_toml_str),
//!   `from_file`, `puma560` ([`PUMA560_TOML`]), the order of the checks,
//!   [`MAX_DOF`], the inertia matrix's definiteness;
//! * `schema` — the file's tables as serde reads them;
//! * `check` — the checks of one value or one value per link, naming the field;
//! * `link` — one `[[link]]` checked into a link (DH, inertia, motor,
//!   limits, capsules; [`MAX_CAPSULES`]);
//! * `controller` — `[controller]` and the state uncertainties;
//! * `error` — [`RobotFileError`];
//! * `tests` — the order of the checks and their messages, word for word.

mod check;
mod controller;
mod error;
mod link;
mod load;
mod schema;

pub use error::RobotFileError;
pub use link::MAX_CAPSULES;
pub use load::{MAX_DOF, PUMA560_TOML};

#[cfg(test)]
mod tests;
