//! Interval arithmetic over `f64` with outward rounding.
//!
//! The bounds reachguard returns are only as sound as the arithmetic that made
//! them. [`Interval`] rounds every endpoint outward (`next_down`/`next_up`; near
//! zero to `0`/`±TINY`, never to a slow subnormal number), so an
//! interval computation encloses the exact real result for every choice of
//! members of its arguments. No CPU rounding-mode switches, no CPU feature flags.
//!
//! * `interval` — the type, its constructors and queries, hull, intersection,
//!   width, midpoint and radius;
//! * `arith` — `+ - * /`, the point forms, `sqr`, the checked division;
//! * `round` — outward rounding of one float ([`round_up`], [`round_down`],
//!   [`TINY`]);
//! * `error` — [`IntervalError`];
//! * `elementary` — `sqrt`, `sin`, `cos` with extrema and a margin for libm;
//! * `linalg` — interval vectors and matrices on nalgebra.

mod arith;
mod elementary;
mod error;
#[allow(clippy::module_inception)]
mod interval;
mod linalg;
mod round;

pub use error::IntervalError;
pub use interval::Interval;
pub use linalg::{
    IntervalMatrix, IntervalVector, box_around, hull_matrix, hull_vector, matrix_contains,
    mid_matrix, mid_vector, point_matrix, point_vector, rad_matrix, rad_vector, vector_contains,
};
pub use round::{TINY, round_down, round_up};
