//! Unit tests of the sampled-data set-up: the shared second derivatives
//! and `prepare` (`docs/maths.md` §3.3).

use std::sync::Arc;

use super::control::slope_margin;
use super::second_derivatives::{second_derivatives, second_derivatives_shared};
use super::*;
use crate::robot::RobotModel;

#[test]
fn shared_second_derivatives_are_the_computed_ones_and_computed_once() {
    // a model of its own (another controller noise) so no other test's
    // entry is found
    let mut model = RobotModel::puma560();
    model.controller.measurement_error.q[0] *= 1.5;
    let gridded = [1usize, 2];
    let margin = slope_margin(&model);
    let direct = second_derivatives(&model, &margin, &gridded);
    let a = second_derivatives_shared(&model, &margin, &gridded);
    let b = second_derivatives_shared(&model, &margin, &gridded);
    assert_eq!(*a, direct, "the memo returns exactly what is computed");
    assert!(Arc::ptr_eq(&a, &b), "computed once");
    // another margin is another entry
    let wider: Vec<f64> = margin.iter().map(|m| m * 2.0).collect();
    let c = second_derivatives_shared(&model, &wider, &gridded);
    assert!(!Arc::ptr_eq(&a, &c));
    assert_eq!(*c, second_derivatives(&model, &wider, &gridded));
}

#[test]
fn prepare_leaves_new_with_the_slopes_it_would_compute() {
    let mut model = RobotModel::puma560();
    model.controller.measurement_error.qd[0] *= 1.25;
    let n = model.dof();
    let fresh = DynamicsSlopes::new(&model, &slope_margin(&model), None);
    SampledControl::prepare(&model);
    let s = SampledControl::new(&model, vec![1.0; n], vec![1.0; n * n], None, 1.0, 1e-9);
    assert_eq!(*s.slopes(), fresh);
}
