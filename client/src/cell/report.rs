//! What one trajectory did ([`TrajectoryReport`]: the counts Table I sums,
//! the monitor's findings against the true robot and person, the service's
//! times) and, with a trace, what the plots draw ([`CycleRecord`] per major
//! cycle, [`SampleRecord`] per drive sample) and the closest call
//! ([`ClosestCall`]) to ask again for the sets (`docs/design.md` §6).

use std::collections::BTreeMap;

use reachguard::verify::VerifyRequest;
use serde::Serialize;

use super::spec::TrajectorySpec;

/// One major cycle, for the report and the plots.
#[derive(Clone, Debug, Serialize)]
pub struct CycleRecord {
    /// `t_k`, s after the trajectory's start.
    pub t: f64,
    /// What the robot does from `t_k + Δ`: the chosen candidate's name,
    /// or `keep` (nothing verified: the last verified path goes on).
    pub chosen: String,
    /// The path speed of the chosen candidate's end (0 when off the path).
    pub speed: f64,
    /// Service time of the cycle's requests, µs.
    pub service_us: u64,
    /// Round trip of the cycle's requests, µs.
    pub round_trip_us: u64,
    /// The verdict's clearance of the chosen candidate, m.
    pub clearance: Option<f64>,
    /// Why the first choice was refused (its reason), when it was.
    pub first_refused: Option<String>,
    /// The latched curtain time sent, s.
    pub since_interrupted: Option<f64>,
}

/// One drive sample, for the plots.
#[derive(Clone, Debug, Serialize)]
pub struct SampleRecord {
    /// Time, s.
    pub t: f64,
    /// True joint positions, rad.
    pub q: Vec<f64>,
    /// Desired joint positions, rad.
    pub q_des: Vec<f64>,
    /// Least distance robot–person, m.
    pub distance: f64,
    /// The person's nearest depth along the first curtain's normal, m.
    pub person_depth: f64,
}

/// What one trajectory did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TrajectoryReport {
    /// Name.
    pub name: String,
    /// The person's script.
    pub script: String,
    /// Nominal duration, s.
    pub nominal: f64,
    /// Time to the goal, s (`None`: not completed).
    pub duration: Option<f64>,
    /// Major cycles run.
    pub cycles: usize,
    /// Cycles where only the stop was safe (and was chosen).
    pub stop_only: usize,
    /// Cycles where nothing was verified in time (the last path went on).
    pub kept: usize,
    /// Cycles spent braking on the verified stop (nothing asked).
    pub braking: usize,
    /// Answers that came too late.
    pub late: usize,
    /// Error answers and broken streams.
    pub errors: BTreeMap<String, usize>,
    /// Stops from motion by cause (the first choice's verdict reason, or
    /// `late` / `error` / `down`).
    pub stops: BTreeMap<String, usize>,
    /// Cycles at rest whose motion was refused, by cause.
    pub held: BTreeMap<String, usize>,
    /// Unsafe verdicts by candidate and reason (`follow: collision`).
    pub refused: BTreeMap<String, usize>,
    /// Contacts of the true robot and person while the robot moved.
    pub contacts_moving: usize,
    /// Least true distance robot–person while the robot moved, m.
    pub min_clearance_moving: f64,
    /// Plant steps where a joint was outside its position limits.
    pub joint_limit_violations: usize,
    /// Plant steps where a joint exceeded its speed limit.
    pub velocity_limit_violations: usize,
    /// Largest `|τ_j| / τ_limit,j` the drive demanded.
    pub max_torque_share: f64,
    /// Largest `|d_eq,j| / τ_ME,j` (1 or less: the verifier's model error
    /// assumption held; measured only with parametric error).
    pub max_model_error_share: f64,
    /// Service time per major step that asked, µs.
    pub service_us: Vec<u64>,
    /// Round trip per major step that asked, µs.
    pub round_trip_us: Vec<u64>,
    /// Curtain interruptions.
    pub interruptions: usize,
    /// Curtain resets.
    pub resets: usize,
    /// Master replans after stops.
    pub replans: usize,
    /// Faults injected, by kind.
    pub faults: BTreeMap<String, usize>,
    /// Category 1 stops (watchdog: no answers, robot at rest, power off).
    pub cat1_stops: usize,
    /// Time spent with the brakes engaged, s.
    pub braked_s: f64,
    /// Time some curtain's interruption was latched (reported, not yet
    /// reset), s: the robot must stop for it (ISO 10218-1), whatever the
    /// verifier proves.
    pub latched_s: f64,
    /// Per cycle (with `trace`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cycle_trace: Vec<CycleRecord>,
    /// Per drive sample (with `trace`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sample_trace: Vec<SampleRecord>,
    /// The closest call (with `trace`): the request of the cycle whose
    /// chosen verdict had the least clearance, to ask again for the sets.
    #[serde(skip)]
    pub closest: Option<ClosestCall>,
}

impl TrajectoryReport {
    /// The empty report of `spec`'s trajectory (no clearance seen yet).
    pub(super) fn starting(spec: &TrajectorySpec) -> Self {
        TrajectoryReport {
            name: spec.name.clone(),
            script: spec.script.name.clone(),
            nominal: spec.duration,
            min_clearance_moving: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Counts one stop by its `cause`: a stop from motion (`moving_on`: the
    /// committed motion does not end at rest) in [`TrajectoryReport::stops`],
    /// a refused start at rest in [`TrajectoryReport::held`].
    pub(super) fn count_stop(&mut self, moving_on: bool, cause: String) {
        let tally = if moving_on {
            &mut self.stops
        } else {
            &mut self.held
        };
        *tally.entry(cause).or_default() += 1;
    }
}

/// The request of the cycle with the least clearance.
#[derive(Clone, Debug)]
pub struct ClosestCall {
    /// `t_k`, s after the trajectory's start.
    pub t: f64,
    /// The chosen verdict's clearance, m.
    pub clearance: f64,
    /// The request as sent.
    pub request: VerifyRequest,
}
