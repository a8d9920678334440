//! `reachguard-sim loadtest`: verify latency under load, the way an
//! integrator measures it before trusting the service (`docs/design.md`
//! §6). A request mix recorded from simulator runs ([`load_mix`],
//! `config/loadtest/`) is sent over gRPC unary calls, one `VerifyStream`
//! per simulated controller, or REST; open loop at a fixed rate with the
//! latency measured from each request's intended send time (no coordinated
//! omission), or closed loop with N controllers; the report gives
//! throughput, errors by code and p50/p90/p99/p99.9/max from HDR
//! histograms ([`markdown`], JSON).

mod mix;
mod report;
mod run;

pub use mix::{
    BUILT_IN, CANDIDATE_COUNTS, CLASSES, FAR_CLEARANCE, MixError, MixItem, Recorded, classes,
    classify, load as load_mix, parse as parse_mix, sample,
};
pub use report::{ClassReport, LoadReport, LoadRun, Percentiles, check_p99, markdown};
pub use run::{Load, LoadError, LoadSettings, Tally, Transport, code_name, run};
