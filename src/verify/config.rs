//! Settings of the verifier (from the service configuration, the `[verifier]`
//! table of `config/reachguard.toml`) and their checks: the time grid of
//! `docs/maths.md` §2, the braking grid of §7, the human model's floors of §5.

use serde::{Deserialize, Serialize};

/// The braking-time grid of the stop search (paper Fig. 4); every field has
/// a default, so a configuration may set only some of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct BrakingConfig {
    /// Shortest braking time tried, s.
    pub t_min: f64,
    /// Longest braking time tried, s.
    pub t_max: f64,
    /// Grid step, s.
    pub step: f64,
}

impl Default for BrakingConfig {
    /// 0.02 s to 0.5 s in steps of 0.02 s.
    fn default() -> Self {
        BrakingConfig {
            t_min: 0.02,
            t_max: 0.5,
            step: 0.02,
        }
    }
}

/// Safety floors of the human model: a request's `human.v_max` and
/// `human.response_time` must be at least these (and default to them). The
/// floor of the state uncertainty is the robot file's `[state_uncertainty]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FloorConfig {
    /// Least human speed, m/s (ISO 13855: 2.0 for a hand or arm reaching
    /// through a curtain, 1.6 for a walking approach).
    pub v_max: f64,
    /// Least light-curtain plus relay response time, s.
    pub response_time: f64,
}

impl Default for FloorConfig {
    /// 2.0 m/s (the paper and ISO 13855's reaching speed) and 50 ms (the paper's curtain).
    fn default() -> Self {
        FloorConfig {
            v_max: 2.0,
            response_time: 0.05,
        }
    }
}

/// The least human speed floor accepted, m/s: ISO 13855's walking speed.
pub const MIN_V_MAX_FLOOR: f64 = 1.6;

/// Verifier settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VerifierConfig {
    /// Time step of the grid of the reachable sets, s: a whole multiple or
    /// divisor of the robot's `controller.sample_time` (the minor cycle).
    pub time_step: f64,
    /// Longest horizon checked after `t_k`; a stop not stationary by then is `no_stop`, s.
    pub max_horizon: f64,
    /// Braking-time grid.
    pub braking: BrakingConfig,
    /// `V_stationary`: the robot is stationary when `q̈_des = 0` and every
    /// joint speed is within this bound, rad/s.
    pub stationary_speed: f64,
    /// Most candidates per request.
    pub max_candidates: usize,
    /// Most trajectory pieces per trajectory.
    pub max_pieces: usize,
    /// The least conservative human model a request may ask for (a request
    /// may only be more conservative; absent values are these).
    pub floors: FloorConfig,
    /// Intervals checked together as one coarse box before refining (1 = off).
    pub window: usize,
    /// Allowed mismatch at trajectory joins (position rad, velocity rad/s;
    /// relative above 1); any mismatch is enclosed in the error sets. The
    /// acceleration may jump at a join.
    pub continuity_tolerance: f64,
}

/// A setting of [`VerifierConfig`] out of range: the key (relative to
/// `verifier`) and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ConfigError {
    /// The key, e.g. `braking.t_max`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl VerifierConfig {
    /// [`VerifierConfig::check`] and the settings that depend on the robot:
    /// the time step a whole multiple or divisor of `controller.sample_time`.
    pub fn check_for(&self, model: &crate::robot::RobotModel) -> Result<(), ConfigError> {
        self.check()?;
        let (dt, ts) = (self.time_step, model.controller.sample_time);
        if ts > 0.0 {
            let whole = |a: f64, b: f64| {
                let m = (a / b).round();
                m >= 1.0 && (m * b - a).abs() <= 1e-9 * a
            };
            if !(whole(ts, dt) || whole(dt, ts)) {
                return Err(ConfigError {
                    field: "time_step".into(),
                    message: format!(
                        "must be a whole multiple or divisor of the robot's controller.sample_time \
                         ({ts} s), got {dt}"
                    ),
                });
            }
        }
        Ok(())
    }

    /// Checks every setting (the one validation the configuration loader, the
    /// CLI and the verifier all call); errors name the key. In the order of
    /// the keys: the time grid, the sizes, the floors, the braking grid.
    pub fn check(&self) -> Result<(), ConfigError> {
        self.check_time_grid()?;
        self.check_sizes()?;
        self.floors.check()?;
        self.braking.check(self.max_horizon)
    }

    /// The time step, the horizon and the number of intervals between them.
    fn check_time_grid(&self) -> Result<(), ConfigError> {
        let c = self;
        if !(c.time_step.is_finite() && c.time_step > 0.0 && c.time_step <= 0.1) {
            return bad(
                "time_step",
                format!("must be in (0, 0.1] s, got {}", c.time_step),
            );
        }
        if !(c.max_horizon.is_finite() && c.max_horizon > c.time_step && c.max_horizon <= 60.0) {
            return bad(
                "max_horizon",
                format!("must be in (time_step, 60] s, got {}", c.max_horizon),
            );
        }
        let steps = (c.max_horizon / c.time_step).ceil();
        if steps > 100_000.0 {
            return bad(
                "time_step",
                format!("max_horizon / time_step must be at most 100000 intervals, got {steps}"),
            );
        }
        Ok(())
    }

    /// The stationary speed, the request's sizes, the window and the
    /// continuity tolerance.
    fn check_sizes(&self) -> Result<(), ConfigError> {
        let c = self;
        if !(c.stationary_speed.is_finite() && c.stationary_speed > 0.0) {
            return bad(
                "stationary_speed",
                format!("must be positive, got {}", c.stationary_speed),
            );
        }
        if c.max_candidates == 0 || c.max_candidates > 1024 {
            return bad(
                "max_candidates",
                format!("must be in 1..=1024, got {}", c.max_candidates),
            );
        }
        if c.max_pieces == 0 {
            return bad("max_pieces", "must be at least 1".into());
        }
        if c.window == 0 || c.window > 4096 {
            return bad("window", format!("must be in 1..=4096, got {}", c.window));
        }
        if !(c.continuity_tolerance.is_finite()
            && c.continuity_tolerance >= 0.0
            && c.continuity_tolerance <= 1e-3)
        {
            return bad(
                "continuity_tolerance",
                format!("must be in [0, 1e-3], got {}", c.continuity_tolerance),
            );
        }
        Ok(())
    }
}

impl FloorConfig {
    /// The human model's floors (keys `floors.*`).
    fn check(&self) -> Result<(), ConfigError> {
        if !(self.v_max.is_finite() && self.v_max >= MIN_V_MAX_FLOOR && self.v_max <= 20.0) {
            return bad(
                "floors.v_max",
                format!(
                    "must be in [{MIN_V_MAX_FLOOR}, 20] m/s (ISO 13855: 1.6 walking, 2.0 reaching), got {}",
                    self.v_max
                ),
            );
        }
        if !(self.response_time.is_finite()
            && self.response_time > 0.0
            && self.response_time <= 1.0)
        {
            return bad(
                "floors.response_time",
                format!("must be in (0, 1] s, got {}", self.response_time),
            );
        }
        Ok(())
    }
}

impl BrakingConfig {
    /// The braking-time grid (keys `braking.*`) below the horizon
    /// `max_horizon`, s.
    fn check(&self, max_horizon: f64) -> Result<(), ConfigError> {
        let b = self;
        if !(b.t_max.is_finite() && b.t_max > 0.0 && b.t_max < max_horizon) {
            return bad(
                "braking.t_max",
                format!("must be in (0, max_horizon) s, got {}", b.t_max),
            );
        }
        if !(b.t_min.is_finite() && b.t_min > 0.0 && b.t_min <= b.t_max) {
            return bad(
                "braking.t_min",
                format!(
                    "must be in (0, braking.t_max = {}] s, got {}",
                    b.t_max, b.t_min
                ),
            );
        }
        if !(b.step.is_finite() && b.step > 0.0) {
            return bad(
                "braking.step",
                format!("must be positive, s, got {}", b.step),
            );
        }
        crate::trajectory::BrakingGrid::new(b.t_min, b.t_max, b.step).map_err(|e| ConfigError {
            field: format!("braking.{}", e.field()),
            message: e.message(),
        })?;
        Ok(())
    }
}

/// The error for setting `field`: `message` says what is wrong.
fn bad(field: &str, message: String) -> Result<(), ConfigError> {
    Err(ConfigError {
        field: field.to_string(),
        message,
    })
}

impl Default for VerifierConfig {
    fn default() -> Self {
        VerifierConfig {
            time_step: 0.004,
            max_horizon: 4.0,
            braking: BrakingConfig::default(),
            stationary_speed: 0.05,
            max_candidates: 16,
            max_pieces: 1000,
            floors: FloorConfig::default(),
            continuity_tolerance: 1e-6,
            window: 32,
        }
    }
}
