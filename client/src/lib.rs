//! reachguard-sim — the PUMA 560 cell the reachguard service is meant for,
//! driving the real service over gRPC like a cell controller (paper Sec. II
//! and VII; `docs/design.md` §6):
//!
//! * the true plant, drive and disturbance come from [`reachguard::sim`];
//! * [`person`] and [`curtain`] — a person who walks, reaches through and
//!   enters, and the light curtain with the cell's latch;
//! * [`planner`] — master trajectories and the candidates of a major cycle;
//! * [`link`] — one long-lived `VerifyStream`;
//! * [`loadtest`] — the integrator's latency test with a recorded mix;
//! * [`cell`] — the closed loop of one trajectory and its monitor;
//!   [`faults`] — the service killed, restarted, slowed, the stream dropped;
//! * [`scenario`] — the scenario files; [`table1`] — the paper's Table I,
//!   ours beside it; [`plot`] — SVG plots of a run; [`service`] — an
//!   in-process service for `--serve`.
#![warn(missing_docs)]

pub mod cell;
pub mod curtain;
pub mod faults;
pub mod geometry;
pub mod link;
pub mod loadtest;
pub mod person;
pub mod planner;
pub mod plot;
pub mod scenario;
pub mod service;
pub mod table1;
