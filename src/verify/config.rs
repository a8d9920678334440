//! Settings of the verifier (from the service configuration).

use serde::{Deserialize, Serialize};

/// The braking-time grid of the stop search (paper Fig. 4); every field has
/// a default, so a configuration may set only some of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

/// Verifier settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VerifierConfig {
    /// Time step of the reachable sets (the minor cycle), s.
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
    /// Default human speed when the request gives none, m/s.
    pub default_v_max: f64,
    /// Default curtain response time when the request gives none, s.
    pub default_response_time: f64,
    /// Intervals checked together as one coarse box before refining (1 = off).
    pub window: usize,
    /// Allowed mismatch at trajectory joins (position rad, velocity rad/s,
    /// acceleration rad/s²); any mismatch is enclosed in the error sets.
    pub continuity_tolerance: f64,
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
            default_v_max: 2.0,
            default_response_time: 0.05,
            continuity_tolerance: 1e-6,
            window: 32,
        }
    }
}
