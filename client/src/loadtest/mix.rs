//! The request mix of a load test: verify requests recorded from simulator
//! runs (`reachguard-sim record-mix`, `Link::record_to`), sorted into
//! classes by what the service answered when they were recorded, and
//! sampled evenly over each class. The built-in mix is the files under
//! `config/loadtest/`, one per class and candidate count
//! (`near-4.jsonl`, …), each line `{"class", "compute_us", "safe",
//! "clearance", "request"}`.
//!
//! Classes (first match wins):
//! * `stop-heavy` — no candidate but the stop was safe (or none): the
//!   braking search ran for every motion candidate;
//! * `breached` — a light curtain reports a person inside
//!   (`since_interrupted` set), yet some motion is still safe;
//! * `far` — every candidate safe with at least [`FAR_CLEARANCE`] to the
//!   human set;
//! * `near` — the rest: some motion candidate safe, the human set close.

use std::collections::BTreeMap;

use reachguard::service::proto::v1 as pb;
use reachguard::verify::VerifyRequest;
use serde::{Deserialize, Serialize};

/// Least clearance of every verdict for a request to count as far, m.
pub const FAR_CLEARANCE: f64 = 0.3;

/// The candidate counts the mix keeps (the paper's runs ask 2 or 4).
pub const CANDIDATE_COUNTS: [usize; 2] = [2, 4];

/// The classes, in the order they are tested.
pub const CLASSES: [&str; 4] = ["stop-heavy", "breached", "far", "near"];

/// The built-in mix (`config/loadtest/*.jsonl`), by file name.
pub const BUILT_IN: [(&str, &str); 8] = [
    (
        "far-2",
        include_str!("../../../config/loadtest/far-2.jsonl"),
    ),
    (
        "far-4",
        include_str!("../../../config/loadtest/far-4.jsonl"),
    ),
    (
        "near-2",
        include_str!("../../../config/loadtest/near-2.jsonl"),
    ),
    (
        "near-4",
        include_str!("../../../config/loadtest/near-4.jsonl"),
    ),
    (
        "breached-2",
        include_str!("../../../config/loadtest/breached-2.jsonl"),
    ),
    (
        "breached-4",
        include_str!("../../../config/loadtest/breached-4.jsonl"),
    ),
    (
        "stop-heavy-2",
        include_str!("../../../config/loadtest/stop-heavy-2.jsonl"),
    ),
    (
        "stop-heavy-4",
        include_str!("../../../config/loadtest/stop-heavy-4.jsonl"),
    ),
];

/// One recorded request with what the service answered.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Recorded {
    /// Its class and candidate count (`near-4`), once classified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class: Option<String>,
    /// The service time when recorded, µs.
    pub compute_us: u64,
    /// Round trip when recorded, µs (not kept in the mix files).
    #[serde(default, skip_serializing)]
    pub round_trip_us: Option<u64>,
    /// Per candidate: was it safe.
    pub safe: Vec<bool>,
    /// Per candidate: the least clearance to the human set, m.
    pub clearance: Vec<Option<f64>>,
    /// The request.
    pub request: VerifyRequest,
}

/// The class of a recorded request (`near-4`, …), or `None` when its
/// candidate count is not one the mix keeps or the record is inconsistent.
pub fn classify(r: &Recorded) -> Option<String> {
    let n = r.request.candidates.len();
    if !CANDIDATE_COUNTS.contains(&n) || r.safe.len() != n || r.clearance.len() != n {
        return None;
    }
    let breached = r
        .request
        .human
        .light_curtains
        .iter()
        .any(|c| c.since_interrupted.is_some());
    let motion_safe = r
        .request
        .candidates
        .iter()
        .zip(&r.safe)
        .any(|(c, &s)| s && !c.stop);
    let far = r.safe.iter().all(|&s| s)
        && r.clearance
            .iter()
            .all(|c| c.is_some_and(|c| c >= FAR_CLEARANCE));
    let class = if !motion_safe {
        "stop-heavy"
    } else if breached {
        "breached"
    } else if far {
        "far"
    } else {
        "near"
    };
    Some(format!("{class}-{n}"))
}

/// Sorts `records` into classes and keeps at most `per_class` of each,
/// spread evenly over the recording order (so every trajectory of the
/// recording can contribute). Returns the kept records by class name.
pub fn sample(records: Vec<Recorded>, per_class: usize) -> BTreeMap<String, Vec<Recorded>> {
    let mut by_class: BTreeMap<String, Vec<Recorded>> = BTreeMap::new();
    for mut r in records {
        if let Some(c) = classify(&r) {
            r.class = Some(c.clone());
            r.round_trip_us = None;
            by_class.entry(c).or_default().push(r);
        }
    }
    for v in by_class.values_mut() {
        if v.len() > per_class {
            let n = v.len();
            let picked: Vec<Recorded> = (0..per_class)
                .map(|i| v[i * n / per_class].clone())
                .collect();
            *v = picked;
        }
    }
    by_class
}

/// Why a mix could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MixError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A line is not a recorded request.
    #[error("{origin}:{line}: {message}")]
    Parse {
        /// File or `built-in NAME`.
        origin: String,
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Nothing to send.
    #[error("{0}")]
    Empty(String),
}

/// One request of the mix, ready for every transport.
#[derive(Clone, Debug)]
pub struct MixItem {
    /// Its class (`near-4`).
    pub class: String,
    /// The request as the library knows it.
    pub request: VerifyRequest,
    /// The same as protobuf (gRPC unary and stream).
    pub grpc: pb::VerifyRequest,
    /// The same as JSON (REST).
    pub json: Vec<u8>,
    /// Per candidate: was it safe when recorded.
    pub recorded_safe: Vec<bool>,
}

/// Parses one mix file's text (JSON lines; blank lines and `#` comments
/// are skipped). A line without a class is classified here.
pub fn parse(text: &str, origin: &str) -> Result<Vec<MixItem>, MixError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| MixError::Parse {
            origin: origin.to_string(),
            line: i + 1,
            message,
        };
        let r: Recorded = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        let class = match &r.class {
            Some(c) => c.clone(),
            None => classify(&r).ok_or_else(|| {
                bad(format!(
                    "{} candidates with {} verdicts: not a class of the mix (2 or 4 candidates)",
                    r.request.candidates.len(),
                    r.safe.len()
                ))
            })?,
        };
        if r.safe.len() != r.request.candidates.len() {
            return Err(bad(format!(
                "safe: {} entries for {} candidates",
                r.safe.len(),
                r.request.candidates.len()
            )));
        }
        let json = serde_json::to_vec(&r.request).map_err(|e| bad(e.to_string()))?;
        out.push(MixItem {
            class,
            grpc: pb::VerifyRequest::from(&r.request),
            request: r.request,
            json,
            recorded_safe: r.safe,
        });
    }
    Ok(out)
}

/// The built-in mix, or the files given (a directory means its `*.jsonl`
/// files), keeping only the classes in `only` when it is not empty
/// (`near-4`, or `near` for both counts). Items are interleaved
/// deterministically so any stretch of the load sees every class.
pub fn load(paths: &[String], only: &[String]) -> Result<Vec<MixItem>, MixError> {
    let mut items = Vec::new();
    if paths.is_empty() {
        for (name, text) in BUILT_IN {
            items.extend(parse(text, &format!("built-in {name}"))?);
        }
    } else {
        for p in paths {
            let read = |path: &std::path::Path| {
                std::fs::read_to_string(path).map_err(|source| MixError::Read {
                    path: path.display().to_string(),
                    source,
                })
            };
            let path = std::path::Path::new(p);
            if path.is_dir() {
                let mut files: Vec<_> = std::fs::read_dir(path)
                    .map_err(|source| MixError::Read {
                        path: p.clone(),
                        source,
                    })?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|f| f.extension().is_some_and(|x| x == "jsonl"))
                    .collect();
                files.sort();
                if files.is_empty() {
                    return Err(MixError::Empty(format!("--mix {p}: no *.jsonl files")));
                }
                for f in files {
                    items.extend(parse(&read(&f)?, &f.display().to_string())?);
                }
            } else {
                items.extend(parse(&read(path)?, p)?);
            }
        }
    }
    if !only.is_empty() {
        items.retain(|i| {
            only.iter().any(|o| {
                i.class == *o
                    || i.class.strip_prefix(o.as_str()).is_some_and(|rest| {
                        rest.starts_with('-') && rest[1..].parse::<usize>().is_ok()
                    })
            })
        });
        if items.is_empty() {
            return Err(MixError::Empty(format!(
                "--only {}: no request of the mix is in these classes",
                only.join(",")
            )));
        }
    }
    if items.is_empty() {
        return Err(MixError::Empty("the mix has no requests".into()));
    }
    Ok(interleave(items))
}

/// Round-robin over the classes (in name order), each in its own order:
/// `a1 b1 c1 a2 b2 c2 …`.
fn interleave(items: Vec<MixItem>) -> Vec<MixItem> {
    let mut by_class: BTreeMap<String, std::collections::VecDeque<MixItem>> = BTreeMap::new();
    for i in items {
        by_class.entry(i.class.clone()).or_default().push_back(i);
    }
    let mut out = Vec::new();
    loop {
        let mut any = false;
        for q in by_class.values_mut() {
            if let Some(i) = q.pop_front() {
                out.push(i);
                any = true;
            }
        }
        if !any {
            return out;
        }
    }
}

/// The classes of `items` with their counts, in name order.
pub fn classes(items: &[MixItem]) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for i in items {
        *m.entry(i.class.clone()).or_insert(0) += 1;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn built_in() -> Vec<MixItem> {
        load(&[], &[]).expect("the built-in mix loads")
    }

    fn recorded(class: &str) -> Recorded {
        let (_, text) = BUILT_IN.iter().find(|(n, _)| *n == class).unwrap();
        let line = text.lines().find(|l| l.starts_with('{')).unwrap();
        serde_json::from_str(line).unwrap()
    }

    #[test]
    fn the_built_in_mix_has_every_class_and_each_file_obeys_its_rule() {
        let items = built_in();
        let counts = classes(&items);
        for class in CLASSES {
            for n in CANDIDATE_COUNTS {
                let name = format!("{class}-{n}");
                assert!(
                    counts.get(&name).copied().unwrap_or(0) >= 16,
                    "{name}: {counts:?}"
                );
            }
        }
        // every stored line is of the class its file claims, by the rules
        for (name, text) in BUILT_IN {
            for line in text.lines().filter(|l| l.starts_with('{')) {
                let r: Recorded = serde_json::from_str(line).unwrap();
                assert_eq!(classify(&r).as_deref(), Some(name), "a line of {name}");
                assert_eq!(r.class.as_deref(), Some(name));
            }
        }
        // interleaved: the first 8 items are one of each class
        let first: std::collections::BTreeSet<&str> =
            items[..8].iter().map(|i| i.class.as_str()).collect();
        assert_eq!(first.len(), 8, "{first:?}");
    }

    #[test]
    fn classes_follow_the_rules_in_order() {
        let mut r = recorded("far-2");
        assert_eq!(classify(&r).as_deref(), Some("far-2"));
        // a clearance under the threshold: near
        r.clearance[0] = Some(FAR_CLEARANCE * 0.5);
        assert_eq!(classify(&r).as_deref(), Some("near-2"));
        // a person inside the curtain while a motion is still safe: breached
        r.request.human.light_curtains[0].since_interrupted = Some(0.1);
        assert_eq!(classify(&r).as_deref(), Some("breached-2"));
        // only the stop safe: stop-heavy, breached or not
        r.safe = vec![false, true];
        assert_eq!(classify(&r).as_deref(), Some("stop-heavy-2"));
        r.request.human.light_curtains[0].since_interrupted = None;
        assert_eq!(classify(&r).as_deref(), Some("stop-heavy-2"));
        // a candidate count the mix does not keep, or verdicts that do not fit
        r.safe = vec![true];
        assert_eq!(classify(&r), None);
        let mut three = recorded("near-4");
        three.request.candidates.pop();
        three.safe.pop();
        three.clearance.pop();
        assert_eq!(classify(&three), None);
    }

    #[test]
    fn sampling_keeps_at_most_n_per_class_spread_over_the_recording() {
        let base = recorded("near-2");
        let records: Vec<Recorded> = (0..10)
            .map(|i| {
                let mut r = base.clone();
                r.class = None;
                r.compute_us = i;
                r
            })
            .collect();
        let kept = sample(records, 4);
        let near = &kept["near-2"];
        assert_eq!(
            near.iter().map(|r| r.compute_us).collect::<Vec<_>>(),
            [0, 2, 5, 7]
        );
        assert!(near.iter().all(|r| r.class.as_deref() == Some("near-2")));
        assert_eq!(kept.len(), 1);
    }

    #[test]
    fn only_filters_by_class_or_by_family_and_refuses_an_unknown_one() {
        let near = load(&[], &["near".into()]).unwrap();
        assert_eq!(
            classes(&near)
                .keys()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            ["near-2", "near-4"]
        );
        let one = load(&[], &["far-4".into()]).unwrap();
        assert!(one.iter().all(|i| i.class == "far-4"));
        let e = load(&[], &["nowhere".into()]).unwrap_err().to_string();
        assert!(e.contains("--only nowhere"), "{e}");
        // `near` must not match a class that merely starts with it
        let stop = load(&[], &["stop".into()]).unwrap_err().to_string();
        assert!(stop.contains("--only stop"), "{stop}");
    }

    #[test]
    fn a_bad_line_names_its_file_and_line() {
        let good = BUILT_IN[0].1.lines().find(|l| l.starts_with('{')).unwrap();
        let text = format!("# a comment\n{good}\n\n{{\"compute_us\": 3}}\n");
        let e = parse(&text, "mix.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("mix.jsonl:4: "), "{e}");
        let e = load(&["/nonexistent/mix.jsonl".into()], &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/nonexistent/mix.jsonl: "), "{e}");
        // the same line parses and is ready for every transport
        let items = parse(good, "x").unwrap();
        assert_eq!(items.len(), 1);
        assert_eq!(
            items[0].grpc.candidates.len(),
            items[0].request.candidates.len()
        );
        let back: VerifyRequest = serde_json::from_slice(&items[0].json).unwrap();
        assert_eq!(back, items[0].request);
    }
}
