//! The human detected by light curtains (paper Sec. IV-C, eq. 7), with the
//! curtain's state latched as a real cell keeps it.
//!
//! Curtain `i` is the plane `nᵢᵀx = dᵢ` with normal `nᵢ` pointing away from the
//! robot. A curtain proves the zone behind it empty only until it is first
//! interrupted: a person who walked right through it leaves it reading clear.
//! So the cell controller latches the curtain from its first interruption
//! until the zone is confirmed empty again (a reset), and sends `sᵢ`, the time
//! since that first interruption (none while the zone is confirmed empty).
//! A human may be anywhere in
//! `{x : n̂ᵢᵀx ≥ d̂ᵢ − v_max (t_r + sᵢ + t)}` (`n̂ = n/|n|`, `d̂ = d/|n|`, `sᵢ = 0`
//! when confirmed empty): beyond the plane, advanced towards the robot by the
//! distance the human covers in the curtain's response time `t_r`, the time
//! since the first interruption, and the time `t` since the measurement. With
//! several curtains the human set is the union of their half-spaces (the human
//! is behind one of them).
//!
//! A robot set `R` misses the half-space iff `max_{x∈R} n̂ᵀx < d̂'`; the margin
//! `d̂' − h_R(n̂)` (support function) is the clearance, m. Over a time interval
//! `[t_a, t_b]` the human set is largest at `t_b`, which is what we check. The
//! normal is used as given (within [`NORMAL_TOLERANCE`] of unit length) and the
//! boundary scaled by `|n|`, so a slightly long normal cannot shift it.

use crate::interval::Interval;

/// Why a curtain description was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct HumanError {
    /// Offending field, e.g. `light_curtains[1].normal`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// One light curtain.
#[derive(Clone, Debug, PartialEq)]
pub struct LightCurtain {
    /// Normal pointing from the robot towards the human side (unit within
    /// [`NORMAL_TOLERANCE`]).
    pub normal: [f64; 3],
    /// Plane offset `d`, m (the plane is `nᵀx = d`, base frame).
    pub offset: f64,
    /// The latched state: time since the curtain was first interrupted after
    /// the zone was last confirmed empty, s (0 while confirmed empty).
    pub since_interrupted: f64,
}

/// All curtains of a cell and the human's motion bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct LightCurtains {
    /// The curtains (possibly none: no human can reach the robot).
    pub curtains: Vec<LightCurtain>,
    /// Maximum human speed, m/s (ISO 13855: 2.0 for a hand or arm reaching,
    /// 1.6 for a walking approach).
    pub v_max: f64,
    /// Curtain plus safety relay response time `t_r`, s.
    pub response_time: f64,
}

/// Tolerance on `|n| = 1`.
pub const NORMAL_TOLERANCE: f64 = 1e-6;

/// `|n|` enclosed.
fn norm(n: &[f64; 3]) -> Interval {
    n.iter()
        .map(|&x| Interval::point(x).sqr())
        .sum::<Interval>()
        .sqrt()
}

impl LightCurtains {
    /// Validates the description; fields are named relative to `light_curtains`.
    pub fn validate(&self) -> Result<(), HumanError> {
        let err = |field: String, message: String| Err(HumanError { field, message });
        if !(self.v_max.is_finite() && self.v_max >= 0.0) {
            return err(
                "v_max".into(),
                format!("must be finite and >= 0 m/s, got {}", self.v_max),
            );
        }
        if !(self.response_time.is_finite() && self.response_time >= 0.0) {
            return err(
                "response_time".into(),
                format!("must be finite and >= 0 s, got {}", self.response_time),
            );
        }
        for (i, c) in self.curtains.iter().enumerate() {
            if c.normal.iter().any(|x| !x.is_finite()) {
                return err(
                    format!("light_curtains[{i}].normal"),
                    "must be finite".into(),
                );
            }
            let len = c.normal.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (len - 1.0).abs() > NORMAL_TOLERANCE {
                return err(
                    format!("light_curtains[{i}].normal"),
                    format!("must be a unit vector, has length {len}"),
                );
            }
            if !c.offset.is_finite() {
                return err(
                    format!("light_curtains[{i}].offset"),
                    format!("must be finite, got {}", c.offset),
                );
            }
            if !(c.since_interrupted.is_finite() && c.since_interrupted >= 0.0) {
                return err(
                    format!("light_curtains[{i}].since_interrupted"),
                    format!("must be finite and >= 0 s, got {}", c.since_interrupted),
                );
            }
        }
        Ok(())
    }

    /// A lower bound of the offset, in units of the given normal, of curtain
    /// `c`'s human half-space `{nᵀx ≥ d'}` at time `t` (s after the
    /// measurement): `d − v_max (t_r + s + t)·|n|`.
    pub fn boundary(&self, c: &LightCurtain, t: f64) -> f64 {
        let reach = Interval::point(self.v_max)
            * (Interval::point(self.response_time)
                + Interval::point(c.since_interrupted)
                + Interval::point(t));
        (Interval::point(c.offset) - reach * Interval::point(norm(&c.normal).hi())).lo()
    }

    /// The clearance over a time interval ending at `t_end` (s), m: the least
    /// `(d' − h(n))/|n|` over the curtains, given `support(n, |n|)` — an upper
    /// bound of the robot's support along `n`. A sound lower bound of the true
    /// clearance; `+inf` without curtains; `−inf` (a collision) when a margin
    /// is not a number. Positive ⇒ provably disjoint.
    pub fn clearance(&self, t_end: f64, mut support: impl FnMut([f64; 3], f64) -> f64) -> f64 {
        let mut best = f64::INFINITY;
        for c in &self.curtains {
            let len = norm(&c.normal);
            let h = support(c.normal, len.hi());
            if h.is_nan() {
                return f64::NEG_INFINITY;
            }
            let margin = Interval::point(self.boundary(c, t_end)) - Interval::point(h);
            // a lower bound in metres: divide a gain by the longest, a loss by
            // the shortest normal
            let m = if margin.lo().is_nan() {
                f64::NEG_INFINITY
            } else if margin.lo() >= 0.0 {
                (margin / Interval::point(len.hi())).lo()
            } else {
                (margin / Interval::point(len.lo())).lo()
            };
            best = if m.is_nan() {
                f64::NEG_INFINITY
            } else {
                best.min(m)
            };
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curtains() -> LightCurtains {
        LightCurtains {
            curtains: vec![LightCurtain {
                normal: [1.0, 0.0, 0.0],
                offset: 0.95,
                since_interrupted: 0.0,
            }],
            v_max: 2.0,
            response_time: 0.05,
        }
    }

    #[test]
    fn boundary_moves_towards_the_robot() {
        let h = curtains();
        let c = &h.curtains[0];
        assert!((h.boundary(c, 0.0) - 0.85).abs() < 1e-12);
        assert!((h.boundary(c, 0.1) - 0.65).abs() < 1e-12);
        assert!(h.boundary(c, 0.1) <= 0.65);
        // latched: interrupted 0.2 s ago, the person may be 0.4 m further in
        let mut late = c.clone();
        late.since_interrupted = 0.2;
        assert!((h.boundary(&late, 0.0) - 0.45).abs() < 1e-12);
    }

    #[test]
    fn clearance_is_the_least_margin() {
        let mut h = curtains();
        h.curtains.push(LightCurtain {
            normal: [0.0, -1.0, 0.0],
            offset: 0.5,
            since_interrupted: 0.0,
        });
        // a robot point at (0.3, -0.2, 0): margins 0.85 − 0.3 = 0.55 and 0.4 − 0.2 = 0.2
        let p = [0.3, -0.2, 0.0];
        let c = h.clearance(0.0, |n, _| n[0] * p[0] + n[1] * p[1] + n[2] * p[2]);
        assert!((c - 0.2).abs() < 1e-12 && c <= 0.2);
        assert_eq!(
            LightCurtains {
                curtains: vec![],
                ..h.clone()
            }
            .clearance(0.0, |_, _| 0.0),
            f64::INFINITY
        );
    }

    /// A support that cannot be computed (NaN) is a collision, never "far".
    #[test]
    fn a_nan_margin_is_a_collision() {
        let h = curtains();
        assert_eq!(h.clearance(0.0, |_, _| f64::NAN), f64::NEG_INFINITY);
        let mut two = curtains();
        two.curtains.push(two.curtains[0].clone());
        let mut k = 0;
        let c = two.clearance(0.0, |_, _| {
            k += 1;
            if k == 1 { 0.0 } else { f64::NAN }
        });
        assert_eq!(c, f64::NEG_INFINITY);
    }

    /// A normal a little longer than 1 describes the same plane as its unit
    /// normal: the boundary in metres and the clearance do not move with it.
    #[test]
    fn a_slightly_long_normal_does_not_shift_the_boundary() {
        let p = [0.3, 0.0, 0.0];
        let unit = curtains();
        let mut long = curtains();
        let s = 1.0 + 0.9 * NORMAL_TOLERANCE;
        long.curtains[0].normal = [s, 0.0, 0.0];
        long.curtains[0].offset = 0.95 * s;
        assert!(long.validate().is_ok());
        let support = |n: [f64; 3], _: f64| n[0] * p[0];
        for t in [0.0, 0.1, 0.3] {
            let (a, b) = (unit.clearance(t, support), long.clearance(t, support));
            // both are 0.85 − 2t − 0.3 up to rounding; the long one is not larger
            assert!((a - b).abs() < 1e-12 && b <= a + 1e-15, "t={t}: {a} vs {b}");
        }
        // without the scaling the long normal would give 2·t·(|n|−1) more room
        let naive = long.curtains[0].offset - 2.0 * (0.05 + 0.3) - s * p[0];
        assert!(naive / s > long.clearance(0.3, support));
    }

    #[test]
    fn validation_names_fields() {
        let mut h = curtains();
        h.curtains[0].normal = [1.0, 1.0, 0.0];
        assert_eq!(h.validate().unwrap_err().field, "light_curtains[0].normal");
        let mut h = curtains();
        h.curtains[0].since_interrupted = -1.0;
        assert_eq!(
            h.validate().unwrap_err().field,
            "light_curtains[0].since_interrupted"
        );
        let mut h = curtains();
        h.v_max = f64::NAN;
        assert_eq!(h.validate().unwrap_err().field, "v_max");
        assert!(curtains().validate().is_ok());
    }
}
