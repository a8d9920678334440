//! What the commands that drive the cell (`table1`, `run`) share: their
//! options ([`Target`]: the service, the scenario, one person for every
//! trajectory, the recording, the faults) and the [`Session`] opened from
//! them — the scenario, the robot, the connected service and its
//! stationary speed, the faults — with the cell set-up of one run
//! (`docs/design.md` §6).

use std::net::SocketAddr;
use std::sync::Arc;

use clap::Args;
use reachguard::robot::RobotModel;
use reachguard_sim::cell::CellSetup;
use reachguard_sim::faults::{Fault, FaultKind, parse_faults};
use reachguard_sim::link::Link;
use reachguard_sim::scenario::{RunSettings, Scenario};
use reachguard_sim::service::InProcess;

use super::connect::{Connected, ServiceArgs};

/// The options of the commands that drive the cell.
#[derive(Args)]
pub struct Target {
    #[command(flatten)]
    pub service: ServiceArgs,
    /// Scenario file (default: the built-in paper scenario, config/scenarios/paper.toml).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Give every trajectory this person script instead of its pair's (e.g.
    /// `nobody`: the paper's scene as its eq. 7 defines it, the curtain's set
    /// of a person who may be at the plane every cycle and nobody crossing).
    #[arg(long)]
    pub person: Option<String>,
    /// Append every answered request as a JSON line to this file (with its
    /// service time and verdicts): a recorded request mix.
    #[arg(long)]
    pub record: Option<String>,
    /// Faults in every trajectory, seconds after its start:
    /// `kill@T`, `restart@T` (both need --serve), `slow@T:DURATION`, `drop@T`.
    #[arg(long)]
    pub faults: Option<String>,
}

/// The scenario, the service, the robot check: what both commands need.
pub struct Session {
    /// The scenario, with `--person` applied.
    pub scenario: Scenario,
    /// The robot the simulator plays (the built-in PUMA 560).
    pub model: Arc<RobotModel>,
    /// The service's gRPC address.
    pub addr: SocketAddr,
    /// The service's stationary speed, rad/s.
    pub stationary_speed: f64,
    /// The in-process service (`--serve`).
    pub service: Option<InProcess>,
    /// The faults of every trajectory (`--faults`).
    pub faults: Vec<Fault>,
}

impl Session {
    /// Loads the scenario, parses the faults and connects to the service,
    /// refusing what cannot work before the service is asked.
    pub fn open(rt: &tokio::runtime::Runtime, t: &Target) -> Result<Session, String> {
        let scenario = scenario_or_paper(t.scenario.as_deref())?;
        let scenario = match &t.person {
            Some(name) => scenario
                .with_person(name)
                .map_err(|e| format!("--person: {e}"))?,
            None => scenario,
        };
        let model = Arc::new(RobotModel::puma560());
        let faults = match &t.faults {
            Some(spec) => parse_faults(spec)?,
            None => Vec::new(),
        };
        if !t.service.serve
            && faults
                .iter()
                .any(|f| matches!(f.kind, FaultKind::Kill | FaultKind::Restart))
        {
            return Err("--faults: kill and restart need the in-process service (--serve)".into());
        }
        let connected = t.service.connect(rt, &model)?;
        let stationary_speed = connected.stationary_speed()?;
        let Connected { service, addr, .. } = connected;
        Ok(Session {
            scenario,
            model,
            addr,
            stationary_speed,
            service,
            faults,
        })
    }

    /// The cell set-up of `run` in this session.
    pub fn cell<'a>(&'a self, run: &'a RunSettings, trace: bool) -> CellSetup<'a> {
        cell_setup(
            &self.scenario,
            run,
            self.model.clone(),
            self.stationary_speed,
            trace,
        )
    }
}

impl Target {
    /// Records every answered request of `link` to `--record`, if given.
    pub fn recorder(&self, link: &mut Link) -> Result<(), String> {
        if let Some(p) = &self.record {
            let f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(p)
                .map_err(|e| format!("--record {p}: {e}"))?;
            link.record_to(Box::new(std::io::BufWriter::new(f)));
        }
        Ok(())
    }
}

/// The scenario file at `path`, or the built-in paper scenario.
pub fn scenario_or_paper(path: Option<&str>) -> Result<Scenario, String> {
    match path {
        Some(p) => Scenario::load(p).map_err(|e| e.to_string()),
        None => Ok(Scenario::paper()),
    }
}

/// The cell set-up every command drives a run with: a trajectory not at
/// its goal after 4 times its nominal duration plus 10 s counts as not
/// completed.
pub fn cell_setup<'a>(
    scenario: &'a Scenario,
    run: &'a RunSettings,
    model: Arc<RobotModel>,
    stationary_speed: f64,
    trace: bool,
) -> CellSetup<'a> {
    CellSetup {
        scenario,
        run,
        model,
        stationary_speed,
        patience_factor: 4.0,
        patience_s: 10.0,
        trace,
    }
}
