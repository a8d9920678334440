//! The Bernstein enclosure of a polynomial with interval coefficients over
//! one interval (steps 2–4 of the sound ranges, `range.rs` and
//! `docs/maths.md` §1): the Taylor shift, the scaling to `[0, 1]` and the
//! Pascal triangle, in midpoint–radius floats with a running error bound
//! ([`bernstein`]); the same steps in outward-rounded interval arithmetic
//! are its test reference (`bernstein_intervals`, tests only).

use crate::interval::{Interval, TINY, round_down, round_up};

use super::factors::BINOM;
#[cfg(test)]
use super::range::mul_point;
use super::values::MAX_COEFFS;

/// The Bernstein enclosure of a polynomial over one interval.
#[derive(Clone, Copy)]
pub(super) struct Bernstein {
    /// `[min β_i, max β_i]`: contains the exact range.
    pub(super) range: Interval,
    /// Whether the lower bound comes from an end coefficient (`β_0` or `β_n`).
    pub(super) lo_at_end: bool,
    /// Whether the upper bound comes from an end coefficient.
    pub(super) hi_at_end: bool,
    /// `β_0`, enclosing the value at the left end.
    pub(super) first: Interval,
    /// `β_n`, enclosing the value at the right end.
    pub(super) last: Interval,
}

impl Bernstein {
    /// Nothing known (a non-finite coefficient): the whole line, with no end
    /// to refine from.
    fn unknown() -> Self {
        Bernstein {
            range: Interval::ENTIRE,
            lo_at_end: true,
            hi_at_end: true,
            first: Interval::ENTIRE,
            last: Interval::ENTIRE,
        }
    }
}

/// The Bernstein enclosure of the polynomial with interval coefficients `p`
/// (ascending powers, `p.len() ≥ 2`) over `[a, b]` (finite, `a ≤ b`).
///
/// The steps of the module docs in midpoint–radius arithmetic on floats:
/// every value is a midpoint `m`, computed in round-to-nearest exactly as the
/// float algorithm would, and a radius `ρ` with the exact real value of the
/// step inside `m ± ρ`. Radii add under sums, become
/// `|m_x| ρ_y + ρ_x |m_y| + ρ_x ρ_y` under products (`|a| ρ` for the exact
/// shift `a`), start as the coefficients' radii and `ρ_h = u|ĥ|` for
/// `ĥ = fl(b − a)` (`u = 2⁻⁵³`), and every rounding adds `u|z|` for its
/// result `z` (round-to-nearest is within `u|z|` of the exact operation) —
/// the running error bound of Higham, *Accuracy and Stability*, §3.3, so a
/// step that happens to be exact costs no more than the interval version's
/// one ulp. The radii themselves are float sums; their own rounding (at most
/// `4·(3n + 2) ≤ 92` in a chain for `n ≤ 7`) is covered by one widening
/// `ρ (1 + 2⁻⁴⁴)` at the end, and underflow by `64·TINY`. No branch per
/// operation, unlike the interval version ([`bernstein_intervals`], the test
/// reference), and as tight to rounding.
pub(super) fn bernstein(p: &[Interval], a: f64, b: f64) -> Bernstein {
    const U: f64 = f64::EPSILON / 2.0;
    let n = p.len() - 1;
    let mut m = [0.0; MAX_COEFFS];
    let mut r = [0.0; MAX_COEFFS];
    for (k, c) in p.iter().enumerate() {
        (m[k], r[k]) = c.mid_rad();
    }
    // Taylor shift: the coefficients of p(a + x); `a` is exact
    if a != 0.0 {
        let aa = a.abs();
        for k in 0..n {
            for j in (k..n).rev() {
                let t = a * m[j + 1];
                let s = m[j] + t;
                r[j] += aa * r[j + 1] + U * (t.abs() + s.abs());
                m[j] = s;
            }
        }
    }
    // scale to u ∈ [0, 1] by h^k and divide by C(n, k) (exact integers)
    let h = b - a;
    let (ha, hr) = (h.abs(), U * h.abs());
    let (mut hk, mut hk_r) = (1.0_f64, 0.0);
    for k in 1..=n {
        // h^k = h^(k−1) · h
        let next = hk * h;
        hk_r = hk.abs() * hr + hk_r * (ha + hr) + U * next.abs();
        hk = next;
        let prod = m[k] * hk;
        r[k] = m[k].abs() * hk_r + r[k] * (hk.abs() + hk_r) + U * prod.abs();
        m[k] = prod;
        let binom = BINOM[n][k];
        if binom != 1.0 {
            m[k] /= binom;
            r[k] = r[k] / binom + U * m[k].abs();
        }
    }
    // β_i = Σ_{k ≤ i} C(i, k) e_k by a Pascal triangle of additions
    for j in 1..=n {
        for i in (j..=n).rev() {
            let s = m[i] + m[i - 1];
            r[i] += r[i - 1] + U * s.abs();
            m[i] = s;
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut ends = [(0.0, 0.0); 2];
    for i in 0..=n {
        let rad = round_up(r[i] + r[i] * BERNSTEIN_ERR + 64.0 * TINY);
        let (l, u) = (round_down(m[i] - rad), round_up(m[i] + rad));
        // a NaN or an infinity anywhere: nothing is known
        if !(l.is_finite() && u.is_finite()) {
            return Bernstein::unknown();
        }
        lo = lo.min(l);
        hi = hi.max(u);
        if i == 0 {
            ends[0] = (l, u);
        }
        if i == n {
            ends[1] = (l, u);
        }
    }
    let [first, last] = ends.map(|(l, u)| Interval::raw(l, u));
    Bernstein {
        range: Interval::raw(lo, hi),
        lo_at_end: first.lo() == lo || last.lo() == lo,
        hi_at_end: first.hi() == hi || last.hi() == hi,
        first,
        last,
    }
}

/// The relative widening of [`bernstein`]'s radii, `2⁻⁴⁴` (their own
/// rounding is below `γ₉₂ < 2⁻⁴⁵`).
const BERNSTEIN_ERR: f64 = 5.684341886080802e-14;

/// `i / c` for a point `c > 0`, rounded outward (dividing by a positive
/// number keeps the order of the ends).
#[cfg(test)]
fn div_positive(i: Interval, c: f64) -> Interval {
    debug_assert!(c > 0.0);
    Interval::new(round_down(i.lo() / c), round_up(i.hi() / c)).unwrap_or(Interval::ENTIRE)
}

/// [`bernstein`] with an outward-rounded interval operation per step (the
/// reference the float version is tested against).
#[cfg(test)]
pub(super) fn bernstein_intervals(p: &[Interval], a: f64, b: f64) -> Bernstein {
    let n = p.len() - 1;
    let mut e = [Interval::ZERO; MAX_COEFFS];
    e[..=n].copy_from_slice(p);
    // Taylor shift: e becomes the coefficients of p(a + x).
    let ai = Interval::point(a);
    if a != 0.0 {
        for k in 0..n {
            for j in (k..n).rev() {
                e[j] += mul_point(a, e[j + 1]);
            }
        }
    }
    // Scale to u ∈ [0, 1] with h ∋ b − a, and divide by C(n, k).
    let h = Interval::point(b) - ai;
    let mut hk = Interval::ONE;
    for k in 1..=n {
        hk *= h;
        e[k] *= hk;
        let binom = BINOM[n][k];
        if binom != 1.0 {
            e[k] = div_positive(e[k], binom);
        }
    }
    // β_i = Σ_{k ≤ i} C(i, k) e_k by a Pascal triangle of additions.
    for j in 1..=n {
        for i in (j..=n).rev() {
            let prev = e[i - 1];
            e[i] += prev;
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in &e[..=n] {
        lo = lo.min(v.lo());
        hi = hi.max(v.hi());
    }
    let lo_at_end = e[0].lo() == lo || e[n].lo() == lo;
    let hi_at_end = e[0].hi() == hi || e[n].hi() == hi;
    // lo ≤ hi and neither NaN: every e[i] is a valid interval.
    Bernstein {
        range: Interval::new(lo, hi).unwrap_or(Interval::ENTIRE),
        lo_at_end,
        hi_at_end,
        first: e[0],
        last: e[n],
    }
}
