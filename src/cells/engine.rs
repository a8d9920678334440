//! The second torque engine — interval RNEA directly over the box — and
//! [`TorqueEngine`], the choice between it, the table, or both intersected.
//!
//! Paper Sec. VI precomputes because MATLAB's interval dynamics were too slow
//! online. In Rust one interval RNEA over the box costs some microseconds,
//! and it is evaluated over the actual box instead of whole cells, so it is
//! usually tighter; the table is faster and its width does not grow with the
//! box. Both are benchmarked and compared (`docs/performance-log.md`, "Cell table").

use std::sync::Arc;

use super::error::CellError;
use super::table::CellTable;
use super::torque::torque_bounds;
use crate::interval::Interval;
use crate::robot::{Data, RobotModel, rnea};

/// Bounds of the demanded torque `H(q) ν + C(q, q̇) q̇ (+ F(q̇)) + g(q)`, N·m,
/// for every `q ∈ q_box` (rad), `q̇ ∈ qd_box` (rad/s), `ν ∈ nu_box` (rad/s²),
/// by interval RNEA over the box. Like the table it refuses a box outside the
/// joint limits ([`CellError::OutOfGrid`]), so both engines agree on what is a
/// joint-limit violation.
pub fn direct_torque_bounds(
    model: &RobotModel,
    data: &mut Data<Interval>,
    q_box: &[Interval],
    qd_box: &[Interval],
    nu_box: &[Interval],
) -> Result<Vec<Interval>, CellError> {
    let n = model.dof();
    for (what, v) in [("q box", q_box), ("q̇ box", qd_box), ("ν box", nu_box)] {
        if v.len() != n {
            return Err(CellError::WrongLength {
                what,
                expected: n,
                found: v.len(),
            });
        }
    }
    for (j, (b, link)) in q_box.iter().zip(&model.links).enumerate() {
        let (lo, hi) = (link.limits.q_min, link.limits.q_max);
        if b.lo() < lo {
            return Err(CellError::OutOfGrid {
                joint: j,
                value: b.lo(),
                limit: lo,
            });
        }
        if b.hi() > hi {
            return Err(CellError::OutOfGrid {
                joint: j,
                value: b.hi(),
                limit: hi,
            });
        }
    }
    let mut tau = vec![Interval::ZERO; n];
    rnea(model, data, q_box, qd_box, nu_box, &mut tau);
    Ok(tau)
}

/// Which engine computes torque bounds.
#[derive(Clone, Debug)]
pub enum TorqueEngine {
    /// The precomputed cell table (build it with [`CellTable::build`] or load
    /// it; construct with [`TorqueEngine::table`], which checks the model).
    Table(Arc<CellTable>),
    /// Interval RNEA over the box ([`direct_torque_bounds`]).
    Direct,
    /// Both, intersected per joint: sound because each is, at least as tight
    /// as the tighter of the two on every joint, at the cost of both
    /// (construct with [`TorqueEngine::intersection`]).
    Intersection(Arc<CellTable>),
}

impl TorqueEngine {
    /// The table engine, refusing a table built for another model.
    pub fn table(table: Arc<CellTable>, model: &RobotModel) -> Result<TorqueEngine, CellError> {
        table.check_model(model)?;
        Ok(TorqueEngine::Table(table))
    }

    /// The intersection engine, refusing a table built for another model.
    pub fn intersection(
        table: Arc<CellTable>,
        model: &RobotModel,
    ) -> Result<TorqueEngine, CellError> {
        table.check_model(model)?;
        Ok(TorqueEngine::Intersection(table))
    }

    /// A short name for logs and metrics: `"table"`, `"direct"` or `"intersection"`.
    pub fn name(&self) -> &'static str {
        match self {
            TorqueEngine::Table(_) => "table",
            TorqueEngine::Direct => "direct",
            TorqueEngine::Intersection(_) => "intersection",
        }
    }

    /// Torque bounds, N·m, over the boxes `q_box` (rad), `qd_box` (rad/s),
    /// `nu_box` (rad/s²). `data` is scratch for the direct engine (the table
    /// engine ignores it); `model` must be the table's model.
    pub fn torque_bounds(
        &self,
        model: &RobotModel,
        data: &mut Data<Interval>,
        q_box: &[Interval],
        qd_box: &[Interval],
        nu_box: &[Interval],
    ) -> Result<Vec<Interval>, CellError> {
        match self {
            TorqueEngine::Table(t) => torque_bounds(t, q_box, qd_box, nu_box),
            TorqueEngine::Direct => direct_torque_bounds(model, data, q_box, qd_box, nu_box),
            TorqueEngine::Intersection(t) => {
                let a = torque_bounds(t, q_box, qd_box, nu_box)?;
                let b = direct_torque_bounds(model, data, q_box, qd_box, nu_box)?;
                a.iter()
                    .zip(&b)
                    .map(|(x, y)| {
                        x.intersection(*y).ok_or_else(|| CellError::Inconsistent {
                            what: "torque bound".into(),
                            a: format!("{x:?}"),
                            b: format!("{y:?}"),
                        })
                    })
                    .collect()
            }
        }
    }
}
