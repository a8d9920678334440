//! The checks of a deserialized configuration that serde cannot make:
//! ranges, settings that must agree with each other, and the verifier's own
//! check ([`ServiceConfig::validate`]; the ranges are those of
//! `config/reachguard.toml` and `docs/contract.md` §9).

use std::fmt;
use std::ops::RangeInclusive;

use super::error::ConfigError;
use super::sections::{ServerConfig, ServiceConfig, TableConfig, TlsConfig};

impl ServiceConfig {
    /// Checks ranges and consistency; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_server(&self.server)?;
        check_table(&self.table)?;
        // the verifier's own check, the one every user of the settings calls
        self.verifier
            .check()
            .map_err(|e| invalid(&format!("verifier.{}", e.field), e.message))?;
        check_tls(&self.tls)
    }
}

/// `[server]`: the ranges, and REST's own address apart from gRPC's.
fn check_server(s: &ServerConfig) -> Result<(), ConfigError> {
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
    Ok(())
}

/// `[table]`: a path and a grid.
fn check_table(t: &TableConfig) -> Result<(), ConfigError> {
    if t.path.as_os_str().is_empty() {
        return Err(invalid("table.path", "must not be empty".to_string()));
    }
    if t.grid.trim().is_empty() {
        return Err(invalid(
            "table.grid",
            "must not be empty (e.g. \"default\" or \"paper\")".to_string(),
        ));
    }
    Ok(())
}

/// `[tls]`: certificate and key together, a client CA only with both.
fn check_tls(t: &TlsConfig) -> Result<(), ConfigError> {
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

/// Refuses `x` outside `range`, naming `key` and the range.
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

/// A [`ConfigError::Invalid`] about `key`.
fn invalid(key: &str, message: String) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_string(),
        message,
    }
}
