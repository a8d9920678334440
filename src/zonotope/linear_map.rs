//! Linear and affine maps of zonotopes: `M·Z = (M c, [M g₁ … M g_p])` and
//! `M·Z + b` (Girard 2005, Prop. 1; Althoff's thesis, Prop. 2.1).
//!
//! The image of a zonotope under a linear map is a zonotope, exactly; only the
//! floating-point products need care. Each entry of `M c` and `M gᵢ` is evaluated
//! as an outward-rounded interval dot product; the midpoints become the new center
//! and generators and the radii, summed per output coordinate (rounded up), become
//! an axis-aligned box appended as generators (see `sound`). The generator `i` of
//! the result is the image of generator `i` of the input for every `i < p`, which
//! keeps the generator correspondence that [`Zonotope::enclose`] exploits.

use nalgebra::{SMatrix, SVector};

use super::ZonotopeError;
use super::sound::{Slack, add_iv, dot_iv};
use super::zonotope::{Zonotope, all_finite};
use crate::interval::Interval;

/// `M v` as midpoints, the radii of the interval products added to `slack`.
fn map_vector<const E: usize, const D: usize>(
    m: &SMatrix<f64, E, D>,
    v: &SVector<f64, D>,
    offset: Option<&SVector<f64, E>>,
    slack: &mut Slack<E>,
) -> SVector<f64, E> {
    SVector::from_fn(|k, _| {
        let mut s = dot_iv((0..D).map(|j| (m[(k, j)], v[j])));
        if let Some(b) = offset
            && b[k] != 0.0
        {
            s = add_iv(s, Interval::point(b[k]));
        }
        slack.split(k, s)
    })
}

impl<const D: usize> Zonotope<D> {
    /// The image parts `(M c + b, [M gᵢ])` and the rounding slack, before the
    /// slack box is added.
    pub(crate) fn map_parts<const E: usize>(
        &self,
        m: &SMatrix<f64, E, D>,
        b: Option<&SVector<f64, E>>,
    ) -> (SVector<f64, E>, Vec<SVector<f64, E>>, Slack<E>) {
        let mut slack = Slack::new();
        let center = map_vector(m, self.center(), b, &mut slack);
        let generators = self
            .generators()
            .iter()
            .map(|g| map_vector(m, g, None, &mut slack))
            .collect();
        (center, generators, slack)
    }

    /// The image `M·Z = { M x : x ∈ Z }` under `M ∈ R^{E×D}`, a zonotope in
    /// `R^E` with `p` image generators plus at most `E` rounding generators.
    /// Sound: contains the exact image of every point of `Z` (see the module
    /// docs). An error when `M` has a non-finite entry or the result overflows.
    pub fn linear_map<const E: usize>(
        &self,
        m: &SMatrix<f64, E, D>,
    ) -> Result<Zonotope<E>, ZonotopeError> {
        if !m.iter().all(|v| v.is_finite()) {
            return Err(ZonotopeError::NonFinite { what: "matrix" });
        }
        let (c, g, slack) = self.map_parts(m, None);
        Zonotope::assemble(c, g, slack, "linear_map")
    }

    /// The image `M·Z + b` under the affine map `x ↦ M x + b` (`M ∈ R^{E×D}`,
    /// `b ∈ R^E`), with one rounding box for both steps. Sound as
    /// [`Zonotope::linear_map`].
    pub fn affine_map<const E: usize>(
        &self,
        m: &SMatrix<f64, E, D>,
        b: &SVector<f64, E>,
    ) -> Result<Zonotope<E>, ZonotopeError> {
        if !m.iter().all(|v| v.is_finite()) {
            return Err(ZonotopeError::NonFinite { what: "matrix" });
        }
        if !all_finite(b) {
            return Err(ZonotopeError::NonFinite { what: "offset" });
        }
        let (c, g, slack) = self.map_parts(m, Some(b));
        Zonotope::assemble(c, g, slack, "affine_map")
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix2, Matrix2x3, Vector2, Vector3};

    use super::*;

    #[test]
    fn zonotope_linear_map_hand_computed() {
        // Unit square rotated by 90° and scaled by 2: exact, no rounding box.
        let z = Zonotope::new(
            Vector2::new(1.0, 0.0),
            vec![Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)],
        )
        .unwrap();
        let m = Matrix2::new(0.0, -2.0, 2.0, 0.0);
        let w = z.linear_map(&m).unwrap();
        assert_eq!(*w.center(), Vector2::new(0.0, 2.0));
        assert_eq!(
            w.generators(),
            &[Vector2::new(0.0, 2.0), Vector2::new(-2.0, 0.0)]
        );
        // Projection 3-D -> 2-D of a segment, with an offset.
        let s = Zonotope::new(
            Vector3::new(1.0, 2.0, 3.0),
            vec![Vector3::new(1.0, 1.0, 1.0)],
        )
        .unwrap();
        let p = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let q = s.affine_map(&p, &Vector2::new(10.0, 0.0)).unwrap();
        assert_eq!(*q.center(), Vector2::new(11.0, 3.0));
        assert_eq!(q.generators(), &[Vector2::new(1.0, 1.0)]);
        // Inexact products: a rounding box is appended, the hull contains the
        // exact image of the center 0.1 * 3.
        let r = Zonotope::new(Vector2::new(0.1, 0.0), vec![]).unwrap();
        let t = r.linear_map(&Matrix2::new(3.0, 0.0, 0.0, 1.0)).unwrap();
        assert!(t.num_generators() == 1 && t.interval_hull()[0].contains(0.30000000000000004));
        assert!(
            r.linear_map(&Matrix2::new(f64::NAN, 0.0, 0.0, 1.0))
                .is_err()
        );
        assert!(
            Zonotope::new(Vector2::new(1e300, 0.0), vec![])
                .unwrap()
                .linear_map(&Matrix2::new(1e300, 0.0, 0.0, 1.0))
                .is_err()
        );
    }
}
