//! The sections of the service configuration and their defaults: one struct
//! per TOML section (`[server]`, `[robot]`, `[table]`, `[tls]`; `[verifier]`
//! is [`VerifierConfig`], the verifier's own), with the ranges the values
//! must lie in and the text forms of addresses and paths. Every key is listed
//! with its default, unit and range in `config/reachguard.toml`; the keys
//! that shape the wire contract in `docs/contract.md` §9, the configuration
//! as a whole in `docs/design.md` §5.

use std::fmt;
use std::net::SocketAddr;
use std::ops::RangeInclusive;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::cells::{CellError, CellTable, TorqueEngine};
use crate::robot::RobotModel;
use crate::verify::VerifierConfig;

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
