//! Sound ranges of the elementary functions the robot model needs: `sqrt`, `sin`, `cos`.
//!
//! `sqrt` is correctly rounded by IEEE 754, so one ulp outward suffices.
//! `sin`/`cos` come from the platform libm, which is not correctly rounded; every
//! endpoint value is widened by [`libm_margin`] (4 ulp relative plus 2⁻⁶⁰ absolute,
//! several times the documented error of glibc and of Rust's fallback libm), and the
//! extrema `±1` are included whenever a maximiser or minimiser may lie inside the
//! interval — the test is deliberately generous (a relative slack of 1e-9), so it may
//! include an extremum just outside the interval (a negligible loss of tightness)
//! but never misses one inside.

use std::f64::consts::{FRAC_PI_2, TAU};

use super::{Interval, IntervalError, round_down, round_up};

/// Arguments beyond this magnitude get the full range `[-1, 1]`: the lattice of
/// extrema can no longer be located reliably in `f64`.
const TRIG_ARG_LIMIT: f64 = 1.0e12;

/// Error margin added on both sides of a libm `sin`/`cos` value `y`.
#[inline]
fn libm_margin(y: f64) -> f64 {
    y.abs() * (4.0 * f64::EPSILON) + f64::from_bits(0x3C30_0000_0000_0000) // 2^-60
}

/// Which multiples `m·π/2` may lie in `[a, b]`: returns a bit set over
/// `m mod 4` (bit r set ⇔ some m ≡ r (mod 4) may lie in the interval). The
/// test is generous by a relative 1e-9, never missing a multiple inside.
fn quarter_hits(a: f64, b: f64) -> u8 {
    let slack = 1.0e-9 * (1.0 + a.abs().max(b.abs()));
    let lo = ((a - slack) / FRAC_PI_2).ceil();
    let hi = ((b + slack) / FRAC_PI_2).floor();
    if hi - lo >= 3.0 {
        return 0b1111;
    }
    let mut bits = 0u8;
    let mut m = lo;
    while m <= hi {
        bits |= 1 << ((m as i64).rem_euclid(4) as u8);
        m += 1.0;
    }
    bits
}

/// The range of `f` on `[a, b]` from its endpoint values and whether its
/// maximiser (`max_bit`) or minimiser (`min_bit`) quarter-multiples are inside.
#[inline]
fn range_from(fa: f64, fb: f64, hits: u8, max_bit: u8, min_bit: u8) -> Interval {
    let mut lo = (fa - libm_margin(fa)).min(fb - libm_margin(fb));
    let mut hi = (fa + libm_margin(fa)).max(fb + libm_margin(fb));
    if hits & (1 << max_bit) != 0 {
        hi = 1.0;
    }
    if hits & (1 << min_bit) != 0 {
        lo = -1.0;
    }
    Interval::raw(lo.max(-1.0), hi.min(1.0))
}

/// `(sin, cos)` ranges together: one pass over the extrema lattice
/// (`sin` peaks at `m ≡ 1`, dips at `m ≡ 3`; `cos` peaks at `m ≡ 0`, dips at
/// `m ≡ 2`, with `m·π/2` the critical points).
fn sin_cos_range(x: Interval) -> (Interval, Interval) {
    let (a, b) = (x.lo(), x.hi());
    if !x.is_bounded() || a.abs().max(b.abs()) > TRIG_ARG_LIMIT || b - a >= TAU - 1.0e-6 {
        return (Interval::UNIT, Interval::UNIT);
    }
    let hits = quarter_hits(a, b);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = if a == b { (sa, ca) } else { b.sin_cos() };
    (
        range_from(sa, sb, hits, 1, 3),
        range_from(ca, cb, hits, 0, 2),
    )
}

impl Interval {
    /// The range of `sin` over the interval.
    pub fn sin(self) -> Interval {
        sin_cos_range(self).0
    }

    /// The range of `cos` over the interval.
    pub fn cos(self) -> Interval {
        sin_cos_range(self).1
    }

    /// Both ranges at once (one pass).
    #[inline]
    pub fn sin_cos(self) -> (Interval, Interval) {
        sin_cos_range(self)
    }

    /// The range of `√x` over the non-negative part of the interval (the
    /// IEEE 1788 convention); an error when the interval is entirely negative.
    pub fn checked_sqrt(self) -> Result<Interval, IntervalError> {
        if self.hi() < 0.0 {
            return Err(IntervalError::NegativeSqrt {
                lo: self.lo(),
                hi: self.hi(),
            });
        }
        let lo = round_down(self.lo().max(0.0).sqrt()).max(0.0);
        let hi = round_up(self.hi().sqrt());
        Ok(Interval::raw(lo, hi))
    }

    /// `√x` over the non-negative part. An entirely negative interval has an
    /// empty image, returned as `[0, 0]` (vacuously an enclosure) after a debug
    /// assertion; prefer [`Interval::checked_sqrt`] where that can happen.
    pub fn sqrt(self) -> Interval {
        match self.checked_sqrt() {
            Ok(r) => r,
            Err(e) => {
                debug_assert!(false, "{e}");
                Interval::ZERO
            }
        }
    }
}
