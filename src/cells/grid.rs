//! The grid of the cell table: which joints are split into how many cells
//! ([`GridSpec`]), and the cell edges over the joint limits ([`Grid`]).
//!
//! Paper Sec. VI partitions `Q_limits` into `c` cells (11025 for the PUMA 560).
//! Here only the joints the dynamics depend on are split (see
//! [`JointDependence`]); a joint left out is one proven not to matter, and is
//! evaluated at a single point.
//!
//! Cells of joint `j` split `[q_min, q_max]` into `N_j` equal parts with edges
//! `e_0 = q_min < e_1 < … < e_N = q_max` (`f64`). Cell `i` is built over
//! `[prev(e_i), next(e_{i+1})]` (one ulp outward), so neighbours overlap by the
//! rounding and never leave a gap; a lookup selects the cells whose
//! `[e_i, e_{i+1}]` meet the box, which together cover it.
//!
//! Presets (over the joints that vary, in joint order; a joint that must be
//! gridded but was not seen to vary gets one cell):
//! * `paper` — 21 cells for each of the first two varying joints, 5 for the
//!   others: 21 × 21 × 5 × 5 = 11025 cells over `q2, q3, q4, q5` for the PUMA 560,
//!   the paper's count. `q2`/`q3` carry the large links, so they get the cells.
//! * `default` — 60 × 60 × 3 × 3 = 32400 cells (PUMA 560): 4.5° cells where the
//!   torques of the big joints change fastest (gravity and inertia of the upper
//!   arm and forearm), while the wrist joints, which move 1.3 kg of the robot's
//!   mass, barely change any torque and get few cells.
//!
//! Text form: `paper`, `default`, `21x21x5x5` (cells per varying joint, in
//! order), or `q2=21,q3=21,q4=5,q5=5` (1-based joint names; every joint that
//! must be gridded needs an entry).

use std::fmt;

use super::dependence::JointDependence;
use super::error::CellError;
use crate::robot::RobotModel;

/// The largest number of cells along one joint.
pub const MAX_CELLS_PER_JOINT: u32 = 100_000;
/// The largest number of cells a table may hold.
pub const MAX_CELLS: usize = 50_000_000;

/// Cells per joint of a cell table; 0 = the joint is not gridded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridSpec {
    counts: Vec<u32>,
}

/// The `paper` preset's cells for the first two varying joints and the rest.
const PAPER: (u32, u32) = (21, 5);
/// The `default` preset's cells for the first two varying joints and the rest.
const DEFAULT: (u32, u32) = (60, 3);

impl GridSpec {
    /// A grid with `counts[j]` cells along joint `j` (0 = not gridded). Checks
    /// the per-joint and total counts; see [`GridSpec::validate`] for the model.
    pub fn new(counts: Vec<u32>) -> Result<GridSpec, CellError> {
        let spec = GridSpec { counts };
        let bad = |reason: String| CellError::InvalidGridSpec {
            spec: spec.to_string(),
            reason,
        };
        if spec.counts.is_empty() {
            return Err(bad("no joints".into()));
        }
        if let Some(j) = spec.counts.iter().position(|&c| c > MAX_CELLS_PER_JOINT) {
            return Err(bad(format!(
                "q{} has {} cells, at most {MAX_CELLS_PER_JOINT} allowed",
                j + 1,
                spec.counts[j]
            )));
        }
        let cells = spec.total_cells_saturating();
        if cells > MAX_CELLS {
            return Err(CellError::TooManyCells {
                cells,
                max: MAX_CELLS,
            });
        }
        Ok(spec)
    }

    /// The `paper` preset for `dep` (11025 cells for the PUMA 560).
    pub fn paper(dep: &JointDependence) -> GridSpec {
        Self::preset(dep, PAPER)
    }

    /// The `default` preset for `dep` (32400 cells for the PUMA 560).
    pub fn default_for(dep: &JointDependence) -> GridSpec {
        Self::preset(dep, DEFAULT)
    }

    fn preset(dep: &JointDependence, (major, minor): (u32, u32)) -> GridSpec {
        let mut varying = 0;
        let counts = dep
            .joints
            .iter()
            .map(|role| {
                if role.varies() {
                    varying += 1;
                    if varying <= 2 { major } else { minor }
                } else if role.needs_grid() {
                    1
                } else {
                    0
                }
            })
            .collect();
        GridSpec { counts }
    }

    /// Parses `paper`, `default`, `AxBx…` (cells per varying joint) or
    /// `qJ=N,…` for `model`, and validates the result.
    pub fn parse(text: &str, model: &RobotModel) -> Result<GridSpec, CellError> {
        let dep = JointDependence::analyse(model);
        let spec = Self::parse_with(text, model.dof(), &dep)?;
        spec.validate(model.dof(), &dep)?;
        Ok(spec)
    }

    /// [`GridSpec::parse`] with a precomputed dependence analysis.
    pub fn parse_with(text: &str, n: usize, dep: &JointDependence) -> Result<GridSpec, CellError> {
        let t = text.trim();
        let bad = |reason: String| CellError::InvalidGridSpec {
            spec: text.to_string(),
            reason,
        };
        let number = |s: &str| -> Result<u32, CellError> {
            s.trim()
                .parse::<u32>()
                .map_err(|_| bad(format!("{:?} is not a cell count", s.trim())))
        };
        match t {
            "paper" => return Ok(Self::paper(dep)),
            "default" => return Ok(Self::default_for(dep)),
            _ => {}
        }
        let mut counts = vec![0u32; n];
        if t.contains('=') {
            for item in t.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                let (name, count) = item
                    .split_once('=')
                    .ok_or_else(|| bad(format!("{item:?}: expected qJ=N")))?;
                let name = name.trim();
                let j: usize = name
                    .strip_prefix('q')
                    .and_then(|s| s.parse().ok())
                    .filter(|&j| (1..=n).contains(&j))
                    .ok_or_else(|| bad(format!("{name:?} is not a joint name q1..q{n}")))?;
                if counts[j - 1] != 0 {
                    return Err(bad(format!("{name} given twice")));
                }
                counts[j - 1] = number(count)?;
                if counts[j - 1] == 0 {
                    return Err(bad(format!("{name} needs at least one cell")));
                }
            }
            for (j, role) in dep.joints.iter().enumerate() {
                if counts[j] == 0 && role.needs_grid() && !role.varies() {
                    // not seen to vary but unproven: one cell over its limits
                    counts[j] = 1;
                }
            }
        } else {
            let varying = dep.dependent_joints();
            let parts: Vec<&str> = t.split(['x', 'X', '×']).collect();
            if parts.len() != varying.len() {
                let names: Vec<String> = varying.iter().map(|j| format!("q{}", j + 1)).collect();
                return Err(bad(format!(
                    "expected {} counts (for {}), got {}",
                    varying.len(),
                    names.join(", "),
                    parts.len()
                )));
            }
            for (&j, p) in varying.iter().zip(&parts) {
                counts[j] = number(p)?;
                if counts[j] == 0 {
                    return Err(bad(format!("q{} needs at least one cell", j + 1)));
                }
            }
            for (j, role) in dep.joints.iter().enumerate() {
                if counts[j] == 0 && role.needs_grid() {
                    counts[j] = 1;
                }
            }
        }
        GridSpec::new(counts).map_err(|e| match e {
            CellError::InvalidGridSpec { reason, .. } => bad(reason),
            other => other,
        })
    }

    /// Checks the grid against a model with `n` joints: one entry per joint,
    /// and every joint that is not proven invariant gridded.
    pub fn validate(&self, n: usize, dep: &JointDependence) -> Result<(), CellError> {
        if self.counts.len() != n || dep.joints.len() != n {
            return Err(CellError::WrongLength {
                what: "grid spec",
                expected: n,
                found: self.counts.len(),
            });
        }
        for (j, (role, &c)) in dep.joints.iter().zip(&self.counts).enumerate() {
            if c == 0 && role.needs_grid() {
                let reason = if role.varies() {
                    "the dynamics change with it".to_string()
                } else {
                    "no proof that the dynamics do not depend on it".to_string()
                };
                return Err(CellError::UngriddedJoint { joint: j, reason });
            }
        }
        Ok(())
    }

    /// Cells per joint (0 = not gridded).
    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    /// The gridded joints, 0-based, in order.
    pub fn gridded_joints(&self) -> Vec<usize> {
        (0..self.counts.len())
            .filter(|&j| self.counts[j] > 0)
            .collect()
    }

    /// The number of cells (product of the gridded joints' counts).
    pub fn total_cells(&self) -> usize {
        self.total_cells_saturating()
    }

    fn total_cells_saturating(&self) -> usize {
        self.counts
            .iter()
            .filter(|&&c| c > 0)
            .fold(1usize, |acc, &c| acc.saturating_mul(c as usize))
    }
}

impl fmt::Display for GridSpec {
    /// The `qJ=N,…` form, gridded joints only.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for (j, &c) in self.counts.iter().enumerate() {
            if c > 0 {
                if !first {
                    write!(f, ",")?;
                }
                write!(f, "q{}={c}", j + 1)?;
                first = false;
            }
        }
        if first {
            write!(f, "(no gridded joint)")?;
        }
        Ok(())
    }
}

/// The cell edges of one gridded joint, or the point where an ungridded one
/// is evaluated.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Axis {
    /// Gridded: `edges[0] = q_min < … < edges[N] = q_max`, rad.
    Cells(Vec<f64>),
    /// Not gridded (proven invariant): evaluated at this joint value, rad.
    Point(f64),
}

/// The grid of a table over a model's joint limits.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grid {
    /// One axis per joint.
    pub axes: Vec<Axis>,
    /// `[q_min, q_max]` per joint, rad.
    pub limits: Vec<(f64, f64)>,
    /// Gridded joints, in order (the cell index is row-major over them, the
    /// last one fastest).
    pub gridded: Vec<usize>,
    /// Cells along each gridded joint.
    pub dims: Vec<usize>,
}

impl Grid {
    /// Lays `spec` over the joint limits of `model`.
    pub fn new(spec: &GridSpec, model: &RobotModel) -> Result<Grid, CellError> {
        let limits: Vec<(f64, f64)> = model
            .links
            .iter()
            .map(|l| (l.limits.q_min, l.limits.q_max))
            .collect();
        Self::from_limits(spec, limits)
    }

    /// Lays `spec` over explicit limits.
    pub fn from_limits(spec: &GridSpec, limits: Vec<(f64, f64)>) -> Result<Grid, CellError> {
        if spec.counts.len() != limits.len() {
            return Err(CellError::WrongLength {
                what: "grid spec",
                expected: limits.len(),
                found: spec.counts.len(),
            });
        }
        let mut axes = Vec::with_capacity(limits.len());
        for (j, (&c, &(lo, hi))) in spec.counts.iter().zip(&limits).enumerate() {
            if c == 0 {
                // any value does (the dynamics do not depend on it); 0 gives
                // exact trigonometry
                axes.push(Axis::Point(0.0));
                continue;
            }
            let nc = c as usize;
            let mut edges: Vec<f64> = (0..=nc)
                .map(|i| lo + (hi - lo) * (i as f64 / nc as f64))
                .collect();
            edges[0] = lo;
            edges[nc] = hi;
            if edges
                .windows(2)
                .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
            {
                return Err(CellError::InvalidGridSpec {
                    spec: spec.to_string(),
                    reason: format!("q{} is split too finely for its range [{lo}, {hi}]", j + 1),
                });
            }
            axes.push(Axis::Cells(edges));
        }
        let gridded = spec.gridded_joints();
        let dims = gridded.iter().map(|&j| spec.counts[j] as usize).collect();
        Ok(Grid {
            axes,
            limits,
            gridded,
            dims,
        })
    }

    /// Total cells.
    pub fn cell_count(&self) -> usize {
        self.dims.iter().product()
    }

    /// The per-gridded-joint indices of cell `index`.
    pub fn unravel(&self, mut index: usize, out: &mut [usize]) {
        for (slot, &d) in out.iter_mut().zip(&self.dims).rev() {
            *slot = index % d;
            index /= d;
        }
    }

    /// The build box of cell `index` (one ulp outward on every gridded edge;
    /// ungridded joints are their point).
    pub fn cell_box(&self, index: usize) -> Vec<crate::interval::Interval> {
        use crate::interval::Interval;
        let mut idx = vec![0usize; self.gridded.len()];
        self.unravel(index, &mut idx);
        let mut slot = 0;
        self.axes
            .iter()
            .map(|axis| match axis {
                Axis::Point(v) => Interval::point(*v),
                Axis::Cells(e) => {
                    let i = idx[slot];
                    slot += 1;
                    Interval::new(e[i].next_down(), e[i + 1].next_up()).unwrap_or(Interval::ENTIRE)
                }
            })
            .collect()
    }

    /// The cells of gridded joint `axis` (its position in `gridded`) whose
    /// `[e_i, e_{i+1}]` meet `[lo, hi]` (assumed inside the limits), as an
    /// inclusive index range.
    pub fn cell_range(&self, slot: usize, lo: f64, hi: f64) -> (usize, usize) {
        let Axis::Cells(e) = &self.axes[self.gridded[slot]] else {
            return (0, 0);
        };
        let nc = e.len() - 1;
        // largest i ≤ N−1 with e_i ≤ lo; smallest i with e_{i+1} ≥ hi
        let first = e[..nc].partition_point(|&x| x <= lo).saturating_sub(1);
        let last = e[1..].partition_point(|&x| x < hi).min(nc - 1);
        (first, last.max(first))
    }
}
