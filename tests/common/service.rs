//! Starting the real service on `127.0.0.1:0` for integration tests, with the
//! shared paper-grid cell table injected (built once per test binary).
#![allow(dead_code)]

use std::net::SocketAddr;
use std::time::Duration;

use reachguard::service::config::ServiceConfig;
use reachguard::service::{ServeError, Server};
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

/// A running service.
pub struct TestServer {
    /// gRPC (and REST, unless split) address.
    pub addr: SocketAddr,
    /// REST address (= `addr` unless split).
    pub rest_addr: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    handle: Option<JoinHandle<Result<(), ServeError>>>,
}

impl TestServer {
    /// `http://addr` of REST.
    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.rest_addr)
    }

    /// `http://addr` of gRPC.
    pub fn grpc_url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// Stops the service and returns how it ended.
    pub async fn stop(mut self) -> Result<(), ServeError> {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        self.handle.take().unwrap().await.expect("the server task")
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
    }
}

/// The default configuration with `overrides` (`key=value`) applied.
pub fn config(overrides: &[&str]) -> ServiceConfig {
    let o: Vec<(String, String)> = overrides
        .iter()
        .map(|s| reachguard::service::config::parse_override(s).unwrap())
        .collect();
    ServiceConfig::load(None, Vec::<(String, String)>::new(), &o).expect("a valid test config")
}

/// Starts the service with `config` and the shared paper-grid table, waits
/// until `/readyz` says ready.
pub async fn start(config: ServiceConfig) -> TestServer {
    start_with(config, true, false).await
}

/// Starts the service with `config`, the robot `model` (whose dynamics must
/// be the PUMA's: the shared paper-grid table is injected) and waits until
/// ready.
pub async fn start_with_model(
    config: ServiceConfig,
    model: std::sync::Arc<reachguard::robot::RobotModel>,
) -> TestServer {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (_, table) = tokio::task::spawn_blocking(super::puma_table)
        .await
        .unwrap();
    let server = Server::new(config).with_model(model).with_table(table);
    let (tx, rx) = oneshot::channel::<()>();
    let handle = tokio::spawn(server.run(listener, None, async {
        let _ = rx.await;
    }));
    let s = TestServer {
        addr,
        rest_addr: addr,
        stop: Some(tx),
        handle: Some(handle),
    };
    wait_ready(&s).await;
    s
}

/// Starts the service; `inject_table`: use the shared table (else the config's
/// `table.path`/`table.grid`); `split`: REST on its own port.
pub async fn start_with(config: ServiceConfig, inject_table: bool, split: bool) -> TestServer {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let rest = if split {
        Some(TcpListener::bind("127.0.0.1:0").await.unwrap())
    } else {
        None
    };
    let rest_addr = rest.as_ref().map_or(addr, |l| l.local_addr().unwrap());
    let mut server = Server::new(config);
    if inject_table {
        let (model, table) = tokio::task::spawn_blocking(super::puma_table)
            .await
            .unwrap();
        server = server.with_model(model).with_table(table);
    }
    let (tx, rx) = oneshot::channel::<()>();
    let handle = tokio::spawn(server.run(listener, rest, async {
        let _ = rx.await;
    }));
    let s = TestServer {
        addr,
        rest_addr,
        stop: Some(tx),
        handle: Some(handle),
    };
    wait_ready(&s).await;
    s
}

/// `POST /v1/verify` with the JSON `body`: the status and the JSON answer.
pub async fn rest_verify(s: &TestServer, body: String) -> (u16, serde_json::Value) {
    let r = reqwest::Client::new()
        .post(s.url("/v1/verify"))
        .header("content-type", "application/json")
        .body(body)
        .send()
        .await
        .unwrap();
    let status = r.status().as_u16();
    (status, r.json().await.unwrap())
}

/// Polls `/readyz` until 200 (at most 120 s: a table build in a debug test).
pub async fn wait_ready(s: &TestServer) {
    let client = reqwest::Client::new();
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    loop {
        let r = client.get(s.url("/readyz")).send().await;
        if r.is_ok_and(|r| r.status() == 200) {
            return;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the service did not become ready"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Starts the service with `config` (no injected table: its own
/// `table.path`/`table.grid`; REST and gRPC on one port) and returns at once,
/// without waiting until it is ready.
pub async fn start_unready(config: ServiceConfig) -> TestServer {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = oneshot::channel::<()>();
    let handle = tokio::spawn(Server::new(config).run(listener, None, async {
        let _ = rx.await;
    }));
    TestServer {
        addr,
        rest_addr: addr,
        stop: Some(tx),
        handle: Some(handle),
    }
}

/// A fresh path under the temp dir (its directory is removed on drop).
pub struct TempTable(pub std::path::PathBuf);

impl TempTable {
    /// A path no other test uses.
    pub fn new() -> TempTable {
        static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "reachguard-test-table-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        TempTable(dir.join("cells.rgcells"))
    }
}

impl Drop for TempTable {
    fn drop(&mut self) {
        if let Some(dir) = self.0.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}
