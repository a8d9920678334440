//! The watchdog (`docs/design.md` §6, faults): a cell whose safety layer
//! stops answering lets the robot finish its verified stop, then removes
//! drive power with the brakes engaged (a category 1 stop) once the robot is
//! at rest after [`WATCHDOG_CYCLES`] cycles without an answer; power returns
//! with the answers.

/// Major cycles without an answer after which a robot at rest is braked and
/// its drive powered off (a category 1 stop).
pub const WATCHDOG_CYCLES: usize = 3;

/// What the watchdog does to the brakes after a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Brakes {
    /// Leave them as they are.
    Keep,
    /// An answer came: release them (power returns).
    Release,
    /// Engage them and power off: a category 1 stop.
    Engage,
}

/// Cycles since the last answer.
#[derive(Clone, Debug, Default)]
pub(super) struct Watchdog {
    /// Major cycles in a row that asked and got no answer in time.
    pub(super) unanswered: usize,
}

impl Watchdog {
    /// After a cycle that `asked` (or not: braking) and whose answer
    /// `failed` (late, an error, the stream down), with the brakes `braked`
    /// and the robot `resting` (its verified path ends at rest and the plant
    /// is stationary): what to do with the brakes.
    pub(super) fn after_cycle(
        &mut self,
        asked: bool,
        failed: bool,
        braked: bool,
        resting: bool,
    ) -> Brakes {
        let mut action = Brakes::Keep;
        let mut braked = braked;
        if asked && failed {
            self.unanswered += 1;
        } else if asked {
            self.unanswered = 0;
            braked = false;
            action = Brakes::Release;
        }
        if !braked && self.unanswered >= WATCHDOG_CYCLES && resting {
            action = Brakes::Engage;
        }
        action
    }
}
