//! Order reduction (Girard 2005, *Reachability of uncertain linear systems using
//! zonotopes*, Sec. 3.4; CORA `reduce(Z, 'girard', order)`).
//!
//! To bring `Z` down to at most `N` generators (`N >= D`), Girard keeps the
//! `N - D` generators with the largest `‖g‖₁ - ‖g‖∞` (the generators that an axis
//! box would over-approximate the most) and replaces all others by their interval
//! hull: the box with radius `Σ_{boxed} |gᵢ|` per coordinate, i.e. at most `D` axis
//! generators. Since `Σ βᵢ gᵢ ∈ box(Σ |gᵢ|)` for every `β ∈ [-1, 1]^p`, the result
//! contains `Z`. Soundness under rounding: the box radii are summed with upward
//! rounding (exact sums are not widened); the criterion itself only chooses which
//! generators to box and needs no rigour. Axis-aligned generators have criterion 0
//! and are boxed first at no loss.

use std::cmp::Ordering;

use super::ZonotopeError;
use super::sound::{Slack, absorb_box};
use super::zonotope::Zonotope;

impl<const D: usize> Zonotope<D> {
    /// Girard's reduction to order at most `order` (at most `order · D`
    /// generators). Unchanged when already within; an error for `order == 0`.
    pub fn reduce_girard(&self, order: usize) -> Result<Self, ZonotopeError> {
        if order == 0 {
            return Err(ZonotopeError::InvalidReductionTarget {
                max_generators: 0,
                dim: D,
            });
        }
        self.reduce_girard_to(order.saturating_mul(D).max(1))
    }

    /// Girard's reduction to at most `max_generators` generators (at least `D`,
    /// or 1 in dimension 0, else an error). The kept generators keep their
    /// relative order and come first; the box follows (or lengthens a kept
    /// axis-aligned generator). Exactly zero generators are dropped.
    pub fn reduce_girard_to(&self, max_generators: usize) -> Result<Self, ZonotopeError> {
        if max_generators < D.max(1) {
            return Err(ZonotopeError::InvalidReductionTarget {
                max_generators,
                dim: D,
            });
        }
        let nonzero: Vec<_> = self
            .generators()
            .iter()
            .filter(|g| g.iter().any(|&v| v != 0.0))
            .copied()
            .collect();
        if nonzero.len() <= max_generators {
            return Ok(Zonotope::from_parts_unchecked(*self.center(), nonzero));
        }
        let keep = max_generators - D;
        // Criterion ‖g‖₁ - ‖g‖∞ (plain f64: it only picks, it bounds nothing).
        let score: Vec<f64> = nonzero
            .iter()
            .map(|g| g.iter().map(|v| v.abs()).sum::<f64>() - g.amax())
            .collect();
        let mut idx: Vec<usize> = (0..nonzero.len()).collect();
        // Largest score first; ties by index for determinism.
        idx.sort_by(|&a, &b| match score[b].total_cmp(&score[a]) {
            Ordering::Equal => a.cmp(&b),
            o => o,
        });
        let mut kept_mask = vec![false; nonzero.len()];
        for &i in &idx[..keep] {
            kept_mask[i] = true;
        }
        let mut slack = Slack::<D>::new();
        let mut kept = Vec::with_capacity(max_generators);
        for (i, g) in nonzero.iter().enumerate() {
            if kept_mask[i] {
                kept.push(*g);
            } else {
                for k in 0..D {
                    slack.add(k, g[k].abs());
                }
            }
        }
        let r = slack.finish("reduce_girard")?;
        absorb_box(&mut kept, &r, "reduce_girard")?;
        debug_assert!(kept.len() <= max_generators);
        Ok(Zonotope::from_parts_unchecked(*self.center(), kept))
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::*;

    #[test]
    fn zonotope_reduce_hand_computed() {
        // Four generators in 2-D reduced to order 1: everything is boxed.
        let z = Zonotope::new(
            Vector2::new(0.0, 0.0),
            vec![
                Vector2::new(1.0, 1.0),
                Vector2::new(0.5, 0.0),
                Vector2::new(1.0, -2.0),
                Vector2::new(0.0, 0.25),
            ],
        )
        .unwrap();
        let r = z.reduce_girard(1).unwrap();
        assert_eq!(
            r.generators(),
            &[Vector2::new(2.5, 0.0), Vector2::new(0.0, 3.25)]
        );
        // To 3 generators: (1, 1) and (1, -2) tie at score 1, the first is kept;
        // (0.5, 0), (1, -2) and (0, 0.25) are boxed.
        let r = z.reduce_girard_to(3).unwrap();
        assert_eq!(
            r.generators(),
            &[
                Vector2::new(1.0, 1.0),
                Vector2::new(1.5, 0.0),
                Vector2::new(0.0, 2.25)
            ]
        );
        assert_eq!(z.reduce_girard(2).unwrap(), z, "already within the order");
        assert!(z.reduce_girard(0).is_err());
        assert!(z.reduce_girard_to(1).is_err());
    }
}
