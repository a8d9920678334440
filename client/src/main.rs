//! `reachguard-sim`: the PUMA 560 cell driving a reachguard service.
//!
//! * `reachguard-sim table1 --serve` — the paper's Table I, ours beside it;
//! * `reachguard-sim run --run D --trajectory 3 --serve --plot DIR` — one
//!   trajectory, its report as JSON, SVG plots;
//! * `reachguard-sim loadtest --addr HOST:PORT --rate 500 --duration 60` —
//!   verify latency under load with the recorded mix (`config/loadtest/`);
//! * `reachguard-sim record-mix --serve --out config/loadtest` — records
//!   that mix again from simulator runs.
//!
//! `--serve` starts the real service in-process on `127.0.0.1:0`;
//! `--addr HOST:PORT` uses a running one.
//!
//! This file parses the command line, starts the runtime and dispatches;
//! each subcommand (its options and its work) is a module of `commands/`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use commands::loadtest::LoadtestArgs;
use commands::record_mix::RecordMixArgs;
use commands::run::RunArgs;
use commands::table1::Table1Args;

mod commands;

#[derive(Parser)]
#[command(
    name = "reachguard-sim",
    version,
    about = "PUMA 560 cell simulator driving a reachguard service"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs every run of the scenario (A–E) over its 16 trajectories and
    /// prints the paper's Table I beside ours.
    Table1(Table1Args),
    /// Runs one trajectory of one run and prints its report (JSON).
    Run(RunArgs),
    /// Load-tests a service with a recorded request mix: gRPC unary, one
    /// stream per controller, REST; open loop at a fixed rate or closed
    /// loop; HDR percentiles as a table and JSON.
    Loadtest(LoadtestArgs),
    /// Records the request mix of `loadtest` from simulator runs (the
    /// scenario's trajectories with 2 and 4 candidates, its curtain and one
    /// farther away), sorted into classes, into `--out`.
    RecordMix(RecordMixArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let result = match cli.command {
        Command::Table1(a) => commands::table1::run(&rt, a),
        Command::Run(a) => commands::run::run(&rt, a),
        Command::Loadtest(a) => commands::loadtest::run(&rt, a),
        Command::RecordMix(a) => commands::record_mix::run(&rt, a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
