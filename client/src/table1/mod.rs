//! Table I of the paper, reproduced: every run of the scenario over the same
//! 16 trajectories and people, aggregated as the paper reports it (average
//! increase in trajectory duration over the trajectories every run
//! completed, mean and standard deviation of the computation time per major
//! step, trajectories completed) and with what the paper did not measure
//! (contacts with the true person while moving, least true clearance, stops
//! by cause, share of cycles where only the stop was safe), as Markdown and
//! JSON.
//!
//! * `report` — a run's report ([`RunReport`]: its trajectories, what
//!   happened on its stream) and the numbers of its column ([`Summary`]);
//! * `summary` — [`summarise`]: the columns, the paper's definitions first;
//! * `markdown` — [`markdown`]: the table, the paper's numbers beside ours.

mod markdown;
mod report;
mod summary;

pub use markdown::markdown;
pub use report::{RunReport, Summary, candidate_names};
pub use summary::summarise;

#[cfg(test)]
mod tests;
