//! Internals exposed for the integration tests and benchmarks only (not a
//! stable API): the link-frame sweep of `sweep.rs` (`H`, `g` and their
//! derivatives), one cell's enclosures as `build.rs` makes them, the inverse
//! enclosure of `inverse.rs`.

use super::multidual::MultiDual;
use crate::interval::Interval;
use crate::robot::RobotModel;

/// `H` (row-major `n×n`) and `g` of the link-frame sweep at `q` (rad).
pub fn sweep_f64(model: &RobotModel, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut s = super::sweep::Sweep::<f64>::new(model);
    s.run(q);
    (s.h, s.g)
}

/// `H`, `g` and the derivatives along `dirs` (at most 8) at a point, by
/// the sweep over `MultiDual<f64, 8>`: `(h, g, dh per dir, dg per dir)`.
pub fn sweep_derivatives_f64(
    model: &RobotModel,
    q: &[f64],
    dirs: &[usize],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let mut s = super::sweep::Sweep::<MultiDual<f64, 8>>::new(model);
    let mut qd: Vec<MultiDual<f64, 8>> = q.iter().map(|&x| MultiDual::constant(x)).collect();
    for (d, &k) in dirs.iter().enumerate() {
        qd[k] = MultiDual::var(q[k], d);
    }
    s.run(&qd);
    let mut dh = vec![0.0; dirs.len() * n * n];
    let mut dg = vec![0.0; dirs.len() * n];
    for d in 0..dirs.len() {
        for e in 0..n * n {
            dh[d * n * n + e] = s.h[e].du(d);
        }
        for i in 0..n {
            dg[d * n + i] = s.g[i].du(d);
        }
    }
    (
        s.h.iter().map(|v| v.re()).collect(),
        s.g.iter().map(|v| v.re()).collect(),
        dh,
        dg,
    )
}

/// `H` and `g` enclosed over a box (rad) by the sweep and the mean-value
/// form, as the table stores them for a cell: `(h n×n, g)`.
pub fn cell_inertia_gravity(
    model: &RobotModel,
    q: &[Interval],
    dirs: &[usize],
) -> (Vec<Interval>, Vec<Interval>) {
    let mut w = super::build::CellWorker::new(model, dirs);
    w.inertia_gravity(model, q).expect("consistent enclosures");
    (w.h.clone(), w.g.clone())
}

/// A reusable cell evaluator (the build's per-thread scratch).
pub struct CellEval(super::build::CellWorker);

impl CellEval {
    /// Scratch for `model` differentiating along `dirs`.
    pub fn new(model: &RobotModel, dirs: &[usize]) -> Self {
        CellEval(super::build::CellWorker::new(model, dirs))
    }
    /// `H` and `g` over `q` as the table stores them.
    pub fn inertia_gravity(
        &mut self,
        model: &RobotModel,
        q: &[Interval],
    ) -> (&[Interval], &[Interval]) {
        self.0
            .inertia_gravity(model, q)
            .expect("consistent enclosures");
        (&self.0.h, &self.0.g)
    }
}

/// A reusable `f64` sweep.
pub struct SweepF64(super::sweep::Sweep<f64>);

impl SweepF64 {
    /// Buffers for `model`.
    pub fn new(model: &RobotModel) -> Self {
        SweepF64(super::sweep::Sweep::new(model))
    }
    /// `(H, g)` at `q`.
    pub fn run(&mut self, q: &[f64]) -> (&[f64], &[f64]) {
        self.0.run(q);
        (&self.0.h, &self.0.g)
    }
}

/// The inverse enclosure of a row-major `n×n` interval matrix, `None` when
/// it fails.
pub fn enclose_inverse(h: &[Interval], n: usize) -> Option<Vec<Interval>> {
    super::inverse::enclose_inverse(h, n).ok()
}
