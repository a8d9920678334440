//! The cell table: precomputed interval enclosures of the dynamics over a grid
//! of joint-space cells, for the torque check of Def. 3 (paper Sec. VI).
//!
//! The verifier must show, for every time interval, that the demanded torque
//! `τ = H(q) ν + C(q, q̇) q̇ + F(q̇) + g(q)` stays inside the limits for every `q`,
//! `q̇`, `ν` in the interval boxes of that time interval. The paper partitions
//! the state space into cells, evaluates `H` and the remainder over each cell
//! offline in interval arithmetic, and online hulls the cells the reachable set
//! touches. We differ in three ways:
//! * only the joints the dynamics depend on are gridded (PUMA 560: `q2..q5`),
//!   detected from the model and proven ([`JointDependence`]);
//! * velocity is not gridded: each cell stores the Christoffel symbols `Γ_ijk`,
//!   so `C(q, q̇) q̇ = Σ Γ_ijk q̇_j q̇_k` is evaluated online with the velocity box;
//! * each cell also stores `H⁻¹`, from which `W = H⁻¹(Q_limits)·τ_ME` (eq. 4) follows.
//!
//! Files, one concept each:
//! * `dependence` — which joints matter, numerically and by proof;
//! * `grid` — [`GridSpec`] (presets `paper`, `default`, text specs) and the cell edges;
//! * `sweep` — `H` and `g` in one link-frame CRBA sweep, over any scalar;
//! * `multidual` — [`MultiDual`], several derivative directions in one pass;
//! * `inverse` — a sound enclosure of `H⁻¹` over an interval matrix;
//! * `layout` — the packed, symmetric, outward-rounded `f32` storage of a cell;
//! * `build` — one cell's enclosures and the parallel build ([`CellTable::build`]);
//! * `table` — [`CellTable`] and [`CellTable::lookup`];
//! * `file` — the versioned, checksummed file ([`CellTable::save`], [`CellTable::load`]);
//! * `open` — [`load_or_build`]: the file at a path, else a build saved there;
//! * `torque` — [`torque_bounds`] and [`w_bound`];
//! * `engine` — [`direct_torque_bounds`] (interval RNEA) and [`TorqueEngine`];
//! * `error` — [`CellError`], [`TableFileError`];
//! * `testing` — internals for the integration tests and benchmarks (hidden).

mod build;
mod dependence;
mod engine;
mod error;
mod file;
mod grid;
mod inverse;
mod layout;
mod multidual;
mod open;
mod sweep;
mod table;
mod torque;

pub use build::MAX_BISECTIONS;
pub use dependence::{Invariance, JointDependence, JointRole};
pub use engine::{TorqueEngine, direct_torque_bounds};
pub use error::{CellError, TableFileError};
pub use file::{FORMAT_VERSION, MAGIC};
pub use grid::{GridSpec, MAX_CELLS, MAX_CELLS_PER_JOINT};
pub use multidual::MultiDual;
pub use open::{OpenTableError, OpenedTable, TableEvent, TableOrigin, TableSpec, load_or_build};
pub use table::{CellEnclosure, CellLocation, CellTable, dynamics_fingerprint};
pub use torque::{PER_CELL_LIMIT, hinv_bound, torque_bounds, w_bound};

#[doc(hidden)]
pub mod testing;
