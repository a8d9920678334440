//! The zonotope type: constructors, accessors, translation, Minkowski sum,
//! negation, interval hull and support function.
//!
//! A zonotope `Z = (c, [g₁ … g_p]) = { c + Σ βᵢ gᵢ : βᵢ ∈ [-1, 1] }` (Girard 2005;
//! Althoff's thesis, ch. 2) is stored as `f64` data that is taken as *exact*: the
//! represented set is the one of the real numbers stored. Every operation returns a
//! zonotope that contains the exact real result of the operation on that set.

use std::fmt;

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use super::sound::{Slack, absorb_box, add_iv, add_up, dot_iv, mid_rad, sub_down};
use crate::interval::Interval;

/// Why a zonotope could not be built or an operation has no representable result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ZonotopeError {
    /// An input (center, generator, matrix, direction, interval) has a NaN or
    /// infinite entry.
    #[error("{what} has a non-finite entry")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The result of an operation is not representable in finite `f64`.
    #[error("the result of {op} overflows f64")]
    Overflow {
        /// Which operation.
        op: &'static str,
    },
    /// A vector of the wrong length (deserialisation).
    #[error("{what} has {found} entries, expected {expected}")]
    DimensionMismatch {
        /// Which vector.
        what: &'static str,
        /// The dimension of the zonotope.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A reduction target that cannot be met (order 0, or fewer generators than
    /// the dimension).
    #[error("cannot reduce to {max_generators} generators in dimension {dim}")]
    InvalidReductionTarget {
        /// The requested maximal number of generators.
        max_generators: usize,
        /// The dimension of the zonotope.
        dim: usize,
    },
}

/// A zonotope in `R^D`: `{ c + Σᵢ βᵢ gᵢ : βᵢ ∈ [-1, 1] }`.
///
/// Center and generators are in the units of the space (m for Cartesian sets,
/// rad and rad/s for joint and error sets). All entries are finite (checked by
/// the constructors). The generator list may be empty (a point) and may hold
/// zero or parallel generators. Serialises as
/// `{"center": [..D], "generators": [[..D], ..]}`; deserialisation checks the
/// lengths and finiteness.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ZonotopeRepr", into = "ZonotopeRepr")]
pub struct Zonotope<const D: usize> {
    center: SVector<f64, D>,
    generators: Vec<SVector<f64, D>>,
}

/// The wire form of a zonotope.
#[derive(Serialize, Deserialize)]
struct ZonotopeRepr {
    center: Vec<f64>,
    generators: Vec<Vec<f64>>,
}

impl<const D: usize> From<Zonotope<D>> for ZonotopeRepr {
    fn from(z: Zonotope<D>) -> Self {
        ZonotopeRepr {
            center: z.center.iter().copied().collect(),
            generators: z
                .generators
                .iter()
                .map(|g| g.iter().copied().collect())
                .collect(),
        }
    }
}

impl<const D: usize> TryFrom<ZonotopeRepr> for Zonotope<D> {
    type Error = ZonotopeError;
    fn try_from(r: ZonotopeRepr) -> Result<Self, Self::Error> {
        let vector = |v: &[f64], what: &'static str| {
            if v.len() != D {
                return Err(ZonotopeError::DimensionMismatch {
                    what,
                    expected: D,
                    found: v.len(),
                });
            }
            Ok(SVector::<f64, D>::from_column_slice(v))
        };
        let center = vector(&r.center, "center")?;
        let generators = r
            .generators
            .iter()
            .map(|g| vector(g, "generator"))
            .collect::<Result<Vec<_>, _>>()?;
        Zonotope::new(center, generators)
    }
}

impl<const D: usize> fmt::Debug for Zonotope<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Zonotope")
            .field("center", &self.center.as_slice())
            .field(
                "generators",
                &self
                    .generators
                    .iter()
                    .map(|g| g.as_slice())
                    .collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// Whether every entry is finite.
#[inline]
pub(crate) fn all_finite<const D: usize>(v: &SVector<f64, D>) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl<const D: usize> Zonotope<D> {
    /// The zonotope with center `c` and generators `gᵢ` (columns of `G`); an
    /// error when an entry is NaN or infinite.
    pub fn new(
        center: SVector<f64, D>,
        generators: Vec<SVector<f64, D>>,
    ) -> Result<Self, ZonotopeError> {
        if !all_finite(&center) {
            return Err(ZonotopeError::NonFinite { what: "center" });
        }
        if !generators.iter().all(all_finite) {
            return Err(ZonotopeError::NonFinite { what: "generator" });
        }
        Ok(Zonotope { center, generators })
    }

    /// Builds from data already known to be finite.
    #[inline]
    pub(crate) fn from_parts_unchecked(
        center: SVector<f64, D>,
        generators: Vec<SVector<f64, D>>,
    ) -> Self {
        debug_assert!(all_finite(&center) && generators.iter().all(all_finite));
        Zonotope { center, generators }
    }

    /// Builds from interval-computed midpoints, generators and the slack of
    /// their rounding: `(center, generators ⊕ box(slack))`.
    pub(crate) fn assemble(
        center: SVector<f64, D>,
        mut generators: Vec<SVector<f64, D>>,
        slack: Slack<D>,
        op: &'static str,
    ) -> Result<Self, ZonotopeError> {
        let r = slack.finish(op)?;
        if !all_finite(&center) || !generators.iter().all(all_finite) {
            return Err(ZonotopeError::Overflow { op });
        }
        absorb_box(&mut generators, &r, op)?;
        Ok(Zonotope { center, generators })
    }

    /// The single point `p` (no generators).
    pub fn from_point(p: SVector<f64, D>) -> Result<Self, ZonotopeError> {
        Zonotope::new(p, Vec::new())
    }

    /// The axis-aligned box `b` (one interval per coordinate): center = the
    /// midpoints, one axis generator per coordinate of nonzero radius. Sound: the
    /// radius is an upper bound, so the zonotope contains the box (and equals it
    /// when the midpoint and radius are exact). An error when an interval is
    /// unbounded.
    pub fn from_box(b: &SVector<Interval, D>) -> Result<Self, ZonotopeError> {
        let mut center = SVector::<f64, D>::zeros();
        let mut generators = Vec::with_capacity(D);
        for k in 0..D {
            let (m, r) = mid_rad(b[k]).ok_or(ZonotopeError::NonFinite { what: "box" })?;
            center[k] = m;
            if r > 0.0 {
                let mut g = SVector::<f64, D>::zeros();
                g[k] = r;
                generators.push(g);
            }
        }
        Ok(Zonotope { center, generators })
    }

    /// The box of one interval per coordinate; see [`Zonotope::from_box`].
    pub fn from_intervals(b: &[Interval; D]) -> Result<Self, ZonotopeError> {
        Zonotope::from_box(&SVector::<Interval, D>::from_fn(|k, _| b[k]))
    }

    /// The center `c`.
    #[inline]
    pub fn center(&self) -> &SVector<f64, D> {
        &self.center
    }

    /// The generators `g₁ … g_p`.
    #[inline]
    pub fn generators(&self) -> &[SVector<f64, D>] {
        &self.generators
    }

    /// The dimension `D`.
    #[inline]
    pub fn dim(&self) -> usize {
        D
    }

    /// The number of generators `p`.
    #[inline]
    pub fn num_generators(&self) -> usize {
        self.generators.len()
    }

    /// The order `p / D` (0 in dimension 0).
    #[inline]
    pub fn order(&self) -> f64 {
        if D == 0 {
            0.0
        } else {
            self.generators.len() as f64 / D as f64
        }
    }

    /// The point reflection `-Z = (-c, G)` (exact: a zonotope is symmetric
    /// about its center, so the generators stay).
    pub fn negate(&self) -> Self {
        Zonotope {
            center: -self.center,
            generators: self.generators.clone(),
        }
    }

    /// The translate `Z + v = (c + v, G)`. Sound: `c + v` is computed with
    /// TwoSum, and its exact rounding error (only where nonzero) becomes an axis
    /// generator (or lengthens an axis-aligned one). An error when `v` is not finite or the center overflows.
    pub fn translate(&self, v: &SVector<f64, D>) -> Result<Self, ZonotopeError> {
        if !all_finite(v) {
            return Err(ZonotopeError::NonFinite {
                what: "translation",
            });
        }
        let mut slack = Slack::new();
        let center = SVector::from_fn(|k, _| slack.sum(k, self.center[k], v[k]));
        Zonotope::assemble(center, self.generators.clone(), slack, "translate")
    }

    /// The Minkowski sum `Z₁ ⊕ Z₂ = (c₁ + c₂, [G₁ G₂])` (exact but for the
    /// rounding of `c₁ + c₂`, enclosed as in [`Zonotope::translate`]). The
    /// generators of `self` come first, then those of `other`.
    pub fn minkowski_sum(&self, other: &Self) -> Result<Self, ZonotopeError> {
        let mut slack = Slack::new();
        let center = SVector::from_fn(|k, _| slack.sum(k, self.center[k], other.center[k]));
        let mut generators = Vec::with_capacity(self.generators.len() + other.generators.len());
        generators.extend_from_slice(&self.generators);
        generators.extend_from_slice(&other.generators);
        Zonotope::assemble(center, generators, slack, "minkowski_sum")
    }

    /// Upper bounds of `Σᵢ |gᵢₖ|` per coordinate `k` (the radius of the interval
    /// hull); `+inf` on overflow.
    pub fn radius_bound(&self) -> SVector<f64, D> {
        let mut r = SVector::<f64, D>::zeros();
        for g in &self.generators {
            for k in 0..D {
                r[k] = add_up(r[k], g[k].abs());
            }
        }
        r
    }

    /// The interval hull: the smallest axis-aligned box containing `Z`,
    /// `cₖ ± Σᵢ |gᵢₖ|` per coordinate, rounded outward (exact sums are not
    /// widened). An overflow gives an unbounded endpoint, still sound.
    pub fn interval_hull(&self) -> SVector<Interval, D> {
        let r = self.radius_bound();
        SVector::from_fn(|k, _| {
            let c = self.center[k];
            let lo = sub_down(c, r[k]);
            let hi = add_up(c, r[k]);
            Interval::new(lo, hi).unwrap_or(Interval::ENTIRE)
        })
    }

    /// An enclosure of the support function `h_Z(d) = max_{x∈Z} dᵀx =
    /// dᵀc + Σᵢ |dᵀgᵢ|`, evaluated in outward-rounded interval arithmetic: the
    /// exact real value lies in the returned interval. `d` need not be a unit
    /// vector (the result scales with `‖d‖`; for a unit `d` it is in the units of
    /// the space). A direction with a non-finite entry yields
    /// [`Interval::ENTIRE`].
    pub fn support(&self, d: &SVector<f64, D>) -> Interval {
        if !all_finite(d) {
            return Interval::ENTIRE;
        }
        let mut h = dot_iv(d.iter().copied().zip(self.center.iter().copied()));
        for g in &self.generators {
            h = add_iv(h, dot_iv(d.iter().copied().zip(g.iter().copied())).abs());
        }
        h
    }

    /// A sound upper bound of `h_Z(d)` (see [`Zonotope::support`]): every point
    /// `x ∈ Z` has `dᵀx <= support_upper(d)`.
    #[inline]
    pub fn support_upper(&self, d: &SVector<f64, D>) -> f64 {
        self.support(d).hi()
    }

    /// A sound lower bound of `h_Z(d)`: some point `x ∈ Z` has
    /// `dᵀx >= support_lower(d)`.
    #[inline]
    pub fn support_lower(&self, d: &SVector<f64, D>) -> f64 {
        self.support(d).lo()
    }

    /// The vertex `c + Σᵢ sign(dᵀgᵢ) gᵢ` maximising `dᵀx` over `Z`, computed in
    /// plain `f64` (an approximation of the exact vertex; for tightness checks
    /// and diagnostics, not for bounds).
    pub fn support_vertex(&self, d: &SVector<f64, D>) -> SVector<f64, D> {
        let mut v = self.center;
        for g in &self.generators {
            let s = d.dot(g);
            if s > 0.0 {
                v += g;
            } else if s < 0.0 {
                v -= g;
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    fn unit_cube() -> Zonotope<3> {
        Zonotope::from_intervals(&[Interval::UNIT; 3]).unwrap()
    }

    #[test]
    fn zonotope_box_and_hull() {
        let b = [
            Interval::new(0.0, 2.0).unwrap(),
            Interval::point(5.0),
            Interval::new(-3.0, -1.0).unwrap(),
        ];
        let z = Zonotope::from_intervals(&b).unwrap();
        assert_eq!(*z.center(), Vector3::new(1.0, 5.0, -2.0));
        assert_eq!(z.num_generators(), 2);
        assert!((z.order() - 2.0 / 3.0).abs() < 1e-15);
        let h = z.interval_hull();
        for k in 0..3 {
            assert_eq!(h[k], b[k], "exact data gives the exact hull");
        }
        assert!(Zonotope::from_intervals(&[Interval::ENTIRE; 3]).is_err());
        assert!(Zonotope::<2>::new(Vector2::new(f64::NAN, 0.0), vec![]).is_err());
    }

    #[test]
    fn zonotope_support_of_cube_and_segment() {
        let c = unit_cube();
        let h = c.support(&Vector3::new(1.0, -2.0, 0.5));
        assert!(h.contains(3.5) && h.width() < 1e-14);
        // Segment from (0,0,0) to (2,2,0): max of x + y is 4, min is 0.
        let s = Zonotope::new(
            Vector3::new(1.0, 1.0, 0.0),
            vec![Vector3::new(1.0, 1.0, 0.0)],
        )
        .unwrap();
        assert!(s.support(&Vector3::new(1.0, 1.0, 0.0)).contains(4.0));
        assert!(s.support(&Vector3::new(-1.0, -1.0, 0.0)).contains(0.0));
        assert_eq!(
            s.support_vertex(&Vector3::new(1.0, 1.0, 0.0)),
            Vector3::new(2.0, 2.0, 0.0)
        );
    }

    #[test]
    fn zonotope_sum_translate_negate() {
        let a = Zonotope::new(Vector2::new(1.0, 0.0), vec![Vector2::new(1.0, 0.0)]).unwrap();
        let b = Zonotope::new(Vector2::new(0.0, 2.0), vec![Vector2::new(0.0, 0.5)]).unwrap();
        let s = a.minkowski_sum(&b).unwrap();
        assert_eq!(*s.center(), Vector2::new(1.0, 2.0));
        assert_eq!(s.num_generators(), 2, "an exact sum adds no rounding box");
        let t = a.translate(&Vector2::new(0.1, 0.2)).unwrap();
        assert!(t.num_generators() >= 1);
        let n = b.negate();
        assert_eq!(*n.center(), Vector2::new(0.0, -2.0));
        // Inexact center sum: the rounding error is enclosed by an extra box.
        let c = Zonotope::new(Vector2::new(0.1, 0.0), vec![]).unwrap();
        let d = Zonotope::new(Vector2::new(0.2, 0.0), vec![Vector2::new(0.0, 1.0)]).unwrap();
        let e = c.minkowski_sum(&d).unwrap();
        assert_eq!(e.num_generators(), 2);
        assert!(e.interval_hull()[0].contains(0.30000000000000004));
    }

    #[test]
    fn zonotope_serde_round_trip() {
        let z = Zonotope::new(Vector2::new(1.0, 2.0), vec![Vector2::new(0.5, -0.5)]).unwrap();
        let json = serde_json::to_string(&z).unwrap();
        assert_eq!(json, r#"{"center":[1.0,2.0],"generators":[[0.5,-0.5]]}"#);
        let back: Zonotope<2> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, z);
        assert!(serde_json::from_str::<Zonotope<3>>(&json).is_err());
    }
}
