//! The subcommands of the `reachguard` binary — this folder belongs to the
//! binary (declared only by `src/main.rs`), not to the library. One module
//! per subcommand, each with its arguments (`Args`, clap) and
//! `pub fn run(args) -> Result<String, String>`: the text to print on
//! stdout (nothing when empty), or the message `main` prints as
//! `error: {message}` before exiting with status 2 (`docs/design.md` §3,
//! the thin binary).
//!
//! * `serve` — the configuration, tracing, the listeners, then the service
//!   until SIGTERM or Ctrl-C;
//! * `dynamics` — the point dynamics at one state, as JSON;
//! * `precompute` — build the cell table and save it;
//! * `verify` — verify one request, print the response JSON;
//! * `robot` — the robot of `--robot`, or the built-in PUMA 560.

pub mod dynamics;
pub mod precompute;
mod robot;
pub mod serve;
pub mod verify;
