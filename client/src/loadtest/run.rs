//! Driving the service: the transports (gRPC unary, one `VerifyStream` per
//! controller, REST), the open loop at a fixed rate and the closed loop of
//! N controllers, and the tally of what came back.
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

use std::collections::{BTreeMap, VecDeque};
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::transport::{Channel, Endpoint};

use super::mix::MixItem;

/// How requests reach the service.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Transport {
    /// One gRPC `Verify` call per request (HTTP/2 multiplexed on one
    /// connection per controller).
    Unary,
    /// One long-lived `VerifyStream` per controller, replies in order.
    Stream,
    /// `POST /v1/verify` with a JSON body (HTTP/1.1 keep-alive pool).
    Rest,
}

impl std::str::FromStr for Transport {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "unary" | "grpc" => Ok(Transport::Unary),
            "stream" => Ok(Transport::Stream),
            "rest" => Ok(Transport::Rest),
            other => Err(format!(
                "{other:?} is not a transport (unary, stream, rest)"
            )),
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Transport::Unary => "gRPC unary",
            Transport::Stream => "gRPC stream",
            Transport::Rest => "REST",
        })
    }
}

/// Open or closed loop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Load {
    /// Requests released at a fixed rate, whatever the replies do.
    Open {
        /// Requests per second, over all controllers.
        rate: f64,
    },
    /// Each controller sends its next request when its last one returned.
    Closed,
}

/// One load run against one service.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadSettings {
    /// The service's address (gRPC and REST share the port).
    pub addr: SocketAddr,
    /// How requests travel.
    pub transport: Transport,
    /// Open or closed loop.
    pub load: Load,
    /// Simulated cell controllers: one connection (and, for the stream
    /// transport, one stream) each.
    pub controllers: usize,
    /// Measured time, s (after the warm-up).
    #[serde(with = "secs")]
    pub duration: Duration,
    /// Sent but not counted, s.
    #[serde(with = "secs")]
    pub warmup: Duration,
    /// A reply later than this after its intended send counts as an error
    /// (`TIMEOUT`), s.
    #[serde(with = "secs")]
    pub timeout: Duration,
}

mod secs {
    pub fn serialize<S: serde::Serializer>(
        d: &std::time::Duration,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.serialize_f64(d.as_secs_f64())
    }
}

/// Why a load run could not be done at all (failed requests are counted,
/// not errors of the run).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A setting is out of range.
    #[error("{field}: {message}")]
    Setting {
        /// The option, e.g. `--rate`.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The service could not be reached before the run.
    #[error("cannot connect to {addr}: {message}")]
    Connect {
        /// Its address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
}

impl LoadSettings {
    /// Refuses settings that would not give a meaningful, bounded run.
    pub fn validate(&self) -> Result<(), LoadError> {
        let bad = |field, message: String| Err(LoadError::Setting { field, message });
        if let Load::Open { rate } = self.load
            && !(rate.is_finite() && rate > 0.0 && rate <= 100_000.0)
        {
            return bad(
                "--rate",
                format!("must be in (0, 100000] requests/s, got {rate}"),
            );
        }
        if self.controllers == 0 || self.controllers > 1024 {
            return bad(
                "--controllers",
                format!("must be in 1..=1024, got {}", self.controllers),
            );
        }
        let d = self.duration.as_secs_f64();
        if !(d > 0.0 && d <= 3600.0) {
            return bad("--duration", format!("must be in (0, 3600] s, got {d}"));
        }
        if self.warmup.as_secs_f64() > 600.0 {
            return bad(
                "--warmup",
                format!("must be at most 600 s, got {}", self.warmup.as_secs_f64()),
            );
        }
        let t = self.timeout.as_secs_f64();
        if !(t > 0.0 && t <= 60.0) {
            return bad("--timeout", format!("must be in (0, 60] s, got {t}"));
        }
        Ok(())
    }
}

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
    fn new() -> Tally {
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

    fn record(&mut self, item: &MixItem, latency: Duration, outcome: Result<Reply, String>) {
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

/// The part of a reply the load test looks at.
#[derive(Debug)]
struct Reply {
    safe: Vec<bool>,
    compute_us: u64,
}

impl From<pb::VerifyResponse> for Reply {
    fn from(r: pb::VerifyResponse) -> Self {
        Reply {
            safe: r.verdicts.iter().map(|v| v.safe).collect(),
            compute_us: r.compute_us,
        }
    }
}

/// The canonical name of a gRPC status code.
pub fn code_name(code: tonic::Code) -> &'static str {
    use tonic::Code::*;
    match code {
        Ok => "OK",
        Cancelled => "CANCELLED",
        Unknown => "UNKNOWN",
        InvalidArgument => "INVALID_ARGUMENT",
        DeadlineExceeded => "DEADLINE_EXCEEDED",
        NotFound => "NOT_FOUND",
        AlreadyExists => "ALREADY_EXISTS",
        PermissionDenied => "PERMISSION_DENIED",
        ResourceExhausted => "RESOURCE_EXHAUSTED",
        FailedPrecondition => "FAILED_PRECONDITION",
        Aborted => "ABORTED",
        OutOfRange => "OUT_OF_RANGE",
        Unimplemented => "UNIMPLEMENTED",
        Internal => "INTERNAL",
        Unavailable => "UNAVAILABLE",
        DataLoss => "DATA_LOSS",
        Unauthenticated => "UNAUTHENTICATED",
    }
}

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

/// One controller's connection.
enum Conn {
    Unary(VerifierClient<Channel>),
    Stream {
        endpoint: Box<Endpoint>,
        stream: Option<VerifyStream>,
    },
    Rest {
        client: reqwest::Client,
        url: String,
    },
}

struct VerifyStream {
    tx: mpsc::Sender<pb::VerifyRequest>,
    rx: tonic::Streaming<pb::StreamReply>,
}

impl Conn {
    async fn open(s: &LoadSettings) -> Result<Conn, LoadError> {
        let connect_err = |message: String| LoadError::Connect {
            addr: s.addr,
            message,
        };
        let endpoint = Endpoint::from_shared(format!("http://{}", s.addr))
            .map_err(|e| connect_err(e.to_string()))?
            .tcp_nodelay(true);
        Ok(match s.transport {
            Transport::Unary => {
                let channel = endpoint
                    .connect()
                    .await
                    .map_err(|e| connect_err(e.to_string()))?;
                Conn::Unary(VerifierClient::new(channel))
            }
            Transport::Stream => {
                let stream = open_stream(&endpoint).await.map_err(connect_err)?;
                Conn::Stream {
                    endpoint: Box::new(endpoint),
                    stream: Some(stream),
                }
            }
            Transport::Rest => Conn::Rest {
                client: reqwest::Client::builder()
                    .tcp_nodelay(true)
                    .build()
                    .map_err(|e| connect_err(e.to_string()))?,
                url: format!("http://{}/v1/verify", s.addr),
            },
        })
    }
}

async fn open_stream(endpoint: &Endpoint) -> Result<VerifyStream, String> {
    let channel = endpoint
        .connect()
        .await
        .map_err(|e| format!("connect: {e}"))?;
    let (tx, rx) = mpsc::channel(4096);
    let response = VerifierClient::new(channel)
        .verify_stream(ReceiverStream::new(rx))
        .await
        .map_err(|s| format!("{}: {}", code_name(s.code()), s.message()))?;
    Ok(VerifyStream {
        tx,
        rx: response.into_inner(),
    })
}

async fn unary(client: &mut VerifierClient<Channel>, item: &MixItem) -> Result<Reply, String> {
    client
        .verify(item.grpc.clone())
        .await
        .map(|r| Reply::from(r.into_inner()))
        .map_err(|s| code_name(s.code()).to_string())
}

#[derive(serde::Deserialize)]
struct RestReply {
    verdicts: Vec<RestVerdict>,
    compute_us: u64,
}

#[derive(serde::Deserialize)]
struct RestVerdict {
    safe: bool,
}

#[derive(serde::Deserialize)]
struct RestError {
    code: String,
}

async fn rest(client: &reqwest::Client, url: &str, item: &MixItem) -> Result<Reply, String> {
    let r = client
        .post(url)
        .header("content-type", "application/json")
        .body(item.json.clone())
        .send()
        .await
        .map_err(|e| {
            if e.is_connect() {
                "CONNECT".to_string()
            } else {
                "HTTP_TRANSPORT".to_string()
            }
        })?;
    let status = r.status();
    let body = r.bytes().await.map_err(|_| "HTTP_TRANSPORT".to_string())?;
    if status.is_success() {
        let reply: RestReply =
            serde_json::from_slice(&body).map_err(|_| "MALFORMED_REPLY".to_string())?;
        Ok(Reply {
            safe: reply.verdicts.iter().map(|v| v.safe).collect(),
            compute_us: reply.compute_us,
        })
    } else {
        Err(serde_json::from_slice::<RestError>(&body)
            .map(|e| e.code)
            .unwrap_or_else(|_| format!("HTTP_{}", status.as_u16())))
    }
}

fn stream_reply(r: pb::StreamReply) -> Result<Reply, String> {
    match r.outcome {
        Some(pb::stream_reply::Outcome::Response(r)) => Ok(Reply::from(r)),
        Some(pb::stream_reply::Outcome::Error(e)) => Err(e.code),
        None => Err("MALFORMED_REPLY".into()),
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
        let outcome = match tokio::time::timeout(timeout, call(&mut conn, item)).await {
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
                        call(&mut conn, item),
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

impl Conn {
    /// A handle for one concurrent call (unary and REST share the
    /// connection; tonic's channel and reqwest's client are cheap clones).
    fn clone_handle(&self) -> Conn {
        match self {
            Conn::Unary(c) => Conn::Unary(c.clone()),
            Conn::Rest { client, url } => Conn::Rest {
                client: client.clone(),
                url: url.clone(),
            },
            Conn::Stream { endpoint, .. } => Conn::Stream {
                endpoint: endpoint.clone(),
                stream: None,
            },
        }
    }

    /// Forgets a stream that timed out (the next call opens a new one).
    fn reset(&mut self) {
        if let Conn::Stream { stream, .. } = self {
            *stream = None;
        }
    }
}

/// One request and its reply on `conn` (closed loop; a stream sends and
/// waits for the one reply).
async fn call(conn: &mut Conn, item: &MixItem) -> Result<Reply, String> {
    match conn {
        Conn::Unary(client) => unary(client, item).await,
        Conn::Rest { client, url } => rest(client, url, item).await,
        Conn::Stream { endpoint, stream } => {
            if stream.is_none() {
                *stream = Some(
                    open_stream(endpoint)
                        .await
                        .map_err(|_| "UNAVAILABLE".to_string())?,
                );
            }
            let s = stream.as_mut().expect("opened above");
            if s.tx.send(item.grpc.clone()).await.is_err() {
                *stream = None;
                return Err("STREAM_BROKEN".into());
            }
            match s.rx.message().await {
                Ok(Some(r)) => stream_reply(r),
                Ok(None) => {
                    *stream = None;
                    Err("STREAM_ENDED".into())
                }
                Err(status) => {
                    *stream = None;
                    Err(code_name(status.code()).to_string())
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> LoadSettings {
        LoadSettings {
            addr: ([127, 0, 0, 1], 1).into(),
            transport: Transport::Stream,
            load: Load::Open { rate: 100.0 },
            controllers: 2,
            duration: Duration::from_secs(1),
            warmup: Duration::ZERO,
            timeout: Duration::from_secs(1),
        }
    }

    #[test]
    fn transports_parse_and_unknown_ones_are_named() {
        assert_eq!("stream".parse::<Transport>(), Ok(Transport::Stream));
        assert_eq!("unary".parse::<Transport>(), Ok(Transport::Unary));
        assert_eq!("grpc".parse::<Transport>(), Ok(Transport::Unary));
        assert_eq!("rest".parse::<Transport>(), Ok(Transport::Rest));
        let e = "udp".parse::<Transport>().unwrap_err();
        assert!(
            e.contains("\"udp\"") && e.contains("unary, stream, rest"),
            "{e}"
        );
    }

    #[test]
    fn settings_out_of_range_are_refused_naming_the_option() {
        assert!(settings().validate().is_ok());
        type Change = fn(&mut LoadSettings);
        let cases: [(&str, Change); 7] = [
            ("--rate", |s| s.load = Load::Open { rate: 0.0 }),
            ("--rate", |s| s.load = Load::Open { rate: f64::NAN }),
            ("--controllers", |s| s.controllers = 0),
            ("--duration", |s| s.duration = Duration::ZERO),
            ("--duration", |s| s.duration = Duration::from_secs(7200)),
            ("--warmup", |s| s.warmup = Duration::from_secs(601)),
            ("--timeout", |s| s.timeout = Duration::ZERO),
        ];
        for (field, change) in cases {
            let mut s = settings();
            change(&mut s);
            let e = s.validate().unwrap_err().to_string();
            assert!(e.starts_with(field), "{field}: {e}");
        }
    }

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

    #[test]
    fn every_grpc_code_has_its_canonical_name() {
        assert_eq!(code_name(tonic::Code::InvalidArgument), "INVALID_ARGUMENT");
        assert_eq!(
            code_name(tonic::Code::ResourceExhausted),
            "RESOURCE_EXHAUSTED"
        );
        assert_eq!(code_name(tonic::Code::Unavailable), "UNAVAILABLE");
    }
}
