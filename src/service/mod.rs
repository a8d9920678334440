//! The service: gRPC (tonic) and REST (axum) adapters around the verifier,
//! validation at the edge, limits, metrics, TLS. The numeric core knows
//! nothing of this module; everything here converts, checks and schedules.
//!
//! * [`config`] — the service configuration ([`config::ServiceConfig`]: defaults,
//!   file, environment, overrides);
//! * `server` — [`Server`]: start-up (table load or build, readiness),
//!   one port or two, TLS, graceful shutdown;
//! * `grpc` / `rest` — the transports; `convert` — proto ⇄ wire types;
//! * `compute` — concurrency limit, rayon pool, deadline, panic isolation;
//! * `error` — [`ServiceError`] and its HTTP / gRPC forms;
//! * `metrics`, `openapi`, `robot_info`, `state`, `tls`.

mod compute;
pub mod config;
pub mod convert;
mod error;
mod grpc;
pub mod metrics;
mod openapi;
pub mod proto;
mod rest;
mod robot_info;
mod server;
mod state;
mod tls;

pub use error::{ErrorBody, ErrorCode, ServiceError};
pub use grpc::GrpcVerifier;
pub use openapi::openapi_document;
pub use robot_info::{
    ControllerInfo, JointInfo, RobotInfo, TableSource, TableSummary, VerifierInfo,
};
pub use server::{SHUTDOWN_GRACE, ServeError, Server};
