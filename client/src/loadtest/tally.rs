//! What came back from a load run, counted over the measured window: HDR
//! histograms (1 µs … 100 s, 3 significant digits) of the latency, the
//! service time each reply reports, the generator's lag and the latency by
//! class of the mix; failed requests by code; answers whose verdicts differ
//! from the recording (`docs/design.md` §6).

use std::collections::BTreeMap;
use std::time::Duration;

use hdrhistogram::Histogram;

use super::conn::Reply;
use super::mix::MixItem;

/// What came back, counted over the measured window.
pub struct Tally {
    /// Latency of every answered request, µs (from the intended send time
    /// in the open loop, from the send in the closed loop).
    pub latency: Histogram<u64>,
    /// The service time each reply reports (`compute_us`), µs.
    pub service: Histogram<u64>,
    /// Open loop: how late each request was handed to its transport after
    /// its intended send time, µs — the generator's own share of the
    /// latency (its timer, its tasks waking). Empty in the closed loop.
    pub lag: Histogram<u64>,
    /// Latency by class of the mix, µs.
    pub classes: BTreeMap<String, Histogram<u64>>,
    /// Failed requests by code (gRPC status name, `TIMEOUT`, …).
    pub errors: BTreeMap<String, u64>,
    /// Requests sent in the window.
    pub sent: u64,
    /// Answered with verdicts.
    pub completed: u64,
    /// Answered, but some verdict differs from the recording (another
    /// configuration of the service, or a bug: shown, not an error).
    pub differing: u64,
}

fn histogram() -> Histogram<u64> {
    // 1 µs … 100 s at 3 significant digits
    Histogram::new_with_bounds(1, 100_000_000, 3).expect("valid bounds")
}

impl Tally {
    pub(super) fn new() -> Tally {
        Tally {
            latency: histogram(),
            service: histogram(),
            lag: histogram(),
            classes: BTreeMap::new(),
            errors: BTreeMap::new(),
            sent: 0,
            completed: 0,
            differing: 0,
        }
    }

    pub(super) fn record(
        &mut self,
        item: &MixItem,
        latency: Duration,
        outcome: Result<Reply, String>,
    ) {
        self.sent += 1;
        match outcome {
            Ok(reply) if reply.safe.len() != item.recorded_safe.len() => {
                *self.errors.entry("MALFORMED_REPLY".into()).or_insert(0) += 1;
            }
            Ok(reply) => {
                self.completed += 1;
                let us = (latency.as_micros() as u64).max(1);
                self.latency.saturating_record(us);
                self.service.saturating_record(reply.compute_us.max(1));
                self.classes
                    .entry(item.class.clone())
                    .or_insert_with(histogram)
                    .saturating_record(us);
                if reply.safe != item.recorded_safe {
                    self.differing += 1;
                }
            }
            Err(code) => *self.errors.entry(code).or_insert(0) += 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tally_counts_answers_errors_and_verdicts_that_differ() {
        let items = crate::loadtest::load_mix(&[], &["near-2".into()]).unwrap();
        let item = &items[0];
        let mut t = Tally::new();
        let ok = |safe: Vec<bool>| {
            Ok(Reply {
                safe,
                compute_us: 300,
            })
        };
        t.record(
            item,
            Duration::from_micros(800),
            ok(item.recorded_safe.clone()),
        );
        let flipped: Vec<bool> = item.recorded_safe.iter().map(|s| !s).collect();
        t.record(item, Duration::from_micros(900), ok(flipped));
        t.record(item, Duration::from_micros(900), ok(vec![true]));
        t.record(item, Duration::from_micros(900), Err("UNAVAILABLE".into()));
        assert_eq!((t.sent, t.completed, t.differing), (4, 2, 1));
        assert_eq!(t.errors["MALFORMED_REPLY"], 1);
        assert_eq!(t.errors["UNAVAILABLE"], 1);
        assert_eq!(t.latency.len(), 2);
        assert_eq!(t.classes["near-2"].len(), 2);
        assert_eq!(t.service.max(), 300);
    }
}
