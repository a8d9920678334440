//! Reduce and restore speed: time scalings of the master path (paper Sec. V-A,
//! "the speed is reduced but the spatial path of the master trajectory is
//! preserved"; Sec. VII, candidates *reduce speed* and *restore original speed*).
//!
//! The master trajectory `q_m(s)` is a [`Trajectory`] whose time argument is the
//! **path parameter** `s` (s of nominal time). A scaled motion follows
//! `q(t) = q_m(s(t))` with path speed `σ = ds/dt` (1 = nominal) and path
//! acceleration `σ̇` (1/s), so
//!
//! ```text
//! qd  = q_m'(s) σ,     qdd = q_m''(s) σ² + q_m'(s) σ̇.
//! ```
//!
//! [`retime`] makes one piece of duration `Δ` (a major cycle) from the path
//! state `(s0, σ0, σ̇0)` to `(s1, σ1, σ̇1)`. The path speed is meant to follow
//! the cubic Hermite profile from `(σ0, σ̇0)` to `(σ1, σ̇1)` over `Δ`, whose
//! integral fixes the end of the piece on the path (see [`smooth_end_parameter`]):
//!
//! ```text
//! s1 = s0 + Δ (σ0 + σ1)/2 + Δ² (σ̇0 − σ̇1)/12       (= s0 + Δ(σ0+σ1)/2 when σ̇ = 0)
//! ```
//!
//! **What is exact and what is not.** The exact composition `q_m(s(t))` is not
//! a polynomial of degree ≤ 7 in general (a quintic of a quartic `s(t)` has
//! degree 20), so the cycle is the Hermite quintic per joint that matches
//! `q, qd, qdd` of the composition at both knots. Hence: it joins the current
//! desired state C² at its start (same formula, same master evaluation), ends
//! *exactly* on the master path at `s1` with velocity `q_m'(s1) σ1` and
//! acceleration `q_m''(s1) σ1² + q_m'(s1) σ̇1`, and leaves the spatial path
//! only between the knots. Measured by the test `path_deviation_is_tiny`
//! (PUMA 560 masters within ±π/2 rad/s, Δ = 80 and 100 ms, reduce 1 → 0.5 and
//! restore 0.5 → 1, Euclidean joint-space distances):
//!
//! | master | segments | max `|q(t) − q_m(s(t))|` | max distance to the spatial path |
//! |---|---|---|---|
//! | rest-to-rest quintic (a straight segment) | 1 | 2.9e-5 rad | 1.1e-6 rad |
//! | curved (two quintics through a via point) | 1 | 6.0e-5 rad | 2.5e-5 rad |
//! | curved | 2 | 1.1e-6 rad | 3.5e-7 rad |
//! | curved | 4 | 2.3e-8 rad | 8.2e-9 rad |
//!
//! On the paper's synchronised rest-to-rest masters the path is a straight
//! segment and all Hermite data lie along it, so the cycle stays on the line;
//! the 1.1e-6 rad is a slight backward creep past the rest start when
//! restoring speed from `s0 = 0`. Most of the first column is timing along the
//! path, not distance from it. `retime(…, segments)` cuts the cycle into
//! `segments` Hermite quintics at knots on the profile (still C², on the path
//! at every knot); the deviation falls like `segments⁻⁶` on smooth stretches
//! of the master, more slowly across a master's own piece joins (jerk jumps).
//! Even one segment is far below the tracking error the verifier accounts
//! for; the verifier checks the cycle actually sent, never the path.
//!
//! After the scaled piece, [`master_tail`] gives the rest of the master from
//! `s1` at constant speed `σ1` (time-shifted and time-scaled, the exact spatial
//! path), so a client can keep following; it joins the piece C² when `σ̇1 = 0`.

use serde::{Deserialize, Serialize};

use super::error::{TrajectoryError, finite, positive_duration};
use super::piecewise::Trajectory;
use super::quintic::quintic_piece;
use super::state::JointState;

/// Where a motion is on the master path and how fast it moves along it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathState {
    /// Path parameter `s` (s of the master's nominal time).
    pub s: f64,
    /// Path speed `σ = ds/dt` (dimensionless; 1 = the master's own speed).
    pub speed: f64,
    /// Path acceleration `σ̇ = d²s/dt²` (1/s).
    pub accel: f64,
}

impl PathState {
    /// Following the master at nominal speed at `s` (s): `σ = 1`, `σ̇ = 0`.
    pub fn nominal(s: f64) -> Self {
        PathState {
            s,
            speed: 1.0,
            accel: 0.0,
        }
    }

    /// The desired joint state of this path state: `q_m(s)` (rad),
    /// `q_m'(s) σ` (rad/s), `q_m''(s) σ² + q_m'(s) σ̇` (rad/s²).
    pub fn joint_state(&self, master: &Trajectory) -> Result<JointState, TrajectoryError> {
        finite(self.speed, || "speed".into())?;
        finite(self.accel, || "accel".into())?;
        let m = master.state_at(self.s).map_err(|e| rename_t(e, "s"))?;
        let (sig, acc) = (self.speed, self.accel);
        Ok(JointState {
            qd: m.qd.iter().map(|v| v * sig).collect(),
            qdd: m
                .qdd
                .iter()
                .zip(&m.qd)
                .map(|(a, v)| a * sig * sig + v * acc)
                .collect(),
            q: m.q,
        })
    }
}

/// A time-scaled major cycle and the path state it ends in.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// The major cycle of duration `Δ` (s): one piece, or `segments` pieces
    /// of `Δ/segments` (see [`retime`]).
    pub trajectory: Trajectory,
    /// The path state at its end (on the master path).
    pub end: PathState,
}

/// The path parameter (s) reached after `delta` (s) when the path speed
/// follows the cubic Hermite profile from `(from.speed, from.accel)` to
/// `(speed1, accel1)`: `s0 + Δ(σ0 + σ1)/2 + Δ²(σ̇0 − σ̇1)/12`.
pub fn smooth_end_parameter(from: PathState, speed1: f64, accel1: f64, delta: f64) -> f64 {
    from.s + delta * (from.speed + speed1) / 2.0 + delta * delta * (from.accel - accel1) / 12.0
}

/// The path state at time `t ∈ [0, Δ]` (s) of the smooth path-speed profile
/// from `from` to `(speed1, accel1)` over `delta` (s): the path speed `σ(t)`
/// is the cubic Hermite interpolant of `(σ0, σ̇0)` at 0 and `(σ1, σ̇1)` at `Δ`,
/// and `s(t) = s0 + ∫σ`. At `t = Δ` the parameter is [`smooth_end_parameter`].
pub fn path_profile(from: PathState, speed1: f64, accel1: f64, delta: f64, t: f64) -> PathState {
    let x = t / delta;
    let (x2, x3) = (x * x, x * x * x);
    let x4 = x2 * x2;
    let (sg0, sg1) = (from.speed, speed1);
    let (m0, m1) = (from.accel * delta, accel1 * delta); // slopes in x
    // σ = h00 σ0 + h10 m0 + h01 σ1 + h11 m1 (cubic Hermite basis in x = t/Δ).
    let speed = (2.0 * x3 - 3.0 * x2 + 1.0) * sg0
        + (x3 - 2.0 * x2 + x) * m0
        + (3.0 * x2 - 2.0 * x3) * sg1
        + (x3 - x2) * m1;
    // σ̇ = dσ/dt = (1/Δ) dσ/dx.
    let accel = ((6.0 * x2 - 6.0 * x) * sg0
        + (3.0 * x2 - 4.0 * x + 1.0) * m0
        + (6.0 * x - 6.0 * x2) * sg1
        + (3.0 * x2 - 2.0 * x) * m1)
        / delta;
    // s = s0 + Δ ∫₀ˣ σ dx.
    let s = from.s
        + delta
            * ((x - x3 + 0.5 * x4) * sg0
                + (0.5 * x2 - 2.0 * x3 / 3.0 + 0.25 * x4) * m0
                + (x3 - 0.5 * x4) * sg1
                + (0.25 * x4 - x3 / 3.0) * m1);
    PathState { s, speed, accel }
}

/// One piece of `delta` (s) from the desired state `start` to the master path
/// at `s1` (s) with path speed `speed1` and path acceleration `accel1` (1/s): a
/// Hermite quintic per joint, C² at both ends.
pub fn retime_from_state(
    start: &JointState,
    master: &Trajectory,
    s1: f64,
    speed1: f64,
    accel1: f64,
    delta: f64,
) -> Result<Trajectory, TrajectoryError> {
    positive_duration(delta, "delta")?;
    master
        .validate(master.joints())
        .map_err(|e| e.prefixed("master"))?;
    start.validate(master.joints(), "start")?;
    let end = PathState {
        s: s1,
        speed: speed1,
        accel: accel1,
    }
    .joint_state(master)
    .map_err(|e| rename_field(e, "s", "s1"))?;
    Ok(Trajectory::single(quintic_piece(start, &end, delta)?))
}

/// One major cycle `delta` (s) along the master path from `from` to path speed
/// `speed1` (≥ 0) and path acceleration `accel1` (1/s), ending at
/// `s1 = smooth_end_parameter(from, speed1, accel1, delta)`.
///
/// `segments ≥ 1` splits the cycle into that many equal pieces, each the
/// Hermite quintic between the states of the smooth profile
/// ([`path_profile`]) at its ends: the result is C² throughout, lies on the
/// master path at every knot, and its deviation from the path between knots
/// shrinks like `segments⁻⁶`. `segments = 1` is a single Hermite quintic.
///
/// Errors: `master.*` (invalid master), `delta`, `segments` (0 or above
/// 1000), `from.s` (outside the master), `from.speed` / `speed1` (negative or
/// not finite), `from.accel` / `accel1` (not finite), `s1` (a knot beyond the
/// master's end or before `from.s`).
pub fn retime(
    master: &Trajectory,
    from: PathState,
    speed1: f64,
    accel1: f64,
    delta: f64,
    segments: usize,
) -> Result<Retimed, TrajectoryError> {
    positive_duration(delta, "delta")?;
    if !(1..=1000).contains(&segments) {
        return Err(TrajectoryError::OutOfRange {
            field: "segments".into(),
            value: segments as f64,
            lo: 1.0,
            hi: 1000.0,
        });
    }
    master
        .validate(master.joints())
        .map_err(|e| e.prefixed("master"))?;
    let end_s = master.total_duration();
    in_range(from.s, 0.0, end_s, "from.s")?;
    in_range(from.speed, 0.0, f64::MAX, "from.speed")?;
    finite(from.accel, || "from.accel".into())?;
    in_range(speed1, 0.0, f64::MAX, "speed1")?;
    finite(accel1, || "accel1".into())?;
    let end = PathState {
        s: smooth_end_parameter(from, speed1, accel1, delta),
        speed: speed1,
        accel: accel1,
    };
    in_range(end.s, from.s, end_s, "s1")?;
    let mut knot = from
        .joint_state(master)
        .map_err(|e| rename_field(e, "s", "from.s"))?;
    let h = delta / segments as f64;
    let mut pieces = Vec::with_capacity(segments);
    for i in 1..=segments {
        let ps = if i == segments {
            end
        } else {
            path_profile(from, speed1, accel1, delta, i as f64 * h)
        };
        in_range(ps.s, 0.0, end_s, "s1")?;
        let next = ps
            .joint_state(master)
            .map_err(|e| rename_field(e, "s", "s1"))?;
        pieces.push(quintic_piece(&knot, &next, h)?);
        knot = next;
    }
    Ok(Retimed {
        trajectory: Trajectory::new(pieces),
        end,
    })
}

/// Reduce speed: one major cycle `delta` (s) from `from` to the path speed
/// `speed1` (e.g. 0.5), ending with zero path acceleration so that
/// [`master_tail`] at `speed1` continues it C². See [`retime`].
pub fn reduce_speed(
    master: &Trajectory,
    from: PathState,
    speed1: f64,
    delta: f64,
) -> Result<Retimed, TrajectoryError> {
    retime(master, from, speed1, 0.0, delta, 1)
}

/// Restore speed: one major cycle `delta` (s) from `from` back to the nominal
/// path speed 1 with zero path acceleration; continue with
/// `master_tail(master, end.s, 1.0)`. See [`retime`].
pub fn restore_speed(
    master: &Trajectory,
    from: PathState,
    delta: f64,
) -> Result<Retimed, TrajectoryError> {
    retime(master, from, 1.0, 0.0, delta, 1)
}

/// The master from path parameter `s1` (s) to its end, traversed at the
/// constant path speed `speed` (> 0): `q(t) = q_m(s1 + speed·t)` — the exact
/// spatial path, time-shifted (and time-scaled when `speed ≠ 1`). Errors name
/// `s1` (outside `[0, end)`) or `speed`.
pub fn master_tail(
    master: &Trajectory,
    s1: f64,
    speed: f64,
) -> Result<Trajectory, TrajectoryError> {
    master
        .validate(master.joints())
        .map_err(|e| e.prefixed("master"))?;
    in_range(speed, f64::MIN_POSITIVE, f64::MAX, "speed")?;
    let end = master.total_duration();
    in_range(s1, 0.0, end, "s1")?;
    let tail = master
        .slice(s1, end)
        .map_err(|e| rename_field(e, "ta", "s1"))?;
    if speed == 1.0 {
        Ok(tail)
    } else {
        tail.time_scaled(speed)
            .map_err(|e| rename_field(e, "sigma", "speed"))
    }
}

fn in_range(value: f64, lo: f64, hi: f64, field: &str) -> Result<f64, TrajectoryError> {
    if value.is_finite() && lo <= value && value <= hi {
        Ok(value)
    } else {
        Err(TrajectoryError::OutOfRange {
            field: field.to_string(),
            value,
            lo,
            hi,
        })
    }
}

/// Renames a time error of the master (`t`) to a path-parameter field.
fn rename_t(e: TrajectoryError, to: &str) -> TrajectoryError {
    rename_field(e, "t", to)
}

/// `e` with its field replaced by `to` when it is exactly `from`; other
/// errors (inside the master) are prefixed `master`.
fn rename_field(e: TrajectoryError, from: &str, to: &str) -> TrajectoryError {
    match e {
        TrajectoryError::OutOfRange {
            field,
            value,
            lo,
            hi,
        } if field == from => TrajectoryError::OutOfRange {
            field: to.to_string(),
            value,
            lo,
            hi,
        },
        other if other.field().starts_with("pieces") => other.prefixed("master"),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::super::quintic::rest_to_rest;
    use super::*;
    use crate::trajectory::ContinuityTolerance;

    fn master() -> Trajectory {
        rest_to_rest(
            &[0.0, -0.5, 0.3, 0.0, 1.0, -1.0],
            &[1.5, 0.7, -1.2, 2.0, -0.5, 1.0],
            3.0,
        )
        .unwrap()
    }

    #[test]
    fn reduce_joins_c2_and_lands_on_the_path() {
        let m = master();
        let from = PathState::nominal(1.0);
        let r = reduce_speed(&m, from, 0.5, 0.1).unwrap();
        assert_eq!(r.end.s, 1.0 + 0.1 * 0.75);
        let start = from.joint_state(&m).unwrap();
        let got = r.trajectory.start_state().unwrap();
        // Start: C² with the current desired state.
        for j in 0..6 {
            assert!((got.q[j] - start.q[j]).abs() < 1e-15);
            assert!((got.qd[j] - start.qd[j]).abs() < 1e-15);
            assert!((got.qdd[j] - start.qdd[j]).abs() < 1e-12, "{got:?}");
        }
        // End: on the master at s1 with velocity q_m' σ1 and acceleration q_m'' σ1².
        let end = r.trajectory.end_state().unwrap();
        let want = r.end.joint_state(&m).unwrap();
        let mq = m.state_at(r.end.s).unwrap();
        for j in 0..6 {
            assert!((end.q[j] - mq.q[j]).abs() < 1e-12);
            assert!((end.qd[j] - 0.5 * mq.qd[j]).abs() < 1e-11);
            assert!((end.qdd[j] - want.qdd[j]).abs() < 1e-9);
        }
        // The tail at the reduced speed continues it C².
        let tail = master_tail(&m, r.end.s, 0.5).unwrap();
        assert!(
            r.trajectory
                .check_continuity(&tail, &ContinuityTolerance::default())
                .is_ok()
        );
        assert!((tail.total_duration() - (3.0 - r.end.s) / 0.5).abs() < 1e-12);
    }

    #[test]
    fn restore_then_tail() {
        let m = master();
        let from = PathState {
            s: 1.2,
            speed: 0.5,
            accel: 0.0,
        };
        let r = restore_speed(&m, from, 0.08).unwrap();
        assert!((r.end.s - (1.2 + 0.08 * 0.75)).abs() < 1e-15);
        let tail = master_tail(&m, r.end.s, 1.0).unwrap();
        assert!(
            r.trajectory
                .check_continuity(&tail, &ContinuityTolerance::default())
                .is_ok()
        );
        let e = tail.end_state().unwrap();
        let me = m.end_state().unwrap();
        for j in 0..6 {
            assert!((e.q[j] - me.q[j]).abs() < 1e-12);
        }
    }

    #[test]
    fn errors_name_fields() {
        let m = master();
        let f = |r: Result<Retimed, TrajectoryError>| r.unwrap_err().field().to_string();
        assert_eq!(
            f(reduce_speed(&m, PathState::nominal(-1.0), 0.5, 0.1)),
            "from.s"
        );
        assert_eq!(
            f(reduce_speed(&m, PathState::nominal(2.95), 0.5, 0.1)),
            "s1"
        );
        assert_eq!(
            f(reduce_speed(&m, PathState::nominal(1.0), -0.5, 0.1)),
            "speed1"
        );
        assert_eq!(
            f(reduce_speed(&m, PathState::nominal(1.0), 0.5, 0.0)),
            "delta"
        );
        assert_eq!(
            f(retime(&m, PathState::nominal(1.0), 0.5, f64::NAN, 0.1, 1)),
            "accel1"
        );
        assert_eq!(
            f(reduce_speed(
                &Trajectory::default(),
                PathState::nominal(0.0),
                0.5,
                0.1
            )),
            "master.pieces"
        );
        assert_eq!(master_tail(&m, 3.0, 1.0).unwrap_err().field(), "s1");
        assert_eq!(master_tail(&m, 1.0, 0.0).unwrap_err().field(), "speed");
        let start = JointState::at_rest(&[0.0; 6]);
        assert_eq!(
            retime_from_state(&start, &m, 4.0, 1.0, 0.0, 0.1)
                .unwrap_err()
                .field(),
            "s1"
        );
        let t = retime_from_state(&start, &m, 0.5, 1.0, 0.0, 0.1).unwrap();
        assert_eq!(t.start_state().unwrap().q, vec![0.0; 6]);
    }
}
