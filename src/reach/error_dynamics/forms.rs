//! The support forms of the homogeneous part (`docs/maths.md` §2,
//! "Time-interval correction" and §3.2): per segment and direction the
//! transposed transitions `a₀ = Φ_aᵀd`, `a₁ = Φ_bᵀd` at the segment's ends and
//! the deviation from the chord `a_F = (F Φ_a)ᵀd`, each kept as the data of its
//! box supports and evaluated by a float sum widened once (§2, "One-widening
//! float supports"); and the hull forms of a block of [`HOM_BLOCK`] intervals
//! (§2, "Blocks").

use super::{DIRECTIONS, ERR_DIM, IVec3};
use crate::interval::{Interval, TINY, round_down, round_up};

/// The support forms of one direction over one segment.
#[derive(Clone, Copy, Debug)]
pub(super) struct Forms {
    /// Transition at the segment's start, transposed, times `d`.
    pub(super) a0: SupportForm,
    /// Transition at the segment's end, transposed, times `d`.
    pub(super) a1: SupportForm,
    /// Deviation from the chord, transposed, times `d`.
    pub(super) af: SupportForm,
}

impl Forms {
    pub(super) fn new(a0: &IVec3, a1: &IVec3, af: &IVec3) -> Self {
        Forms {
            a0: SupportForm::new(a0),
            a1: SupportForm::new(a1),
            af: SupportForm::new(af),
        }
    }

    /// `max(|a0_i|, |a1_i|) + |af_i|` per component: the largest coefficient
    /// of component `i` at any time of the segment.
    pub(super) fn peak(&self) -> [f64; ERR_DIM] {
        std::array::from_fn(|i| {
            (Interval::point(self.a0.mag[i].max(self.a1.mag[i])) + Interval::point(self.af.mag[i]))
                .hi()
        })
    }
}

/// An interval vector `a` kept as the data of its box supports: every
/// `a' ∈ a` lies in `mid ± rad` and has `|a'_i| ≤ mag_i`.
#[derive(Clone, Copy, Debug)]
pub(super) struct SupportForm {
    mid: [f64; ERR_DIM],
    rad: [f64; ERR_DIM],
    mag: [f64; ERR_DIM],
}

impl SupportForm {
    pub(super) fn new(a: &IVec3) -> Self {
        SupportForm {
            mid: std::array::from_fn(|i| a[i].mid()),
            rad: std::array::from_fn(|i| a[i].rad()),
            mag: std::array::from_fn(|i| a[i].mag()),
        }
    }

    /// `(hi, lo)`: `hi ≥ max aᵀx` and `lo ≤ min aᵀx` over every `a` of the
    /// form and every `x` in the box `m ± r` (`r ≥ 0`).
    ///
    /// The exact bounds are the sums of nine products,
    /// `Σ mid_i m_i ± Σ (rad_i |m_i| + mag_i r_i)`. They are evaluated in plain
    /// round-to-nearest arithmetic and widened once: every term passes at
    /// most 9 roundings, so the error is at most `γ₉ Σ|terms|` (γ₉ = 9u/(1−9u),
    /// u = 2⁻⁵³; Higham, *Accuracy and Stability*, §3.1) plus `9·2⁻¹⁰⁷⁵` for
    /// products in the subnormal range. The widening `2⁻⁴⁸·A + 2·TINY`, with
    /// `A` the computed absolute sum (within a factor `1 ± γ₁₀` of the exact
    /// one), covers both with room; the final sums round outward. Five times
    /// cheaper than an outward-rounded interval operation per term.
    #[inline]
    pub(super) fn box_support(&self, m: &[f64; ERR_DIM], r: &[f64; ERR_DIM]) -> (f64, f64) {
        let mut centre = 0.0;
        let mut abs_centre = 0.0;
        let mut spread = 0.0;
        for i in 0..ERR_DIM {
            let c = self.mid[i] * m[i];
            centre += c;
            abs_centre += c.abs();
            spread += self.rad[i] * m[i].abs() + self.mag[i] * r[i];
        }
        let err = (abs_centre + spread) * SUPPORT_ERR + 2.0 * TINY;
        (
            round_up(centre + spread + err),
            round_down(centre - spread - err),
        )
    }
}

impl SupportForm {
    /// A form holding every `a` of every form in `forms` (non-empty): the
    /// componentwise hull of their `mid ± rad` boxes, rounded outward, with
    /// the largest `mag`.
    fn hull<'f>(forms: impl IntoIterator<Item = &'f SupportForm>) -> SupportForm {
        let mut lo = [f64::INFINITY; ERR_DIM];
        let mut hi = [f64::NEG_INFINITY; ERR_DIM];
        let mut mag = [0.0f64; ERR_DIM];
        for f in forms {
            for i in 0..ERR_DIM {
                lo[i] = lo[i].min(round_down(f.mid[i] - f.rad[i]));
                hi[i] = hi[i].max(round_up(f.mid[i] + f.rad[i]));
                mag[i] = mag[i].max(f.mag[i]);
            }
        }
        let a: IVec3 =
            IVec3::from_fn(|i, _| Interval::new(lo[i], hi[i]).unwrap_or(Interval::ENTIRE));
        let mut h = SupportForm::new(&a);
        for i in 0..ERR_DIM {
            h.mag[i] = h.mag[i].max(mag[i]);
        }
        h
    }
}

/// The forms of a block of [`HOM_BLOCK`] intervals: every segment's
/// transition along a direction lies in `a ⊕ af` (the hull of the
/// segments' chords — their ends — plus the hull of their deviations).
#[derive(Clone, Copy, Debug)]
pub(super) struct BlockForms {
    pub(super) a: SupportForm,
    pub(super) af: SupportForm,
}

/// Intervals per block of
/// [`JointErrorReach::homogeneous_block`](super::JointErrorReach::homogeneous_block).
pub const HOM_BLOCK: usize = 8;

/// The relative widening of [`SupportForm::box_support`], `2⁻⁴⁸` (≥ 2γ₁₀).
pub(super) const SUPPORT_ERR: f64 = 3.552713678800501e-15;

/// The hull forms of every block of [`HOM_BLOCK`] intervals. A block's
/// intervals read the segment-start forms `a0` of their segments and of
/// the segment after the block (or the last `a1`), the ends `a1` and the
/// deviations `af`; the hull holds all of them.
pub(super) fn block_forms(
    segments: &[[Forms; DIRECTIONS]],
    spi: usize,
    steps: usize,
) -> Vec<[BlockForms; DIRECTIONS]> {
    (0..steps.div_ceil(HOM_BLOCK))
        .map(|b| {
            let g0 = b * HOM_BLOCK * spi;
            let g1 = ((b + 1) * HOM_BLOCK).min(steps) * spi;
            std::array::from_fn(|d| {
                let ends = segments[g0..g1]
                    .iter()
                    .flat_map(|f| [&f[d].a0, &f[d].a1])
                    .chain(segments.get(g1).map(|f| &f[d].a0));
                BlockForms {
                    a: SupportForm::hull(ends),
                    af: SupportForm::hull(segments[g0..g1].iter().map(|f| &f[d].af)),
                }
            })
        })
        .collect()
}
