//! The real `reachguard serve` binary as a process: it builds the cell table
//! when the file is missing and loads it the next time; SIGTERM stops it with
//! success after finishing the requests in flight; an invalid configuration
//! (a bad key, value, file, robot, table or TLS file) refuses to start with a
//! non-zero exit and the key named; `--print-config` prints valid TOML.
//!
//! Every test has its own temporary directory (the child's working directory
//! and the table's home) and its own free port.

use std::io::Read;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_reachguard");

/// The tiny grid: 36 cells, built in milliseconds.
const TINY_GRID: &str = "table.grid=q2=3,q3=3,q4=2,q5=2";

/// A directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "reachguard-service-binary-{tag}-{}-{n}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A port that was free a moment ago.
fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// Removes ANSI escape sequences (in case the log is coloured).
fn strip_ansi(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            if chars.peek() == Some(&'[') {
                chars.next();
                for c in chars.by_ref() {
                    if c.is_ascii_alphabetic() {
                        break;
                    }
                }
            }
            continue;
        }
        out.push(c);
    }
    out
}

/// `reachguard serve ARGS` in `dir`, with a clean `REACHGUARD_*` environment
/// plus `env`, no colours, info logging.
fn serve_command(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut cmd = Command::new(BIN);
    cmd.arg("serve").args(args).current_dir(dir);
    for (name, _) in std::env::vars() {
        if name.starts_with("REACHGUARD_") {
            cmd.env_remove(name);
        }
    }
    cmd.env("NO_COLOR", "1").env("REACHGUARD_LOG", "info");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd
}

/// Collects a pipe into a shared string on a thread (so the child never
/// blocks on a full pipe).
fn drain(mut pipe: impl Read + Send + 'static) -> Arc<Mutex<String>> {
    let out = Arc::new(Mutex::new(String::new()));
    let sink = out.clone();
    std::thread::spawn(move || {
        let mut buf = [0u8; 8192];
        loop {
            match pipe.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => sink
                    .lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n])),
            }
        }
    });
    out
}

/// A running `reachguard serve`; killed on drop if still running.
struct Served {
    child: Child,
    port: u16,
    stdout: Arc<Mutex<String>>,
    stderr: Arc<Mutex<String>>,
}

impl Served {
    fn spawn(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Served {
        let port = free_port();
        let listen = format!("127.0.0.1:{port}");
        let mut all = vec!["--listen", listen.as_str()];
        all.extend_from_slice(args);
        Self::spawn_exact(dir, &all, env, port)
    }

    fn spawn_exact(dir: &Path, args: &[&str], env: &[(&str, &str)], port: u16) -> Served {
        let mut child = serve_command(dir, args, env).spawn().unwrap();
        let stdout = drain(child.stdout.take().unwrap());
        let stderr = drain(child.stderr.take().unwrap());
        Served {
            child,
            port,
            stdout,
            stderr,
        }
    }

    fn url(&self, path: &str) -> String {
        format!("http://127.0.0.1:{}{path}", self.port)
    }

    fn stderr(&self) -> String {
        strip_ansi(&self.stderr.lock().unwrap())
    }

    fn stdout(&self) -> String {
        self.stdout.lock().unwrap().clone()
    }

    /// Sends SIGTERM (no libc: the `kill` utility).
    fn sigterm(&self) {
        let pid = self.child.id().to_string();
        let st = Command::new("kill")
            .args(["-TERM", pid.as_str()])
            .status()
            .unwrap();
        assert!(st.success(), "kill -TERM {pid} failed");
    }

    /// Waits for the process to exit, at most `timeout`.
    async fn wait_exit(&mut self, timeout: Duration) -> ExitStatus {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                // let the drain threads take the last output
                tokio::time::sleep(Duration::from_millis(50)).await;
                return st;
            }
            assert!(
                Instant::now() < deadline,
                "the server did not exit within {timeout:?}; stderr:\n{}",
                self.stderr()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Polls `/readyz` until 200 (at most 120 s); fails early if the process
    /// exits.
    async fn wait_ready(&mut self) {
        let client = reqwest::Client::builder()
            .timeout(Duration::from_secs(5))
            .build()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                tokio::time::sleep(Duration::from_millis(50)).await;
                panic!(
                    "the server exited ({st}) before it was ready; stderr:\n{}",
                    self.stderr()
                );
            }
            let r = client.get(self.url("/readyz")).send().await;
            if r.is_ok_and(|r| r.status() == 200) {
                return;
            }
            assert!(
                Instant::now() < deadline,
                "the server did not become ready; stderr:\n{}",
                self.stderr()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Runs `reachguard serve ARGS` to its exit (at most 60 s): status, stdout,
/// stderr.
async fn run_to_exit(
    dir: &Path,
    args: &[&str],
    env: &[(&str, &str)],
) -> (ExitStatus, String, String) {
    let mut s = Served::spawn_exact(dir, args, env, 0);
    let st = s.wait_exit(Duration::from_secs(60)).await;
    (st, s.stdout(), s.stderr())
}

fn example_request() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/requests/example.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The example with `include_sets` and its candidates repeated to 12.
fn heavy_request() -> Value {
    let mut req = example_request();
    let candidates = req["candidates"].as_array().unwrap().clone();
    let repeated: Vec<Value> = (0..12)
        .map(|i| {
            let mut c = candidates[i % candidates.len()].clone();
            c["name"] = Value::String(format!("{}-{i}", c["name"].as_str().unwrap()));
            c
        })
        .collect();
    req["candidates"] = Value::Array(repeated);
    req["options"]["include_sets"] = Value::Bool(true);
    req
}

/// `POST /v1/verify`: status and body text, or the transport error.
async fn post_verify(
    client: &reqwest::Client,
    url: &str,
    body: String,
) -> Result<(u16, Result<String, String>), reqwest::Error> {
    let r = client
        .post(url)
        .header("content-type", "application/json")
        .body(body)
        .send()
        .await?;
    let status = r.status().as_u16();
    Ok((status, r.text().await.map_err(|e| format!("{e:?}"))))
}

fn reqwest_client() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serve_builds_the_missing_table_then_loads_it_and_stops_on_sigterm() {
    let dir = TempDir::new("build");
    let table = dir.path("cells.rgcells");
    let table_arg = table.to_str().unwrap();
    let args = ["--set", TINY_GRID, "--table", table_arg];
    assert!(!table.exists());

    // first start: no table file, so it is built and saved
    let started = Instant::now();
    let mut s = Served::spawn(&dir.0, &args, &[]);
    s.wait_ready().await;
    eprintln!("first start ready in {:.2?}", started.elapsed());
    assert!(table.exists(), "the table was saved to {}", table.display());
    let client = reqwest_client();
    let (status, body) = post_verify(&client, &s.url("/v1/verify"), example_request().to_string())
        .await
        .unwrap();
    let body = body.unwrap();
    assert_eq!(status, 200, "{body}");
    let v: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(v["verdicts"].as_array().map(Vec::len), Some(2), "{v}");
    let robot: Value = client
        .get(s.url("/v1/robot"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(robot["table"]["source"], "built", "{}", robot["table"]);
    assert_eq!(robot["table"]["cells"], 36, "{}", robot["table"]);
    let log = s.stderr();
    assert!(log.contains("building the cell table"), "{log}");
    assert!(!log.contains("loading the cell table"), "{log}");
    drop(client);

    s.sigterm();
    let st = s.wait_exit(Duration::from_secs(15)).await;
    assert!(st.success(), "exit {st}; stderr:\n{}", s.stderr());
    let log = s.stderr();
    assert!(log.contains("SIGTERM"), "{log}");
    assert!(log.contains("stopped"), "{log}");
    let size = std::fs::metadata(&table).unwrap().len();

    // second start, same table: loaded, not rebuilt
    let started = Instant::now();
    let mut s = Served::spawn(&dir.0, &args, &[]);
    s.wait_ready().await;
    eprintln!("second start ready in {:.2?}", started.elapsed());
    let log = s.stderr();
    assert!(log.contains("loading the cell table"), "{log}");
    assert!(log.contains("cell table loaded"), "{log}");
    assert!(!log.contains("building the cell table"), "{log}");
    let client = reqwest_client();
    let robot: Value = client
        .get(s.url("/v1/robot"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(robot["table"]["source"], "loaded", "{}", robot["table"]);
    let (status, _) = post_verify(&client, &s.url("/v1/verify"), example_request().to_string())
        .await
        .unwrap();
    assert_eq!(status, 200);
    assert_eq!(std::fs::metadata(&table).unwrap().len(), size);
    drop(client);
    s.sigterm();
    let st = s.wait_exit(Duration::from_secs(15)).await;
    assert!(st.success(), "exit {st}; stderr:\n{}", s.stderr());
}

/// The `reachguard_requests_in_flight` gauge from `/metrics`.
async fn in_flight(client: &reqwest::Client, s: &Served) -> Option<f64> {
    let text = client
        .get(s.url("/metrics"))
        .send()
        .await
        .ok()?
        .text()
        .await
        .ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix("reachguard_requests_in_flight "))
        .and_then(|v| v.trim().parse().ok())
}

/// Checks one answer: a complete 200 JSON with the 12 verdicts.
fn check_complete(i: usize, status: u16, body: Result<String, String>) {
    let body = body.unwrap_or_else(|e| panic!("request {i}: the body was cut: {e}"));
    assert_eq!(
        status,
        200,
        "request {i}: {}",
        body.chars().take(500).collect::<String>()
    );
    let v: Value = serde_json::from_str(&body)
        .unwrap_or_else(|e| panic!("request {i}: not complete JSON ({} bytes): {e}", body.len()));
    let verdicts = v["verdicts"].as_array().expect("verdicts");
    assert_eq!(verdicts.len(), 12, "request {i}");
    assert!(
        verdicts.iter().all(|x| x["sets"].is_array()),
        "request {i}: every verdict has its sets"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn sigterm_finishes_the_requests_in_flight() {
    let dir = TempDir::new("graceful");
    let table = dir.path("cells.rgcells");
    let mut s = Served::spawn(
        &dir.0,
        &[
            "--set",
            TINY_GRID,
            "--table",
            table.to_str().unwrap(),
            "--set",
            "server.deadline_ms=60000",
        ],
        &[],
    );
    s.wait_ready().await;
    let body = heavy_request().to_string();
    let url = s.url("/v1/verify");

    // one request alone, and wait until the server is surely computing it
    let first = {
        let (url, body) = (url.clone(), body.clone());
        tokio::spawn(async move {
            let r = post_verify(&reqwest_client(), &url, body).await;
            (r, Instant::now())
        })
    };
    let probe = reqwest::Client::builder()
        .timeout(Duration::from_secs(5))
        .build()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if in_flight(&probe, &s).await.is_some_and(|n| n >= 1.0) {
            break;
        }
        if first.is_finished() {
            let r = first.await.unwrap().0.map(|(st, _)| st);
            panic!("the first request finished before it was seen in flight: {r:?}");
        }
        assert!(Instant::now() < deadline, "no request in flight");
        tokio::time::sleep(Duration::from_millis(1)).await;
    }
    drop(probe);
    // more requests at once, then SIGTERM while they are on their way
    let more: Vec<_> = (0..3)
        .map(|_| {
            let (url, body) = (url.clone(), body.clone());
            tokio::spawn(async move { post_verify(&reqwest_client(), &url, body).await })
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(2)).await;
    let term_at = Instant::now();
    s.sigterm();
    // and one surely after it
    tokio::time::sleep(Duration::from_millis(200)).await;
    let late = post_verify(&reqwest_client(), &url, body.clone()).await;

    let (r, first_done) = first.await.unwrap();
    let (status, text) = r.expect("the first request, in flight at SIGTERM, gets its answer");
    check_complete(0, status, text);
    eprintln!(
        "first answer came {:?} after SIGTERM",
        first_done.checked_duration_since(term_at)
    );
    let mut answered = 1;
    for (i, h) in more.into_iter().enumerate() {
        match h.await.unwrap() {
            Ok((status, text)) => {
                check_complete(i + 1, status, text);
                answered += 1;
            }
            // not accepted before the listener closed: no response at all
            Err(e) => eprintln!("request {} got no response: {e:?}", i + 1),
        }
    }
    match late {
        Ok((status, text)) => {
            check_complete(4, status, text);
            answered += 1;
        }
        Err(e) => assert!(
            {
                eprintln!("the request after SIGTERM got no response: {e:?}");
                e.is_connect() || e.is_request()
            },
            "after SIGTERM the listener is closed: {e:?}"
        ),
    }
    eprintln!("{answered} of 5 requests answered");
    let st = s.wait_exit(Duration::from_secs(15)).await;
    assert!(st.success(), "exit {st}; stderr:\n{}", s.stderr());
    let log = s.stderr();
    assert!(log.contains("finishing in-flight requests"), "{log}");
    assert!(!log.contains("grace period over"), "{log}");
}

/// Runs `serve ARGS` with `--listen` on a port this test holds (unless
/// `args` set the address themselves, `own_listen`): the configuration must
/// be refused before binding (else the error would be the busy port).
async fn refused_before_binding(
    dir: &Path,
    args: &[&str],
    env: &[(&str, &str)],
    key: &str,
    own_listen: bool,
) {
    let held = TcpListener::bind("127.0.0.1:0").unwrap();
    let listen = format!("127.0.0.1:{}", held.local_addr().unwrap().port());
    let mut all = if own_listen {
        vec![]
    } else {
        vec!["--listen", listen.as_str()]
    };
    all.extend_from_slice(args);
    let (st, _, err) = run_to_exit(dir, &all, env).await;
    assert!(!st.success(), "{args:?} {env:?}: exit {st}");
    assert_eq!(st.code(), Some(2), "{args:?} {env:?}: {err}");
    assert!(
        err.contains(key),
        "{args:?} {env:?}: expected {key} in:\n{err}"
    );
    assert!(
        !err.contains("cannot bind") && !err.contains("serving"),
        "{args:?} {env:?}: refused only after binding:\n{err}"
    );
    drop(held);
}

/// Runs `serve ARGS` on a free port; it must exit non-zero naming `key`.
async fn refused(dir: &Path, args: &[&str], key: &str) -> String {
    let listen = format!("127.0.0.1:{}", free_port());
    let mut all = vec!["--listen", listen.as_str()];
    all.extend_from_slice(args);
    let (st, _, err) = run_to_exit(dir, &all, &[]).await;
    assert!(!st.success(), "{args:?}: exit {st}");
    assert_eq!(st.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(key), "{args:?}: expected {key} in:\n{err}");
    err
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_configuration_refuses_to_start_naming_the_key() {
    let dir = TempDir::new("invalid");
    let table = dir.path("cells.rgcells");
    let table_arg = table.to_str().unwrap().to_string();
    let base = ["--set", TINY_GRID, "--table", table_arg.as_str()];
    fn with_args(base: &[&str], extra: &[&str]) -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    }
    let with = |extra: &[&str]| with_args(&base, extra);
    fn refs(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }

    // from the command line, the environment and the file: refused before binding
    let a = with(&["--set", "server.deadline_ms=0"]);
    refused_before_binding(&dir.0, &refs(&a), &[], "server.deadline_ms", false).await;
    let a = with(&[]);
    refused_before_binding(
        &dir.0,
        &refs(&a),
        &[("REACHGUARD_SERVER_CONCURRENCY_LIMIT", "0")],
        "server.concurrency_limit",
        false,
    )
    .await;
    refused_before_binding(
        &dir.0,
        &refs(&a),
        &[("REACHGUARD_NO_SUCH_KEY", "1")],
        "REACHGUARD_NO_SUCH_KEY",
        false,
    )
    .await;
    let bad = dir.path("bad.toml");
    std::fs::write(&bad, "[server]\nlisten = 5\n").unwrap();
    let a = with(&["--config", bad.to_str().unwrap()]);
    // (no --listen: it would win over the file's value)
    refused_before_binding(&dir.0, &refs(&a), &[], "server.listen", true).await;

    // a verifier range the verifier itself would refuse only later: refused
    // before binding, and no table is built for it
    let a = with(&["--set", "verifier.time_step=0.5"]);
    refused_before_binding(&dir.0, &refs(&a), &[], "verifier.time_step", false).await;
    // checked when the service starts
    let a = with(&["--robot", "/nonexistent.toml"]);
    refused(&dir.0, &refs(&a), "robot.file").await;
    // a grid that does not fit the drive's 4 ms minor cycle: refused before
    // the table is built
    let a = with(&["--set", "verifier.time_step=0.003"]);
    refused(&dir.0, &refs(&a), "verifier.time_step").await;
    let a = with(&[
        "--set",
        "tls.cert=/nonexistent.pem",
        "--set",
        "tls.key=/nonexistent.pem",
    ]);
    refused(&dir.0, &refs(&a), "tls.cert").await;
    assert!(!table.exists(), "no table was built for a refused start");

    // a garbage table file: refused, and left as it was (not rebuilt over)
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let garbage: Vec<u8> = (0..4096)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    std::fs::write(&table, &garbage).unwrap();
    let a = with(&[]);
    let err = refused(&dir.0, &refs(&a), "table.path").await;
    assert!(err.contains("error:"), "{err}");
    assert_eq!(
        std::fs::read(&table).unwrap(),
        garbage,
        "the bad file was kept"
    );
}

#[tokio::test]
async fn print_config_prints_the_effective_configuration_as_toml() {
    let dir = TempDir::new("print");
    let (st, out, err) = run_to_exit(&dir.0, &["--print-config"], &[]).await;
    assert!(st.success(), "exit {st}: {err}");
    assert!(out.contains("listen = \"127.0.0.1:50051\""), "{out}");
    let parsed: toml::Table = toml::from_str(&out).unwrap_or_else(|e| panic!("{e}\n{out}"));
    assert_eq!(parsed["server"]["listen"].as_str(), Some("127.0.0.1:50051"));
    assert_eq!(parsed["server"]["deadline_ms"].as_integer(), Some(100));
    for section in ["server", "robot", "table", "verifier", "tls"] {
        assert!(parsed[section].is_table(), "[{section}] in\n{out}");
    }

    // with overrides from the command line and the environment
    let (st, out, err) = run_to_exit(
        &dir.0,
        &[
            "--print-config",
            "--set",
            "server.deadline_ms=7",
            "--listen",
            "127.0.0.1:1",
        ],
        &[("REACHGUARD_SERVER_CONCURRENCY_LIMIT", "3")],
    )
    .await;
    assert!(st.success(), "exit {st}: {err}");
    let parsed: toml::Table = toml::from_str(&out).unwrap();
    assert_eq!(parsed["server"]["deadline_ms"].as_integer(), Some(7));
    assert_eq!(parsed["server"]["concurrency_limit"].as_integer(), Some(3));
    assert_eq!(parsed["server"]["listen"].as_str(), Some("127.0.0.1:1"));
    let back = reachguard::service::config::ServiceConfig::from_toml_str(
        &out,
        "<print-config>",
        Vec::<(String, String)>::new(),
        &[],
    )
    .unwrap();
    assert_eq!(back.server.deadline_ms, 7);
}

/// SIGTERM while the table is being built exits promptly (the build is
/// abandoned — it saves atomically — instead of holding the exit; a
/// regression test: the runtime's drop used to wait for the build).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_during_the_table_build_exits_promptly() {
    let dir = TempDir::new("build-sigterm");
    let table = dir.path("cells.rgcells");
    // 129600 cells: about 10 s on two cores
    let mut s = Served::spawn(
        &dir.0,
        &[
            "--set",
            "table.grid=q2=120,q3=120,q4=3,q5=3",
            "--table",
            table.to_str().unwrap(),
        ],
        &[],
    );
    let client = reqwest_client();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let r = client.get(s.url("/readyz")).send().await;
        if let Ok(r) = r {
            let v: Value = r.json().await.unwrap();
            if v["detail"]
                .as_str()
                .is_some_and(|d| d.starts_with("building"))
            {
                break;
            }
        }
        assert!(Instant::now() < deadline, "{}", s.stderr());
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    s.sigterm();
    let t = Instant::now();
    let st = s.wait_exit(Duration::from_secs(120)).await;
    let took = t.elapsed();
    assert!(st.success(), "exit {st}");
    assert!(
        took < Duration::from_secs(3),
        "exited {took:?} after SIGTERM; stderr:\n{}",
        s.stderr()
    );
}

/// A memory figure of process `pid` from `/proc/PID/status` (Linux), KiB:
/// `VmHWM` is the peak resident set, `VmRSS` the current one.
fn memory_kib(pid: u32, key: &str) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_serving_process_with_the_default_table_peaks_under_128_mib() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("no /proc on this system: the memory test cannot measure");
        return;
    }
    let dir = TempDir::new("memory");
    let table = dir.path("default.rgcells");
    let table_arg = table.to_str().unwrap();
    // the first start builds the default table (32400 cells) and saves it
    let mut s = Served::spawn(&dir.0, &["--table", table_arg], &[]);
    s.wait_ready().await;
    s.sigterm();
    assert!(s.wait_exit(Duration::from_secs(60)).await.success());
    // the second loads it, as a service in production starts
    let mut s = Served::spawn(&dir.0, &["--table", table_arg], &[]);
    s.wait_ready().await;
    assert!(s.stderr().contains("cell table loaded"), "{}", s.stderr());
    let client = reqwest_client();
    let url = s.url("/v1/verify");
    for body in [example_request(), heavy_request()]
        .iter()
        .map(Value::to_string)
        .cycle()
        .take(40)
    {
        let (status, _) = post_verify(&client, &url, body).await.unwrap();
        assert_eq!(status, 200);
    }
    let pid = s.child.id();
    let peak = memory_kib(pid, "VmHWM").expect("VmHWM in /proc/PID/status");
    let now = memory_kib(pid, "VmRSS").expect("VmRSS in /proc/PID/status");
    eprintln!(
        "serving with the default table: peak resident {:.1} MiB, now {:.1} MiB",
        peak as f64 / 1024.0,
        now as f64 / 1024.0
    );
    assert!(
        peak <= 128 * 1024,
        "peak resident memory {:.1} MiB exceeds 128 MiB",
        peak as f64 / 1024.0
    );
}
