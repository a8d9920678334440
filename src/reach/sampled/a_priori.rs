//! The a priori bounds the fixed point rests on (`docs/maths.md` §3.3, §3.4):
//! bounds of the desired motion over a phase and, per joint, the envelope of
//! the error the sets computed with a disturbance bound `W` give.

/// Relative and absolute margins of the a priori bounds over the values the
/// sets confirm (strict inequalities for the continuity argument).
const A_PRIORI_REL: f64 = 1e-9;
const A_PRIORI_ABS: f64 = 1e-300;

/// Bounds of the desired motion over a phase, per joint (rad/s, rad/s², rad/s³).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionBounds {
    /// `max |q̇_des|`.
    pub qd: Vec<f64>,
    /// `max |q̈_des|` (every piece a sample could evaluate).
    pub qdd: Vec<f64>,
    /// `max |q⃛_des|` inside pieces.
    pub jerk: Vec<f64>,
}

impl MotionBounds {
    /// All zero for `n` joints.
    pub fn zero(n: usize) -> Self {
        MotionBounds {
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            jerk: vec![0.0; n],
        }
    }

    /// The componentwise maximum with `o`.
    pub fn max(&self, o: &MotionBounds) -> MotionBounds {
        let m = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x.max(*y)).collect();
        MotionBounds {
            qd: m(&self.qd, &o.qd),
            qdd: m(&self.qdd, &o.qdd),
            jerk: m(&self.jerk, &o.jerk),
        }
    }
}

/// What the sets computed with a disturbance bound `w_j` give for joint `j`
/// over the whole horizon: `sup |x_d| ≤ base[d] + slope[d]·w_j` for
/// `d = e, ė, feedback`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorEnvelope {
    /// From the initial box, the joins and the pulses, (rad, rad/s, rad/s²).
    pub base: [f64; 3],
    /// Per unit `W` (s², s, 1).
    pub slope: [f64; 3],
}

impl ErrorEnvelope {
    /// The a priori bound of direction `d` for `w` (strictly above the value
    /// the sets confirm; the relative margin also covers the rounding).
    pub(super) fn a_priori(&self, d: usize, w: f64) -> f64 {
        (self.base[d] + self.slope[d] * w) * (1.0 + A_PRIORI_REL) + A_PRIORI_ABS
    }
}
