//! The verifier (paper Def. 3, Secs. V–VI): which candidates are provably safe.
//!
//! * `wire` — the request and response of the wire contract (serde);
//! * `validate` — every field checked, errors name their path;
//! * `config` — time step, horizon, braking grid, defaults;
//! * `disturbance` — a table-free sound bound of `W = H⁻¹ τ_ME`;
//! * `verifier` — [`Verifier`]: reachable sets along committed + candidate +
//!   stop, the braking search of Fig. 4, and the checks of Def. 3.

mod config;
mod disturbance;
mod validate;
mod verifier;
mod wire;

pub use crate::cells::TorqueEngine;
pub use config::{BrakingConfig, ConfigError, FloorConfig, MIN_V_MAX_FLOOR, VerifierConfig};
pub use disturbance::{DynamicsBounds, rotor_disturbance_bound};
pub use validate::ValidationError;
pub use verifier::{Verifier, VerifierSetupError, VerifyError};
pub(crate) use wire::error_field;
pub use wire::{
    Candidate, Human, LightCurtain, LinkSet, MeasuredState, Options, ReachableSet, Reason,
    StateUncertainty, TorqueBounds, Verdict, VerifyRequest, VerifyResponse, parse_request,
};
