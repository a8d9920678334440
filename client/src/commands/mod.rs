//! The subcommands of `reachguard-sim`, one module each: its clap
//! arguments and its `run`, which does the work with the library
//! `reachguard_sim` (`docs/design.md` §6). These modules belong to the
//! binary (`main.rs` declares them), not to the library.
//!
//! * `table1` — every run of the scenario, the paper's Table I beside ours;
//! * `run` — one trajectory of one run: its report as JSON, SVG plots;
//! * `loadtest` — verify latency under load with a recorded request mix;
//! * `record_mix` — that mix recorded again from simulator runs;
//!
//! and what they share:
//!
//! * `connect` — which service (`--serve`, `--addr`, `--set`): started or
//!   reached, ready, running the simulator's robot;
//! * `session` — the options and the set-up of the commands that drive the
//!   cell (`table1`, `run`): scenario, person, recording, faults;
//! * `output` — the progress bar, the machine's cores and load, the
//!   Markdown and JSON files of a report.

mod connect;
mod output;
mod session;

pub mod loadtest;
pub mod record_mix;
pub mod run;
pub mod table1;
