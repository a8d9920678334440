//! The errors of the cell table (paper Sec. VI): building it, looking a box up
//! in it, and reading or writing its file.
//!
//! Joint indices in these errors are 0-based (`joint = 1` is the PUMA's
//! shoulder, `q2`); the messages also print the 1-based name `q{joint+1}`.

use std::path::PathBuf;

/// Why a grid could not be made, a table not be built or a box not be looked up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CellError {
    /// The grid specification text or value is not valid.
    #[error("grid spec {spec:?}: {reason}")]
    InvalidGridSpec {
        /// The specification given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A joint the dynamics may depend on was left out of the grid.
    #[error(
        "joint {joint} (q{}) must be gridded: {reason} (give it at least one cell)",
        .joint + 1
    )]
    UngriddedJoint {
        /// The joint, 0-based.
        joint: usize,
        /// Why the joint matters.
        reason: String,
    },
    /// The grid would hold more cells than a table may.
    #[error("the grid has {cells} cells, more than the {max} a table may hold")]
    TooManyCells {
        /// Cells the grid asks for (saturated at `usize::MAX`).
        cells: usize,
        /// The largest accepted number of cells.
        max: usize,
    },
    /// The interval inverse of the inertia matrix could not be enclosed over a
    /// cell, even after subdividing it.
    #[error(
        "cannot enclose H⁻¹ over cell {cell}: ‖I − C·[H]‖∞ ≥ 1 (best {rho}) after {depth} bisections"
    )]
    InverseFailed {
        /// Index of the cell.
        cell: usize,
        /// The smallest upper bound of `‖I − C·[H]‖∞` reached (must be < 1).
        rho: f64,
        /// Bisection depth tried.
        depth: u32,
    },
    /// Two sound enclosures of the same quantity did not intersect: a bug,
    /// reported rather than papered over.
    #[error("internal inconsistency: {what} has disjoint enclosures {a} and {b}")]
    Inconsistent {
        /// The quantity.
        what: String,
        /// First enclosure.
        a: String,
        /// Second enclosure.
        b: String,
    },
    /// A box or vector does not have one entry per joint.
    #[error("{what}: expected {expected} entries (one per joint), found {found}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// The model's number of joints.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A joint box leaves the grid, i.e. the joint limits `[q_min, q_max]`:
    /// the verifier reports a joint-limit violation.
    #[error(
        "joint {joint} (q{}) box reaches {value} rad, beyond its limit {limit} rad",
        .joint + 1
    )]
    OutOfGrid {
        /// The joint, 0-based.
        joint: usize,
        /// The box endpoint that lies outside, rad.
        value: f64,
        /// The limit it passes (`q_min` or `q_max`), rad.
        limit: f64,
    },
    /// The table was built for another robot than the one given.
    #[error(
        "the cell table was built for robot file hash {table:#018x}, the robot given has {robot:#018x}"
    )]
    RobotMismatch {
        /// The robot-file hash stored in the table.
        table: u64,
        /// The hash of the robot given.
        robot: u64,
    },
}

/// Why a cell-table file could not be written or was refused.
#[derive(Debug, thiserror::Error)]
pub enum TableFileError {
    /// Reading or writing failed.
    #[error("cell table file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the cell-table magic bytes.
    #[error("not a reachguard cell table: magic bytes {found:02x?}, expected {expected:02x?}")]
    BadMagic {
        /// The first bytes found.
        found: Vec<u8>,
        /// The magic expected.
        expected: Vec<u8>,
    },
    /// The file has a format version this build cannot read.
    #[error(
        "cell table format version {found} is not supported (this build reads version {supported})"
    )]
    UnsupportedVersion {
        /// Version in the file.
        found: u32,
        /// The version this build reads and writes.
        supported: u32,
    },
    /// The file is shorter than its header says.
    #[error("cell table file is truncated: {found} bytes, the header announces {expected}")]
    Truncated {
        /// Bytes the file must have.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The file is longer than its header says.
    #[error("cell table file has {found} bytes, the header announces {expected}: trailing data")]
    TrailingData {
        /// Bytes the file must have.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The checksum over the file does not match: the file is corrupted.
    #[error(
        "cell table file is corrupted: checksum {computed:#018x} does not match the stored {stored:#018x}"
    )]
    Checksum {
        /// Checksum stored in the file.
        stored: u64,
        /// Checksum of the bytes read.
        computed: u64,
    },
    /// The table was built from another robot file.
    #[error(
        "cell table was built from robot file hash {table:#018x}, but the robot file given hashes to {robot:#018x}: rebuild it with `reachguard precompute`"
    )]
    RobotHashMismatch {
        /// Hash stored in the table.
        table: u64,
        /// Hash of the robot file given.
        robot: u64,
    },
    /// Same robot file, but the model's dynamic parameters differ from the
    /// ones the table was built with (a model modified in memory).
    #[error(
        "cell table was built for dynamic parameters {table:#018x}, the model given has {robot:#018x}: rebuild it"
    )]
    ParameterMismatch {
        /// Parameter fingerprint stored in the table.
        table: u64,
        /// Fingerprint of the model given.
        robot: u64,
    },
    /// The header or data is inconsistent (checksum valid, content not).
    #[error("cell table file is invalid: {reason}")]
    Invalid {
        /// What is wrong.
        reason: String,
    },
}
