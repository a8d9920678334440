//! The service configuration: defaults, the shipped file, precedence of file,
//! environment and command line, and errors that name the key.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use reachguard::service::config::{
    ConfigError, ENV_ALLOWED, EngineKind, LogFormat, ServiceConfig, env_name, parse_override,
};

const SHIPPED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/config/reachguard.toml");

fn env(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn cli(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    env(pairs)
}

/// Loads `text` as the file, with no environment and no overrides.
fn from_str(text: &str) -> Result<ServiceConfig, ConfigError> {
    ServiceConfig::from_toml_str(text, "test.toml", env(&[]), &[])
}

fn with_cli(pairs: &[(&str, &str)]) -> Result<ServiceConfig, ConfigError> {
    ServiceConfig::load(None, env(&[]), &cli(pairs))
}

fn with_env(pairs: &[(&str, &str)]) -> Result<ServiceConfig, ConfigError> {
    ServiceConfig::load(None, env(pairs), &[])
}

/// Asserts an error whose key is `key` and whose Display starts with `key: `.
#[track_caller]
fn assert_names(r: Result<ServiceConfig, ConfigError>, key: &str) -> ConfigError {
    let e = r.expect_err("expected a configuration error");
    assert_eq!(e.key(), key, "{e}");
    assert!(e.to_string().starts_with(&format!("{key}: ")), "{e}");
    e
}

/// A scratch file unique to the test (tests run in parallel).
fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reachguard-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn defaults() {
    let d = ServiceConfig::default();
    assert_eq!(
        d.server.listen,
        "127.0.0.1:50051".parse::<SocketAddr>().unwrap()
    );
    assert_eq!(d.server.rest_listen, None);
    assert_eq!(d.server.worker_threads, 0);
    assert_eq!(d.server.max_request_bytes, 1 << 20);
    assert_eq!(d.server.deadline_ms, 100);
    assert_eq!(d.server.deadline(), std::time::Duration::from_millis(100));
    assert_eq!(d.server.concurrency_limit, 32);
    assert!(d.server.debug_routes);
    assert_eq!(d.server.log_format, LogFormat::Text);
    assert_eq!(d.robot.file, None);
    assert_eq!(d.table.path, Path::new("tables/puma560-default.rgcells"));
    assert_eq!(d.table.grid, "default");
    assert_eq!(d.table.engine, EngineKind::Table);
    assert_eq!(d.verifier, reachguard::verify::VerifierConfig::default());
    assert_eq!(
        d.verifier.braking,
        reachguard::verify::BrakingConfig::default()
    );
    assert_eq!(d.tls.cert, None);
    assert!(!d.tls.enabled() && !d.tls.mutual());
    // no file, no environment, no overrides; an empty file; empty sections
    assert_eq!(ServiceConfig::load(None, env(&[]), &[]).unwrap(), d);
    assert_eq!(from_str("").unwrap(), d);
    assert_eq!(
        from_str("[server]\n[robot]\n[table]\n[verifier]\n[verifier.braking]\n[tls]\n").unwrap(),
        d
    );
}

#[test]
fn shipped_file_is_the_defaults() {
    let loaded = ServiceConfig::load(Some(Path::new(SHIPPED)), [], &[]).unwrap();
    assert_eq!(loaded, ServiceConfig::default());
    // and it names every key, with its environment variable in a comment
    let text = std::fs::read_to_string(SHIPPED).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    for (key, env_var) in ServiceConfig::keys() {
        let mut v = table.get(key.split('.').next().unwrap());
        for part in key.split('.').skip(1) {
            v = v.and_then(|v| v.as_table()).and_then(|t| t.get(part));
        }
        assert!(v.is_some(), "{key} missing from config/reachguard.toml");
        assert!(
            text.contains(&env_var),
            "{env_var} not mentioned in the file"
        );
    }
}

#[test]
fn to_toml_string_round_trips() {
    let c = with_cli(&[
        ("server.rest_listen", "127.0.0.1:8080"),
        ("robot.file", "config/robots/puma560.toml"),
        ("table.engine", "intersection"),
        ("server.log_format", "json"),
        ("tls.cert", "c.pem"),
        ("tls.key", "k.pem"),
        ("tls.client_ca", "ca.pem"),
        ("verifier.braking.t_max", "0.4"),
    ])
    .unwrap();
    let back = ServiceConfig::from_toml_str(&c.to_toml_string(), "x", env(&[]), &[]).unwrap();
    assert_eq!(back, c);
    assert!(c.tls.mutual());
}

#[test]
fn partial_braking_section() {
    let c = from_str("[verifier.braking]\nt_max = 0.3\n").unwrap();
    assert_eq!(c.verifier.braking.t_max, 0.3);
    assert_eq!(c.verifier.braking.t_min, 0.02);
    assert_eq!(c.verifier.braking.step, 0.02);
    assert_eq!(c.verifier.time_step, 0.004);
}

#[test]
fn file_values_and_types() {
    let c = from_str(
        r#"
[server]
listen = "0.0.0.0:6000"
rest_listen = "[::1]:6001"
worker_threads = 4
debug_routes = false
log_format = "json"
[robot]
file = "robots/ur5.toml"
[table]
engine = "direct"
grid = "paper"
[verifier]
time_step = 0.002
max_candidates = 8
window = 1
[tls]
cert = "server.pem"
key = "server.key"
"#,
    )
    .unwrap();
    assert_eq!(
        c.server.listen,
        "0.0.0.0:6000".parse::<SocketAddr>().unwrap()
    );
    assert_eq!(c.server.rest_listen, Some("[::1]:6001".parse().unwrap()));
    assert_eq!(c.server.worker_threads, 4);
    assert!(!c.server.debug_routes);
    assert_eq!(c.server.log_format, LogFormat::Json);
    assert_eq!(c.robot.file.as_deref(), Some(Path::new("robots/ur5.toml")));
    assert_eq!(c.table.engine, EngineKind::Direct);
    assert_eq!(c.table.grid, "paper");
    assert_eq!(c.verifier.time_step, 0.002);
    assert_eq!(c.verifier.max_candidates, 8);
    assert_eq!(c.verifier.window, 1);
    assert!(c.tls.enabled() && !c.tls.mutual());
    // an integer where a float is expected is fine
    assert_eq!(
        from_str("[verifier]\nmax_horizon = 3\n")
            .unwrap()
            .verifier
            .max_horizon,
        3.0
    );
}

#[test]
fn precedence_cli_over_env_over_file_over_default() {
    let path = scratch(
        "precedence.toml",
        "[server]\ndeadline_ms = 10\nconcurrency_limit = 10\nworker_threads = 10\n",
    );
    let c = ServiceConfig::load(
        Some(&path),
        env(&[
            ("REACHGUARD_SERVER_CONCURRENCY_LIMIT", "20"),
            ("REACHGUARD_SERVER_WORKER_THREADS", "20"),
            ("PATH", "/usr/bin"),
            ("HOME", "/root"),
        ]),
        &cli(&[("server.worker_threads", "30")]),
    )
    .unwrap();
    assert_eq!(c.server.deadline_ms, 10, "file over default");
    assert_eq!(c.server.concurrency_limit, 20, "env over file");
    assert_eq!(c.server.worker_threads, 30, "CLI over env");
    assert_eq!(c.server.max_request_bytes, 1 << 20, "default");
    // the later of two overrides of one key wins
    let c = with_cli(&[("server.deadline_ms", "5"), ("server.deadline_ms", "6")]).unwrap();
    assert_eq!(c.server.deadline_ms, 6);
}

#[test]
fn every_key_is_reachable_through_env() {
    let keys = ServiceConfig::keys();
    assert_eq!(keys.len(), 28);
    let defaults = toml::Table::try_from(ServiceConfig::default()).unwrap();
    for (key, env_var) in &keys {
        assert_eq!(env_var, &env_name(key));
        assert!(env_var.starts_with("REACHGUARD_"));
        let mut v = defaults.get(key.split('.').next().unwrap());
        for part in key.split('.').skip(1) {
            v = v.and_then(|v| v.as_table()).and_then(|t| t.get(part));
        }
        // a valid value of the key's type, different from the default
        let value = match (key.as_str(), v.unwrap()) {
            ("server.listen", _) => "0.0.0.0:7000".to_string(),
            ("server.rest_listen", _) => "127.0.0.1:7001".to_string(),
            ("server.log_format", _) => "json".to_string(),
            ("table.engine", _) => "direct".to_string(),
            ("verifier.floors.v_max", _) => "2.5".to_string(),
            ("tls.cert" | "tls.key" | "tls.client_ca", _) => "x.pem".to_string(),
            (_, toml::Value::String(_)) => "changed".to_string(),
            (_, toml::Value::Integer(i)) => (i + 1).to_string(),
            (_, toml::Value::Float(f)) => (f * 0.5).to_string(),
            (_, toml::Value::Boolean(b)) => (!b).to_string(),
            (_, other) => panic!("{key}: unexpected type {other:?}"),
        };
        // TLS keys depend on each other: give them together
        let mut vars = vec![(env_var.clone(), value.clone())];
        if key.starts_with("tls.") {
            for k in ["REACHGUARD_TLS_CERT", "REACHGUARD_TLS_KEY"] {
                if k != env_var {
                    vars.push((k.to_string(), "other.pem".to_string()));
                }
            }
        }
        let c = ServiceConfig::load(None, vars, &[])
            .unwrap_or_else(|e| panic!("{env_var}={value}: {e}"));
        assert_ne!(c, ServiceConfig::default(), "{env_var} had no effect");
        // the effect is at the key: the loaded table holds the value there
        let t = toml::Table::try_from(&c).unwrap();
        let mut got = t.get(key.split('.').next().unwrap());
        for part in key.split('.').skip(1) {
            got = got.and_then(|v| v.as_table()).and_then(|t| t.get(part));
        }
        match got.unwrap() {
            toml::Value::String(s) => assert_eq!(s, &value, "{env_var}"),
            toml::Value::Float(f) => assert_eq!(*f, value.parse::<f64>().unwrap(), "{env_var}"),
            other => assert_eq!(other.to_string(), value, "{env_var}"),
        }
    }
}

#[test]
fn typed_env_values() {
    let c = with_env(&[
        ("REACHGUARD_SERVER_LISTEN", "0.0.0.0:9000"),
        ("REACHGUARD_SERVER_DEADLINE_MS", "250"),
        ("REACHGUARD_SERVER_DEBUG_ROUTES", "false"),
        ("REACHGUARD_SERVER_LOG_FORMAT", "json"),
        ("REACHGUARD_VERIFIER_BRAKING_T_MIN", "0.04"),
        ("REACHGUARD_VERIFIER_TIME_STEP", "0.01"),
        ("REACHGUARD_TABLE_ENGINE", "intersection"),
        ("REACHGUARD_ROBOT_FILE", "r.toml"),
        ("REACHGUARD_TLS_CERT", "c.pem"),
        ("REACHGUARD_TLS_KEY", "k.pem"),
        ("REACHGUARD_TLS_CLIENT_CA", "ca.pem"),
        ("REACHGUARD_CONFIG", "ignored.toml"),
        ("REACHGUARD_LOG", "debug"),
    ])
    .unwrap();
    assert_eq!(
        c.server.listen,
        "0.0.0.0:9000".parse::<SocketAddr>().unwrap()
    );
    assert_eq!(c.server.deadline_ms, 250);
    assert!(!c.server.debug_routes);
    assert_eq!(c.server.log_format, LogFormat::Json);
    assert_eq!(c.verifier.braking.t_min, 0.04);
    assert_eq!(c.verifier.time_step, 0.01);
    assert_eq!(c.table.engine, EngineKind::Intersection);
    assert_eq!(c.robot.file.as_deref(), Some(Path::new("r.toml")));
    assert_eq!(c.tls.client_ca.as_deref(), Some(Path::new("ca.pem")));
    assert!(c.tls.mutual());
    assert_eq!(ENV_ALLOWED, &["REACHGUARD_CONFIG", "REACHGUARD_LOG"]);
    // an empty string clears an optional setting from the file
    let c = ServiceConfig::from_toml_str(
        "[robot]\nfile = \"r.toml\"\n[server]\nrest_listen = \"127.0.0.1:1\"\n",
        "f",
        env(&[
            ("REACHGUARD_ROBOT_FILE", ""),
            ("REACHGUARD_SERVER_REST_LISTEN", ""),
        ]),
        &[],
    )
    .unwrap();
    assert_eq!(c.robot.file, None);
    assert_eq!(c.server.rest_listen, None);
}

#[test]
fn unknown_key_in_file() {
    let e = assert_names(
        from_str("[server]\nlisten_port = 1\n"),
        "server.listen_port",
    );
    assert!(matches!(e, ConfigError::UnknownKey { .. }));
    assert!(e.message().contains("test.toml"), "{e}");
    assert_names(from_str("[servers]\nlisten = \"x\"\n"), "servers");
    assert_names(
        from_str("[verifier.braking]\ntmax = 1.0\n"),
        "verifier.braking.tmax",
    );
    assert_names(from_str("[verifier]\nbraking = 1\n"), "verifier.braking");
}

#[test]
fn unknown_key_via_cli() {
    let e = assert_names(with_cli(&[("server.port", "1")]), "server.port");
    assert!(matches!(e, ConfigError::UnknownKey { .. }));
    assert_names(with_cli(&[("server", "1")]), "server");
    assert_names(with_cli(&[("SERVER.LISTEN", "0.0.0.0:1")]), "SERVER.LISTEN");
}

#[test]
fn unknown_env_var() {
    let e = assert_names(
        with_env(&[("REACHGUARD_SERVER_PORT", "1")]),
        "REACHGUARD_SERVER_PORT",
    );
    assert!(matches!(e, ConfigError::UnknownKey { .. }));
    // other prefixes are not ours
    with_env(&[
        ("REACHGUARDX", "1"),
        ("RUST_LOG", "x"),
        ("reachguard_server_port", "1"),
    ])
    .unwrap();
}

#[test]
fn wrong_type() {
    // from the command line and the environment: typed after the default
    let e = assert_names(
        with_cli(&[("server.deadline_ms", "fast")]),
        "server.deadline_ms",
    );
    assert!(matches!(e, ConfigError::InvalidValue { .. }));
    assert!(e.message().contains("fast"), "{e}");
    let e = assert_names(
        with_env(&[("REACHGUARD_SERVER_DEADLINE_MS", "fast")]),
        "server.deadline_ms",
    );
    assert!(e.message().contains("REACHGUARD_SERVER_DEADLINE_MS"), "{e}");
    assert_names(
        with_env(&[("REACHGUARD_SERVER_DEBUG_ROUTES", "yes")]),
        "server.debug_routes",
    );
    assert_names(
        with_cli(&[("verifier.time_step", "small")]),
        "verifier.time_step",
    );
    assert_names(
        with_cli(&[("server.worker_threads", "-1")]),
        "server.worker_threads",
    );
    // in the file: serde's error at the dotted path
    let e = assert_names(
        from_str("[server]\ndeadline_ms = \"fast\"\n"),
        "server.deadline_ms",
    );
    assert!(e.message().contains("invalid type"), "{e}");
    assert_names(
        from_str("[verifier.braking]\nstep = \"x\"\n"),
        "verifier.braking.step",
    );
    assert_names(
        from_str("[server]\ndebug_routes = 1\n"),
        "server.debug_routes",
    );
    assert_names(from_str("server = 3\n"), "server");
}

#[test]
fn out_of_range() {
    for (key, value, msg) in [
        ("server.deadline_ms", "0", "must be in 1..=60000, got 0"),
        (
            "server.deadline_ms",
            "60001",
            "must be in 1..=60000, got 60001",
        ),
        (
            "server.concurrency_limit",
            "0",
            "must be in 1..=4096, got 0",
        ),
        ("server.concurrency_limit", "4097", "must be in 1..=4096"),
        (
            "server.max_request_bytes",
            "67108865",
            "must be in 1024..=67108864",
        ),
        (
            "server.max_request_bytes",
            "1023",
            "must be in 1024..=67108864",
        ),
        (
            "server.worker_threads",
            "1025",
            "must be in 0..=1024, got 1025",
        ),
        ("verifier.time_step", "0", "must be in (0, 0.1] s, got 0"),
        ("verifier.time_step", "-0.004", "must be in (0, 0.1] s"),
        (
            "verifier.time_step",
            "inf",
            "must be in (0, 0.1] s, got inf",
        ),
        (
            "verifier.time_step",
            "NaN",
            "must be in (0, 0.1] s, got NaN",
        ),
        // the verifier's own ranges, checked before anything binds (issue #10, item 5)
        (
            "verifier.time_step",
            "0.5",
            "must be in (0, 0.1] s, got 0.5",
        ),
        (
            "verifier.max_horizon",
            "0.001",
            "must be in (time_step, 60] s",
        ),
        ("verifier.window", "0", "must be in 1..=4096"),
        (
            "verifier.braking.t_max",
            "inf",
            "must be in (0, max_horizon) s, got inf",
        ),
        (
            "verifier.braking.t_min",
            "0.6",
            "must be in (0, braking.t_max = 0.5] s, got 0.6",
        ),
        ("verifier.floors.v_max", "1.5", "must be in [1.6, 20] m/s"),
        ("verifier.floors.response_time", "0", "must be in (0, 1] s"),
        ("table.grid", "", "must not be empty"),
        ("table.grid", "  ", "must not be empty"),
        ("table.path", "", "must not be empty"),
    ] {
        let e = assert_names(with_cli(&[(key, value)]), key);
        assert!(matches!(e, ConfigError::Invalid { .. }), "{e}");
        assert!(e.message().contains(msg), "{key}={value}: {e}");
    }
    assert_eq!(
        with_cli(&[("server.concurrency_limit", "0")])
            .unwrap_err()
            .to_string(),
        "server.concurrency_limit: must be in 1..=4096, got 0"
    );
    // the edges are fine
    with_cli(&[
        ("server.deadline_ms", "60000"),
        ("server.concurrency_limit", "4096"),
        ("server.max_request_bytes", "67108864"),
        ("server.worker_threads", "1024"),
    ])
    .unwrap();
    // a negative time step in the file is caught here too (and would be by the Verifier)
    assert_names(
        from_str("[verifier]\ntime_step = -1.0\n"),
        "verifier.time_step",
    );
    // every verifier range is checked by the loader too: one validation,
    // before anything binds
    assert_names(
        with_cli(&[("verifier.max_candidates", "0")]),
        "verifier.max_candidates",
    );
}

#[test]
fn bad_listen_address() {
    let e = assert_names(
        from_str("[server]\nlisten = \"localhost\"\n"),
        "server.listen",
    );
    assert!(e.message().contains("socket address"), "{e}");
    assert_names(with_cli(&[("server.listen", "1.2.3.4")]), "server.listen");
    assert_names(
        with_env(&[("REACHGUARD_SERVER_LISTEN", "127.0.0.1:99999")]),
        "server.listen",
    );
    assert_names(
        with_cli(&[("server.rest_listen", "nope")]),
        "server.rest_listen",
    );
    assert_names(
        with_cli(&[("server.rest_listen", "127.0.0.1:50051")]),
        "server.rest_listen",
    );
    // two ephemeral ports on one address are fine
    with_cli(&[
        ("server.listen", "127.0.0.1:0"),
        ("server.rest_listen", "127.0.0.1:0"),
    ])
    .unwrap();
}

#[test]
fn bad_engine_and_log_format() {
    let e = assert_names(with_cli(&[("table.engine", "fast")]), "table.engine");
    assert!(e.message().contains("unknown variant"), "{e}");
    assert_names(from_str("[table]\nengine = \"Table\"\n"), "table.engine");
    let e = assert_names(
        with_env(&[("REACHGUARD_SERVER_LOG_FORMAT", "xml")]),
        "server.log_format",
    );
    assert!(e.message().contains("json"), "{e}");
}

#[test]
fn tls_consistency() {
    assert_names(with_cli(&[("tls.key", "k.pem")]), "tls.key");
    assert_names(with_cli(&[("tls.cert", "c.pem")]), "tls.cert");
    assert_names(with_cli(&[("tls.client_ca", "ca.pem")]), "tls.client_ca");
    assert_names(
        with_cli(&[("tls.client_ca", "ca.pem"), ("tls.key", "k.pem")]),
        "tls.key",
    );
    let c = with_cli(&[("tls.cert", "c.pem"), ("tls.key", "k.pem")]).unwrap();
    assert!(c.tls.enabled() && !c.tls.mutual());
}

#[test]
fn file_errors() {
    let missing = Path::new("/nonexistent/reachguard.toml");
    let e = assert_names(
        ServiceConfig::load(Some(missing), env(&[]), &[]),
        "/nonexistent/reachguard.toml",
    );
    assert!(matches!(e, ConfigError::Read { .. }));
    let path = scratch("syntax.toml", "[server]\ndeadline_ms = 5\nlisten = \n");
    let e = assert_names(
        ServiceConfig::load(Some(&path), env(&[]), &[]),
        &path.display().to_string(),
    );
    assert!(matches!(e, ConfigError::Syntax { .. }));
    assert!(e.message().contains("line 3, column"), "{e}");
    assert!(!e.message().contains('\n'), "one line: {e}");
}

#[test]
fn override_parsing() {
    assert_eq!(
        parse_override("server.deadline_ms=5").unwrap(),
        ("server.deadline_ms".to_string(), "5".to_string())
    );
    let e = parse_override("server.deadline_ms").unwrap_err();
    assert_eq!(e.key(), "server.deadline_ms");
    let c = ServiceConfig::load(
        None,
        env(&[]),
        &[parse_override("table.grid=q2=21,q3=21,q4=5,q5=5").unwrap()],
    )
    .unwrap();
    assert_eq!(c.table.grid, "q2=21,q3=21,q4=5,q5=5");
}
