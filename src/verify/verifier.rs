//! The verifier: Def. 3 of the paper over every time interval from `t_k` until
//! the robot is stationary, for every candidate with its planned stop
//! (`docs/design.md` §4, "The verifier's flow"; `docs/maths.md` §8).
//!
//! Per request: the initial error box of every joint (measured state ± its
//! uncertainty against the committed trajectory's start) and its homogeneous
//! error bounds (cached, shared by the candidates: [`super::request`]). Per
//! candidate (in parallel on rayon, [`super::candidate`]): the desired
//! trajectory `committed ++ candidate`, then a category-2 stop from its end;
//! the longest braking time on the grid that stops in time (no collision,
//! joint and velocity limits kept, stationary within the horizon) is searched
//! as in the paper's Fig. 4 ([`super::stop`]), then the demanded torques are
//! checked for it.
//!
//! The disturbance bound `W` of the error dynamics is computed per candidate
//! for the loop as it really runs ([`SampledControl`]): one bound for the
//! candidate's own motion, a second, larger one from the stop on. A join of
//! the desired trajectory between two samples adds a pulse (the drive keeps
//! the old piece until its next sample; a sample *at* a join takes the new
//! piece), and position and velocity jumps within the continuity tolerance a
//! uniform slack ([`super::joins`]). Per time interval `[t_j, t_j+1]`
//! ([`super::span`], [`super::torque`]):
//! * joint boxes `q ⊆ q_des([t]) ⊖ E_e`, `q̇ ⊆ q̇_des([t]) ⊖ E_ė` (the true state);
//! * stationary when `q̈_des = 0` on the interval and `|q̇| ≤ V_stationary`;
//! * otherwise: joint limits, velocity limits (strict), the clearance to the
//!   human (light curtains, eq. 7) of the link enclosures (eq. 6), and the
//!   demanded torques — the torque the drive holds during the interval was
//!   computed at a sample up to `T_s` earlier, from the measured state, so
//!   the boxes reach back one sample time and are widened by the noise.
//!
//! Any doubt is a failure: the verifier never answers *safe* without a proof.
//! Results do not depend on the number of threads.
//!
//! This file holds the [`Verifier`] itself (built once, shared by every
//! request), its errors and [`Verifier::verify_until`].

use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use super::candidate::CandidateCheck;
use super::config::VerifierConfig;
use super::drive::check_drive_modelled;
use super::dynamics_bounds::DynamicsBounds;
use super::request::Request;
use super::validate::{ValidationError, validate};
use super::wire::{VerifyRequest, VerifyResponse};
use crate::cells::{CellError, CellTable, TorqueEngine};
use crate::reach::{CartesianModel, ErrorReach, ReachError, SampledControl};
use crate::robot::RobotModel;
use crate::trajectory::{BrakingGrid, TrajectoryError};

/// Why a request produced no verdicts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// The request breaks the contract.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The deadline passed before every verdict was computed (no partial
    /// verdict is returned).
    #[error("deadline exceeded after {elapsed_us} µs")]
    DeadlineExceeded {
        /// Time spent when the computation gave up, µs.
        elapsed_us: u64,
    },
    /// Something the verifier could not compute (never a partial verdict).
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<TrajectoryError> for VerifyError {
    fn from(e: TrajectoryError) -> Self {
        VerifyError::Internal(format!("trajectory: {e}"))
    }
}

/// Why a verifier could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifierSetupError {
    /// A setting is out of range.
    #[error("{field}: {message}")]
    Config {
        /// The setting.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The robot file describes a drive the proof does not cover yet.
    #[error("{field}: {message}")]
    DriveNotModelled {
        /// The robot-file key (`controller.delay`).
        field: String,
        /// What the drive does that is not modelled.
        message: String,
    },
    /// The reachable-set tables could not be built.
    #[error(transparent)]
    Reach(#[from] ReachError),
    /// The cell table does not fit the robot.
    #[error(transparent)]
    Cells(#[from] CellError),
}

/// How close a join must be to a sample instant to be one, s (the drive
/// counts whole minor cycles; this only absorbs the rounding of summed
/// durations).
pub const JOIN_ON_SAMPLE: f64 = 1e-9;

/// The immutable verifier: model, precomputed tables and settings, shared by
/// every request (`Arc`).
pub struct Verifier {
    pub(super) model: Arc<RobotModel>,
    pub(super) config: VerifierConfig,
    pub(super) geometry: CartesianModel,
    pub(super) reach: ErrorReach,
    pub(super) sampled: SampledControl,
    pub(super) torque: TorqueEngine,
    /// The braking times of the grid, s, ascending.
    pub(super) braking: Vec<f64>,
}

impl std::fmt::Debug for Verifier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Verifier")
            .field("robot", &self.model.name)
            .field("config", &self.config)
            .field("torque", &self.torque)
            .finish()
    }
}

impl Verifier {
    /// Builds a verifier for `model` with the bounds of `H⁻¹` over the joint
    /// limits (`W = H⁻¹(Q_limits)·τ_ME` and `|H⁻¹|`, from the cell table or the
    /// rotor bound), a torque engine and settings.
    pub fn new(
        model: Arc<RobotModel>,
        inertia: &DynamicsBounds,
        torque: TorqueEngine,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        check_drive_modelled(&model.controller)?;
        config
            .check_for(&model)
            .map_err(|e| VerifierSetupError::Config {
                field: e.field,
                message: e.message,
            })?;
        let c = &config;
        let bad = |field: &str, message: String| VerifierSetupError::Config {
            field: field.to_string(),
            message,
        };
        let n = model.dof();
        if inertia.w.len() != n || inertia.abs.len() != n * n {
            return Err(bad(
                "inertia",
                format!(
                    "bounds for {} joints given, the robot has {n}",
                    inertia.w.len()
                ),
            ));
        }
        let grid = BrakingGrid::new(c.braking.t_min, c.braking.t_max, c.braking.step)
            .map_err(|e| bad(&format!("braking.{}", e.field()), e.message()))?;
        let steps = (c.max_horizon / c.time_step).ceil() as usize + 1;
        let ctl = &model.controller;
        let reach = ErrorReach::new(
            &ctl.kp,
            &ctl.kv,
            &ctl.ki,
            c.time_step,
            steps,
            ctl.sample_time,
        )?;
        let sampled = SampledControl::new(
            &model,
            inertia.w.clone(),
            inertia.abs.clone(),
            inertia.slopes.as_ref(),
            steps as f64 * c.time_step,
            c.continuity_tolerance,
        );
        Ok(Verifier {
            geometry: CartesianModel::new(&model),
            model,
            braking: grid.times(),
            config,
            reach,
            sampled,
            torque,
        })
    }

    /// A verifier whose bounds of `H⁻¹` come from the cell table's
    /// enclosures, bounding torques with the table (`direct = false`) or by
    /// interval RNEA over the box (`direct = true`).
    pub fn with_table(
        model: Arc<RobotModel>,
        table: Arc<CellTable>,
        direct: bool,
        config: VerifierConfig,
    ) -> Result<Self, VerifierSetupError> {
        let inertia = DynamicsBounds::from_table(&table, &model)?;
        let engine = if direct {
            TorqueEngine::Direct
        } else {
            TorqueEngine::table(table, &model)?
        };
        Verifier::new(model, &inertia, engine, config)
    }

    /// The torque engine.
    pub fn torque_engine(&self) -> &TorqueEngine {
        &self.torque
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &VerifierConfig {
        &self.config
    }

    /// The paper's disturbance bound `W = H⁻¹(Q_limits)·τ_ME` per joint,
    /// rad/s² (each request's bound adds the sampled-data deviations).
    pub fn disturbance(&self) -> Vec<f64> {
        self.sampled.model_error_bound()
    }

    /// Verifies every candidate of `req`.
    pub fn verify(&self, req: &VerifyRequest) -> Result<VerifyResponse, VerifyError> {
        self.verify_until(req, None)
    }

    /// Verifies every candidate of `req`, giving up with
    /// [`VerifyError::DeadlineExceeded`] once `deadline` has passed (checked
    /// between spans of intervals, so the overrun is a span's work, tens of
    /// µs). Never returns a partial verdict.
    pub fn verify_until(
        &self,
        req: &VerifyRequest,
        deadline: Option<Instant>,
    ) -> Result<VerifyResponse, VerifyError> {
        let started = Instant::now();
        let validated = validate(req, &self.model, &self.config)?;
        let request = Request::new(self, validated, deadline, started);
        request.check_deadline()?;
        let verdicts = request
            .validated
            .candidates
            .par_iter()
            .map(|(name, plan)| CandidateCheck::new(self, &request).verdict(name, plan))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VerifyResponse {
            selected: verdicts.iter().position(|verdict| verdict.safe),
            verdicts,
            compute_us: started.elapsed().as_micros() as u64,
        })
    }
}
