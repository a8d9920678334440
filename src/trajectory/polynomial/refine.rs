//! The tightening of a Bernstein enclosure by branch and bound (the last
//! paragraph of the sound ranges, `range.rs`; `docs/maths.md` §1): the side
//! (lower or upper bound) whose extreme Bernstein coefficient is an interior
//! one is refined by bisecting the subinterval holding the current bound,
//! until the bound comes from an end coefficient or [`REFINEMENT_BUDGET`] is
//! spent.

use crate::interval::Interval;

use super::bernstein::{Bernstein, bernstein};

/// Tightening effort of a range query: at most this many bisections per side
/// (lower / upper bound), spent only where an interior extreme makes the plain
/// Bernstein enclosure loose (none where the polynomial is monotone).
pub const REFINEMENT_BUDGET: usize = 24;

/// Bernstein enclosure over `[a, b]`, tightened where an interior Bernstein
/// coefficient is the extreme one (see [`refine`]).
pub(super) fn enclose(p: &[Interval], a: f64, b: f64) -> Interval {
    let whole = bernstein(p, a, b);
    let range = whole.range;
    if (whole.lo_at_end && whole.hi_at_end) || !range.is_bounded() {
        return range;
    }
    let lo = if whole.lo_at_end {
        range.lo()
    } else {
        refine(p, a, b, &whole, false)
    };
    let hi = if whole.hi_at_end {
        range.hi()
    } else {
        -refine(p, a, b, &whole, true)
    };
    Interval::new(lo.max(range.lo()), hi.min(range.hi())).unwrap_or(range)
}

/// One side of a leaf for [`refine`], as a lower-bound problem (the upper side
/// is the lower side of `−p`): `(outer, at_end, inner, noise)` — a sound lower
/// bound, whether it comes from an end coefficient, an upper bound of the
/// value at an end of the leaf (so of the minimum), and the rounding noise
/// (width of the end coefficients).
fn side(e: &Bernstein, upper: bool) -> (f64, bool, f64, f64) {
    let noise = e.first.width().max(e.last.width());
    if upper {
        (
            -e.range.hi(),
            e.hi_at_end,
            -(e.first.lo().max(e.last.lo())),
            noise,
        )
    } else {
        (
            e.range.lo(),
            e.lo_at_end,
            e.first.hi().min(e.last.hi()),
            noise,
        )
    }
}

/// Branch and bound on one side of the range: a sound lower bound of `p` over
/// `[a, b]` (of `−p` when `upper`; the caller negates), starting from the
/// enclosure `whole` of the whole interval.
///
/// The leaves always partition `[a, b]` and each carries a sound lower bound
/// from its own Bernstein enclosure, so their minimum is a sound lower bound
/// of the range. The leaf holding the minimum is bisected until that minimum
/// comes from an end coefficient (it is then a point value up to rounding),
/// is within a few rounding widths of the best point value seen, or
/// [`REFINEMENT_BUDGET`] bisections are spent.
fn refine(p: &[Interval], a: f64, b: f64, whole: &Bernstein, upper: bool) -> f64 {
    const BUDGET: usize = REFINEMENT_BUDGET;
    let (outer0, _, mut inner, noise0) = side(whole, upper);
    let mut noise = noise0;
    // (a, b, lower bound, whether that bound is attained at an end coefficient)
    let mut leaves = [(0.0, 0.0, 0.0, false); BUDGET + 1];
    leaves[0] = (a, b, outer0, false);
    let mut n = 1;
    while n <= BUDGET {
        let (k, &(x, y, outer, at_end)) = leaves[..n]
            .iter()
            .enumerate()
            .min_by(|u, v| u.1.2.total_cmp(&v.1.2))
            .expect("at least one leaf");
        let m = 0.5 * x + 0.5 * y;
        if at_end || inner - outer <= 4.0 * noise || !(x < m && m < y) {
            break;
        }
        let (l1, e1, i1, n1) = side(&bernstein(p, x, m), upper);
        let (l2, e2, i2, n2) = side(&bernstein(p, m, y), upper);
        inner = inner.min(i1).min(i2);
        noise = noise.max(n1).max(n2);
        leaves[k] = (x, m, l1, e1);
        leaves[n] = (m, y, l2, e2);
        n += 1;
    }
    leaves[..n]
        .iter()
        .map(|l| l.2)
        .fold(f64::INFINITY, f64::min)
}
