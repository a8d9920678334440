//! The service the simulator talks to: an address given explicitly, or the
//! real reachguard server started in-process on `127.0.0.1:0` (`--serve`),
//! and what the client checks before it trusts it (same robot file).

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use reachguard::config::{ServiceConfig, parse_override};
use reachguard::service::Server;
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use tokio::net::TcpListener;
use tokio::sync::oneshot;

/// A service started in-process; stopped when dropped.
pub struct InProcess {
    /// Its address.
    pub addr: SocketAddr,
    config: ServiceConfig,
    stop: Option<oneshot::Sender<()>>,
    task: Option<tokio::task::JoinHandle<()>>,
}

impl Drop for InProcess {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
    }
}

impl InProcess {
    /// Kills the service abruptly (its task aborted: listeners and open
    /// streams close without a goodbye), as a crash would.
    pub fn kill(&mut self) {
        self.stop = None;
        if let Some(t) = self.task.take() {
            t.abort();
        }
    }

    /// Whether it is running.
    pub fn running(&self) -> bool {
        self.task.as_ref().is_some_and(|t| !t.is_finished())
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
        let (stop, task) = spawn(self.config.clone(), listener);
        self.stop = Some(stop);
        self.task = Some(task);
        Ok(())
    }
}

fn spawn(
    config: ServiceConfig,
    listener: TcpListener,
) -> (oneshot::Sender<()>, tokio::task::JoinHandle<()>) {
    let (tx, rx) = oneshot::channel::<()>();
    let server = Server::new(config);
    let task = tokio::spawn(async move {
        if let Err(e) = server
            .run(listener, None, async {
                let _ = rx.await;
            })
            .await
        {
            eprintln!("the in-process service stopped: {e}");
        }
    });
    (tx, task)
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
    let (stop, task) = spawn(config.clone(), listener);
    Ok(InProcess {
        addr,
        config,
        stop: Some(stop),
        task: Some(task),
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
