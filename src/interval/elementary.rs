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

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::arith::{Interval, IntervalError};

/// Arguments beyond this magnitude get the full range `[-1, 1]`: the lattice of
/// extrema can no longer be located reliably in `f64`.
const TRIG_ARG_LIMIT: f64 = 1.0e12;

/// Error margin added on both sides of a libm `sin`/`cos` value `y`.
#[inline]
fn libm_margin(y: f64) -> f64 {
    y.abs() * (4.0 * f64::EPSILON) + f64::from_bits(0x3C30_0000_0000_0000) // 2^-60
}

/// Whether some `offset + k·2π` (k integer) may lie in `[a, b]`; never `false`
/// when one does.
fn lattice_hits(a: f64, b: f64, offset: f64) -> bool {
    let slack = 1.0e-9 * (1.0 + a.abs().max(b.abs()));
    let lo = a - slack;
    let hi = b + slack;
    let k0 = ((lo - offset) / TAU).floor() - 1.0;
    (0..4).any(|i| {
        let x = offset + (k0 + i as f64) * TAU;
        lo <= x && x <= hi
    })
}

/// The range of a periodic function on `[a, b]` from its endpoint values and
/// whether a maximiser / minimiser may be inside.
fn trig_range(x: Interval, f: fn(f64) -> f64, max_at: f64, min_at: f64) -> Interval {
    let (a, b) = (x.lo(), x.hi());
    if !x.is_bounded() || a.abs().max(b.abs()) > TRIG_ARG_LIMIT || b - a >= TAU - 1.0e-6 {
        return Interval::UNIT;
    }
    let (fa, fb) = (f(a), f(b));
    let mut lo = (fa - libm_margin(fa)).min(fb - libm_margin(fb));
    let mut hi = (fa + libm_margin(fa)).max(fb + libm_margin(fb));
    if lattice_hits(a, b, max_at) {
        hi = 1.0;
    }
    if lattice_hits(a, b, min_at) {
        lo = -1.0;
    }
    Interval::raw(lo.max(-1.0), hi.min(1.0))
}

impl Interval {
    /// The range of `sin` over the interval.
    pub fn sin(self) -> Interval {
        trig_range(self, f64::sin, FRAC_PI_2, -FRAC_PI_2)
    }

    /// The range of `cos` over the interval.
    pub fn cos(self) -> Interval {
        trig_range(self, f64::cos, 0.0, PI)
    }

    /// Both ranges at once.
    #[inline]
    pub fn sin_cos(self) -> (Interval, Interval) {
        (self.sin(), self.cos())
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
        let lo = self.lo().max(0.0).sqrt().next_down().max(0.0);
        let hi = self.hi().sqrt().next_up();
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
