//! Which service a command talks to: started in-process on loopback
//! (`--serve`, with `--set` settings) or a running one (`--addr`; there is
//! no default address), waited for until it is ready, and refused unless it
//! runs the robot the simulator plays (the same robot file:
//! `docs/design.md` §6).

use std::net::SocketAddr;
use std::time::Duration;

use clap::Args;
use reachguard::robot::RobotModel;
use reachguard::service::proto::v1::RobotInfo;
use reachguard_sim::service::{InProcess, serve, wait_ready};

/// Which service: started in-process on loopback, or a running one at an
/// address given explicitly (there is no default address).
#[derive(Args)]
pub struct ServiceArgs {
    /// Start the service in-process on 127.0.0.1:0.
    #[arg(long, conflicts_with = "addr")]
    pub serve: bool,
    /// A running service's gRPC address.
    #[arg(long)]
    pub addr: Option<SocketAddr>,
    /// `key=value` settings for the in-process service (as `reachguard serve --set`).
    #[arg(long = "set", requires = "serve")]
    pub set: Vec<String>,
}

/// A service to talk to, ready, running the simulator's robot.
pub struct Connected {
    /// The in-process service (`--serve`), stopped when dropped.
    pub service: Option<InProcess>,
    /// Its gRPC address (REST shares the port).
    pub addr: SocketAddr,
    /// Its robot, verifier and table, as it describes them.
    pub info: RobotInfo,
}

impl ServiceArgs {
    /// Starts or reaches the service, waits until it is ready and checks
    /// that it runs `model`'s robot file.
    pub fn connect(
        &self,
        rt: &tokio::runtime::Runtime,
        model: &RobotModel,
    ) -> Result<Connected, String> {
        let (service, addr) = if self.serve {
            let s = rt.block_on(serve(&self.set))?;
            let a = s.addr;
            eprintln!("started the service in-process on {a}");
            (Some(s), a)
        } else {
            let a = self
                .addr
                .ok_or("give --serve (start the service in-process) or --addr HOST:PORT")?;
            (None, a)
        };
        // an in-process service may first have to build its cell table; a
        // running one should answer at once
        let patience = Duration::from_secs(if self.serve { 600 } else { 30 });
        eprintln!("waiting for the service at {addr} to be ready (at most {patience:?})");
        let info = rt.block_on(wait_ready(addr, patience))?;
        let ours = format!("0x{:016x}", model.source_hash);
        if info.robot_hash != ours {
            return Err(format!(
                "the service runs robot {:?} (file hash {}), the simulator plays the built-in PUMA 560 (hash {ours}): they must be the same robot file",
                info.name, info.robot_hash
            ));
        }
        Ok(Connected {
            service,
            addr,
            info,
        })
    }
}

impl Connected {
    /// The joint speed below which the service's verifier counts the robot
    /// at rest, rad/s (from its robot description).
    pub fn stationary_speed(&self) -> Result<f64, String> {
        self.info
            .verifier
            .as_ref()
            .map(|v| v.stationary_speed)
            .ok_or_else(|| "the service's robot description has no verifier settings".into())
    }
}
