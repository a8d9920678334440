//! Zonotope versus half-space `H = { x : nᵀx >= d }`: the light-curtain test of
//! the paper (Pereira & Althoff 2015, eq. 7).
//!
//! `Z ∩ H ≠ ∅ ⇔ max_{x∈Z} nᵀx >= d ⇔ h_Z(n) >= d` with the support function
//! `h_Z(n) = nᵀc + Σᵢ |nᵀgᵢ|` (Girard 2005; Althoff's thesis, Lemma 2.1). The
//! margin `d - h_Z(n)` is positive exactly when `Z` misses `H`.
//!
//! Soundness: `h_Z(n)` is enclosed by outward-rounded interval arithmetic
//! ([`Zonotope::support`]), and the margin returned is the *lower* end of the
//! enclosure of `d - h_Z(n)`, so a positive margin is a proof of disjointness.

use nalgebra::SVector;

use super::ZonotopeError;
use super::intersect::Overlap;
use super::sound::sub_iv;
use super::zonotope::{Zonotope, all_finite};
use crate::interval::Interval;

/// The closed half-space `{ x ∈ R^D : nᵀx >= d }` with a finite normal `n` and
/// offset `d`. When `n` is a unit vector, `d` and the margins below are lengths
/// in the units of the space (m for the light curtain); the normal points *into*
/// the half-space (towards the human for a light curtain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace<const D: usize> {
    normal: SVector<f64, D>,
    offset: f64,
}

impl<const D: usize> HalfSpace<D> {
    /// The half-space `{ x : normalᵀx >= offset }`; an error for a non-finite
    /// entry. A zero normal is allowed (all of `R^D` for `offset <= 0`, empty
    /// otherwise; the margins handle both).
    pub fn new(normal: SVector<f64, D>, offset: f64) -> Result<Self, ZonotopeError> {
        if !all_finite(&normal) {
            return Err(ZonotopeError::NonFinite {
                what: "half-space normal",
            });
        }
        if !offset.is_finite() {
            return Err(ZonotopeError::NonFinite {
                what: "half-space offset",
            });
        }
        Ok(HalfSpace { normal, offset })
    }

    /// The normal `n`.
    #[inline]
    pub fn normal(&self) -> &SVector<f64, D> {
        &self.normal
    }

    /// The offset `d`.
    #[inline]
    pub fn offset(&self) -> f64 {
        self.offset
    }
}

impl<const D: usize> Zonotope<D> {
    /// An enclosure of the exact margin `d - max_{x∈Z} nᵀx` (in the units of
    /// `nᵀx`).
    pub fn halfspace_margin_enclosure(&self, h: &HalfSpace<D>) -> Interval {
        sub_iv(Interval::point(h.offset), self.support(&h.normal))
    }

    /// A sound lower bound of the margin `d - max_{x∈Z} nᵀx`: positive ⇒ `Z` and
    /// the half-space are provably disjoint (every point of `Z` has
    /// `nᵀx <= d - margin < d`). Never positive when a point of `Z` lies in the
    /// half-space.
    #[inline]
    pub fn halfspace_margin(&self, h: &HalfSpace<D>) -> f64 {
        self.halfspace_margin_enclosure(h).lo()
    }

    /// Whether `Z` may intersect the half-space: `false` only when the margin is
    /// provably positive.
    #[inline]
    pub fn may_intersect_halfspace(&self, h: &HalfSpace<D>) -> bool {
        let m = self.halfspace_margin(h);
        m.is_nan() || m <= 0.0
    }

    /// The three-valued answer: [`Overlap::Disjoint`] when the margin is provably
    /// positive, [`Overlap::Intersecting`] when it is provably `<= 0` (some point
    /// of `Z` satisfies `nᵀx >= d`), [`Overlap::Undecided`] otherwise.
    pub fn halfspace_overlap(&self, h: &HalfSpace<D>) -> Overlap {
        let m = self.halfspace_margin_enclosure(h);
        if m.lo() > 0.0 {
            Overlap::Disjoint
        } else if m.hi() <= 0.0 {
            Overlap::Intersecting
        } else {
            Overlap::Undecided
        }
    }

    /// A sound lower bound of the signed Euclidean gap `(d - max_{x∈Z} nᵀx) / ‖n‖`
    /// between `Z` and the half-space (the distance when positive; minus the
    /// depth of penetration along `n` when negative), in the units of the space.
    /// For a zero normal: `+inf` when the half-space is provably empty
    /// (`d > 0`), else `-inf`.
    pub fn halfspace_distance_lower_bound(&self, h: &HalfSpace<D>) -> f64 {
        let norm = h
            .normal
            .iter()
            .map(|&v| Interval::point(v).sqr())
            .sum::<Interval>()
            .sqrt();
        let margin = self.halfspace_margin(h).clamp(-f64::MAX, f64::MAX);
        if h.normal.iter().all(|&v| v == 0.0) {
            // Zero normal: the half-space is empty when the margin d - 0 is
            // positive, everything otherwise.
            return if margin > 0.0 {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            };
        }
        // Divide a positive margin by an upper bound of ‖n‖, a negative one by a
        // lower bound (which may underflow to 0: then no finite bound).
        let divisor = if margin > 0.0 { norm.hi() } else { norm.lo() };
        if !(divisor.is_finite() && divisor > 0.0) {
            return if margin > 0.0 { 0.0 } else { f64::NEG_INFINITY };
        }
        (Interval::point(margin) / Interval::point(divisor)).lo()
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    #[test]
    fn zonotope_segment_vs_plane() {
        // Segment from (0,0,0) to (2,0,0); curtain x >= 3: margin 1, disjoint.
        let s = Zonotope::new(
            Vector3::new(1.0, 0.0, 0.0),
            vec![Vector3::new(1.0, 0.0, 0.0)],
        )
        .unwrap();
        let h = HalfSpace::new(Vector3::new(1.0, 0.0, 0.0), 3.0).unwrap();
        assert_eq!(s.halfspace_margin(&h), 1.0);
        assert!(!s.may_intersect_halfspace(&h));
        assert_eq!(s.halfspace_overlap(&h), Overlap::Disjoint);
        // Touching at x = 2: margin 0, may intersect, provably intersecting.
        let t = HalfSpace::new(Vector3::new(1.0, 0.0, 0.0), 2.0).unwrap();
        assert_eq!(s.halfspace_margin(&t), 0.0);
        assert!(s.may_intersect_halfspace(&t));
        assert_eq!(s.halfspace_overlap(&t), Overlap::Intersecting);
        // Oblique normal (1, 1, 0) scaled by 2, offset 10: max nᵀx = 4, margin 6,
        // distance 6 / (2√2) = 2.1213...
        let o = HalfSpace::new(Vector3::new(2.0, 2.0, 0.0), 10.0).unwrap();
        assert_eq!(s.halfspace_margin(&o), 6.0);
        let d = s.halfspace_distance_lower_bound(&o);
        assert!(d <= 6.0 / 8f64.sqrt() && d > 6.0 / 8f64.sqrt() - 1e-14);
        assert!(HalfSpace::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.0).is_err());
    }
}
