//! Asking the service (paper Sec. V-A, "computed only when needed";
//! step 3 of the loop in `mod.rs`): the request of a cycle's proposals from the
//! measured state, the committed motion and the latched curtains
//! ([`request`]), and [`decide`] — all proposals in one request, or one
//! request per proposal until one is safe, within the cycle's budget — into a
//! [`Decision`]; [`ask`] tallies it into the report. Any error, a broken
//! stream or a late answer is "nothing verified" (`docs/contract.md` §4).

use std::time::Duration;

use reachguard::verify::{
    Candidate, Human, MeasuredState, Options, Reason, Verdict, VerifyRequest,
};

use super::control::CyclePlan;
use super::physics::Measured;
use super::report::{ClosestCall, TrajectoryReport};
use super::trajectory::Inputs;
use crate::link::{Answer, Link};
use crate::planner::Proposal;
use crate::scenario::Order;

/// What answers a verify request within a budget: the service over the
/// cell's [`Link`] (or a scripted service in the unit tests).
pub(super) trait Verify {
    /// Sends `request` and waits at most `budget` for its answer.
    fn verify(&mut self, request: &VerifyRequest, budget: Duration) -> Answer;
}

impl Verify for Link {
    fn verify(&mut self, request: &VerifyRequest, budget: Duration) -> Answer {
        Link::verify(self, request, budget)
    }
}

/// What the service said about one cycle's candidates.
#[derive(Default)]
pub(super) struct Decision {
    /// The chosen proposal and its verdict.
    pub(super) chosen: Option<(usize, Verdict)>,
    /// The first choice's verdict reason (or the transport outcome).
    pub(super) first_cause: Option<String>,
    /// Service time of the cycle's requests, µs.
    pub(super) service_us: u64,
    /// Round trip of the cycle's requests, µs.
    pub(super) round_trip_us: u64,
    /// An answer came too late.
    pub(super) late: bool,
    /// The error answer or broken stream (`CODE: message`, `down: …`).
    pub(super) error: Option<String>,
    /// `(candidate, reason)` of every verdict that was not safe.
    pub(super) refused: Vec<(String, String)>,
}

/// The request for `proposals` from the drive's `measured` state, the
/// `committed` motion and the `human`.
pub(super) fn request(
    measured: &Measured,
    committed: &reachguard::trajectory::Trajectory,
    proposals: &[&Proposal],
    human: &Human,
) -> VerifyRequest {
    let state = MeasuredState::new(measured.state.0.clone(), measured.state.1.clone())
        .with_integral(measured.integral.clone());
    VerifyRequest {
        state: match measured.sample_phase {
            Some(phase) => state.with_sample_phase(phase),
            None => state,
        },
        state_uncertainty: None,
        committed: committed.clone(),
        candidates: proposals
            .iter()
            .map(|p| match &p.trajectory {
                Some(trajectory) => Candidate::follow(p.name.clone(), trajectory.clone()),
                None => Candidate::stop(p.name.clone()),
            })
            .collect(),
        human: human.clone(),
        options: Options {
            include_sets: false,
        },
    }
}

/// A verdict reason as the wire names it (`collision`, …).
pub(super) fn reason_name(r: Reason) -> String {
    serde_json::to_value(r)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{r:?}"))
}

/// Asks for the proposals in `order`, within `budget` in all.
pub(super) fn decide(
    link: &mut dyn Verify,
    order: Order,
    budget: Duration,
    make: &dyn Fn(&[&Proposal]) -> VerifyRequest,
    proposals: &[Proposal],
) -> Decision {
    let mut d = Decision::default();
    let groups: Vec<Vec<usize>> = match order {
        Order::Parallel => vec![(0..proposals.len()).collect()],
        Order::Sequential => (0..proposals.len()).map(|i| vec![i]).collect(),
    };
    let mut left = budget;
    for group in groups {
        let asked: Vec<&Proposal> = group.iter().map(|&i| &proposals[i]).collect();
        let answer = link.verify(&make(&asked), left);
        match answer {
            Answer::Verdicts {
                response,
                round_trip,
            } => {
                d.service_us += response.compute_us;
                d.round_trip_us += round_trip.as_micros() as u64;
                if d.first_cause.is_none() {
                    d.first_cause = response.verdicts.first().map(|v| reason_name(v.reason));
                }
                left = left.saturating_sub(round_trip);
                for v in response.verdicts.iter().filter(|v| !v.safe) {
                    d.refused.push((v.name.clone(), reason_name(v.reason)));
                }
                if let Some(s) = response.selected {
                    let v = response
                        .verdicts
                        .into_iter()
                        .nth(s)
                        .expect("checked by the conversion");
                    d.chosen = Some((group[s], v));
                    return d;
                }
            }
            Answer::Late => {
                d.late = true;
                d.first_cause.get_or_insert_with(|| "late".into());
                d.round_trip_us += left.as_micros() as u64;
                return d;
            }
            Answer::Refused { code, message } => {
                d.error = Some(format!("{code}: {message}"));
                d.first_cause.get_or_insert_with(|| "error".into());
                return d;
            }
            Answer::Down { message } => {
                d.error = Some(format!("down: {message}"));
                d.first_cause.get_or_insert_with(|| "down".into());
                return d;
            }
        }
    }
    d
}

/// Step 3c: asks the service for the plan's proposals (or nothing while
/// braking) within the cycle, and tallies the answer: cycles, braking, the
/// times, late answers, refusals, errors and (with a trace) the closest call.
pub(super) fn ask(
    inputs: Inputs<'_>,
    t_k: f64,
    plan: &CyclePlan,
    link: &mut dyn Verify,
    report: &mut TrajectoryReport,
) -> Decision {
    let run = inputs.setup.run;
    report.cycles += 1;
    let proposals = &plan.proposals;
    let decision = if proposals.is_empty() {
        report.braking += 1;
        Decision::default()
    } else {
        let make =
            |asked: &[&Proposal]| request(&plan.measured, &plan.committed, asked, &plan.human);
        let budget = Duration::from_secs_f64(run.cycle);
        let d = decide(link, run.order, budget, &make, proposals);
        if inputs.setup.trace
            && let Some((_, v)) = &d.chosen
            && let Some(c) = v.clearance
            && report.closest.as_ref().is_none_or(|x| c < x.clearance)
            && proposals.len() > 1
        {
            let all: Vec<&Proposal> = proposals.iter().collect();
            report.closest = Some(ClosestCall {
                t: t_k,
                clearance: c,
                request: make(&all),
            });
        }
        report.service_us.push(d.service_us);
        report.round_trip_us.push(d.round_trip_us);
        d
    };
    if decision.late {
        report.late += 1;
    }
    for (name, reason) in &decision.refused {
        *report
            .refused
            .entry(format!("{name}: {reason}"))
            .or_default() += 1;
    }
    if let Some(e) = &decision.error {
        let code = e.split(':').next().unwrap_or("error").to_string();
        *report.errors.entry(code).or_default() += 1;
    }
    decision
}
