//! The verifier (paper Def. 3, Secs. V–VI): which candidates are provably safe.
//!
//! The contract and the settings:
//! * `wire` — the request and response of the wire contract (serde);
//! * `validate` — every field checked, errors name their path;
//! * `config` — time step, horizon, braking grid, defaults;
//! * `drive` — what of the drive the proof covers (the rest is refused);
//! * `dynamics_bounds` — what the verifier knows of the dynamics over the
//!   joint limits (`W`, `|H⁻¹|`, slopes), from the cell table or the
//!   table-free rotor bound of `W = H⁻¹ τ_ME`.
//!
//! The flow (`docs/design.md` §4), one room per step:
//! * `verifier` — [`Verifier`]: built once, shared by every request; its
//!   errors and [`Verifier::verify_until`];
//! * `request` — the per-request context: the initial error boxes and the
//!   cache of homogeneous error bounds the candidates share;
//! * `candidate` — one candidate's check (its context, the desired
//!   trajectory under check, the prefix) and its verdict;
//! * `joins` — a phase's joins (pulses, uniform slack) and motion bounds;
//! * `intervals` — the time grid: intervals and spans;
//! * `error_bounds` — the error bounds of a span (homogeneous, input,
//!   slack, pulses);
//! * `span` — one span's check: true state, limits, link sets, clearance,
//!   stationarity, the output sets;
//! * `torque` — the inputs the drive holds and the torque limit;
//! * `run` — a run over intervals and the search for a first failure;
//! * `stop` — stop planning, the longest stop and the braking search of
//!   Fig. 4.

mod candidate;
mod config;
mod drive;
mod dynamics_bounds;
mod error_bounds;
mod intervals;
mod joins;
mod request;
mod run;
mod span;
mod stop;
mod torque;
mod validate;
mod verifier;
mod wire;

pub use config::{BrakingConfig, ConfigError, FloorConfig, MIN_V_MAX_FLOOR, VerifierConfig};
pub use drive::check_drive_modelled;
pub use dynamics_bounds::{DynamicsBounds, rotor_disturbance_bound};
pub use validate::ValidationError;
pub use verifier::{Verifier, VerifierSetupError, VerifyError};
pub(crate) use wire::error_field;
pub use wire::{
    Candidate, Human, LightCurtain, LinkSet, MeasuredState, Options, ReachableSet, Reason,
    StateUncertainty, TorqueBounds, Verdict, VerifyRequest, VerifyResponse, parse_request,
};
