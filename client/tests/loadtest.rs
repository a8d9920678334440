//! The load test, CI-sized: `reachguard-sim loadtest` against the real
//! service (started in-process on 127.0.0.1:0, its table built in a
//! temporary directory) over all three transports, open and closed loop, a
//! few seconds each with a loose bound, so the tool keeps working; its
//! verdicts must be the ones recorded in the mix; `record-mix` records a
//! mix the load test takes; and bad options are refused, naming the
//! option, before any load is sent.

use std::process::Command;
use std::time::Duration;

use reachguard_sim::service::{serve, wait_ready};

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reachguard-sim"))
}

/// `reachguard-sim loadtest --addr ADDR ARGS… --json JSON`: exit code,
/// stdout, stderr.
fn loadtest(addr: &str, args: &[&str], json: &std::path::Path) -> (Option<i32>, String, String) {
    let out = sim()
        .args(["loadtest", "--addr", addr])
        .args(args)
        .arg("--json")
        .arg(json)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_load_test_drives_every_transport_and_checks_its_p99() {
    let dir = std::env::temp_dir().join(format!("reachguard-sim-loadtest-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let service = rt
        .block_on(serve(&[format!(
            "table.path={}",
            dir.join("puma560.rgcells").display()
        )]))
        .expect("the service starts");
    rt.block_on(wait_ready(service.addr, Duration::from_secs(600)))
        .expect("the service gets ready");
    let addr = service.addr.to_string();

    // open loop, every transport, a loose p99 bound
    let open = dir.join("open.json");
    let (code, stdout, stderr) = loadtest(
        &addr,
        &[
            "--transport",
            "stream,unary,rest",
            "--rate",
            "40",
            "--duration",
            "2",
            "--warmup",
            "0.3",
            "--check-p99",
            "2000",
        ],
        &open,
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("check passed"), "{stderr}");
    assert!(
        stdout.contains("| gRPC stream | open 40/s, 4 ctl |"),
        "{stdout}"
    );
    let report = json(&open);
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (run, transport) in runs.iter().zip(["stream", "unary", "rest"]) {
        assert_eq!(run["settings"]["transport"], transport);
        // 2 s at 40/s: 80 requests in the window, every one answered
        assert_eq!(run["sent"], 80, "{transport}: {run}");
        assert_eq!(run["completed"], 80, "{transport}: {run}");
        assert!(run["errors"].as_object().unwrap().is_empty(), "{run}");
        // the service computed the verdicts the mix was recorded with
        // (if the verifier changed on purpose: `reachguard-sim record-mix`)
        assert_eq!(run["verdicts_differing"], 0, "{transport}: {run}");
        let lat = &run["latency_ms"];
        // the generator's lag, part of each latency, of every request sent
        let lag = &run["generator_lag_ms"];
        assert_eq!(lag["count"], 80, "{transport}: {run}");
        assert!(
            lag["max"].as_f64().unwrap() <= lat["max"].as_f64().unwrap(),
            "{transport}: {run}"
        );
        assert!(lat["p50"].as_f64().unwrap() > 0.0);
        assert!(lat["p50"].as_f64().unwrap() <= lat["p99"].as_f64().unwrap());
        assert!(lat["p99"].as_f64().unwrap() <= lat["max"].as_f64().unwrap());
        assert_eq!(
            run["classes"].as_array().unwrap().len(),
            8,
            "every class was sent"
        );
    }
    assert_eq!(report["mix"].as_object().unwrap().len(), 8);

    // closed loop on streams, one class; a p99 bound nobody meets fails
    let closed = dir.join("closed.json");
    let (code, _, stderr) = loadtest(
        &addr,
        &[
            "--closed",
            "--controllers",
            "2",
            "--duration",
            "1",
            "--warmup",
            "0.2",
            "--only",
            "near-4",
            "--check-p99",
            "0.001",
        ],
        &closed,
    );
    assert_eq!(code, Some(3), "{stderr}");
    assert!(
        stderr.contains("check failed: gRPC stream (closed, 2 ctl): p99"),
        "{stderr}"
    );
    let report = json(&closed);
    let run = &report["runs"][0];
    assert!(run["completed"].as_u64().unwrap() >= 10, "{run}");
    assert_eq!(run["completed"], run["sent"], "{run}");
    assert_eq!(run["verdicts_differing"], 0, "{run}");
    // no intended send times in the closed loop: no lag
    assert_eq!(run["generator_lag_ms"]["count"], 0, "{run}");
    assert_eq!(report["mix"], serde_json::json!({"near-4": 32}));

    // record-mix on two trajectories: files per class whose every line
    // obeys its class's rule, and the load test takes them as its mix
    let mix = dir.join("mix");
    let out = sim()
        .args([
            "record-mix",
            "--addr",
            &addr,
            "--trajectories",
            "2",
            "--per-class",
            "4",
            "--out",
        ])
        .arg(&mix)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("requests recorded; by class:"), "{stderr}");
    let mut lines = 0;
    for class in reachguard_sim::loadtest::CLASSES {
        for n in reachguard_sim::loadtest::CANDIDATE_COUNTS {
            let name = format!("{class}-{n}");
            let text = std::fs::read_to_string(mix.join(format!("{name}.jsonl"))).unwrap();
            assert!(text.starts_with(&format!("# {name}: ")), "{text}");
            let items = reachguard_sim::loadtest::parse_mix(&text, &name).unwrap();
            assert!(items.len() <= 4, "{name}: {} kept", items.len());
            for line in text.lines().filter(|l| l.starts_with('{')) {
                let r: reachguard_sim::loadtest::Recorded = serde_json::from_str(line).unwrap();
                assert_eq!(
                    reachguard_sim::loadtest::classify(&r).as_deref(),
                    Some(name.as_str())
                );
            }
            lines += items.len();
        }
    }
    assert!(
        lines >= 8,
        "two trajectories give requests of several classes: {lines}"
    );
    let out = sim()
        .args([
            "loadtest",
            "--addr",
            &addr,
            "--closed",
            "--controllers",
            "1",
        ])
        .args(["--duration", "0.5", "--warmup", "0", "--mix"])
        .arg(&mix)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("| gRPC stream | closed, 1 ctl |"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_options_are_refused_by_name_before_any_load() {
    for (args, expected) in [
        (
            &["--addr", "127.0.0.1:9", "--rate", "0"][..],
            "--rate: must be in (0, 100000]",
        ),
        (
            &["--addr", "127.0.0.1:9", "--controllers", "0"][..],
            "--controllers: must be in 1..=1024",
        ),
        (
            &["--addr", "127.0.0.1:9", "--duration=-1"][..],
            "--duration: must be a number of seconds",
        ),
        (
            &["--addr", "127.0.0.1:9", "--only", "nearby"][..],
            "--only nearby: no request",
        ),
        (
            &["--addr", "127.0.0.1:9", "--check-p99", "0"][..],
            "--check-p99: must be a positive",
        ),
        (
            &["--addr", "127.0.0.1:9", "--mix", "/nonexistent"][..],
            "/nonexistent: ",
        ),
        (
            &["--rate", "10"][..],
            "give --serve (start the service in-process) or --addr",
        ),
    ] {
        let out = sim().arg("loadtest").args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    let out = sim()
        .args(["loadtest", "--addr", "127.0.0.1:9", "--transport", "udp"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("\"udp\" is not a transport"), "{stderr}");
}
