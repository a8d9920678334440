//! Table I as Markdown: a column per run, the paper's numbers beside ours,
//! then what the paper did not measure, and the machine at the foot.

use super::report::RunReport;
use crate::scenario::Order;

/// A percentage to one decimal, `—` where there is none.
fn pct(x: Option<f64>) -> String {
    x.map_or("—".into(), |v| format!("{v:.1} %"))
}

/// The Markdown table: the paper's numbers beside ours.
pub fn markdown(runs: &[RunReport], machine: &str) -> String {
    let mut table = Table::header(runs);
    table.run_rows();
    table.duration_rows();
    table.time_rows();
    table.completion_rows();
    table.safety_rows();
    table.fault_and_limit_rows();
    table.out.push_str(&format!("\n{machine}\n"));
    table.out
}

/// The Markdown table being written: a column per run.
struct Table<'a> {
    runs: &'a [RunReport],
    out: String,
}

impl<'a> Table<'a> {
    /// The header: a column per run, by name.
    fn header(runs: &'a [RunReport]) -> Table<'a> {
        let mut out = String::new();
        out.push_str("| | ");
        out.push_str(
            &runs
                .iter()
                .map(|r| r.name.clone())
                .collect::<Vec<_>>()
                .join(" | "),
        );
        out.push_str(" |\n|---|");
        out.push_str(&"---|".repeat(runs.len()));
        out.push('\n');
        Table { runs, out }
    }

    /// One row: its label, then `cell` of every run.
    fn row(&mut self, label: &str, cell: impl Fn(&RunReport) -> String) {
        self.out.push_str(&format!("| {label} | "));
        self.out
            .push_str(&self.runs.iter().map(cell).collect::<Vec<_>>().join(" | "));
        self.out.push_str(" |\n");
    }

    /// The major cycle and the candidates.
    fn run_rows(&mut self) {
        self.row("major cycle", |r| {
            format!("{} ms", (r.cycle * 1000.0).round())
        });
        self.row("candidates", |r| {
            format!(
                "{} ({})",
                r.candidates.len(),
                match r.order {
                    Order::Parallel => "parallel",
                    Order::Sequential => "sequential",
                }
            )
        });
    }

    /// The paper's duration increase, ours over the trajectories every run
    /// completed, this run's, split by crossing, less the latched time.
    fn duration_rows(&mut self) {
        self.row("**paper**: duration increase", |r| {
            r.paper.map_or("—".into(), |p| {
                format!("{:.1} %", p.duration_increase_pct)
            })
        });
        self.row(
            "**ours**: duration increase (trajectories all runs completed)",
            |r| pct(r.summary.duration_increase_common_pct),
        );
        self.row("ours: duration increase (this run's completed)", |r| {
            pct(r.summary.duration_increase_pct)
        });
        self.row("ours: … where nobody crossed the curtain", |r| {
            pct(r.summary.duration_increase_uncrossed_pct)
        });
        self.row(
            "ours: … where someone crossed it (stop, wait for the reset)",
            |r| pct(r.summary.duration_increase_crossed_pct),
        );
        self.row(
            "ours: duration increase less the time the curtain was latched (all runs completed)",
            |r| pct(r.summary.duration_increase_unlatched_pct),
        );
    }

    /// The paper's computation time per major step, our service time and
    /// round trip.
    fn time_rows(&mut self) {
        self.row("**paper**: computation per major step, mean ± sd", |r| {
            r.paper.map_or("—".into(), |p| {
                format!("{:.0} ± {:.0} ms", p.mean_ms, p.std_ms)
            })
        });
        self.row("**ours**: service time per major step, mean ± sd", |r| {
            format!(
                "{:.3} ± {:.3} ms",
                r.summary.service_mean_ms, r.summary.service_std_ms
            )
        });
        self.row("ours: round trip per major step, mean ± sd (p99)", |r| {
            format!(
                "{:.3} ± {:.3} ms ({:.2})",
                r.summary.round_trip_mean_ms,
                r.summary.round_trip_std_ms,
                r.summary.round_trip_p99_ms
            )
        });
    }

    /// The trajectories completed, the paper's and ours.
    fn completion_rows(&mut self) {
        self.row("**paper**: completed", |r| {
            r.paper
                .map_or("—".into(), |p| format!("{} / 16", p.completed))
        });
        self.row("**ours**: completed", |r| {
            format!("{} / {}", r.summary.completed, r.summary.attempted)
        });
    }

    /// What the paper did not measure: contacts, the least clearance, stops
    /// by cause, cycles where only the stop was safe or nothing was
    /// verified.
    fn safety_rows(&mut self) {
        self.row("contacts with the person while moving", |r| {
            r.summary.contacts_moving.to_string()
        });
        self.row("least true clearance while moving", |r| {
            if r.summary.min_clearance_moving.is_finite() {
                format!("{:.3} m", r.summary.min_clearance_moving)
            } else {
                "—".into()
            }
        });
        self.row("stops by cause", |r| {
            if r.summary.stops.is_empty() {
                "none".into()
            } else {
                r.summary
                    .stops
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        });
        self.row("cycles where only the stop was safe", |r| {
            format!("{:.1} %", r.summary.stop_only_pct)
        });
        self.row("cycles without a verified answer (late / error)", |r| {
            format!(
                "{} ({} late, {} error)",
                r.summary.kept,
                r.summary.late,
                r.summary.errors.values().sum::<usize>()
            )
        });
    }

    /// The faults injected (only if any run had some), the verify streams
    /// opened, the true robot's limit violations and peak torque.
    fn fault_and_limit_rows(&mut self) {
        if self.runs.iter().any(|r| !r.summary.faults.is_empty()) {
            self.row("faults injected; category 1 stops", |r| {
                let f: Vec<String> = r
                    .summary
                    .faults
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect();
                format!("{}; {}", f.join(", "), r.summary.cat1_stops)
            });
        }
        self.row(
            "verify streams opened (abandoned after a late answer)",
            |r| format!("{} ({})", r.link.streams_opened, r.link.abandoned),
        );
        self.row("true limit violations; peak torque / limit", |r| {
            format!(
                "{}; {:.2}",
                r.summary.limit_violations, r.summary.max_torque_share
            )
        });
    }
}
