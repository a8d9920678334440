//! Where the configuration comes from and in which order (`docs/design.md`
//! §5, Configuration): the defaults, the TOML file, the `REACHGUARD_*`
//! environment variables and the command-line overrides, later sources
//! winning; [`ServiceConfig::load`] merges them, deserializes and validates.

use std::path::Path;

use toml::{Table, Value};

use super::error::ConfigError;
use super::keys::{
    check_known, defaults_table, key_order, leaves, lookup, section_keys, set, typed,
};
use super::sections::ServiceConfig;

/// The prefix of the environment variables of the configuration.
pub const ENV_PREFIX: &str = "REACHGUARD_";

/// Environment variables with the [`ENV_PREFIX`] that are not configuration
/// keys and are not errors: `REACHGUARD_CONFIG` (the configuration file, read
/// by the binary when no `--config` is given) and `REACHGUARD_LOG` (the log
/// filter, `tracing` env-filter syntax, e.g. `info,reachguard=debug`).
pub const ENV_ALLOWED: &[&str] = &["REACHGUARD_CONFIG", "REACHGUARD_LOG"];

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
        merge_env(&mut table, &leaves, env)?;
        merge_overrides(&mut table, &defaults, &leaves, overrides)?;

        let config = deserialize(table)?;
        config.validate()?;
        Ok(config)
    }
}

/// Sets in `table` the key of every `REACHGUARD_` variable of `env` (the
/// allowed others skipped), typed after its default in `leaves`; a variable
/// that names no key is refused.
fn merge_env(
    table: &mut Table,
    leaves: &[(String, Value)],
    env: impl IntoIterator<Item = (String, String)>,
) -> Result<(), ConfigError> {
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
        set(table, key, value)?;
    }
    Ok(())
}

/// Sets in `table` the key of every override, typed after its default in
/// `leaves`; a key that is not a leaf of `defaults` is refused, naming the
/// keys there are.
fn merge_overrides(
    table: &mut Table,
    defaults: &Table,
    leaves: &[(String, Value)],
    overrides: &[(String, String)],
) -> Result<(), ConfigError> {
    for (key, raw) in overrides {
        let key = key.trim();
        let Some((key, default)) = leaves.iter().find(|(k, _)| k == key) else {
            return Err(ConfigError::UnknownKey {
                key: key.to_string(),
                message: unknown_override(defaults, key, raw),
            });
        };
        let value = typed(key, default, raw, &format!("from override `{key}={raw}`"))?;
        set(table, key, value)?;
    }
    Ok(())
}

/// Why the override `key=raw` names no key of `defaults`: a section, an
/// unknown key of a known section, or an unknown section (with the keys or
/// sections there are).
fn unknown_override(defaults: &Table, key: &str, raw: &str) -> String {
    match lookup(defaults, key) {
        Some(Value::Table(_)) => format!(
            "is a section, not a key (override `{key}={raw}`); its keys: {}",
            section_keys(key)
        ),
        _ => {
            let section = key.rsplit_once('.').map_or("", |(s, _)| s);
            match lookup(defaults, section) {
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
    }
}

/// The merged `table` as a configuration; a value of the wrong type names
/// its dotted key (`config` for the whole).
fn deserialize(table: Table) -> Result<ServiceConfig, ConfigError> {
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
    })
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
