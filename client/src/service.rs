//! The service the simulator talks to: an address given explicitly, or the
//! real reachguard server started in-process on `127.0.0.1:0` (`--serve`),
//! and what the client checks before it trusts it (same robot file).

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use reachguard::service::Server;
use reachguard::service::config::{ServiceConfig, parse_override};
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use tokio::net::TcpListener;

/// A service started in-process, on a tokio runtime of its own so that a
/// kill takes its connections down with it; killed when dropped.
pub struct InProcess {
    /// Its address.
    pub addr: SocketAddr,
    config: ServiceConfig,
    running: Option<Running>,
}

/// The runtime a started service runs on, and its server task.
struct Running {
    runtime: tokio::runtime::Runtime,
    task: tokio::task::JoinHandle<()>,
}

impl Drop for InProcess {
    fn drop(&mut self) {
        self.kill();
    }
}

impl InProcess {
    /// Kills the service abruptly, as a crash would: its runtime is shut
    /// down without waiting, so every task — the listeners and each
    /// connection's, open streams included — is dropped and its sockets close
    /// without a goodbye. (Aborting the server task alone would leave the
    /// connection tasks it spawned answering.)
    pub fn kill(&mut self) {
        if let Some(r) = self.running.take() {
            r.task.abort();
            r.runtime.shutdown_background();
        }
    }

    /// Whether it is running.
    pub fn running(&self) -> bool {
        self.running.as_ref().is_some_and(|r| !r.task.is_finished())
    }

    /// Starts it again on the same address (after [`InProcess::kill`]); it
    /// loads its table again and is unavailable until then.
    pub async fn restart(&mut self) -> Result<(), String> {
        self.kill();
        // the old listener is gone once the aborted task has been dropped
        let mut tries = 0;
        let listener = loop {
            match TcpListener::bind(self.addr).await {
                Ok(l) => break l,
                Err(e) if tries < 50 => {
                    tries += 1;
                    let _ = e;
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
                Err(e) => return Err(format!("rebind {}: {e}", self.addr)),
            }
        };
        self.running = Some(spawn(self.config.clone(), listener)?);
        Ok(())
    }
}

fn spawn(config: ServiceConfig, listener: TcpListener) -> Result<Running, String> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("in-process-service")
        .enable_all()
        .build()
        .map_err(|e| format!("the in-process service's runtime: {e}"))?;
    // the listener was bound on the caller's runtime: hand its socket over
    let std_listener = listener
        .into_std()
        .map_err(|e| format!("the in-process service's listener: {e}"))?;
    let server = Server::new(config);
    let task = runtime.spawn(async move {
        let listener = match TcpListener::from_std(std_listener) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("the in-process service's listener: {e}");
                return;
            }
        };
        if let Err(e) = server.run(listener, None, std::future::pending()).await {
            eprintln!("the in-process service stopped: {e}");
        }
    });
    Ok(Running { runtime, task })
}

/// Starts the real service with the built-in configuration plus
/// `overrides` (`key=value`, as `reachguard serve --set`) on `127.0.0.1:0`.
pub async fn serve(overrides: &[String]) -> Result<InProcess, String> {
    let o = overrides
        .iter()
        .map(|s| parse_override(s).map_err(|e| format!("--set {s}: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let config =
        ServiceConfig::load(None, Vec::<(String, String)>::new(), &o).map_err(|e| e.to_string())?;
    let listener = TcpListener::bind("127.0.0.1:0")
        .await
        .map_err(|e| format!("bind 127.0.0.1:0: {e}"))?;
    let addr = listener.local_addr().map_err(|e| e.to_string())?;
    let running = spawn(config.clone(), listener)?;
    Ok(InProcess {
        addr,
        config,
        running: Some(running),
    })
}

/// Waits until the service at `addr` is ready (its robot answers and its
/// table is loaded), at most `patience`; returns its robot description.
pub async fn wait_ready(addr: SocketAddr, patience: Duration) -> Result<pb::RobotInfo, String> {
    let deadline = Instant::now() + patience;
    loop {
        let last = match robot_info(addr).await {
            Ok(info) if info.table.is_some() => return Ok(info),
            Ok(_) => "no cell table yet".to_string(),
            Err(e) => e,
        };
        if Instant::now() > deadline {
            return Err(format!(
                "the service at {addr} was not ready within {patience:?}: {last}"
            ));
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// `GetRobot` of the service at `addr`.
pub async fn robot_info(addr: SocketAddr) -> Result<pb::RobotInfo, String> {
    let mut c = VerifierClient::connect(format!("http://{addr}"))
        .await
        .map_err(|e| format!("connect {addr}: {e}"))?;
    c.get_robot(pb::GetRobotRequest {})
        .await
        .map(|r| r.into_inner())
        .map_err(|s| format!("{}: {}", s.code(), s.message()))
}
