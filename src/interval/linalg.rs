//! Interval vectors and matrices on nalgebra, and the conversions between point
//! and interval objects.
//!
//! [`Interval`] implements the traits nalgebra's products need (`Zero`, `One`,
//! closed `+`/`*`), so `IntervalMatrix * IntervalVector` and
//! `IntervalMatrix * IntervalMatrix` are ordinary nalgebra products in which
//! every scalar operation is outward-rounded: the product encloses
//! `{A x | A ∈ [A], x ∈ [x]}`.

use nalgebra::{DMatrix, DVector};

use super::Interval;

/// A column vector of intervals (an axis-aligned box).
pub type IntervalVector = DVector<Interval>;
/// A matrix of intervals.
pub type IntervalMatrix = DMatrix<Interval>;

/// The degenerate interval vector of a point.
pub fn point_vector(x: &[f64]) -> IntervalVector {
    IntervalVector::from_iterator(x.len(), x.iter().map(|&v| Interval::point(v)))
}

/// The degenerate interval matrix of a point matrix.
pub fn point_matrix(m: &DMatrix<f64>) -> IntervalMatrix {
    m.map(Interval::point)
}

/// Componentwise midpoints.
pub fn mid_vector(x: &IntervalVector) -> DVector<f64> {
    x.map(Interval::mid)
}

/// Componentwise radii (upper bounds, see [`Interval::rad`]).
pub fn rad_vector(x: &IntervalVector) -> DVector<f64> {
    x.map(Interval::rad)
}

/// Componentwise midpoints of a matrix.
pub fn mid_matrix(m: &IntervalMatrix) -> DMatrix<f64> {
    m.map(Interval::mid)
}

/// Componentwise radii of a matrix.
pub fn rad_matrix(m: &IntervalMatrix) -> DMatrix<f64> {
    m.map(Interval::rad)
}

/// Componentwise hull of two interval vectors of equal length.
pub fn hull_vector(a: &IntervalVector, b: &IntervalVector) -> IntervalVector {
    a.zip_map(b, Interval::hull)
}

/// Componentwise hull of two interval matrices of equal shape.
pub fn hull_matrix(a: &IntervalMatrix, b: &IntervalMatrix) -> IntervalMatrix {
    a.zip_map(b, Interval::hull)
}

/// Whether every component of `x` lies in the matching interval.
pub fn vector_contains(b: &IntervalVector, x: &[f64]) -> bool {
    b.len() == x.len() && b.iter().zip(x).all(|(i, &v)| i.contains(v))
}

/// Whether every entry of `m` lies in the matching interval.
pub fn matrix_contains(b: &IntervalMatrix, m: &DMatrix<f64>) -> bool {
    b.shape() == m.shape() && b.iter().zip(m.iter()).all(|(i, &v)| i.contains(v))
}

/// The box `[x - r, x + r]`, rounded outward.
pub fn box_around(x: &[f64], r: &[f64]) -> IntervalVector {
    debug_assert_eq!(x.len(), r.len());
    IntervalVector::from_iterator(
        x.len(),
        x.iter().zip(r).map(|(&c, &rad)| Interval::centered(c, rad)),
    )
}
