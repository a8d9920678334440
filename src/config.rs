//! The service configuration.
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

use std::fmt;
use std::net::SocketAddr;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use crate::cells::{CellError, CellTable, TorqueEngine};
use crate::robot::RobotModel;
use crate::verify::VerifierConfig;

/// The prefix of the environment variables of the configuration.
pub const ENV_PREFIX: &str = "REACHGUARD_";

/// Environment variables with the [`ENV_PREFIX`] that are not configuration
/// keys and are not errors: `REACHGUARD_CONFIG` (the configuration file, read
/// by the binary when no `--config` is given) and `REACHGUARD_LOG` (the log
/// filter, `tracing` env-filter syntax, e.g. `info,reachguard=debug`).
pub const ENV_ALLOWED: &[&str] = &["REACHGUARD_CONFIG", "REACHGUARD_LOG"];

/// The whole service configuration: one field per TOML section.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServiceConfig {
    /// `[server]`: listening addresses, limits, logging.
    pub server: ServerConfig,
    /// `[robot]`: the robot file.
    pub robot: RobotConfig,
    /// `[table]`: the cell table and the torque engine.
    pub table: TableConfig,
    /// `[verifier]` and `[verifier.braking]`: the verifier settings.
    pub verifier: VerifierConfig,
    /// `[tls]`: certificates for TLS and mutual TLS.
    pub tls: TlsConfig,
}

/// `[server]`: how the service listens and how much it accepts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServerConfig {
    /// Address of gRPC and REST on one port (both when
    /// [`rest_listen`](Self::rest_listen) is `None`, gRPC alone otherwise);
    /// an IP address and a port, no host name. Default `127.0.0.1:50051`.
    #[serde(with = "addr")]
    pub listen: SocketAddr,
    /// When set, REST alone listens here and gRPC alone on
    /// [`listen`](Self::listen); in TOML an empty string means `None`.
    /// Default `None`.
    #[serde(with = "opt_addr")]
    pub rest_listen: Option<SocketAddr>,
    /// Threads of the rayon compute pool; 0 = one per core. Range
    /// [`ServerConfig::WORKER_THREADS`], default 0.
    pub worker_threads: usize,
    /// Pin compute thread `i` to core `i` (modulo the cores the process may
    /// run on). A request's candidates then start on both cores at once:
    /// unpinned, the kernel may wake the second thread on the busy core
    /// after a pause between requests. Default `true`.
    pub pin_workers: bool,
    /// Largest request body (REST) and gRPC message, bytes. Range
    /// [`ServerConfig::MAX_REQUEST_BYTES`] (1 KiB to 64 MiB), default 1 MiB.
    pub max_request_bytes: usize,
    /// Per-request deadline, ms; a gRPC `grpc-timeout` can shorten it. Range
    /// [`ServerConfig::DEADLINE_MS`], default 100 ms.
    pub deadline_ms: u64,
    /// Verifications in flight; beyond it the service answers 503 /
    /// `RESOURCE_EXHAUSTED`. Range [`ServerConfig::CONCURRENCY_LIMIT`],
    /// default 32.
    pub concurrency_limit: usize,
    /// Serve the debug routes `/v1/dynamics` and `/v1/cells`. Default `true`.
    pub debug_routes: bool,
    /// Log line format. Default [`LogFormat::Text`].
    pub log_format: LogFormat,
}

impl ServerConfig {
    /// Allowed [`worker_threads`](Self::worker_threads) (0 = one per core).
    pub const WORKER_THREADS: RangeInclusive<usize> = 0..=1024;
    /// Allowed [`max_request_bytes`](Self::max_request_bytes), bytes.
    pub const MAX_REQUEST_BYTES: RangeInclusive<usize> = 1024..=64 * 1024 * 1024;
    /// Allowed [`deadline_ms`](Self::deadline_ms), ms.
    pub const DEADLINE_MS: RangeInclusive<u64> = 1..=60_000;
    /// Allowed [`concurrency_limit`](Self::concurrency_limit).
    pub const CONCURRENCY_LIMIT: RangeInclusive<usize> = 1..=4096;

    /// The per-request deadline, [`deadline_ms`](Self::deadline_ms) as a
    /// duration.
    pub fn deadline(&self) -> Duration {
        Duration::from_millis(self.deadline_ms)
    }
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            listen: SocketAddr::from(([127, 0, 0, 1], 50051)),
            rest_listen: None,
            worker_threads: 0,
            pin_workers: true,
            max_request_bytes: 1024 * 1024,
            deadline_ms: 100,
            concurrency_limit: 32,
            debug_routes: true,
            log_format: LogFormat::Text,
        }
    }
}

/// Format of the log lines (`server.log_format`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// Human-readable lines (`"text"`).
    #[default]
    Text,
    /// One JSON object per line (`"json"`).
    Json,
}

impl LogFormat {
    /// The name in the configuration: `"text"` or `"json"`.
    pub fn as_str(self) -> &'static str {
        match self {
            LogFormat::Text => "text",
            LogFormat::Json => "json",
        }
    }
}

impl fmt::Display for LogFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// `[robot]`: which robot the service verifies.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// The robot file (TOML); `None` (an empty string in TOML) = the built-in
    /// PUMA 560. Default `None`.
    #[serde(with = "opt_path")]
    pub file: Option<PathBuf>,
}

/// `[table]`: the cell table of the dynamics and the torque engine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableConfig {
    /// The cell table file: loaded when present, else built at start-up and
    /// saved here. Must not be empty. Default
    /// `tables/puma560-default.rgcells`.
    pub path: PathBuf,
    /// Grid of the table when it has to be built, as `reachguard precompute
    /// --grid` (`paper`, `default`, `21x21x5x5` or `q2=21,q3=21,...`). Only
    /// checked to be non-empty here; parsed against the robot at start-up.
    /// Default `default`.
    pub grid: String,
    /// How torques are bounded. Default [`EngineKind::Table`].
    pub engine: EngineKind,
}

impl Default for TableConfig {
    fn default() -> Self {
        TableConfig {
            path: PathBuf::from("tables/puma560-default.rgcells"),
            grid: "default".to_string(),
            engine: EngineKind::Table,
        }
    }
}

/// The torque engine (`table.engine`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The cell table's interval enclosures (`"table"`).
    #[default]
    Table,
    /// Interval RNEA evaluated directly over the state box (`"direct"`).
    Direct,
    /// Both, intersected (`"intersection"`).
    Intersection,
}

impl EngineKind {
    /// The name in the configuration: `"table"`, `"direct"` or
    /// `"intersection"`.
    pub fn as_str(self) -> &'static str {
        match self {
            EngineKind::Table => "table",
            EngineKind::Direct => "direct",
            EngineKind::Intersection => "intersection",
        }
    }

    /// The torque engine of this kind over `table`, refusing a table built
    /// for another model than `model` (`Direct` uses no table).
    pub fn torque_engine(
        self,
        table: Arc<CellTable>,
        model: &RobotModel,
    ) -> Result<TorqueEngine, CellError> {
        match self {
            EngineKind::Table => TorqueEngine::table(table, model),
            EngineKind::Direct => Ok(TorqueEngine::Direct),
            EngineKind::Intersection => TorqueEngine::intersection(table, model),
        }
    }
}

impl fmt::Display for EngineKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// `[tls]`: TLS on both gRPC and REST when `cert` and `key` are set; mutual
/// TLS when `client_ca` is set too. In TOML an empty string means `None`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TlsConfig {
    /// PEM certificate chain of the server. Needs `key`. Default `None`.
    #[serde(with = "opt_path")]
    pub cert: Option<PathBuf>,
    /// PEM private key of the server. Needs `cert`. Default `None`.
    #[serde(with = "opt_path")]
    pub key: Option<PathBuf>,
    /// PEM CA bundle: when set, clients must present a certificate that it
    /// verifies (mutual TLS). Needs `cert` and `key`. Default `None`.
    #[serde(with = "opt_path")]
    pub client_ca: Option<PathBuf>,
}

impl TlsConfig {
    /// Whether TLS is on (`cert` and `key` set).
    pub fn enabled(&self) -> bool {
        self.cert.is_some() && self.key.is_some()
    }

    /// Whether client certificates are required and verified.
    pub fn mutual(&self) -> bool {
        self.enabled() && self.client_ca.is_some()
    }
}

/// Why a configuration was refused. Every variant names what it is about in
/// `key` (a dotted key, the file path, the environment variable or the
/// override) and displays as `"{key}: {message}"`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// The configuration file could not be read; `key` is its path.
    #[error("{key}: {message}")]
    Read {
        /// The file path.
        key: String,
        /// What went wrong.
        message: String,
    },
    /// The configuration file is not valid TOML; `key` is its path and the
    /// message gives line and column (from 1).
    #[error("{key}: {message}")]
    Syntax {
        /// The file path.
        key: String,
        /// The TOML error, with line and column.
        message: String,
    },
    /// A key that the configuration does not have (in the file, an override,
    /// or a `REACHGUARD_` environment variable; then `key` is the variable).
    #[error("{key}: {message}")]
    UnknownKey {
        /// The dotted key, or the environment variable.
        key: String,
        /// Where it came from and what keys there are.
        message: String,
    },
    /// A value of the wrong type, or one that does not parse.
    #[error("{key}: {message}")]
    InvalidValue {
        /// The dotted key.
        key: String,
        /// What was expected and what was given.
        message: String,
    },
    /// A well-typed value outside its range, or inconsistent settings.
    #[error("{key}: {message}")]
    Invalid {
        /// The dotted key.
        key: String,
        /// The allowed range or the rule broken, and the value.
        message: String,
    },
    /// An override argument not of the form `key=value`.
    #[error("{key}: {message}")]
    BadOverride {
        /// The argument as given.
        key: String,
        /// What the form should be.
        message: String,
    },
}

impl ConfigError {
    /// The key (or file, variable, argument) the error is about.
    pub fn key(&self) -> &str {
        match self {
            ConfigError::Read { key, .. }
            | ConfigError::Syntax { key, .. }
            | ConfigError::UnknownKey { key, .. }
            | ConfigError::InvalidValue { key, .. }
            | ConfigError::Invalid { key, .. }
            | ConfigError::BadOverride { key, .. } => key,
        }
    }

    /// What is wrong, without the key.
    pub fn message(&self) -> &str {
        match self {
            ConfigError::Read { message, .. }
            | ConfigError::Syntax { message, .. }
            | ConfigError::UnknownKey { message, .. }
            | ConfigError::InvalidValue { message, .. }
            | ConfigError::Invalid { message, .. }
            | ConfigError::BadOverride { message, .. } => message,
        }
    }
}

/// The environment variable of the dotted `key`: [`ENV_PREFIX`] + the key
/// upper-cased with `.` replaced by `_` (`verifier.braking.t_min` →
/// `REACHGUARD_VERIFIER_BRAKING_T_MIN`).
pub fn env_name(key: &str) -> String {
    format!("{ENV_PREFIX}{}", key.to_uppercase().replace('.', "_"))
}

/// Splits a command-line override `key=value` (at the first `=`; the key is
/// trimmed, the value kept as given). Fits clap's `value_parser`.
pub fn parse_override(arg: &str) -> Result<(String, String), ConfigError> {
    match arg.split_once('=') {
        Some((key, value)) if !key.trim().is_empty() => {
            Ok((key.trim().to_string(), value.to_string()))
        }
        _ => Err(ConfigError::BadOverride {
            key: arg.to_string(),
            message: "expected key=value, e.g. server.deadline_ms=50".to_string(),
        }),
    }
}

impl ServiceConfig {
    /// Builds the configuration from the defaults, the TOML `file` (none:
    /// defaults only), the environment `env` (pass `std::env::vars()`;
    /// variables without the `REACHGUARD_` prefix are ignored) and the
    /// command-line `overrides` (`(dotted key, value)`, see
    /// [`parse_override`]), later sources winning; then checks it with
    /// [`validate`](Self::validate).
    pub fn load(
        file: Option<&Path>,
        env: impl IntoIterator<Item = (String, String)>,
        overrides: &[(String, String)],
    ) -> Result<ServiceConfig, ConfigError> {
        let Some(path) = file else {
            return Self::build(Table::new(), "", env, overrides);
        };
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read {
            key: origin.clone(),
            message: format!("cannot read the configuration file: {e}"),
        })?;
        Self::from_toml_str(&text, &origin, env, overrides)
    }

    /// As [`load`](Self::load), with the file's contents given as `text`;
    /// `origin` names it in errors (a path, or e.g. `"<string>"`).
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        env: impl IntoIterator<Item = (String, String)>,
        overrides: &[(String, String)],
    ) -> Result<ServiceConfig, ConfigError> {
        let table: Table = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            key: origin.to_string(),
            message: syntax_message(text, &e),
        })?;
        Self::build(table, origin, env, overrides)
    }

    /// Every key, in declaration order: `(dotted key, environment variable)`,
    /// e.g. `("server.listen", "REACHGUARD_SERVER_LISTEN")`.
    pub fn keys() -> Vec<(String, String)> {
        key_order()
            .into_iter()
            .map(|k| {
                let env = env_name(&k);
                (k, env)
            })
            .collect()
    }

    /// The configuration as TOML, every key present (`None` as `""`); it
    /// loads back to an equal configuration.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("the service configuration serializes to TOML")
    }

    /// Checks ranges and consistency; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.server;
        in_range(
            "server.worker_threads",
            s.worker_threads,
            ServerConfig::WORKER_THREADS,
        )?;
        in_range(
            "server.max_request_bytes",
            s.max_request_bytes,
            ServerConfig::MAX_REQUEST_BYTES,
        )?;
        in_range(
            "server.deadline_ms",
            s.deadline_ms,
            ServerConfig::DEADLINE_MS,
        )?;
        in_range(
            "server.concurrency_limit",
            s.concurrency_limit,
            ServerConfig::CONCURRENCY_LIMIT,
        )?;
        if let Some(rest) = s.rest_listen
            && rest == s.listen
            && rest.port() != 0
        {
            return Err(invalid(
                "server.rest_listen",
                format!(
                    "must differ from server.listen ({rest}); leave it empty to serve REST and gRPC on one port"
                ),
            ));
        }

        if self.table.path.as_os_str().is_empty() {
            return Err(invalid("table.path", "must not be empty".to_string()));
        }
        if self.table.grid.trim().is_empty() {
            return Err(invalid(
                "table.grid",
                "must not be empty (e.g. \"default\" or \"paper\")".to_string(),
            ));
        }

        // the verifier's own check, the one every user of the settings calls
        self.verifier
            .check()
            .map_err(|e| invalid(&format!("verifier.{}", e.field), e.message))?;

        let t = &self.tls;
        match (&t.cert, &t.key) {
            (Some(_), None) => {
                return Err(invalid(
                    "tls.cert",
                    "is set without tls.key (TLS needs both)".to_string(),
                ));
            }
            (None, Some(_)) => {
                return Err(invalid(
                    "tls.key",
                    "is set without tls.cert (TLS needs both)".to_string(),
                ));
            }
            _ => {}
        }
        if t.client_ca.is_some() && t.cert.is_none() {
            return Err(invalid(
                "tls.client_ca",
                "is set without tls.cert and tls.key (mutual TLS needs server TLS)".to_string(),
            ));
        }
        Ok(())
    }

    /// Merges `env` and `overrides` into the file's `table`, deserializes
    /// and validates.
    fn build(
        mut table: Table,
        origin: &str,
        env: impl IntoIterator<Item = (String, String)>,
        overrides: &[(String, String)],
    ) -> Result<ServiceConfig, ConfigError> {
        let defaults = defaults_table();
        let from = if origin.is_empty() {
            String::new()
        } else {
            format!(" in {origin}")
        };
        check_known(&table, &defaults, "", &from)?;

        let leaves = leaves(&defaults);
        for (name, raw) in env {
            if !name.starts_with(ENV_PREFIX) || ENV_ALLOWED.contains(&name.as_str()) {
                continue;
            }
            let Some((key, default)) = leaves.iter().find(|(k, _)| env_name(k) == name) else {
                return Err(ConfigError::UnknownKey {
                    key: name,
                    message: format!(
                        "environment variable names no configuration key (the variables are \
                         {ENV_PREFIX} + the dotted key upper-cased, `.` as `_`; also allowed: {})",
                        ENV_ALLOWED.join(", ")
                    ),
                });
            };
            let value = typed(key, default, &raw, &format!("from {name}"))?;
            set(&mut table, key, value)?;
        }

        for (key, raw) in overrides {
            let key = key.trim();
            let Some((key, default)) = leaves.iter().find(|(k, _)| k == key) else {
                let message = match lookup(&defaults, key) {
                    Some(Value::Table(_)) => format!(
                        "is a section, not a key (override `{key}={raw}`); its keys: {}",
                        section_keys(key)
                    ),
                    _ => {
                        let section = key.rsplit_once('.').map_or("", |(s, _)| s);
                        match lookup(&defaults, section) {
                            Some(Value::Table(_)) => format!(
                                "unknown key (override `{key}={raw}`); known keys in [{section}]: {}",
                                section_keys(section)
                            ),
                            _ => format!(
                                "unknown key (override `{key}={raw}`); known sections: {}",
                                section_keys("")
                            ),
                        }
                    }
                };
                return Err(ConfigError::UnknownKey {
                    key: key.to_string(),
                    message,
                });
            };
            let value = typed(key, default, raw, &format!("from override `{key}={raw}`"))?;
            set(&mut table, key, value)?;
        }

        let config: ServiceConfig =
            serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| {
                let path = e.path().to_string();
                ConfigError::InvalidValue {
                    key: if path == "." {
                        "config".to_string()
                    } else {
                        path
                    },
                    message: e.inner().message().to_string(),
                }
            })?;
        config.validate()?;
        Ok(config)
    }
}

/// `ServiceConfig::default()` as a TOML table: the key tree and the type of
/// every key.
fn defaults_table() -> Table {
    Table::try_from(ServiceConfig::default()).expect("the defaults serialize to a TOML table")
}

/// Every leaf of `t`: `(dotted key, default value)`, sorted.
fn leaves(t: &Table) -> Vec<(String, Value)> {
    fn walk(t: &Table, prefix: &str, out: &mut Vec<(String, Value)>) {
        for (k, v) in t {
            let key = join(prefix, k);
            match v {
                Value::Table(sub) => walk(sub, &key, out),
                _ => out.push((key, v.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk(t, "", &mut out);
    out
}

/// The leaf keys in declaration order (the order the serializer writes
/// them), falling back to sorted order for any it did not find.
fn key_order() -> Vec<String> {
    let text = toml::to_string(&ServiceConfig::default()).expect("the defaults serialize");
    let all: Vec<String> = leaves(&defaults_table())
        .into_iter()
        .map(|(k, _)| k)
        .collect();
    let mut section = String::new();
    let mut out = Vec::with_capacity(all.len());
    for line in text.lines().map(str::trim) {
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = name.trim().to_string();
        } else if let Some((name, _)) = line.split_once('=') {
            let key = join(&section, name.trim());
            if all.contains(&key) && !out.contains(&key) {
                out.push(key);
            }
        }
    }
    for key in all {
        if !out.contains(&key) {
            out.push(key);
        }
    }
    out
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The value at dotted `key` in `t`.
fn lookup<'a>(t: &'a Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// The keys and subsections of the section `prefix` (`""`: the sections),
/// in declaration order, comma-separated.
fn section_keys(prefix: &str) -> String {
    let mut out: Vec<String> = Vec::new();
    for key in key_order() {
        let rest = if prefix.is_empty() {
            Some(key.as_str())
        } else {
            key.strip_prefix(prefix).and_then(|r| r.strip_prefix('.'))
        };
        if let Some(rest) = rest {
            let name = rest.split('.').next().unwrap_or(rest).to_string();
            if !out.contains(&name) {
                out.push(name);
            }
        }
    }
    out.join(", ")
}

/// `type_str` with its article: "an integer", "a string".
fn a(type_str: &str) -> String {
    match type_str.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => format!("an {type_str}"),
        _ => format!("a {type_str}"),
    }
}

/// Refuses keys of `t` that the defaults do not have, naming the full key.
fn check_known(t: &Table, defaults: &Table, prefix: &str, from: &str) -> Result<(), ConfigError> {
    for (k, v) in t {
        let key = join(prefix, k);
        match defaults.get(k) {
            None => {
                let what = if prefix.is_empty() {
                    format!("known sections: {}", section_keys(""))
                } else {
                    format!("known keys in [{prefix}]: {}", section_keys(prefix))
                };
                return Err(ConfigError::UnknownKey {
                    key,
                    message: format!("unknown key{from} ({what})"),
                });
            }
            Some(Value::Table(sub)) => match v {
                Value::Table(vt) => check_known(vt, sub, &key, from)?,
                other => {
                    return Err(ConfigError::InvalidValue {
                        key: key.clone(),
                        message: format!(
                            "expected a table [{key}], got {}{from}",
                            a(other.type_str())
                        ),
                    });
                }
            },
            Some(_) => {}
        }
    }
    Ok(())
}

/// Parses `raw` as the type of `default` (the value at `key`).
fn typed(key: &str, default: &Value, raw: &str, from: &str) -> Result<Value, ConfigError> {
    let bad = |what: &str| ConfigError::InvalidValue {
        key: key.to_string(),
        message: format!("expected {what}, got {raw:?} ({from})"),
    };
    let s = raw.trim();
    match default {
        Value::String(_) => Ok(Value::String(raw.to_string())),
        Value::Integer(_) => s
            .parse::<i64>()
            .map(Value::Integer)
            .map_err(|_| bad("an integer")),
        Value::Float(_) => s
            .parse::<f64>()
            .map(Value::Float)
            .map_err(|_| bad("a number")),
        Value::Boolean(_) => match s.to_ascii_lowercase().as_str() {
            "true" => Ok(Value::Boolean(true)),
            "false" => Ok(Value::Boolean(false)),
            _ => Err(bad("true or false")),
        },
        other => Err(bad(&a(other.type_str()))),
    }
}

/// Sets the dotted `key` in `t`, creating sections as needed.
fn set(t: &mut Table, key: &str, value: Value) -> Result<(), ConfigError> {
    let (sections, leaf) = match key.rsplit_once('.') {
        Some((s, l)) => (Some(s), l),
        None => (None, key),
    };
    let mut cur = t;
    let mut path = String::new();
    for part in sections.into_iter().flat_map(|s| s.split('.')) {
        path = join(&path, part);
        let entry = cur
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        cur = match entry {
            Value::Table(sub) => sub,
            other => {
                return Err(ConfigError::InvalidValue {
                    key: path.clone(),
                    message: format!("expected a table [{path}], got {}", a(other.type_str())),
                });
            }
        };
    }
    cur.insert(leaf.to_string(), value);
    Ok(())
}

fn in_range<T: PartialOrd + fmt::Display>(
    key: &str,
    x: T,
    range: RangeInclusive<T>,
) -> Result<(), ConfigError> {
    if range.contains(&x) {
        Ok(())
    } else {
        Err(invalid(
            key,
            format!("must be in {}..={}, got {x}", range.start(), range.end()),
        ))
    }
}

fn invalid(key: &str, message: String) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_string(),
        message,
    }
}

/// A TOML syntax error as one line: `line L, column C: message`.
fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim();
    match e.span() {
        Some(span) => {
            let at = span.start.min(text.len());
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let col = before
                .rsplit_once('\n')
                .map_or(before, |(_, l)| l)
                .chars()
                .count()
                + 1;
            format!("TOML syntax error at line {line}, column {col}: {message}")
        }
        None => format!("TOML syntax error: {message}"),
    }
}

/// A socket address as a string (`"127.0.0.1:50051"`, `"[::1]:50051"`).
mod addr {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::net::SocketAddr;

    pub(super) fn serialize<S: Serializer>(a: &SocketAddr, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(a)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<SocketAddr, D::Error> {
        let s = String::deserialize(d)?;
        parse(&s).map_err(serde::de::Error::custom)
    }

    pub(super) fn parse(s: &str) -> Result<SocketAddr, String> {
        s.trim().parse().map_err(|_| {
            format!(
                "expected a socket address, an IP address and a port such as \
                 \"127.0.0.1:50051\" or \"[::]:50051\", got {s:?}"
            )
        })
    }
}

/// An optional socket address; `""` is `None`.
mod opt_addr {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::net::SocketAddr;

    pub(super) fn serialize<S: Serializer>(
        a: &Option<SocketAddr>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match a {
            Some(a) => s.collect_str(a),
            None => s.serialize_str(""),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<SocketAddr>, D::Error> {
        let s = String::deserialize(d)?;
        if s.trim().is_empty() {
            return Ok(None);
        }
        super::addr::parse(&s)
            .map(Some)
            .map_err(|e| serde::de::Error::custom(format!("{e}, or \"\" for none")))
    }
}

/// An optional path; `""` is `None`.
mod opt_path {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::path::PathBuf;

    pub(super) fn serialize<S: Serializer>(p: &Option<PathBuf>, s: S) -> Result<S::Ok, S::Error> {
        match p {
            Some(p) => match p.to_str() {
                Some(p) => s.serialize_str(p),
                None => Err(serde::ser::Error::custom("path is not valid UTF-8")),
            },
            None => s.serialize_str(""),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<PathBuf>, D::Error> {
        let s = String::deserialize(d)?;
        Ok((!s.is_empty()).then(|| PathBuf::from(s)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn none() -> Vec<(String, String)> {
        Vec::new()
    }

    #[test]
    fn config_keys_cover_the_defaults_in_declaration_order() {
        let keys: Vec<String> = ServiceConfig::keys().into_iter().map(|(k, _)| k).collect();
        let mut sorted: Vec<String> = leaves(&defaults_table())
            .into_iter()
            .map(|(k, _)| k)
            .collect();
        sorted.sort();
        let mut got = keys.clone();
        got.sort();
        assert_eq!(got, sorted);
        assert_eq!(keys[0], "server.listen");
        assert_eq!(keys[1], "server.rest_listen");
        let pos = |k: &str| keys.iter().position(|x| x == k).unwrap();
        assert!(pos("server.log_format") < pos("robot.file"));
        assert!(pos("table.engine") < pos("verifier.time_step"));
        assert!(pos("verifier.braking.step") < pos("tls.cert"));
        assert_eq!(keys.len(), 9 + 1 + 3 + 9 + 3 + 3);
    }

    #[test]
    fn config_env_names_are_unique_and_exact() {
        let keys = ServiceConfig::keys();
        let mut names: Vec<&str> = keys.iter().map(|(_, e)| e.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), keys.len());
        assert!(keys.iter().any(
            |(k, e)| k == "verifier.braking.t_min" && e == "REACHGUARD_VERIFIER_BRAKING_T_MIN"
        ));
        for allowed in ENV_ALLOWED {
            assert!(!names.contains(allowed));
        }
    }

    #[test]
    fn config_defaults_are_valid_and_round_trip() {
        let d = ServiceConfig::default();
        d.validate().unwrap();
        let text = d.to_toml_string();
        let back = ServiceConfig::from_toml_str(&text, "<string>", none(), &[]).unwrap();
        assert_eq!(back, d);
        assert_eq!(
            ServiceConfig::from_toml_str("", "<string>", none(), &[]).unwrap(),
            d
        );
    }

    #[test]
    fn config_syntax_error_has_line_and_column() {
        let e = ServiceConfig::from_toml_str("[server]\nlisten = = 1\n", "f.toml", none(), &[])
            .unwrap_err();
        assert!(matches!(e, ConfigError::Syntax { .. }));
        assert_eq!(e.key(), "f.toml");
        assert!(e.message().contains("line 2, column"), "{e}");
    }

    #[test]
    fn config_set_creates_sections() {
        let mut t = Table::new();
        set(&mut t, "verifier.braking.t_max", Value::Float(0.3)).unwrap();
        assert_eq!(
            lookup(&t, "verifier.braking.t_max"),
            Some(&Value::Float(0.3))
        );
        let mut t: Table = toml::from_str("server = 1").unwrap();
        let e = set(&mut t, "server.listen", Value::String("x".into())).unwrap_err();
        assert_eq!(e.key(), "server");
    }

    #[test]
    fn config_section_keys_in_declaration_order() {
        assert_eq!(section_keys(""), "server, robot, table, verifier, tls");
        assert_eq!(section_keys("table"), "path, grid, engine");
        assert_eq!(section_keys("verifier.braking"), "t_min, t_max, step");
        assert!(
            section_keys("verifier").ends_with("continuity_tolerance, braking, floors"),
            "{}",
            section_keys("verifier")
        );
        assert_eq!(section_keys("verifier.floors"), "v_max, response_time");
        assert_eq!(a("integer"), "an integer");
        assert_eq!(a("string"), "a string");
    }

    #[test]
    fn config_parse_override() {
        assert_eq!(
            parse_override("server.listen=0.0.0.0:1").unwrap(),
            ("server.listen".to_string(), "0.0.0.0:1".to_string())
        );
        assert_eq!(
            parse_override("table.grid=q2=3").unwrap().1,
            "q2=3".to_string()
        );
        assert!(parse_override("novalue").is_err());
        assert!(parse_override("=1").is_err());
    }
}
