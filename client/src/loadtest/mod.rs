//! `reachguard-sim loadtest`: verify latency under load, the way an
//! integrator measures it before trusting the service (`docs/design.md`
//! §6). A request mix recorded from simulator runs ([`load_mix`],
//! `config/loadtest/`) is sent over gRPC unary calls, one `VerifyStream`
//! per simulated controller, or REST; open loop at a fixed rate with the
//! latency measured from each request's intended send time (no coordinated
//! omission), or closed loop with N controllers; the report gives
//! throughput, errors by code and p50/p90/p99/p99.9/max from HDR
//! histograms ([`markdown`], JSON).
//!
//! * `mix` — the recorded request mix: its files, classes and sampling;
//! * `settings` — one load run: transport, open or closed loop,
//!   controllers, warm-up, measured window, timeout, and their ranges;
//! * `conn` — one controller's connection and one request on it (unary,
//!   stream, REST), replies and failures as codes;
//! * `run` — the open loop's dispatcher and the controllers of both loops;
//! * `tally` — what came back, counted over the measured window;
//! * `report` — throughput, errors and percentiles as Markdown and JSON,
//!   and the p99 gate.

mod conn;
mod mix;
mod report;
mod run;
mod settings;
mod tally;

pub use conn::code_name;
pub use mix::{
    BUILT_IN, CANDIDATE_COUNTS, CLASSES, FAR_CLEARANCE, MixError, MixItem, Recorded, classes,
    classify, load as load_mix, parse as parse_mix, sample,
};
pub use report::{ClassReport, LoadReport, LoadRun, Percentiles, check_p99, markdown};
pub use run::run;
pub use settings::{Load, LoadError, LoadSettings, Transport};
pub use tally::Tally;
