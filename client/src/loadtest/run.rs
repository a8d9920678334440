//! Driving the service: the open loop at a fixed rate and the closed loop
//! of N controllers, over the connections of `conn`, counted in the tally
//! of `tally`.
//!
//! Open loop: a dispatcher thread (not the async timer, whose resolution
//! is 1 ms) releases request `k` at `t0 + k / rate`, round-robin over the
//! controllers; its latency is measured **from that intended send time**,
//! so a stalled service or a late dispatcher shows in the percentiles
//! instead of silently lowering the rate (no coordinated omission). On a
//! stream the controller sends at once and reads the replies in order
//! (pipelined); unary and REST calls are concurrent tasks. Closed loop: each
//! of N controllers sends its next request when the last one came back.
//! Requests released during the warm-up are sent but not counted.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::sync::mpsc;
use tonic::transport::Endpoint;

use super::conn::{Conn, Reply, VerifyStream, code_name, open_stream, stream_reply};
use super::mix::MixItem;
use super::settings::{Load, LoadError, LoadSettings};
use super::tally::Tally;

/// The measured window: requests released in `[from, to)` count.
#[derive(Clone, Copy)]
struct Window {
    from: Instant,
    to: Instant,
}

impl Window {
    fn counts(&self, t: Instant) -> bool {
        t >= self.from && t < self.to
    }
}

/// What every controller shares.
struct Shared {
    settings: LoadSettings,
    mix: Arc<Vec<MixItem>>,
    tally: Mutex<Tally>,
    window: Window,
}

impl Shared {
    /// Request `released` (its intended send time) is being handed to the
    /// transport now.
    fn record_lag(&self, released: Instant) {
        if !self.window.counts(released) {
            return;
        }
        let us = (released.elapsed().as_micros() as u64).max(1);
        self.tally
            .lock()
            .expect("no panics while tallying")
            .lag
            .saturating_record(us);
    }

    fn record(&self, released: Instant, index: usize, outcome: Result<Reply, String>) {
        if !self.window.counts(released) {
            return;
        }
        let item = &self.mix[index % self.mix.len()];
        let latency = released.elapsed();
        let outcome = match outcome {
            Ok(_) if latency > self.settings.timeout => Err("TIMEOUT".to_string()),
            o => o,
        };
        self.tally
            .lock()
            .expect("no panics while tallying")
            .record(item, latency, outcome);
    }
}

/// Runs `settings` with `mix` and returns the tally of the measured window.
pub async fn run(settings: &LoadSettings, mix: Arc<Vec<MixItem>>) -> Result<Tally, LoadError> {
    settings.validate()?;
    if mix.is_empty() {
        return Err(LoadError::Setting {
            field: "--mix",
            message: "no requests".into(),
        });
    }
    let mut conns = Vec::with_capacity(settings.controllers);
    for _ in 0..settings.controllers {
        conns.push(Conn::open(settings).await?);
    }
    let start = Instant::now() + Duration::from_millis(20);
    let window = Window {
        from: start + settings.warmup,
        to: start + settings.warmup + settings.duration,
    };
    let shared = Arc::new(Shared {
        settings: settings.clone(),
        mix,
        tally: Mutex::new(Tally::new()),
        window,
    });
    let mut tasks = tokio::task::JoinSet::new();
    match settings.load {
        Load::Closed => {
            for (c, conn) in conns.into_iter().enumerate() {
                let shared = shared.clone();
                tasks.spawn(closed_controller(shared, conn, c, start));
            }
        }
        Load::Open { rate } => {
            let mut senders = Vec::new();
            for conn in conns {
                let (tx, rx) = mpsc::unbounded_channel::<(Instant, usize)>();
                senders.push(tx);
                tasks.spawn(open_controller(shared.clone(), conn, rx));
            }
            let period = Duration::from_secs_f64(1.0 / rate);
            let end = window.to;
            // the dispatcher: OS sleeps (µs resolution), not the async timer
            std::thread::Builder::new()
                .name("loadtest-dispatch".into())
                .spawn(move || dispatch(senders, start, period, end))
                .map_err(|e| LoadError::Setting {
                    field: "--rate",
                    message: format!("cannot start the dispatcher thread: {e}"),
                })?;
        }
    }
    while tasks.join_next().await.is_some() {}
    let shared = Arc::into_inner(shared).expect("every controller has finished");
    Ok(shared.tally.into_inner().expect("no panics while tallying"))
}

/// Releases request `k` at `start + k·period` to controller `k mod N`
/// until `end`; dropping the senders tells the controllers to finish.
fn dispatch(
    senders: Vec<mpsc::UnboundedSender<(Instant, usize)>>,
    start: Instant,
    period: Duration,
    end: Instant,
) {
    let mut k: usize = 0;
    loop {
        let at = start + period.mul_f64(k as f64);
        if at >= end {
            return;
        }
        let now = Instant::now();
        if at > now {
            std::thread::sleep(at - now);
        }
        if senders[k % senders.len()].send((at, k)).is_err() {
            return;
        }
        k += 1;
    }
}

/// A closed-loop controller: send, wait, record, until the window ends.
async fn closed_controller(shared: Arc<Shared>, mut conn: Conn, c: usize, start: Instant) {
    let n = shared.mix.len();
    // controllers start at different places of the mix
    let mut index = c * n / shared.settings.controllers.max(1);
    let timeout = shared.settings.timeout;
    tokio::time::sleep_until(start.into()).await;
    loop {
        let sent = Instant::now();
        if sent >= shared.window.to {
            return;
        }
        let item = &shared.mix[index % n];
        let outcome = match tokio::time::timeout(timeout, conn.call(item)).await {
            Ok(o) => o,
            Err(_) => {
                conn.reset();
                Err("TIMEOUT".into())
            }
        };
        shared.record(sent, index, outcome);
        index += 1;
    }
}

/// An open-loop controller: sends each request the dispatcher releases at
/// once; on a stream it reads the replies in order while it sends.
async fn open_controller(
    shared: Arc<Shared>,
    conn: Conn,
    mut released: mpsc::UnboundedReceiver<(Instant, usize)>,
) {
    match conn {
        Conn::Stream { endpoint, stream } => {
            open_stream_controller(shared, endpoint, stream, released).await
        }
        conn => {
            let mut calls = tokio::task::JoinSet::new();
            while let Some((at, index)) = released.recv().await {
                let mut conn = conn.clone_handle();
                let shared = shared.clone();
                calls.spawn(async move {
                    let item = &shared.mix[index % shared.mix.len()];
                    shared.record_lag(at);
                    let outcome = match tokio::time::timeout_at(
                        (at + shared.settings.timeout).into(),
                        conn.call(item),
                    )
                    .await
                    {
                        Ok(o) => o,
                        Err(_) => Err("TIMEOUT".into()),
                    };
                    shared.record(at, index, outcome);
                });
                while calls.try_join_next().is_some() {}
            }
            while calls.join_next().await.is_some() {}
        }
    }
}

/// The pipelined stream: requests go out as released, replies come back
/// in order and are matched to the oldest outstanding request. A broken or
/// silent stream fails every outstanding request and is opened again.
async fn open_stream_controller(
    shared: Arc<Shared>,
    endpoint: Box<Endpoint>,
    mut stream: Option<VerifyStream>,
    mut released: mpsc::UnboundedReceiver<(Instant, usize)>,
) {
    let timeout = shared.settings.timeout;
    let mut outstanding: VecDeque<(Instant, usize)> = VecDeque::new();
    let mut open = true;
    let fail_all = |outstanding: &mut VecDeque<(Instant, usize)>, code: &str| {
        for (at, index) in outstanding.drain(..) {
            shared.record(at, index, Err(code.to_string()));
        }
    };
    loop {
        if !open && outstanding.is_empty() {
            return;
        }
        let front_deadline = outstanding.front().map(|(at, _)| *at + timeout);
        tokio::select! {
            next = released.recv(), if open => match next {
                None => open = false,
                Some((at, index)) => {
                    if stream.is_none() {
                        match open_stream(&endpoint).await {
                            Ok(s) => stream = Some(s),
                            Err(_) => {
                                shared.record(at, index, Err("UNAVAILABLE".into()));
                                continue;
                            }
                        }
                    }
                    let s = stream.as_ref().expect("opened above");
                    let item = &shared.mix[index % shared.mix.len()];
                    shared.record_lag(at);
                    if s.tx.send(item.grpc.clone()).await.is_err() {
                        stream = None;
                        shared.record(at, index, Err("STREAM_BROKEN".into()));
                        fail_all(&mut outstanding, "STREAM_BROKEN");
                    } else {
                        outstanding.push_back((at, index));
                    }
                }
            },
            reply = async { stream.as_mut().expect("outstanding implies a stream").rx.message().await },
                if !outstanding.is_empty() && stream.is_some() => {
                match reply {
                    Ok(Some(r)) => {
                        let (at, index) = outstanding.pop_front().expect("not empty");
                        shared.record(at, index, stream_reply(r));
                    }
                    Ok(None) => {
                        stream = None;
                        fail_all(&mut outstanding, "STREAM_ENDED");
                    }
                    Err(status) => {
                        stream = None;
                        fail_all(&mut outstanding, code_name(status.code()));
                    }
                }
            },
            _ = tokio::time::sleep_until(front_deadline.unwrap_or_else(Instant::now).into()),
                if front_deadline.is_some() => {
                // replies come in order: the rest would queue behind it
                stream = None;
                fail_all(&mut outstanding, "TIMEOUT");
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatcher_releases_every_request_at_its_intended_time_round_robin() {
        let (tx0, mut rx0) = mpsc::unbounded_channel();
        let (tx1, mut rx1) = mpsc::unbounded_channel();
        let start = Instant::now();
        let period = Duration::from_micros(500);
        let end = start + Duration::from_millis(10);
        dispatch(vec![tx0, tx1], start, period, end);
        let mut got = Vec::new();
        while let Ok(x) = rx0.try_recv() {
            got.push((0, x));
        }
        while let Ok(x) = rx1.try_recv() {
            got.push((1, x));
        }
        got.sort_by_key(|(_, (_, k))| *k);
        assert_eq!(got.len(), 20, "10 ms at 2 kHz");
        for (c, (at, k)) in got {
            assert_eq!(c, k % 2, "round robin");
            // the intended time, not when it was released: a late release
            // cannot hide in the latency
            assert_eq!(at, start + period.mul_f64(k as f64));
        }
    }
}
