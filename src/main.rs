//! The `reachguard` binary: thin — parse the arguments, run the subcommand
//! (one module each in `cli/`), print what it returns or its error. `serve`
//! sets up tracing itself once its configuration, which names the log
//! format, is loaded.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// reachguard — formal online safety verification for robot arms under
/// computed-torque control (Pereira & Althoff, ICRA 2015).
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Serve gRPC and REST (one port by default, 127.0.0.1:50051) with the
    /// built-in PUMA 560 and the default configuration; loads the cell table
    /// from `table.path` or builds and saves it there first. Every setting:
    /// the config file, `REACHGUARD_*` environment variables, `--set`.
    Serve(cli::serve::Args),
    /// Print inertia matrix, gravity torque, RNEA torque and link frames at one
    /// state, as one JSON object (SI units).
    Dynamics(cli::dynamics::Args),
    /// Build the cell table (paper Sec. VI) and write it to a file; progress
    /// on stderr, a one-line summary (cells, seconds, bytes) on stdout.
    Precompute(cli::precompute::Args),
    /// Verify the candidates of one request (the wire contract's JSON) and
    /// print the response JSON.
    Verify(cli::verify::Args),
}

fn main() -> ExitCode {
    let result = match &Cli::parse().command {
        Command::Serve(args) => cli::serve::run(args),
        Command::Dynamics(args) => cli::dynamics::run(args),
        Command::Precompute(args) => cli::precompute::run(args),
        Command::Verify(args) => cli::verify::run(args),
    };
    match result {
        Ok(out) if out.is_empty() => ExitCode::SUCCESS,
        Ok(out) => {
            println!("{out}");
            ExitCode::SUCCESS
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}
