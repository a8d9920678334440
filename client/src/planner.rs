//! The cell controller's planner (paper Sec. V-A): the master trajectory, a
//! rest-to-rest quintic to the goal (replanned from rest whenever a stop has
//! left the path), and the candidates of one major cycle from the end of the
//! committed motion — *follow* (keep the path speed), *restore* (back to the
//! master's speed), *reduce* (slower along the same spatial path) and
//! *stop* (the verifier plans the category-2 stop).

use reachguard::trajectory::{
    JointState, PathState, Piece, Trajectory, TrajectoryError, rest_to_rest, retime,
};

use crate::scenario::CandidateKind;

/// How long the master is extended by a still piece at its goal, s (so path
/// queries near the end never run off it).
const STILL_TAIL: f64 = 30.0;

/// A master trajectory with a still tail at its goal.
#[derive(Clone, Debug)]
pub struct Master {
    path: Trajectory,
    /// Where it starts (at rest), rad.
    pub start: Vec<f64>,
    /// The path parameter at which the goal is reached, s.
    pub end: f64,
}

impl Master {
    /// The rest-to-rest quintic from `from` to `goal` (rad) over `duration`
    /// (s), with a still tail.
    pub fn new(from: &[f64], goal: &[f64], duration: f64) -> Result<Master, TrajectoryError> {
        let q = rest_to_rest(from, goal, duration)?;
        let tail = Trajectory::single(Piece::constant(STILL_TAIL, goal)?);
        Ok(Master {
            path: q.then(tail),
            start: from.to_vec(),
            end: duration,
        })
    }

    /// The master path (quintic, then still).
    pub fn path(&self) -> &Trajectory {
        &self.path
    }
}

/// A candidate the planner proposes.
#[derive(Clone, Debug)]
pub struct Proposal {
    /// The name sent to the verifier (`follow`, `restore`, `reduce 0.5`,
    /// `stop`).
    pub name: String,
    /// Its kind.
    pub kind: CandidateKind,
    /// The motion for one major cycle (`None` for a stop).
    pub trajectory: Option<Trajectory>,
    /// The path state at its end (`None` for a stop).
    pub end: Option<PathState>,
}

/// How fast the path speed may change.
#[derive(Clone, Copy, Debug)]
pub struct SpeedLimits {
    /// Slowest path speed a reduce may go to.
    pub min_speed: f64,
    /// Largest rise of the path speed by one restore (`None`: back to 1).
    pub restore_step: Option<f64>,
}

/// The candidates, in preference order, for a cycle of `cycle` (s) whose
/// committed motion ends on the master at `at` (or off it: only `stop`).
/// Kinds that do not apply are left out: `restore` at full speed, `reduce`
/// at or below the slowest speed, and anything but `stop` off the path.
pub fn candidates(
    master: &Master,
    at: Option<PathState>,
    kinds: &[CandidateKind],
    cycle: f64,
    speeds: SpeedLimits,
) -> Result<Vec<Proposal>, TrajectoryError> {
    let SpeedLimits {
        min_speed,
        restore_step,
    } = speeds;
    let mut out = Vec::new();
    for &kind in kinds {
        let moving =
            |name: String, speed: f64, from: PathState| -> Result<Proposal, TrajectoryError> {
                let (trajectory, end) = along(master, from, speed, cycle)?;
                Ok(Proposal {
                    name,
                    kind,
                    trajectory: Some(trajectory),
                    end: Some(end),
                })
            };
        match (kind, at) {
            (CandidateKind::Stop, _) => out.push(Proposal {
                name: "stop".into(),
                kind,
                trajectory: None,
                end: None,
            }),
            (_, None) => {}
            (CandidateKind::Follow, Some(p)) => out.push(moving("follow".into(), p.speed, p)?),
            (CandidateKind::Restore, Some(p)) => {
                if p.speed < 1.0 {
                    let speed = restore_step.map_or(1.0, |d| (p.speed + d).min(1.0));
                    out.push(moving("restore".into(), speed, p)?);
                }
            }
            (CandidateKind::Reduce { factor }, Some(p)) => {
                if p.speed > min_speed * (1.0 + 1e-9) {
                    let speed = (p.speed * factor).max(min_speed);
                    out.push(moving(format!("reduce {factor}"), speed, p)?);
                }
            }
        }
    }
    Ok(out)
}

/// One cycle along the master from `from` to path speed `speed`: at constant
/// speed the exact master (time-scaled); otherwise the path speed ramps
/// linearly from `σ0` to `σ1` (constant path acceleration `(σ1 − σ0)/Δ`, the
/// Hermite retiming of `reachguard::trajectory::retime` with equal end
/// slopes). Either way the cycle starts at the path state's position and
/// velocity, and its acceleration may jump there (by `q_m'(s) Δσ̇`): a
/// linear ramp keeps the jerk small, where a profile that starts and ends
/// with `σ̇ = 0` within one short cycle would need `σ̈ ≈ 6 Δσ / Δ²`, a jerk the
/// sampled drive's deviation bound grows with.
fn along(
    master: &Master,
    from: PathState,
    speed: f64,
    cycle: f64,
) -> Result<(Trajectory, PathState), TrajectoryError> {
    if speed == from.speed {
        let s1 = from.s + speed * cycle;
        let piece = master.path.slice(from.s, s1)?;
        let trajectory = if speed == 1.0 {
            piece
        } else {
            piece.time_scaled(speed)?
        };
        return Ok((
            trajectory,
            PathState {
                s: s1,
                speed,
                accel: 0.0,
            },
        ));
    }
    let slope = (speed - from.speed) / cycle;
    let start = PathState {
        accel: slope,
        ..from
    };
    let r = retime(&master.path, start, speed, slope, cycle, 1)?;
    Ok((r.trajectory, r.end))
}

/// Whether a desired state is at rest (velocity and acceleration zero).
pub fn at_rest(s: &JointState) -> bool {
    s.qd.iter().chain(&s.qdd).all(|x| x.abs() <= 1e-12)
}

/// The duration (s) of a replanned rest-to-rest master from `from` to `goal`
/// (rad) that moves no faster than the original: its fastest joint peaks
/// at most at `peak_speed` (rad/s; the quintic's peak is `1.875 Δq / T`) and
/// `peak_accel` (rad/s²; `(10/√3) Δq / T²`), and it lasts at least `min` (s).
pub fn replan_duration(
    from: &[f64],
    goal: &[f64],
    peak_speed: f64,
    peak_accel: f64,
    min: f64,
) -> f64 {
    let dq = from
        .iter()
        .zip(goal)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let by_speed = 1.875 * dq / peak_speed;
    let by_accel = (10.0 / 3f64.sqrt() * dq / peak_accel).sqrt();
    by_speed.max(by_accel).max(min)
}

/// The peak speed (rad/s) and acceleration (rad/s²) of the fastest joint of
/// the rest-to-rest quintic from `from` to `goal` over `duration` (s).
pub fn quintic_peaks(from: &[f64], goal: &[f64], duration: f64) -> (f64, f64) {
    let dq = from
        .iter()
        .zip(goal)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (
        1.875 * dq / duration,
        10.0 / 3f64.sqrt() * dq / (duration * duration),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn master() -> Master {
        Master::new(&[0.0; 6], &[0.5, -0.3, 0.2, 0.1, 0.0, 0.4], 2.0).unwrap()
    }

    const LIMITS: SpeedLimits = SpeedLimits {
        min_speed: 0.2,
        restore_step: None,
    };

    const KINDS: [CandidateKind; 4] = [
        CandidateKind::Restore,
        CandidateKind::Follow,
        CandidateKind::Reduce { factor: 0.5 },
        CandidateKind::Stop,
    ];

    #[test]
    fn candidates_join_the_committed_end_and_stay_on_the_path() {
        let m = master();
        let p = PathState {
            s: 0.6,
            speed: 0.5,
            accel: 0.0,
        };
        let start = p.joint_state(m.path()).unwrap();
        let c = candidates(&m, Some(p), &KINDS, 0.1, LIMITS).unwrap();
        let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["restore", "follow", "reduce 0.5", "stop"]);
        for cand in &c[..3] {
            let t = cand.trajectory.as_ref().unwrap();
            assert!((t.total_duration() - 0.1).abs() < 1e-12);
            let s0 = t.start_state().unwrap();
            for j in 0..6 {
                assert!((s0.q[j] - start.q[j]).abs() < 1e-12, "{}", cand.name);
                assert!((s0.qd[j] - start.qd[j]).abs() < 1e-12, "{}", cand.name);
            }
            // the end lies on the master at the end path state
            let end = cand.end.unwrap();
            let on = end.joint_state(m.path()).unwrap();
            let e = t.end_state().unwrap();
            for j in 0..6 {
                assert!((e.q[j] - on.q[j]).abs() < 1e-9, "{}", cand.name);
            }
        }
        assert_eq!(c[0].end.unwrap().speed, 1.0);
        assert_eq!(c[2].end.unwrap().speed, 0.25);
    }

    #[test]
    fn full_speed_has_no_restore_slow_has_no_reduce_and_off_the_path_only_stop() {
        let m = master();
        let full = candidates(&m, Some(PathState::nominal(0.3)), &KINDS, 0.1, LIMITS).unwrap();
        assert!(full.iter().all(|c| c.name != "restore"));
        let slow = PathState {
            s: 0.3,
            speed: 0.2,
            accel: 0.0,
        };
        let slow = candidates(&m, Some(slow), &KINDS, 0.1, LIMITS).unwrap();
        assert!(slow.iter().all(|c| !c.name.starts_with("reduce")));
        let off = candidates(&m, None, &KINDS, 0.1, LIMITS).unwrap();
        assert_eq!(off.len(), 1);
        assert!(off[0].trajectory.is_none());
    }

    #[test]
    fn following_past_the_goal_holds_the_goal() {
        let m = master();
        let c = candidates(
            &m,
            Some(PathState::nominal(1.95)),
            &[CandidateKind::Follow],
            0.1,
            LIMITS,
        )
        .unwrap();
        let e = c[0].trajectory.as_ref().unwrap().end_state().unwrap();
        assert!(at_rest(&e));
        assert!((e.q[0] - 0.5).abs() < 1e-12);
        let (v, a) = quintic_peaks(&[0.0; 6], &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0);
        assert!(
            (replan_duration(&[0.0; 6], &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0], v, a, 0.2) - 1.0).abs()
                < 1e-12
        );
        // a short way left is planned no faster than the original accelerates
        let t = replan_duration(&[0.0; 6], &[0.01, 0.0, 0.0, 0.0, 0.0, 0.0], v, a, 0.05);
        assert!((t - (0.01f64 / 0.5).sqrt()).abs() < 1e-12, "{t}");
    }
}
