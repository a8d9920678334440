//! The controlled stop: a category-2 stop (paper Def. 4: deceleration to
//! standstill by the actuators, power kept) with **constant deceleration** and
//! the **instantaneous velocity direction kept** (paper Sec. V-B), and the
//! grid of braking times the verifier searches (paper Fig. 4: the longest
//! braking time that stops in time is chosen, then the torques are checked).
//!
//! From the state `(q0, qd0)` at the stop's start, per joint, for `t ∈ [0, t_b]`:
//!
//! ```text
//! qd(t)  = qd0 (1 − t/t_b)                 (same sign as qd0, zero at t_b)
//! q(t)   = q0 + qd0 t − qd0 t² / (2 t_b)   (coefficients [q0, qd0, −qd0/(2 t_b)])
//! qdd(t) = −qd0 / t_b                       (constant)
//! ```
//!
//! followed by a constant piece holding `q(t_b) = q0 + qd0 t_b / 2` with
//! `qd = qdd = 0` for the dwell time: the desired trajectory is stationary
//! from `t_b` on (paper Def. 2 additionally needs the robot's reachable
//! velocities inside `V_stationary`; the verifier checks that).
//!
//! **Continuity.** The stop joins the preceding motion in position and
//! velocity (C¹). Its acceleration is the constant deceleration from the
//! start, so when the preceding motion ends accelerating (`qdd0 ≠ 0`) the
//! desired acceleration jumps at the stop's start — exactly the paper's stop,
//! a constant deceleration from the candidate's end state. (The jump is a step
//! in `qdd_des`, i.e. in the feed-forward `ν`. Under a continuous law the error
//! dynamics do not see it; a sampled drive whose sample falls after the join
//! keeps the old acceleration until then, which the verifier bounds as a
//! pulse — `docs/maths.md` §3.)

use super::error::{TrajectoryError, all_finite, length, positive_duration};
use super::piece::Piece;
use super::piecewise::Trajectory;
use super::state::JointState;

/// Largest number of braking times a [`BrakingGrid`] may hold.
pub const MAX_GRID_POINTS: usize = 100_000;

/// The stop from positions `q0` (rad) and velocities `qd0` (rad/s) with braking
/// time `t_b` (s, > 0), then stationary for `dwell` (s, ≥ 0; 0 omits the
/// stationary piece). Errors name `q0[i]`, `qd0`, `t_b` or `dwell`.
pub fn stop_trajectory(
    q0: &[f64],
    qd0: &[f64],
    t_b: f64,
    dwell: f64,
) -> Result<Trajectory, TrajectoryError> {
    all_finite(q0, "q0")?;
    length(qd0, q0.len(), "qd0")?;
    all_finite(qd0, "qd0")?;
    positive_duration(t_b, "t_b")?;
    if !(dwell.is_finite() && dwell >= 0.0) {
        return Err(TrajectoryError::InvalidDuration {
            field: "dwell".into(),
            value: dwell,
        });
    }
    let rows: Vec<Vec<f64>> = q0
        .iter()
        .zip(qd0)
        .map(|(&q, &v)| {
            let c2 = -v / (2.0 * t_b);
            if !c2.is_finite() {
                return Err(TrajectoryError::Overflow {
                    field: "t_b".into(),
                });
            }
            Ok(vec![q, v, c2])
        })
        .collect::<Result<_, _>>()?;
    let braking = Piece::new(t_b, rows);
    let mut pieces = Vec::with_capacity(2);
    if dwell > 0.0 {
        // The held position is the braking piece's own end value, so the two
        // pieces agree exactly in f64 at the join.
        let q_end = braking.derivative_at(0, t_b);
        all_finite(&q_end, "t_b").map_err(|_| TrajectoryError::Overflow {
            field: "t_b".into(),
        })?;
        pieces.push(braking);
        pieces.push(Piece::constant(dwell, &q_end)?);
    } else {
        pieces.push(braking);
    }
    Ok(Trajectory::new(pieces))
}

/// The stop from a full desired state; its acceleration `qdd` is not used (the
/// stop is C¹ at its start, see the module docs).
pub fn stop_from_state(
    state: &JointState,
    t_b: f64,
    dwell: f64,
) -> Result<Trajectory, TrajectoryError> {
    state.validate(state.joints(), "state")?;
    stop_trajectory(&state.q, &state.qd, t_b, dwell)
}

/// The constant deceleration of the stop per joint, `−qd0 / t_b` (rad/s²).
pub fn braking_deceleration(qd0: &[f64], t_b: f64) -> Result<Vec<f64>, TrajectoryError> {
    all_finite(qd0, "qd0")?;
    positive_duration(t_b, "t_b")?;
    Ok(qd0.iter().map(|v| -v / t_b).collect())
}

/// The time (s) from the stop's start until the desired trajectory is
/// stationary: `t_b`, or 0 when every velocity in `qd0` is already zero.
pub fn time_to_stationary(qd0: &[f64], t_b: f64) -> f64 {
    if qd0.iter().all(|&v| v == 0.0) {
        0.0
    } else {
        t_b
    }
}

/// The shortest braking time (s) for which every joint's constant deceleration
/// `|qd0_j| / t_b` stays within `max_decel[j]` (rad/s², > 0; `+inf` means no
/// limit). Rounded up so that the check `|qd0_j| / t_b ≤ max_decel[j]` holds in
/// `f64` too. 0 when nothing moves.
pub fn min_braking_time(qd0: &[f64], max_decel: &[f64]) -> Result<f64, TrajectoryError> {
    all_finite(qd0, "qd0")?;
    length(max_decel, qd0.len(), "max_decel")?;
    let mut t: f64 = 0.0;
    for (j, (&v, &a)) in qd0.iter().zip(max_decel).enumerate() {
        if a.is_nan() || a <= 0.0 {
            return Err(TrajectoryError::OutOfRange {
                field: format!("max_decel[{j}]"),
                value: a,
                lo: f64::MIN_POSITIVE,
                hi: f64::INFINITY,
            });
        }
        if v != 0.0 && a.is_finite() {
            t = t.max((v.abs() / a).next_up());
        }
    }
    Ok(t)
}

/// The candidate braking times `t_min, t_min + step, …, ≤ t_max` (s) the
/// verifier tries (paper Fig. 4 uses steps of 4 ms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakingGrid {
    t_min: f64,
    step: f64,
    count: usize,
    t_max: f64,
}

impl BrakingGrid {
    /// The grid from `t_min` (s, > 0) to `t_max` (s, ≥ `t_min`) in steps of
    /// `step` (s, > 0); `t_max` is included when it is on the grid (up to
    /// rounding). Errors name `t_min`, `t_max` or `step` (also when the grid
    /// would have more than [`MAX_GRID_POINTS`] entries).
    pub fn new(t_min: f64, t_max: f64, step: f64) -> Result<Self, TrajectoryError> {
        positive_duration(t_min, "t_min")?;
        if !(t_max.is_finite() && t_max >= t_min) {
            return Err(TrajectoryError::OutOfRange {
                field: "t_max".into(),
                value: t_max,
                lo: t_min,
                hi: f64::MAX,
            });
        }
        positive_duration(step, "step")?;
        let steps = ((t_max - t_min) / step + 1e-9).floor();
        if steps.is_nan() || steps >= MAX_GRID_POINTS as f64 {
            return Err(TrajectoryError::OutOfRange {
                field: "step".into(),
                value: step,
                lo: (t_max - t_min) / (MAX_GRID_POINTS as f64 - 1.0),
                hi: f64::MAX,
            });
        }
        Ok(BrakingGrid {
            t_min,
            step,
            count: steps as usize + 1,
            t_max,
        })
    }

    /// Number of braking times (≥ 1).
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: a grid holds at least `t_min`.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The `k`-th braking time (s), `t_min + k·step` (not accumulated), or
    /// `None` beyond the grid.
    pub fn time(&self, k: usize) -> Option<f64> {
        (k < self.count).then(|| (self.t_min + k as f64 * self.step).min(self.t_max))
    }

    /// All braking times (s), ascending.
    pub fn times(&self) -> Vec<f64> {
        (0..self.count).filter_map(|k| self.time(k)).collect()
    }

    /// The braking times (s), ascending, whose constant deceleration respects
    /// the per-joint limits `max_decel` (rad/s²) from the velocities `qd0`
    /// (rad/s); all of them without limits. May be empty (no admissible stop
    /// on the grid).
    pub fn feasible_times(
        &self,
        qd0: &[f64],
        max_decel: Option<&[f64]>,
    ) -> Result<Vec<f64>, TrajectoryError> {
        all_finite(qd0, "qd0")?;
        let t_req = match max_decel {
            Some(a) => min_braking_time(qd0, a)?,
            None => 0.0,
        };
        Ok(self.times().into_iter().filter(|&t| t >= t_req).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::ContinuityTolerance;

    #[test]
    fn stop_profile() {
        let q0 = [0.1, -0.4, 2.0];
        let qd0 = [1.2, -0.8, 0.0];
        let tb = 0.3;
        let s = stop_trajectory(&q0, &qd0, tb, 0.2).unwrap();
        assert!(s.validate(3).is_ok());
        assert_eq!(s.pieces.len(), 2);
        assert_eq!(s.stationary_from(), Some(tb));
        assert_eq!(time_to_stationary(&qd0, tb), tb);
        assert!((s.total_duration() - 0.5).abs() < 1e-15);
        let dec = braking_deceleration(&qd0, tb).unwrap();
        for k in 0..=30 {
            let t = k as f64 * 0.01;
            let st = s.state_at(t).unwrap();
            for j in 0..3 {
                let want = qd0[j] * (1.0 - t / tb);
                assert!((st.qd[j] - want).abs() < 1e-14);
                assert!(st.qd[j] * qd0[j] >= 0.0, "direction kept");
                if t < tb - 1e-12 {
                    assert!((st.qdd[j] - dec[j]).abs() < 1e-14);
                }
            }
        }
        let e = s.end_state().unwrap();
        for j in 0..3 {
            assert!((e.q[j] - (q0[j] + qd0[j] * tb / 2.0)).abs() < 1e-15);
            assert_eq!((e.qd[j], e.qdd[j]), (0.0, 0.0));
        }
        // Braking and holding pieces join in position and velocity.
        let first = Trajectory::single(s.pieces[0].clone());
        let second = Trajectory::single(s.pieces[1].clone());
        let tol = ContinuityTolerance {
            position: 1e-15,
            velocity: 1e-15,
            acceleration: f64::INFINITY,
        };
        assert!(first.check_continuity(&second, &tol).is_ok());
        // Without dwell: one piece, not stationary as a piece.
        let s = stop_trajectory(&q0, &qd0, tb, 0.0).unwrap();
        assert_eq!(s.pieces.len(), 1);
        // Already at rest: stationary from the start.
        let s = stop_trajectory(&q0, &[0.0; 3], tb, 0.1).unwrap();
        assert_eq!(s.stationary_from(), Some(0.0));
        assert_eq!(time_to_stationary(&[0.0; 3], tb), 0.0);
    }

    #[test]
    fn stop_from_accelerating_state_is_c1() {
        let st = JointState::new(vec![0.3], vec![0.9], vec![2.0]);
        let s = stop_from_state(&st, 0.25, 0.1).unwrap();
        let b = s.start_state().unwrap();
        assert_eq!(b.q, st.q);
        assert_eq!(b.qd, st.qd);
        assert!((b.qdd[0] - (-0.9 / 0.25)).abs() < 1e-14);
    }

    #[test]
    fn stop_errors() {
        let f = |r: Result<Trajectory, TrajectoryError>| r.unwrap_err().field().to_string();
        assert_eq!(f(stop_trajectory(&[0.0], &[0.0, 1.0], 0.1, 0.0)), "qd0");
        assert_eq!(f(stop_trajectory(&[f64::NAN], &[0.0], 0.1, 0.0)), "q0[0]");
        assert_eq!(f(stop_trajectory(&[0.0], &[0.0], 0.0, 0.0)), "t_b");
        assert_eq!(f(stop_trajectory(&[0.0], &[0.0], 0.1, -1.0)), "dwell");
        assert_eq!(f(stop_trajectory(&[0.0], &[1e300], 1e-300, 0.0)), "t_b");
        let bad = JointState::new(vec![0.0], vec![], vec![0.0]);
        assert_eq!(f(stop_from_state(&bad, 0.1, 0.0)), "state.qd");
    }

    #[test]
    fn grid_and_limits() {
        let g = BrakingGrid::new(0.052, 0.068, 0.004).unwrap();
        assert_eq!(g.len(), 5);
        let t = g.times();
        for (a, b) in t.iter().zip([0.052, 0.056, 0.060, 0.064, 0.068]) {
            assert!((a - b).abs() < 1e-15);
        }
        assert!(*t.last().unwrap() <= 0.068);
        assert_eq!(g.time(5), None);
        assert_eq!(
            BrakingGrid::new(0.1, 0.1, 0.004).unwrap().times(),
            vec![0.1]
        );
        assert_eq!(
            BrakingGrid::new(0.0, 0.1, 0.004).unwrap_err().field(),
            "t_min"
        );
        assert_eq!(
            BrakingGrid::new(0.2, 0.1, 0.004).unwrap_err().field(),
            "t_max"
        );
        assert_eq!(BrakingGrid::new(0.1, 0.2, 0.0).unwrap_err().field(), "step");
        assert_eq!(
            BrakingGrid::new(0.1, 1e6, 1e-3).unwrap_err().field(),
            "step"
        );

        // |qd| = 1.5 rad/s, limit 25 rad/s² → t_b ≥ 0.06 s.
        let qd = [1.5, -0.3];
        let lim = [25.0, 100.0];
        let tmin = min_braking_time(&qd, &lim).unwrap();
        assert!((0.06..0.06 + 1e-15).contains(&tmin));
        assert!(qd[0].abs() / tmin <= lim[0]);
        let f = g.feasible_times(&qd, Some(&lim)).unwrap();
        assert_eq!(f.len(), 2);
        assert!(f.iter().all(|&t| t >= tmin));
        for &t in &f {
            for (v, a) in braking_deceleration(&qd, t).unwrap().iter().zip(lim) {
                assert!(v.abs() <= a);
            }
        }
        assert_eq!(g.feasible_times(&qd, None).unwrap().len(), 5);
        assert!(
            g.feasible_times(&[100.0, 0.0], Some(&lim))
                .unwrap()
                .is_empty()
        );
        assert_eq!(
            min_braking_time(&qd, &[1.0, 0.0]).unwrap_err().field(),
            "max_decel[1]"
        );
        assert_eq!(
            min_braking_time(&qd, &[1.0]).unwrap_err().field(),
            "max_decel"
        );
        assert_eq!(min_braking_time(&[0.0, 0.0], &lim).unwrap(), 0.0);
        assert_eq!(min_braking_time(&qd, &[f64::INFINITY; 2]).unwrap(), 0.0);
    }
}
