//! Convex-hull enclosure of two zonotopes (Girard 2005, Sec. 3.2; Althoff's
//! thesis, Sec. 3.2; CORA `enclose`).
//!
//! For `Z₁ = (c₁, G₁)` with `p₁` and `Z₂ = (c₂, G₂)` with `p₂ <= p₁` generators
//! (else swap the roles), with `G₁ = [G_cut G_add]` split after column `p₂`:
//!
//! `enclose(Z₁, Z₂) = ((c₁ + c₂)/2, [(G_cut + G₂)/2, (c₁ - c₂)/2, (G_cut - G₂)/2, G_add])`.
//!
//! It contains `conv(Z₁ ∪ Z₂)`, with independent factors for the two sets: for
//! `x₁ = c₁ + G₁β`, `x₂ = c₂ + G₂γ` and `λ ∈ [0, 1]`, the point
//! `λx₁ + (1-λ)x₂` is obtained with the factors `λβᵢ + (1-λ)γᵢ` on
//! `(g₁ᵢ + g₂ᵢ)/2`, `λβᵢ - (1-λ)γᵢ` on `(g₁ᵢ - g₂ᵢ)/2`, `2λ - 1` on
//! `(c₁ - c₂)/2` and `λβⱼ` on the extra generators, all in `[-1, 1]`. It is tight
//! when `Z₂` is a linear image of `Z₁` with matching generator order (the time
//! interval enclosure of reachability analysis), which is why [`Zonotope::linear_map`]
//! keeps the generator order.
//!
//! Soundness: the half sums and half differences are computed as intervals (TwoSum,
//! exact halving) and their radii go to the rounding box.

use nalgebra::SVector;

use super::ZonotopeError;
use super::sound::{Slack, diff_iv, half_iv, sum_iv};
use super::zonotope::Zonotope;

impl<const D: usize> Zonotope<D> {
    /// A zonotope containing the convex hull of `self ∪ other` (CORA's
    /// `enclose`, see the module docs). Generator `i < min(p₁, p₂)` of the result
    /// is `(g₁ᵢ + g₂ᵢ)/2`; exactly zero difference generators are dropped; at most
    /// `D` rounding generators are added. An error on overflow.
    pub fn enclose(&self, other: &Self) -> Result<Self, ZonotopeError> {
        let (long, short) = if other.num_generators() <= self.num_generators() {
            (self, other)
        } else {
            (other, self)
        };
        let p = short.num_generators();
        let mut slack = Slack::<D>::new();
        let half_sum = |a: &SVector<f64, D>, b: &SVector<f64, D>, slack: &mut Slack<D>| {
            SVector::<f64, D>::from_fn(|k, _| slack.split(k, half_iv(sum_iv(a[k], b[k]))))
        };
        let half_diff = |a: &SVector<f64, D>, b: &SVector<f64, D>, slack: &mut Slack<D>| {
            SVector::<f64, D>::from_fn(|k, _| slack.split(k, half_iv(diff_iv(a[k], b[k]))))
        };
        let nonzero = |g: &SVector<f64, D>| g.iter().any(|&v| v != 0.0);

        let center = half_sum(long.center(), short.center(), &mut slack);
        let (lg, sg) = (long.generators(), short.generators());
        let mut generators = Vec::with_capacity(long.num_generators() + p + 1 + D);
        for i in 0..p {
            generators.push(half_sum(&lg[i], &sg[i], &mut slack));
        }
        let cg = half_diff(long.center(), short.center(), &mut slack);
        if nonzero(&cg) {
            generators.push(cg);
        }
        for i in 0..p {
            let d = half_diff(&lg[i], &sg[i], &mut slack);
            if nonzero(&d) {
                generators.push(d);
            }
        }
        generators.extend_from_slice(&lg[p..]);
        Zonotope::assemble(center, generators, slack, "enclose")
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;

    #[test]
    fn zonotope_enclose_hand_computed() {
        // Two unit squares centred at (0, 0) and (4, 0): the hull is
        // [-1, 5] x [-1, 1], and enclose gives exactly that box.
        let sq = |x: f64| {
            Zonotope::new(
                Vector2::new(x, 0.0),
                vec![Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)],
            )
            .unwrap()
        };
        let e = sq(0.0).enclose(&sq(4.0)).unwrap();
        assert_eq!(*e.center(), Vector2::new(2.0, 0.0));
        assert_eq!(
            e.generators(),
            &[
                Vector2::new(1.0, 0.0),
                Vector2::new(0.0, 1.0),
                Vector2::new(-2.0, 0.0)
            ]
        );
        // A point and a segment: the triangle's enclosure contains all three corners.
        let pt = Zonotope::from_point(Vector2::new(0.0, 2.0)).unwrap();
        let seg = Zonotope::new(Vector2::new(0.0, 0.0), vec![Vector2::new(1.0, 0.0)]).unwrap();
        let e = pt.enclose(&seg).unwrap();
        assert_eq!(e.num_generators(), 2);
        for (x, y) in [(0.0, 2.0), (1.0, 0.0), (-1.0, 0.0)] {
            let h = e.interval_hull();
            assert!(h[0].contains(x) && h[1].contains(y));
        }
    }
}
