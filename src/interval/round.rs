//! Outward rounding of one round-to-nearest result (`docs/maths.md` §2,
//! "Outward rounding"): the exact value lies in `[x.down(), x.up()]` — the
//! next float down and up, except that a bound within [`TINY`] of zero goes
//! to `0` or `±TINY` (further out, never a subnormal number).

/// Outward rounding of a round-to-nearest result: the exact value lies in
/// `[x.down(), x.up()]`.
pub(crate) trait Round {
    /// An upper bound of the exact value that rounded to `self`.
    fn up(self) -> f64;
    /// A lower bound of the exact value that rounded to `self`.
    fn down(self) -> f64;
}

/// Results this close to zero are rounded outward to `±TINY` or to `0`
/// (`2⁻⁵¹¹ ≈ 1.5e-154`): never a subnormal endpoint. A product of two
/// endpoints that are `0` or at least `TINY` in magnitude is then `0` or at
/// least `2⁻¹⁰²²` — a normal number — and a sum of two such is `0` or
/// normal too, so no operation meets or makes a subnormal operand (each costs
/// a ~150-cycle microcode assist on Intel cores, and zeros are everywhere:
/// exact-zero geometry turned `0 ± 1 ulp` into chains of subnormals that made
/// the verifier 2–3× slower). Outward: the snapped bound is further from the
/// exact value than `next_up`/`next_down`'s, by at most `TINY`.
pub const TINY: f64 = 1.4916681462400413e-154;

/// An upper bound of the exact value whose round-to-nearest result is `x`
/// (`x`'s next float up, or `0`/[`TINY`] near zero).
#[inline(always)]
pub fn round_up(x: f64) -> f64 {
    x.up()
}

/// A lower bound of the exact value whose round-to-nearest result is `x`
/// (`x`'s next float down, or `0`/`-TINY` near zero).
#[inline(always)]
pub fn round_down(x: f64) -> f64 {
    x.down()
}

// `next_up`/`next_down` (bit manipulation, well-predicted branches) beat a
// branch-free `x ± max(|x|·2⁻⁵², tiny)` here: RNEA's dependency chains are
// latency-bound, and the float version's latency is about twice as long.
//
// The common case `TINY < |x| < ∞` is one predictable branch and a step of
// the bits: for such `x` the neighbour towards `+∞` is `bits + 1` when
// `x > 0` and `bits − 1` when `x < 0` (the magnitude shrinks), i.e.
// `bits + (sign ? −1 : 1)`, and it is never within `TINY` of zero (the float
// below a magnitude `> TINY` is `≥ TINY`). Everything else (zeros, `±TINY`
// and below, infinities, NaN) takes the reference path below; both give
// bit-identical results (`round_fast_path_is_the_reference`).
impl Round for f64 {
    #[inline(always)]
    fn up(self) -> f64 {
        let a = self.abs();
        if a > TINY && a < f64::INFINITY {
            let b = self.to_bits() as i64;
            f64::from_bits(b.wrapping_add((b >> 63) | 1) as u64)
        } else {
            reference_up(self)
        }
    }
    #[inline(always)]
    fn down(self) -> f64 {
        let a = self.abs();
        if a > TINY && a < f64::INFINITY {
            let b = self.to_bits() as i64;
            f64::from_bits(b.wrapping_sub((b >> 63) | 1) as u64)
        } else {
            reference_down(self)
        }
    }
}

/// [`Round::up`] by its definition: `next_up`, then snapped outward to
/// `0`/[`TINY`] within `TINY` of zero.
#[inline(never)]
fn reference_up(x: f64) -> f64 {
    let y = x.next_up();
    if y.abs() < TINY {
        // y ≤ 0 ⇒ 0 ≥ y; 0 < y < TINY ⇒ TINY ≥ y
        if y <= 0.0 { 0.0 } else { TINY }
    } else {
        y
    }
}

/// [`Round::down`] by its definition (see [`reference_up`]).
#[inline(never)]
fn reference_down(x: f64) -> f64 {
    let y = x.next_down();
    if y.abs() < TINY {
        if y >= 0.0 { 0.0 } else { -TINY }
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::{Round, TINY, reference_down, reference_up};

    /// The fast path of [`Round`] gives bit-identical results to its
    /// definition (`next_up`/`next_down`, snapped near zero) on every kind
    /// of float: zeros, `±TINY` and its neighbours, subnormals, powers of two
    /// (where the ulp changes), the largest finite values, infinities, NaN,
    /// and a million random bit patterns.
    #[test]
    fn round_fast_path_is_the_reference() {
        let same = |x: f64| {
            let (u, d) = (x.up(), x.down());
            let (ru, rd) = (reference_up(x), reference_down(x));
            assert!(
                u.to_bits() == ru.to_bits() || (u.is_nan() && ru.is_nan()),
                "up({x:e}) = {u:e}, reference {ru:e}"
            );
            assert!(
                d.to_bits() == rd.to_bits() || (d.is_nan() && rd.is_nan()),
                "down({x:e}) = {d:e}, reference {rd:e}"
            );
        };
        let mut special = vec![
            0.0,
            f64::MIN_POSITIVE,
            5e-324,
            TINY,
            TINY.next_up(),
            TINY.next_down(),
            TINY.next_up().next_up(),
            1.0,
            1.0f64.next_down(),
            2.0,
            f64::MAX,
            f64::MAX.next_down(),
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(0x7fff_ffff_ffff_ffff),
            f64::from_bits(0x7ff0_0000_0000_0001),
        ];
        for e in -1074..1024 {
            let p = 2f64.powi(e);
            special.extend([p, p.next_up(), p.next_down()]);
        }
        for &x in &special {
            same(x);
            same(-x);
        }
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..1_000_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            same(f64::from_bits(s));
            // magnitudes within a factor 2⁸ of TINY
            let near = f64::from_bits(s % 0x0010_0000_0000_0000 + 0x1ff8_0000_0000_0000);
            same(near);
            same(-near);
        }
    }
}
