//! The second derivatives of `H` and `g` over coarse sub-boxes of the
//! widened joint limits, by nested interval dual numbers: they extend the
//! cell table's slopes over the noise margin and give the slopes of the
//! Christoffel symbols (`docs/maths.md` §3.3). Computed once per model,
//! margin and gridded joints and shared.

use std::sync::{Arc, Mutex, OnceLock};

use rayon::prelude::*;

use super::slopes::{max_into, sub_boxes};
use crate::interval::Interval;
use crate::robot::{Data, RobotModel, Terms, rnea_terms};
use crate::scalar::{Dual, Scalar};

/// Sub-boxes per gridded joint for the second derivatives of `H`.
const SPLITS_SECOND: usize = 3;

/// The second derivatives computed so far, by model, margin and gridded
/// joints: a pure function of immutable inputs (≈ 0.5 s for the PUMA 560 on
/// two cores), so a service can compute it while it loads its cell table
/// ([`SampledControl::prepare`](super::SampledControl::prepare)) and every verifier for an equal model shares
/// it. A few entries at most.
type SecondDerivatives = (Vec<f64>, Vec<f64>);

struct SecondEntry {
    model: RobotModel,
    margin_q: Vec<f64>,
    gridded: Vec<usize>,
    value: Arc<OnceLock<Arc<SecondDerivatives>>>,
}

static SECOND_DERIVATIVES: Mutex<Vec<SecondEntry>> = Mutex::new(Vec::new());

/// Entries kept (tests build many perturbed models; a service one).
const SECOND_DERIVATIVES_KEPT: usize = 8;

/// [`second_derivatives`], computed once per equal input; a second caller
/// while the first computes waits for its result.
pub(super) fn second_derivatives_shared(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
) -> Arc<SecondDerivatives> {
    let cell = {
        // a poisoned lock only means another thread panicked mid-lookup:
        // the entries themselves are always whole
        let mut cache = SECOND_DERIVATIVES.lock().unwrap_or_else(|e| e.into_inner());
        match cache
            .iter()
            .find(|e| e.model == *model && e.margin_q == margin_q && e.gridded == gridded)
        {
            Some(e) => e.value.clone(),
            None => {
                if cache.len() >= SECOND_DERIVATIVES_KEPT {
                    cache.remove(0);
                }
                let value = Arc::new(OnceLock::new());
                cache.push(SecondEntry {
                    model: model.clone(),
                    margin_q: margin_q.to_vec(),
                    gridded: gridded.to_vec(),
                    value: value.clone(),
                });
                value
            }
        }
    };
    cell.get_or_init(|| Arc::new(second_derivatives(model, margin_q, gridded)))
        .clone()
}

/// Second-order interval dual numbers: `re.du` carries `∂/∂q_m`, `du.re`
/// carries `∂/∂q_b`, `du.du` the mixed second derivative.
type D2 = Dual<Dual<Interval>>;

/// `(ddh, ddg)`: `|∂²H_kl/∂q_b∂q_m|` at `((k·n + l)·n + b)·n + m` and
/// `|∂²g_k/∂q_b∂q_m|` at `(k·n + b)·n + m` over coarse sub-boxes of the
/// widened limits, by nested interval dual numbers.
pub(super) fn second_derivatives(
    model: &RobotModel,
    margin_q: &[f64],
    gridded: &[usize],
) -> (Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let boxes = sub_boxes(model, margin_q, gridded, SPLITS_SECOND);
    let pairs: Vec<(usize, usize)> = gridded
        .iter()
        .flat_map(|&b| {
            gridded
                .iter()
                .filter(move |&&m| m >= b)
                .map(move |&m| (b, m))
        })
        .collect();
    boxes
        .par_iter()
        .fold(
            || SecondMaxima::new(model),
            |maxima, q| maxima.add_box(model, q, &pairs),
        )
        .map(|m| (m.ddh, m.ddg))
        .reduce(
            || (vec![0.0; n * n * n * n], vec![0.0; n * n * n]),
            |(mut a, mut b), (c, d)| {
                max_into(&mut a, &c);
                max_into(&mut b, &d);
                (a, b)
            },
        )
}

/// One worker's running maxima of the second derivatives (indexed as
/// [`second_derivatives`]' result) and its scratch data.
struct SecondMaxima {
    ddh: Vec<f64>,
    ddg: Vec<f64>,
    data: Data<D2>,
}

impl SecondMaxima {
    /// All zero, with scratch for `model`.
    fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        SecondMaxima {
            ddh: vec![0.0f64; n * n * n * n],
            ddg: vec![0.0f64; n * n * n],
            data: Data::<D2>::new(model),
        }
    }

    /// The maxima raised by the second derivatives over the sub-box `q`
    /// along every pair `(b, m)` of gridded joints (`b ≤ m`; both orders
    /// stored).
    fn add_box(mut self, model: &RobotModel, q: &[Interval], pairs: &[(usize, usize)]) -> Self {
        let n = model.dof();
        let gravity = Terms {
            gravity: true,
            friction: false,
        };
        let SecondMaxima { ddh, ddg, data } = &mut self;
        let zeros: Vec<D2> = vec![D2::cst(0.0); n];
        let mut tau = zeros.clone();
        for &(b, m) in pairs {
            let qv = seeded(q, b, m);
            for l in 0..n {
                let mut e = zeros.clone();
                e[l] = D2::cst(1.0);
                rnea_terms(model, data, &qv, &zeros, &e, Terms::INERTIAL, &mut tau);
                for k in 0..n {
                    let v = tau[k].du.du.mag();
                    for (x, y) in [(b, m), (m, b)] {
                        let s = &mut ddh[((k * n + l) * n + x) * n + y];
                        *s = s.max(v);
                    }
                }
            }
            rnea_terms(model, data, &qv, &zeros, &zeros, gravity, &mut tau);
            for k in 0..n {
                let v = tau[k].du.du.mag();
                for (x, y) in [(b, m), (m, b)] {
                    let s = &mut ddg[(k * n + x) * n + y];
                    *s = s.max(v);
                }
            }
        }
        self
    }
}

/// The configuration `q` as second-order duals seeded for `∂²/∂q_b∂q_m`.
fn seeded(q: &[Interval], b: usize, m: usize) -> Vec<D2> {
    (0..q.len())
        .map(|j| Dual {
            re: Dual {
                re: q[j],
                du: if j == m {
                    Interval::ONE
                } else {
                    Interval::ZERO
                },
            },
            du: Dual {
                re: if j == b {
                    Interval::ONE
                } else {
                    Interval::ZERO
                },
                du: Interval::ZERO,
            },
        })
        .collect()
}
