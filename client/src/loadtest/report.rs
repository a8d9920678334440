//! The load test's report: throughput, errors by code, and latency
//! percentiles from the HDR histograms, as a Markdown table and as JSON.

use std::collections::BTreeMap;

use hdrhistogram::Histogram;
use serde::Serialize;

use super::settings::{Load, LoadSettings};
use super::tally::Tally;

/// Percentiles of one histogram, ms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Percentiles {
    /// Samples.
    pub count: u64,
    /// Median, ms.
    pub p50: f64,
    /// 90th percentile, ms.
    pub p90: f64,
    /// 99th percentile, ms.
    pub p99: f64,
    /// 99.9th percentile, ms.
    pub p999: f64,
    /// Largest, ms.
    pub max: f64,
    /// Mean, ms.
    pub mean: f64,
}

impl Percentiles {
    /// From a histogram of µs (all zero when empty).
    pub fn of(h: &Histogram<u64>) -> Percentiles {
        if h.is_empty() {
            return Percentiles::default();
        }
        let ms = |us: u64| us as f64 / 1000.0;
        Percentiles {
            count: h.len(),
            p50: ms(h.value_at_quantile(0.5)),
            p90: ms(h.value_at_quantile(0.9)),
            p99: ms(h.value_at_quantile(0.99)),
            p999: ms(h.value_at_quantile(0.999)),
            max: ms(h.max()),
            mean: h.mean() / 1000.0,
        }
    }
}

/// One class of the mix.
#[derive(Clone, Debug, Serialize)]
pub struct ClassReport {
    /// `near-4`, …
    pub class: String,
    /// Its latency.
    pub latency_ms: Percentiles,
}

/// One load run.
#[derive(Clone, Debug, Serialize)]
pub struct LoadRun {
    /// What was run.
    pub settings: LoadSettings,
    /// Requests sent in the measured window.
    pub sent: u64,
    /// Answered with verdicts.
    pub completed: u64,
    /// Failed, by code.
    pub errors: BTreeMap<String, u64>,
    /// Answered requests per second of the window.
    pub throughput: f64,
    /// Answered, with some verdict other than when recorded.
    pub verdicts_differing: u64,
    /// Latency (from the intended send in the open loop), ms.
    pub latency_ms: Percentiles,
    /// The service time the replies report, ms.
    pub service_ms: Percentiles,
    /// Open loop: how late requests were handed to the transport after
    /// their intended send time (the generator's share of the latency), ms;
    /// `count` 0 in the closed loop.
    pub generator_lag_ms: Percentiles,
    /// Latency by class.
    pub classes: Vec<ClassReport>,
}

impl LoadRun {
    /// The report of `tally` for `settings`.
    pub fn new(settings: &LoadSettings, tally: &Tally) -> LoadRun {
        LoadRun {
            settings: settings.clone(),
            sent: tally.sent,
            completed: tally.completed,
            errors: tally.errors.clone(),
            throughput: tally.completed as f64 / settings.duration.as_secs_f64(),
            verdicts_differing: tally.differing,
            latency_ms: Percentiles::of(&tally.latency),
            service_ms: Percentiles::of(&tally.service),
            generator_lag_ms: Percentiles::of(&tally.lag),
            classes: tally
                .classes
                .iter()
                .map(|(c, h)| ClassReport {
                    class: c.clone(),
                    latency_ms: Percentiles::of(h),
                })
                .collect(),
        }
    }

    /// Failed requests in all.
    pub fn failed(&self) -> u64 {
        self.errors.values().sum()
    }

    fn load(&self) -> String {
        let s = &self.settings;
        match s.load {
            Load::Open { rate } => format!("open {rate:.0}/s, {} ctl", s.controllers),
            Load::Closed => format!("closed, {} ctl", s.controllers),
        }
    }
}

/// The whole load test.
#[derive(Clone, Debug, Serialize)]
pub struct LoadReport {
    /// Cores, load average, where the service ran.
    pub machine: String,
    /// Requests in the mix, by class.
    pub mix: BTreeMap<String, usize>,
    /// One per transport run.
    pub runs: Vec<LoadRun>,
}

fn errors_text(e: &BTreeMap<String, u64>) -> String {
    if e.is_empty() {
        "0".into()
    } else {
        e.iter()
            .map(|(k, v)| format!("{v} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The report as Markdown: one row per run, then latency by class.
pub fn markdown(r: &LoadReport) -> String {
    let mut s = String::new();
    s.push_str(&format!("{}\n\n", r.machine));
    s.push_str(&format!(
        "Mix: {}\n\n",
        r.mix
            .iter()
            .map(|(c, n)| format!("{c} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    s.push_str("| transport | load | duration | answered | errors | verifies/s | p50 | p90 | p99 | p99.9 | max | service p50 / p99 | generator lag p50 / p99 |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for run in &r.runs {
        let l = &run.latency_ms;
        let g = &run.generator_lag_ms;
        let lag = if g.count == 0 {
            "–".to_string()
        } else {
            format!("{:.2} / {:.2} ms", g.p50, g.p99)
        };
        s.push_str(&format!(
            "| {} | {} | {:.0} s | {} of {} | {} | {:.0} | {:.2} ms | {:.2} ms | {:.2} ms | {:.2} ms | {:.2} ms | {:.2} / {:.2} ms | {lag} |\n",
            run.settings.transport,
            run.load(),
            run.settings.duration.as_secs_f64(),
            run.completed,
            run.sent,
            errors_text(&run.errors),
            run.throughput,
            l.p50,
            l.p90,
            l.p99,
            l.p999,
            l.max,
            run.service_ms.p50,
            run.service_ms.p99,
        ));
    }
    let classes: Vec<&str> = r.mix.keys().map(String::as_str).collect();
    if !classes.is_empty() {
        s.push_str("\nLatency by class, p50 / p99 (ms):\n\n");
        s.push_str(&format!("| transport | load | {} |\n", classes.join(" | ")));
        s.push_str(&format!("|---|---|{}\n", "---|".repeat(classes.len())));
        for run in &r.runs {
            let cells: Vec<String> = classes
                .iter()
                .map(|c| {
                    run.classes
                        .iter()
                        .find(|x| x.class == *c)
                        .map_or("–".into(), |x| {
                            format!("{:.2} / {:.2}", x.latency_ms.p50, x.latency_ms.p99)
                        })
                })
                .collect();
            s.push_str(&format!(
                "| {} | {} | {} |\n",
                run.settings.transport,
                run.load(),
                cells.join(" | ")
            ));
        }
    }
    let differing: u64 = r.runs.iter().map(|x| x.verdicts_differing).sum();
    if differing > 0 {
        s.push_str(&format!(
            "\n{differing} answers had verdicts other than when the mix was recorded (another service configuration?).\n"
        ));
    }
    s
}

/// The runs whose p99 exceeds `limit_ms` or that had errors, as sentences
/// (empty: the check passed).
pub fn check_p99(r: &LoadReport, limit_ms: f64) -> Vec<String> {
    let mut out = Vec::new();
    for run in &r.runs {
        let what = format!("{} ({})", run.settings.transport, run.load());
        if run.completed == 0 {
            out.push(format!("{what}: no request was answered"));
        } else if run.latency_ms.p99 > limit_ms {
            out.push(format!(
                "{what}: p99 {:.3} ms exceeds {limit_ms} ms",
                run.latency_ms.p99
            ));
        }
        if run.failed() > 0 {
            out.push(format!(
                "{what}: {} failed requests ({})",
                run.failed(),
                errors_text(&run.errors)
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;
    use crate::loadtest::Transport;

    fn run(p99_us: u64, errors: &[(&str, u64)]) -> LoadRun {
        let mut h = Histogram::<u64>::new_with_bounds(1, 100_000_000, 3).unwrap();
        for us in 1..=1000 {
            h.record(us).unwrap();
        }
        h.record(p99_us).unwrap();
        let settings = LoadSettings {
            addr: ([127, 0, 0, 1], 1).into(),
            transport: Transport::Unary,
            load: Load::Open { rate: 500.0 },
            controllers: 1,
            duration: Duration::from_secs(2),
            warmup: Duration::ZERO,
            timeout: Duration::from_secs(1),
        };
        LoadRun {
            settings,
            sent: 1001 + errors.iter().map(|e| e.1).sum::<u64>(),
            completed: 1001,
            errors: errors.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            throughput: 500.5,
            verdicts_differing: 0,
            latency_ms: Percentiles::of(&h),
            service_ms: Percentiles::of(&h),
            generator_lag_ms: Percentiles::default(),
            classes: vec![],
        }
    }

    #[test]
    fn percentiles_come_from_the_histogram_in_ms() {
        let mut h = Histogram::<u64>::new_with_bounds(1, 100_000_000, 3).unwrap();
        for us in 1..=1000 {
            h.record(us).unwrap();
        }
        let p = Percentiles::of(&h);
        assert_eq!(p.count, 1000);
        assert!((p.p50 - 0.5).abs() < 0.002, "{p:?}");
        assert!((p.p99 - 0.99).abs() < 0.002, "{p:?}");
        assert!((p.max - 1.0).abs() < 0.002, "{p:?}");
        assert_eq!(
            Percentiles::of(&Histogram::new(3).unwrap()),
            Percentiles::default()
        );
    }

    #[test]
    fn the_p99_check_names_what_missed_and_counts_failures() {
        let fine = LoadReport {
            machine: "m".into(),
            mix: BTreeMap::new(),
            runs: vec![run(900, &[])],
        };
        assert!(check_p99(&fine, 2.0).is_empty());
        let missed = check_p99(&fine, 0.5);
        assert_eq!(missed.len(), 1);
        assert!(
            missed[0].contains("gRPC unary") && missed[0].contains("exceeds 0.5 ms"),
            "{missed:?}"
        );
        let failing = LoadReport {
            runs: vec![run(900, &[("UNAVAILABLE", 3)])],
            ..fine
        };
        let m = check_p99(&failing, 2.0);
        assert_eq!(m.len(), 1);
        assert!(m[0].contains("3 failed requests (3 UNAVAILABLE)"), "{m:?}");
        let text = markdown(&failing);
        assert!(
            text.contains(
                "| gRPC unary | open 500/s, 1 ctl | 2 s | 1001 of 1004 | 3 UNAVAILABLE |"
            ),
            "{text}"
        );
        // no lag measured: a dash, not zeros
        assert!(text.contains(" ms | – |\n"), "{text}");
    }
}
