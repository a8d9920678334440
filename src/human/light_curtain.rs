//! The human detected by light curtains (paper Sec. IV-C, eq. 7).
//!
//! Curtain `i` is the plane `nᵢᵀx = dᵢ` with unit normal `nᵢ` pointing away
//! from the robot. A human may be anywhere in
//! `{x : nᵢᵀx ≥ dᵢ − v_max (t_r + sᵢ + t)}`: beyond the plane, advanced towards the
//! robot by the distance the human covers in the curtain's response time `t_r`,
//! the time `sᵢ` since the curtain was last seen clear (0 while clear) and the
//! time `t` since the measurement. With several curtains the human set is the
//! union of their half-spaces (the human is behind one of them).
//!
//! A robot set `R` misses the half-space iff `max_{x∈R} nᵀx < d'`; the margin
//! `d' − h_R(n)` (support function) is the clearance. Over a time interval
//! `[t_a, t_b]` the human set is largest at `t_b`, which is what we check.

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
    /// Unit normal pointing from the robot towards the human side.
    pub normal: [f64; 3],
    /// Plane offset `d`, m (the plane is `nᵀx = d`, base frame).
    pub offset: f64,
    /// Time since the curtain was last seen clear, s (0 when clear).
    pub since_clear: f64,
}

/// All curtains of a cell and the human's motion bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct LightCurtains {
    /// The curtains (possibly none: no human can reach the robot).
    pub curtains: Vec<LightCurtain>,
    /// Maximum human speed, m/s (ISO 13855: 2.0 walking, 1.6 hand).
    pub v_max: f64,
    /// Curtain plus safety relay response time `t_r`, s.
    pub response_time: f64,
}

/// Tolerance on `|n| = 1`.
pub const NORMAL_TOLERANCE: f64 = 1e-6;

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
            let norm = c.normal.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > NORMAL_TOLERANCE {
                return err(
                    format!("light_curtains[{i}].normal"),
                    format!("must be a unit vector, has length {norm}"),
                );
            }
            if !c.offset.is_finite() {
                return err(
                    format!("light_curtains[{i}].offset"),
                    format!("must be finite, got {}", c.offset),
                );
            }
            if !(c.since_clear.is_finite() && c.since_clear >= 0.0) {
                return err(
                    format!("light_curtains[{i}].since_clear"),
                    format!("must be finite and >= 0 s, got {}", c.since_clear),
                );
            }
        }
        Ok(())
    }

    /// The (lower bound of the) offset `d'` of curtain `c`'s human half-space at
    /// time `t` (s after the measurement): `d − v_max (t_r + s + t)`.
    pub fn boundary(&self, c: &LightCurtain, t: f64) -> f64 {
        let reach = Interval::point(self.v_max)
            * (Interval::point(self.response_time)
                + Interval::point(c.since_clear)
                + Interval::point(t));
        (Interval::point(c.offset) - reach).lo()
    }

    /// An upper bound of `|n|`, for support functions of non-exactly-unit normals.
    pub fn normal_norm(c: &LightCurtain) -> f64 {
        c.normal
            .iter()
            .map(|&x| Interval::point(x).sqr())
            .sum::<Interval>()
            .sqrt()
            .hi()
    }

    /// The clearance over a time interval ending at `t_end` (s): the least
    /// `d' − h(n)` over the curtains, given `support(n, |n|)` — an upper bound of
    /// the robot's support along `n`. A sound lower bound of the true
    /// clearance; `+inf` without curtains. Positive ⇒ provably disjoint.
    pub fn clearance(&self, t_end: f64, mut support: impl FnMut([f64; 3], f64) -> f64) -> f64 {
        let mut best = f64::INFINITY;
        for c in &self.curtains {
            let h = support(c.normal, Self::normal_norm(c));
            let margin = (Interval::point(self.boundary(c, t_end)) - Interval::point(h)).lo();
            best = best.min(margin);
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
                since_clear: 0.0,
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
        let mut late = c.clone();
        late.since_clear = 0.2;
        assert!((h.boundary(&late, 0.0) - 0.45).abs() < 1e-12);
    }

    #[test]
    fn clearance_is_the_least_margin() {
        let mut h = curtains();
        h.curtains.push(LightCurtain {
            normal: [0.0, -1.0, 0.0],
            offset: 0.5,
            since_clear: 0.0,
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

    #[test]
    fn validation_names_fields() {
        let mut h = curtains();
        h.curtains[0].normal = [1.0, 1.0, 0.0];
        assert_eq!(h.validate().unwrap_err().field, "light_curtains[0].normal");
        let mut h = curtains();
        h.curtains[0].since_clear = -1.0;
        assert_eq!(
            h.validate().unwrap_err().field,
            "light_curtains[0].since_clear"
        );
        let mut h = curtains();
        h.v_max = f64::NAN;
        assert_eq!(h.validate().unwrap_err().field, "v_max");
        assert!(curtains().validate().is_ok());
    }
}
