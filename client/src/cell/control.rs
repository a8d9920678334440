//! The cell controller's state and its plan of a major cycle (paper Sec. V-A;
//! steps 1–3 of the loop in `mod.rs`): the last verified path, from which the
//! committed motion `[t_k, t_k + Δ]` is cut ([`split`]); the master, replanned
//! from rest towards the goal; where the committed motion ends on it; and the
//! proposals from there. Asking is in `ask.rs`, switching in `switch.rs`, the
//! watchdog in `watchdog.rs`.

use reachguard::trajectory::{JointState, PathState, Piece, Trajectory, TrajectoryError};
use reachguard::verify::Human;

use super::error::CellError;
use super::physics::Measured;
use super::report::TrajectoryReport;
use super::trajectory::Inputs;
use super::watchdog::Watchdog;
use crate::planner::{
    Master, Proposal, SpeedLimits, at_rest, candidates, quintic_peaks, replan_duration,
};

/// The shortest replanned master, s.
const REPLAN_MIN: f64 = 0.3;

/// A verified path and the absolute time it starts at.
#[derive(Clone, Debug)]
pub(super) struct VerifiedPath {
    /// The path (committed motion, candidate, its stop).
    pub(super) path: Trajectory,
    /// Its start, s.
    pub(super) start: f64,
}

/// The cell controller's state between major cycles.
pub(super) struct Controller {
    /// The last verified path: the drive executes it until a switch.
    pub(super) verified: VerifiedPath,
    /// The master trajectory to the goal (`None` until the first plan).
    pub(super) master: Option<Master>,
    /// Where the committed motion ends on the master (`None`: off it).
    pub(super) at: Option<PathState>,
    /// The original master's fastest joint: peak speed and acceleration.
    pub(super) peaks: (f64, f64),
    /// How fast the path speed may change.
    pub(super) speeds: SpeedLimits,
    /// Major cycles without an answer, and the category 1 stop.
    pub(super) watchdog: Watchdog,
}

/// One major cycle's plan: the committed motion, the request's inputs and
/// the proposals.
pub(super) struct CyclePlan {
    /// The committed motion `[t_k, t_k + Δ]`, as handed to the drive.
    pub(super) committed: Trajectory,
    /// Its end state.
    pub(super) end: JointState,
    /// The drive's measurement at `t_k`.
    pub(super) measured: Measured,
    /// The human as the curtains report it.
    pub(super) human: Human,
    /// Each curtain's time since its interruption, s.
    pub(super) since: Vec<Option<f64>>,
    /// Off the path and still braking: nothing is asked.
    pub(super) braking: bool,
    /// The candidates, in preference order.
    pub(super) proposals: Vec<Proposal>,
}

impl Controller {
    /// At the start, off any master, the drive holding `verified` (from time
    /// 0).
    pub(super) fn new(inputs: Inputs<'_>, verified: Trajectory) -> Self {
        let Inputs { setup, spec } = inputs;
        Controller {
            verified: VerifiedPath {
                path: verified,
                start: 0.0,
            },
            master: None,
            at: None,
            peaks: quintic_peaks(&spec.start, &spec.goal, spec.duration),
            speeds: SpeedLimits {
                min_speed: setup.run.min_speed,
                restore_step: setup.run.restore_step,
            },
            watchdog: Watchdog::default(),
        }
    }

    /// Step 1: cuts the committed motion `[t_k, t_k + cycle]` from the last
    /// verified path, which from now on starts at `t_k`; returns it.
    pub(super) fn commit(&mut self, t_k: f64, cycle: f64) -> Result<Trajectory, CellError> {
        let v = &self.verified;
        let (committed, rest) = split(&v.path, t_k - v.start, cycle)?;
        self.verified = VerifiedPath {
            path: committed.clone().then(rest),
            start: t_k,
        };
        Ok(committed)
    }

    /// Step 3a: at rest off the path, a master from the committed `end` to
    /// the goal (unless the current one already starts there), followed
    /// from its start.
    pub(super) fn replan_at_rest(
        &mut self,
        inputs: Inputs<'_>,
        end: &JointState,
        report: &mut TrajectoryReport,
    ) -> Result<(), CellError> {
        let spec = inputs.spec;
        if self.at.is_some() || !at_rest(end) {
            return Ok(());
        }
        let far = end
            .q
            .iter()
            .zip(&spec.goal)
            .any(|(a, b)| (a - b).abs() > 1e-9);
        // a master from here, unless the current one already starts here
        // (waiting at rest for the person to leave)
        let same = self.master.as_ref().is_some_and(|m| m.start == end.q);
        if far && !same {
            let duration = if self.master.is_none() {
                spec.duration
            } else {
                report.replans += 1;
                let (v, a) = self.peaks;
                replan_duration(&end.q, &spec.goal, v, a, REPLAN_MIN)
            };
            self.master = Some(Master::new(&end.q, &spec.goal, duration)?);
        }
        if far {
            self.at = Some(PathState::nominal(0.0));
        }
        Ok(())
    }

    /// Off the path and still braking: the verified path already ends
    /// stationary and stays proven, so there is nothing to ask (a fresh stop
    /// every cycle would only brake ever more gently).
    pub(super) fn braking(&self, end: &JointState) -> bool {
        self.at.is_none() && !at_rest(end)
    }

    /// Step 3b: the proposals from the committed `end` (none while
    /// `braking`); without a master, a stop only.
    pub(super) fn proposals(
        &self,
        inputs: Inputs<'_>,
        end: &JointState,
        braking: bool,
    ) -> Result<Vec<Proposal>, CellError> {
        let run = inputs.setup.run;
        Ok(match (&self.master, braking) {
            (_, true) => Vec::new(),
            (Some(m), false) => candidates(m, self.at, &run.candidates, run.cycle, self.speeds)?,
            (None, false) => candidates(
                &Master::new(&end.q, &inputs.spec.goal, 1.0)?,
                None,
                &run.candidates,
                run.cycle,
                self.speeds,
            )?,
        })
    }
}

/// Cuts `[off, off + len]` from `path` (s), extending a path that ends
/// stationary with a still piece; returns the cut and the rest after it.
pub(super) fn split(
    path: &Trajectory,
    off: f64,
    len: f64,
) -> Result<(Trajectory, Trajectory), TrajectoryError> {
    let total = path.total_duration();
    let mut p = path.clone();
    if off + len + 1.0 > total {
        let end = path.end_state()?;
        p = p.then(Trajectory::single(Piece::constant(
            off + len + 5.0 - total,
            &end.q,
        )?));
    }
    let total = p.total_duration();
    Ok((p.slice(off, off + len)?, p.slice(off + len, total)?))
}
