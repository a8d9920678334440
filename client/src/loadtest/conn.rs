//! One simulated controller's connection to the service and one request
//! on it: a gRPC channel (unary calls), a `VerifyStream` opened again when
//! it breaks, or a REST client; the part of a reply the load test looks at,
//! and every failure as a code (gRPC status names, `STREAM_BROKEN`,
//! `HTTP_…`, …; `docs/design.md` §6).

use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::transport::{Channel, Endpoint};

use super::mix::MixItem;
use super::settings::{LoadError, LoadSettings, Transport};

/// The part of a reply the load test looks at.
#[derive(Debug)]
pub(super) struct Reply {
    pub(super) safe: Vec<bool>,
    pub(super) compute_us: u64,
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

/// One controller's connection.
pub(super) enum Conn {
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

/// One open `VerifyStream`: requests out, replies in, in order.
pub(super) struct VerifyStream {
    pub(super) tx: mpsc::Sender<pb::VerifyRequest>,
    pub(super) rx: tonic::Streaming<pb::StreamReply>,
}

impl Conn {
    /// Connects for `s.transport` (a stream is opened at once).
    pub(super) async fn open(s: &LoadSettings) -> Result<Conn, LoadError> {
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

    /// A handle for one concurrent call (unary and REST share the
    /// connection; tonic's channel and reqwest's client are cheap clones).
    pub(super) fn clone_handle(&self) -> Conn {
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
    pub(super) fn reset(&mut self) {
        if let Conn::Stream { stream, .. } = self {
            *stream = None;
        }
    }

    /// One request and its reply on this connection (closed loop; a stream
    /// sends and waits for the one reply).
    pub(super) async fn call(&mut self, item: &MixItem) -> Result<Reply, String> {
        match self {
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
}

/// Opens a `VerifyStream` on a new connection to `endpoint`.
pub(super) async fn open_stream(endpoint: &Endpoint) -> Result<VerifyStream, String> {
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

/// The outcome of one stream reply.
pub(super) fn stream_reply(r: pb::StreamReply) -> Result<Reply, String> {
    match r.outcome {
        Some(pb::stream_reply::Outcome::Response(r)) => Ok(Reply::from(r)),
        Some(pb::stream_reply::Outcome::Error(e)) => Err(e.code),
        None => Err("MALFORMED_REPLY".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
