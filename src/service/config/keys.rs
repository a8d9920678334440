//! The key tree of the configuration, read off the defaults: every dotted
//! key, its default value (hence its type) and its declaration order, and the
//! edits of a TOML table by dotted key that the environment and the overrides
//! make (`docs/design.md` §5, Configuration).

use toml::{Table, Value};

use super::error::ConfigError;
use super::sections::ServiceConfig;

/// `ServiceConfig::default()` as a TOML table: the key tree and the type of
/// every key.
pub(super) fn defaults_table() -> Table {
    Table::try_from(ServiceConfig::default()).expect("the defaults serialize to a TOML table")
}

/// Every leaf of `t`: `(dotted key, default value)`, sorted.
pub(super) fn leaves(t: &Table) -> Vec<(String, Value)> {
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
pub(super) fn key_order() -> Vec<String> {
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

/// `prefix.key`, or `key` at the top level.
pub(super) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The value at dotted `key` in `t`.
pub(super) fn lookup<'a>(t: &'a Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// The keys and subsections of the section `prefix` (`""`: the sections),
/// in declaration order, comma-separated.
pub(super) fn section_keys(prefix: &str) -> String {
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
pub(super) fn a(type_str: &str) -> String {
    match type_str.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => format!("an {type_str}"),
        _ => format!("a {type_str}"),
    }
}

/// Refuses keys of `t` that the defaults do not have, naming the full key.
pub(super) fn check_known(
    t: &Table,
    defaults: &Table,
    prefix: &str,
    from: &str,
) -> Result<(), ConfigError> {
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
pub(super) fn typed(
    key: &str,
    default: &Value,
    raw: &str,
    from: &str,
) -> Result<Value, ConfigError> {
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
pub(super) fn set(t: &mut Table, key: &str, value: Value) -> Result<(), ConfigError> {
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
