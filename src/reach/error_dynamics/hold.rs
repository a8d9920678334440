//! The drive's hold, exactly (`docs/maths.md` §3.2): the hold transition
//! `M(τ) = e^{A₀τ} − γ(τ)kᵀ` as polynomial coefficients, enclosed at a point
//! and, over a segment `[τa, τb]`, by its chord plus the chord error; the
//! one-hold input box `c(τ)`; and how the time grid of the sets sits against
//! the drive's samples (`δ` and `T_s` whole multiples of one another, the
//! position classes of a segment within a hold).

use super::{ERR_DIM, IMat3, ReachError};
use crate::interval::Interval;

/// How the time grid of the sets sits against the drive's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Clock {
    /// The law is evaluated continuously.
    Continuous,
    /// `T_s = m·δ`: interval `k` is position `k mod m` of hold `k / m`.
    Fine { m: usize },
    /// `δ = m·T_s`: interval `k` covers the holds `k·m .. k·m + m`.
    Coarse { m: usize },
}

/// The grid of a sampled law against its holds: the position classes
/// `[τa, τb]` (s after a sample) of the segments within a hold, the segments
/// per grid interval and the holds the grid spans.
pub(super) struct HoldGrid {
    /// Per class, its start and end within the hold, s.
    pub(super) classes: Vec<(f64, f64)>,
    /// Segments per grid interval.
    pub(super) segments_per_interval: usize,
    /// Holds spanned by the grid.
    pub(super) holds: usize,
}

impl Clock {
    /// The clock of a sampled law with step `dt` and sample time `ts` (s),
    /// one a whole multiple of the other.
    pub(super) fn sampled(dt: f64, ts: f64) -> Result<Clock, ReachError> {
        let whole = |a: f64, b: f64| -> Option<usize> {
            let m = (a / b).round();
            (m >= 1.0 && (m * b - a).abs() <= 1e-9 * a).then_some(m as usize)
        };
        if ts >= dt {
            whole(ts, dt).map(|m| Clock::Fine { m })
        } else {
            whole(dt, ts).map(|m| Clock::Coarse { m })
        }
        .ok_or(ReachError::NotCommensurate {
            dt,
            sample_time: ts,
        })
    }

    /// The grid of `steps` intervals of `dt` against holds of `ts` (s) for
    /// a sampled clock.
    pub(super) fn hold_grid(self, dt: f64, ts: f64, steps: usize) -> HoldGrid {
        // position classes within a hold: [τa, τb] and their count per hold
        let (classes, spi, holds): (Vec<(f64, f64)>, usize, usize) = match self {
            Clock::Fine { m } => (
                (0..m)
                    .map(|p| {
                        let ta = if p == 0 {
                            0.0
                        } else {
                            (Interval::point(p as f64) * Interval::point(dt)).lo()
                        };
                        let tb = if p + 1 == m {
                            ts
                        } else {
                            (Interval::point((p + 1) as f64) * Interval::point(dt)).hi()
                        };
                        (ta, tb)
                    })
                    .collect(),
                1,
                steps.div_ceil(m),
            ),
            Clock::Coarse { m } => (vec![(0.0, ts)], m, steps * m),
            Clock::Continuous => unreachable!("sampled"),
        };
        HoldGrid {
            classes,
            segments_per_interval: spi,
            holds,
        }
    }
}

/// `c(τ) = (τ³/6, τ²/2, τ)`, rounded up: the one-hold input set for `|u| ≤ 1`
/// over `[0, τ]` lies in `box(c(τ))`.
pub(super) fn input_box(tau: f64) -> [f64; ERR_DIM] {
    let t = Interval::point(tau);
    [
        (t * t * t / Interval::point(6.0)).hi(),
        (t * t / Interval::point(2.0)).hi(),
        tau,
    ]
}

/// The hold transition `M(τ) = e^{A₀τ} − γ(τ)kᵀ` as polynomial coefficients
/// per entry: `coef[r][c][p]` of `τ^p`.
pub(super) fn hold_polynomials(kp: f64, kv: f64, ki: f64) -> [[[f64; 4]; ERR_DIM]; ERR_DIM] {
    let k = [ki, kp, kv];
    // e^{A₀τ} = [[1, τ, τ²/2], [0, 1, τ], [0, 0, 1]]; γ = (τ³/6, τ²/2, τ)
    let mut c = [[[0.0; 4]; ERR_DIM]; ERR_DIM];
    for r in 0..ERR_DIM {
        c[r][r][0] = 1.0;
    }
    c[0][1][1] = 1.0;
    c[0][2][2] = 0.5;
    c[1][2][1] = 1.0;
    // − γ_r(τ) k_c: γ_0 = τ³/6, γ_1 = τ²/2, γ_2 = τ (the coefficients are exact
    // only for the τ term; 1/6 and 1/2 are handled as intervals below)
    for col in 0..ERR_DIM {
        c[0][col][3] -= k[col]; // × 1/6
        c[1][col][2] -= k[col]; // × 1/2
        c[2][col][1] -= k[col];
    }
    c
}

/// The divisor of coefficient `p` in row `r` of [`hold_polynomials`] (the
/// `1/6`, `1/2` of `γ` and of `e^{A₀τ}` kept exact).
fn hold_divisor(r: usize, p: usize) -> f64 {
    match (r, p) {
        (0, 3) => 6.0,
        (0, 2) | (1, 2) => 2.0,
        _ => 1.0,
    }
}

/// `M(τ)` enclosed at the point `τ`.
pub(super) fn hold_at(poly: &[[[f64; 4]; ERR_DIM]; ERR_DIM], tau: f64) -> IMat3 {
    let t = Interval::point(tau);
    IMat3::from_fn(|r, c| {
        let mut acc = Interval::ZERO;
        let mut pw = Interval::ONE;
        for p in 0..4 {
            if poly[r][c][p] != 0.0 {
                acc += Interval::point(poly[r][c][p]) * pw / Interval::point(hold_divisor(r, p));
            }
            pw *= t;
        }
        acc
    })
}

/// Encloses `M(τ) − [(1−λ)M(τa) + λM(τb)]` over `τ ∈ [τa, τb]`, `λ = (τ−τa)/(τb−τa)`:
/// for `τ^p` (convex on `τ ≥ 0` for `p ≥ 2`) the chord error lies in
/// `[−(τb−τa)² p(p−1) τb^{p−2} / 8, 0]`; terms of degree ≤ 1 have none.
pub(super) fn hold_chord_error(poly: &[[[f64; 4]; ERR_DIM]; ERR_DIM], ta: f64, tb: f64) -> IMat3 {
    let w = Interval::point(tb) - Interval::point(ta);
    let w2 = (w * w).hi();
    IMat3::from_fn(|r, c| {
        let mut acc = Interval::ZERO;
        for p in 2..4 {
            let coef = poly[r][c][p];
            if coef == 0.0 {
                continue;
            }
            let pp = (p * (p - 1)) as f64;
            let tpow = if p == 2 {
                Interval::ONE
            } else {
                Interval::point(tb)
            };
            let bound = Interval::point(w2) * Interval::point(pp) * tpow / Interval::point(8.0);
            let scaled = Interval::point(coef) / Interval::point(hold_divisor(r, p));
            acc += scaled * Interval::new(-bound.hi(), 0.0).expect("bound >= 0");
        }
        acc
    })
}
