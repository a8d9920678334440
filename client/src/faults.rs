//! Faults injected into a run (`--faults kill@1.0,restart@1.6,slow@2.0:0.5,drop@3.0`,
//! seconds after each trajectory's start): the in-process service killed
//! (its runtime shut down, open connections with it) and restarted on the same address, answers delayed
//! past the major cycle ("slowed"), the verify stream dropped. The cell must
//! keep executing its last verified path, end stationary, and touch nobody;
//! each event is counted in the report.

use std::time::Duration;

use tokio::runtime::Handle;

use crate::link::Link;
use crate::service::{InProcess, wait_ready};

/// One kind of fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// Kill the in-process service.
    Kill,
    /// Start it again on the same address.
    Restart,
    /// Delay every request by 1.5 major cycles for this long, s.
    Slow(f64),
    /// Drop the verify stream (the next request opens a new one).
    Drop,
}

/// A fault at a time after the trajectory's start, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    /// When, s.
    pub at: f64,
    /// What.
    pub kind: FaultKind,
}

/// Parses `kind@t[,kind@t…]` (`slow@t:duration`); errors name the item.
pub fn parse_faults(spec: &str) -> Result<Vec<Fault>, String> {
    let mut out = Vec::new();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let bad = |why: &str| format!("--faults: {item:?}: {why}");
        let (kind, rest) = item
            .split_once('@')
            .ok_or_else(|| bad("expected kind@seconds"))?;
        let number = |s: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .ok_or_else(|| bad("times must be finite numbers >= 0"))
        };
        let (at, kind) = match kind {
            "kill" => (number(rest)?, FaultKind::Kill),
            "restart" => (number(rest)?, FaultKind::Restart),
            "drop" => (number(rest)?, FaultKind::Drop),
            "slow" => {
                let (a, d) = rest
                    .split_once(':')
                    .ok_or_else(|| bad("slow needs slow@start:duration"))?;
                (number(a)?, FaultKind::Slow(number(d)?))
            }
            _ => return Err(bad("the kinds are kill, restart, slow, drop")),
        };
        out.push(Fault { at, kind });
    }
    out.sort_by(|a, b| a.at.total_cmp(&b.at));
    Ok(out)
}

/// What the cell calls once per major cycle, before it asks.
pub trait FaultHook {
    /// Acts on the faults due by `t` (s after the trajectory's start) and
    /// returns their names.
    fn before_cycle(&mut self, t: f64, cycle: f64, link: &mut Link) -> Vec<&'static str>;
}

/// No faults.
pub struct NoFaults;

impl FaultHook for NoFaults {
    fn before_cycle(&mut self, _t: f64, _cycle: f64, _link: &mut Link) -> Vec<&'static str> {
        Vec::new()
    }
}

/// Injects a plan of faults into one trajectory.
pub struct Injector<'a> {
    plan: Vec<Fault>,
    next: usize,
    service: Option<&'a mut InProcess>,
    handle: Handle,
    slow_until: f64,
    restarting_until: f64,
    /// How long each restart took until the service was ready, wall clock, s.
    pub restart_s: Vec<f64>,
}

impl<'a> Injector<'a> {
    /// The plan against `service` (needed for kill and restart); `handle`
    /// runs the restart.
    pub fn new(plan: Vec<Fault>, service: Option<&'a mut InProcess>, handle: Handle) -> Self {
        Injector {
            plan,
            next: 0,
            service,
            handle,
            slow_until: f64::NEG_INFINITY,
            restarting_until: f64::NEG_INFINITY,
            restart_s: Vec::new(),
        }
    }
}

impl FaultHook for Injector<'_> {
    fn before_cycle(&mut self, t: f64, cycle: f64, link: &mut Link) -> Vec<&'static str> {
        let mut events = Vec::new();
        while self.next < self.plan.len() && self.plan[self.next].at <= t + 1e-9 {
            let f = self.plan[self.next];
            self.next += 1;
            match f.kind {
                FaultKind::Kill => {
                    if let Some(s) = self.service.as_deref_mut() {
                        s.kill();
                        events.push("kill");
                    }
                }
                FaultKind::Restart => {
                    if let Some(s) = self.service.as_deref_mut() {
                        // the simulation runs faster than the wall clock: the
                        // time the service takes to get ready again (loading
                        // its table) is spent here, and the cell sees no
                        // answers for that long in simulated time
                        let started = std::time::Instant::now();
                        let ready = self.handle.block_on(async {
                            s.restart().await?;
                            wait_ready(s.addr, Duration::from_secs(120))
                                .await
                                .map(|_| ())
                        });
                        match ready {
                            Ok(()) => {
                                let took = started.elapsed().as_secs_f64();
                                self.restart_s.push(took);
                                self.restarting_until = f.at + took;
                                events.push("restart");
                            }
                            Err(e) => {
                                eprintln!("warning: restart failed: {e}");
                                events.push("restart failed");
                            }
                        }
                    }
                }
                FaultKind::Slow(d) => {
                    self.slow_until = f.at + d;
                    events.push("slow");
                }
                FaultKind::Drop => {
                    link.reset();
                    events.push("drop");
                }
            }
        }
        link.set_delay((t < self.slow_until).then(|| Duration::from_secs_f64(1.5 * cycle)));
        link.set_offline(t < self.restarting_until);
        events
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_specs_parse_in_time_order_and_bad_ones_are_named() {
        let f = parse_faults("restart@1.5, kill@1.0,slow@2:0.5,drop@3").unwrap();
        let kinds: Vec<FaultKind> = f.iter().map(|f| f.kind).collect();
        assert_eq!(
            kinds,
            [
                FaultKind::Kill,
                FaultKind::Restart,
                FaultKind::Slow(0.5),
                FaultKind::Drop
            ]
        );
        for bad in ["kill", "kill@x", "slow@1", "melt@1", "drop@-1"] {
            let e = parse_faults(bad).unwrap_err();
            assert!(
                e.contains("--faults") && e.contains(bad.split('@').next().unwrap()),
                "{e}"
            );
        }
    }
}
