//! The service configuration (`docs/design.md` §5, Configuration; the keys
//! that shape the wire contract: `docs/contract.md` §9).
//!
//! One [`ServiceConfig`] is built at start-up from, in increasing order of
//! precedence:
//! 1. the built-in defaults ([`ServiceConfig::default`]);
//! 2. a TOML file (`config/reachguard.toml` is the shipped one: every key with
//!    its default value, unit, range and environment variable);
//! 3. environment variables: every key `a.b.c` has the variable
//!    `REACHGUARD_A_B_C` (see [`env_name`] and [`ServiceConfig::keys`]);
//! 4. `key=value` overrides from the command line (dotted keys, e.g.
//!    `server.deadline_ms=5`; see [`parse_override`]).
//!
//! Every section and key has a default, so an empty file (or none) is a valid
//! configuration. Unknown keys are errors wherever they come from, and so is a
//! variable with the `REACHGUARD_` prefix that names no key, except the ones
//! in [`ENV_ALLOWED`]. Values from the environment and the command line are
//! typed after the default at their key (integer, float, boolean or string).
//! Every error is a [`ConfigError`] naming the key (or the file, or the
//! variable) it is about: `server.concurrency_limit: must be in 1..=4096, got
//! 0`; the service prints it and refuses to start.
//!
//! * `sections` — [`ServiceConfig`] and its sections ([`ServerConfig`],
//!   [`RobotConfig`], [`TableConfig`], [`TlsConfig`]), the enums
//!   [`LogFormat`] and [`EngineKind`], defaults, ranges, and the text forms
//!   of addresses and paths;
//! * `sources` — [`ServiceConfig::load`]: the file, the environment and the
//!   overrides merged in that order, [`env_name`], [`parse_override`];
//! * `keys` — the key tree read off the defaults (dotted keys, their types
//!   and declaration order) and edits by dotted key;
//! * `validate` — [`ServiceConfig::validate`]: ranges and consistency;
//! * `error` — [`ConfigError`];
//! * `tests` — unit tests of the above.

mod error;
mod keys;
mod sections;
mod sources;
mod validate;

pub use error::ConfigError;
pub use sections::{
    EngineKind, LogFormat, RobotConfig, ServerConfig, ServiceConfig, TableConfig, TlsConfig,
};
pub use sources::{ENV_ALLOWED, ENV_PREFIX, env_name, parse_override};

#[cfg(test)]
mod tests;
