//! Unit tests of the configuration: the key tree, the environment names,
//! the defaults, syntax errors, dotted-key edits and overrides.

use toml::{Table, Value};

use super::keys::{a, defaults_table, leaves, lookup, section_keys, set};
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
