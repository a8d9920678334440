//! The cell controller's line to the service: one long-lived gRPC
//! `VerifyStream` (one reply per request, in order), re-opened when it
//! breaks. An answer counts only if it arrives within the budget (the time
//! left before the next major-cycle boundary); a late reply is discarded
//! when it finally arrives, so replies never get matched to the wrong
//! request; since the service answers a stream in order, a late answer also
//! abandons the stream so that the next request does not queue behind it.
//! Any error, a broken stream or a missing answer is "nothing
//! verified" (`docs/contract.md` §4).

use std::io::Write as _;
use std::time::{Duration, Instant};

use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use reachguard::verify::{VerifyRequest, VerifyResponse};
use tokio::runtime::Handle;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::transport::{Channel, Endpoint};

/// What came of one request.
#[derive(Debug)]
pub enum Answer {
    /// The verdicts, in time.
    Verdicts {
        /// The response.
        response: VerifyResponse,
        /// Send to receive, wall clock.
        round_trip: Duration,
    },
    /// No reply within the budget.
    Late,
    /// The service answered with an error (no verdicts).
    Refused {
        /// The error code (`INVALID_ARGUMENT`, …).
        code: String,
        /// Its message.
        message: String,
    },
    /// The stream is down (connect failed, broke, or the service went away).
    Down {
        /// Why.
        message: String,
    },
}

struct Stream {
    tx: mpsc::Sender<pb::VerifyRequest>,
    rx: tonic::Streaming<pb::StreamReply>,
    /// Requests sent whose replies have not been read.
    outstanding: usize,
}

/// Counts of what happened on the line.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct LinkStats {
    /// Streams opened.
    pub streams_opened: usize,
    /// Streams that broke.
    pub streams_broken: usize,
    /// Failed connection attempts.
    pub connect_failures: usize,
    /// Late replies discarded when they arrived.
    pub stale_discarded: usize,
    /// Streams abandoned after a late answer.
    pub abandoned: usize,
}

/// A verify stream to one service.
pub struct Link {
    handle: Handle,
    endpoint: Endpoint,
    stream: Option<Stream>,
    recorder: Option<Box<dyn std::io::Write + Send>>,
    delay: Option<Duration>,
    offline: bool,
    /// What happened so far.
    pub stats: LinkStats,
}

impl Link {
    /// A link to `http://addr` (not yet connected; the first request
    /// connects). `handle` runs the I/O; call [`Link::verify`] from outside
    /// the runtime's threads.
    pub fn new(handle: Handle, addr: &str) -> Result<Link, String> {
        let endpoint = Endpoint::from_shared(format!("http://{addr}"))
            .map_err(|e| format!("--addr {addr}: {e}"))?
            .tcp_nodelay(true);
        Ok(Link {
            handle,
            endpoint,
            stream: None,
            recorder: None,
            delay: None,
            offline: false,
            stats: LinkStats::default(),
        })
    }

    /// Records every request answered with verdicts as one JSON line
    /// `{"compute_us", "round_trip_us", "safe", "clearance", "request"}` to
    /// `out` (the request mix of a load test).
    pub fn record_to(&mut self, out: Box<dyn std::io::Write + Send>) {
        self.recorder = Some(out);
    }

    /// Sends `request` and waits at most `budget` for its reply.
    pub fn verify(&mut self, request: &VerifyRequest, budget: Duration) -> Answer {
        let answer = self.exchange(request, budget);
        if let (
            Some(out),
            Answer::Verdicts {
                response,
                round_trip,
            },
        ) = (&mut self.recorder, &answer)
        {
            let line = serde_json::json!({
                "compute_us": response.compute_us,
                "round_trip_us": round_trip.as_micros() as u64,
                "safe": response.verdicts.iter().map(|v| v.safe).collect::<Vec<bool>>(),
                "clearance": response.verdicts.iter().map(|v| v.clearance).collect::<Vec<Option<f64>>>(),
                "request": request,
            });
            if writeln!(out, "{line}").is_err() {
                eprintln!("warning: could not write the request record; recording stops");
                self.recorder = None;
            }
        }
        answer
    }

    /// One request on the stream, its reply within `budget`: the stream
    /// opened if there is none, the request sent, replies to earlier, late
    /// requests skipped, the reply held back while the service is slow.
    fn exchange(&mut self, request: &VerifyRequest, budget: Duration) -> Answer {
        if self.offline {
            self.stream = None;
            return Answer::Down {
                message: "the service is restarting".into(),
            };
        }
        let started = Instant::now();
        let deadline = started + budget;
        let message = pb::VerifyRequest::from(request);
        let handle = self.handle.clone();
        handle.block_on(async {
            if let Err(answer) = self.ensure_stream(deadline).await {
                return answer;
            }
            if let Err(answer) = self.send(message).await {
                return answer;
            }
            let reply = match self.reply(deadline).await {
                Ok(reply) => reply,
                Err(answer) => return answer,
            };
            if let Some(late) = self.hold_back(started, deadline).await {
                return late;
            }
            answer_of(reply, started.elapsed())
        })
    }

    /// Opens the stream if there is none, by `deadline`.
    async fn ensure_stream(&mut self, deadline: Instant) -> Result<(), Answer> {
        if self.stream.is_none() {
            match tokio::time::timeout_at(deadline.into(), open(self.endpoint.clone())).await {
                Ok(Ok(s)) => {
                    self.stats.streams_opened += 1;
                    self.stream = Some(s);
                }
                Ok(Err(e)) => {
                    self.stats.connect_failures += 1;
                    return Err(Answer::Down { message: e });
                }
                Err(_) => {
                    self.stats.connect_failures += 1;
                    return Err(Answer::Late);
                }
            }
        }
        Ok(())
    }

    /// Sends `message` on the open stream.
    async fn send(&mut self, message: pb::VerifyRequest) -> Result<(), Answer> {
        let stream = self.stream.as_mut().expect("opened above");
        if stream.tx.send(message).await.is_err() {
            self.stream = None;
            self.stats.streams_broken += 1;
            return Err(Answer::Down {
                message: "the stream closed".into(),
            });
        }
        stream.outstanding += 1;
        Ok(())
    }

    /// The reply to the request just sent, by `deadline`: the replies to
    /// earlier, late requests that come first are discarded.
    async fn reply(&mut self, deadline: Instant) -> Result<pb::StreamReply, Answer> {
        let stream = self.stream.as_mut().expect("opened above");
        loop {
            let next = tokio::time::timeout_at(deadline.into(), stream.rx.message()).await;
            let reply = match next {
                Err(_) => {
                    // the service answers a stream in order: the next
                    // request would queue behind this one, so abandon
                    // the stream (the next request opens a new one)
                    self.stream = None;
                    self.stats.abandoned += 1;
                    return Err(Answer::Late);
                }
                Ok(Ok(Some(r))) => r,
                Ok(Ok(None)) => {
                    self.stream = None;
                    self.stats.streams_broken += 1;
                    return Err(Answer::Down {
                        message: "the service ended the stream".into(),
                    });
                }
                Ok(Err(status)) => {
                    self.stream = None;
                    self.stats.streams_broken += 1;
                    return Err(Answer::Down {
                        message: format!("{}: {}", status.code(), status.message()),
                    });
                }
            };
            stream.outstanding -= 1;
            if stream.outstanding > 0 {
                self.stats.stale_discarded += 1;
                continue; // the reply to an earlier, late request
            }
            return Ok(reply);
        }
    }

    /// A slow service ([`Link::set_delay`]): the reply is held back until
    /// the delay after `started`, late if that is past `deadline`.
    async fn hold_back(&self, started: Instant, deadline: Instant) -> Option<Answer> {
        if let Some(d) = self.delay {
            // a slow service: the reply is held back by `d`
            if started + d > deadline {
                tokio::time::sleep_until(deadline.into()).await;
                return Some(Answer::Late);
            }
            tokio::time::sleep_until((started + d).into()).await;
        }
        None
    }

    /// Holds every reply back until `delay` after its request was sent (a
    /// slow service, for fault runs); past the budget it is late.
    pub fn set_delay(&mut self, delay: Option<Duration>) {
        self.delay = delay;
    }

    /// While `true`, every request is answered "down" at once (a service
    /// that is restarting, in simulated time; for fault runs).
    pub fn set_offline(&mut self, offline: bool) {
        self.offline = offline;
    }

    /// Drops the stream (the next request opens a new one).
    pub fn reset(&mut self) {
        self.stream = None;
    }
}

/// What the reply says, taken `round_trip` after its request was sent.
fn answer_of(reply: pb::StreamReply, round_trip: Duration) -> Answer {
    match reply.outcome {
        Some(pb::stream_reply::Outcome::Response(r)) => match VerifyResponse::try_from(r) {
            Ok(response) => Answer::Verdicts {
                response,
                round_trip,
            },
            Err(e) => Answer::Refused {
                code: "MALFORMED_REPLY".into(),
                message: e.to_string(),
            },
        },
        Some(pb::stream_reply::Outcome::Error(e)) => Answer::Refused {
            code: e.code,
            message: if e.field.is_empty() {
                e.error
            } else {
                format!("{}: {}", e.field, e.error)
            },
        },
        None => Answer::Refused {
            code: "MALFORMED_REPLY".into(),
            message: "a reply without outcome".into(),
        },
    }
}

async fn open(endpoint: Endpoint) -> Result<Stream, String> {
    let channel: Channel = endpoint
        .connect()
        .await
        .map_err(|e| format!("connect: {e}"))?;
    let mut client = VerifierClient::new(channel);
    let (tx, rx) = mpsc::channel(4);
    let response = client
        .verify_stream(ReceiverStream::new(rx))
        .await
        .map_err(|s| format!("{}: {}", s.code(), s.message()))?;
    Ok(Stream {
        tx,
        rx: response.into_inner(),
        outstanding: 0,
    })
}
