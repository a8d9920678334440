//! Interval matrix times zonotope (Althoff's thesis, Th. 3.3; CORA
//! `intervalMatrix * zonotope`).
//!
//! For `M ∈ [M] = [M_mid - M_rad, M_mid + M_rad]` and `x ∈ Z`:
//! `M x = M_mid x + Δ x` with `|Δ| <= M_rad` entrywise, and
//! `|Δ x| <= M_rad |x| <= M_rad (|c| + Σᵢ |gᵢ|)` componentwise. Hence
//! `[M]·Z ⊆ M_mid·Z ⊕ box(M_rad (|c| + Σᵢ |gᵢ|))`.
//!
//! Soundness: `M_mid` and `M_rad` are the midpoint and an upper bound of the radius
//! of every entry (so `[M_mid ± M_rad] ⊇ [M]`); `M_mid·Z` is computed as in
//! [`Zonotope::linear_map`]; the box radius is summed and multiplied with upward
//! rounding, and both boxes are merged into one.

use nalgebra::SMatrix;

use super::ZonotopeError;
use super::sound::{add_up, mid_rad, mul_up};
use super::zonotope::Zonotope;
use crate::interval::Interval;

impl<const D: usize> Zonotope<D> {
    /// An enclosure of `[M]·Z = { M x : M ∈ [M], x ∈ Z }` for an interval matrix
    /// `[M] ∈ IR^{E×D}`: the midpoint map plus the box
    /// `rad[M] (|c| + Σ|gᵢ|)`. The result has `p` generators (the midpoint
    /// images, in order) plus at most `E` box generators. An error when an entry
    /// of `[M]` is unbounded or the result overflows.
    pub fn interval_map<const E: usize>(
        &self,
        m: &SMatrix<Interval, E, D>,
    ) -> Result<Zonotope<E>, ZonotopeError> {
        let mut mid = SMatrix::<f64, E, D>::zeros();
        let mut rad = SMatrix::<f64, E, D>::zeros();
        for k in 0..E {
            for j in 0..D {
                let (a, r) = mid_rad(m[(k, j)]).ok_or(ZonotopeError::NonFinite {
                    what: "interval matrix",
                })?;
                mid[(k, j)] = a;
                rad[(k, j)] = r;
            }
        }
        let (c, g, mut slack) = self.map_parts(&mid, None);
        if rad.iter().any(|&r| r > 0.0) {
            // s = |c| + Σ|gᵢ|, an upper bound of |x| over Z.
            let gr = self.radius_bound();
            let s: Vec<f64> = (0..D)
                .map(|j| add_up(self.center()[j].abs(), gr[j]))
                .collect();
            if s.iter().any(|v| !v.is_finite()) {
                slack.set_overflow();
            }
            for k in 0..E {
                let mut b = 0.0;
                for j in 0..D {
                    b = add_up(b, mul_up(rad[(k, j)], s[j]));
                }
                if !b.is_finite() {
                    slack.set_overflow();
                } else {
                    slack.add(k, b);
                }
            }
        }
        Zonotope::assemble(c, g, slack, "interval_map")
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix2, Vector2};

    use super::*;

    #[test]
    fn zonotope_interval_map_hand_computed() {
        // Z = [-1, 1] x {2}; [M] = [[1, [-0.5, 0.5]], [0, 1]].
        // Image: x' = x + m y with y = 2, m ∈ [-0.5, 0.5] -> x' ∈ [-2, 2]; y' = 2.
        let z = Zonotope::new(Vector2::new(0.0, 2.0), vec![Vector2::new(1.0, 0.0)]).unwrap();
        let m = Matrix2::new(
            Interval::point(1.0),
            Interval::new(-0.5, 0.5).unwrap(),
            Interval::ZERO,
            Interval::point(1.0),
        );
        let w = z.interval_map(&m).unwrap();
        assert_eq!(*w.center(), Vector2::new(0.0, 2.0));
        let h = w.interval_hull();
        assert_eq!(h[0], Interval::new(-2.0, 2.0).unwrap());
        assert_eq!(h[1], Interval::point(2.0));
        // The box is merged into the axis-aligned image generator.
        assert_eq!(w.num_generators(), 1);
        let bad = Matrix2::new(
            Interval::ENTIRE,
            Interval::ZERO,
            Interval::ZERO,
            Interval::ONE,
        );
        assert!(z.interval_map(&bad).is_err());
    }
}
