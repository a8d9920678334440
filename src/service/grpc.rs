//! The gRPC adapter (tonic): `reachguard.v1.Verifier` — `Verify` (unary),
//! `VerifyStream` (one long-lived bidirectional stream per cell controller:
//! one reply per request, in order; a bad request gets an error reply and the
//! stream goes on) and `GetRobot`. Messages are converted to the wire types
//! ([`super::convert`]) and verified exactly as over REST.

use std::pin::Pin;
use std::sync::Arc;
use std::time::{Duration, Instant};

use prost::Message;
use tokio::sync::{mpsc, watch};
use tokio_stream::wrappers::ReceiverStream;
use tokio_stream::{Stream, StreamExt};
use tonic::{Request, Response, Status, Streaming};

use super::compute;
use super::error::ServiceError;
use super::metrics;
use super::proto::v1 as pb;
use super::state::AppState;
use crate::verify::VerifyRequest;

/// The `Verifier` service over the shared state.
pub struct GrpcVerifier {
    state: Arc<AppState>,
    stop: watch::Receiver<bool>,
}

impl GrpcVerifier {
    /// The service; `stop` turns true at shutdown (open streams end after
    /// their current reply).
    pub(crate) fn new(state: Arc<AppState>, stop: watch::Receiver<bool>) -> Self {
        GrpcVerifier { state, stop }
    }
}

/// Parses a `grpc-timeout` header value (`100m`, `2S`, `500u`, …).
pub(crate) fn parse_grpc_timeout(v: &str) -> Option<Duration> {
    let (digits, unit) = v.split_at(v.len().checked_sub(1)?);
    if digits.is_empty() || digits.len() > 8 {
        return None;
    }
    let n: u64 = digits.parse().ok()?;
    Some(match unit {
        "H" => Duration::from_secs(n * 3600),
        "M" => Duration::from_secs(n * 60),
        "S" => Duration::from_secs(n),
        "m" => Duration::from_millis(n),
        "u" => Duration::from_micros(n),
        "n" => Duration::from_nanos(n),
        _ => return None,
    })
}

/// When a request reached the service (set by [`record_arrival`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Arrival(pub Instant);

/// Middleware: stamps every request with its arrival time, at the moment
/// tonic starts its own `grpc-timeout` timer.
pub(crate) async fn record_arrival(
    mut req: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    req.extensions_mut().insert(Arrival(Instant::now()));
    next.run(req).await
}

/// What is left of the client's `grpc-timeout`, less a margin: tonic's own
/// timer answers an expired call with `CANCELLED`, so the service answers
/// `DEADLINE_EXCEEDED` first — the margin (a quarter of the timeout plus
/// the timer's 1 ms granularity, at most 5 ms) keeps ours ahead.
pub(crate) fn client_deadline<T>(request: &Request<T>) -> Option<Duration> {
    let timeout = request
        .metadata()
        .get("grpc-timeout")
        .and_then(|v| v.to_str().ok())
        .and_then(parse_grpc_timeout)?;
    let margin = (timeout / 4 + Duration::from_millis(1)).min(Duration::from_millis(5));
    let spent = request
        .extensions()
        .get::<Arrival>()
        .map_or(Duration::ZERO, |a| a.0.elapsed());
    Some(timeout.saturating_sub(margin).saturating_sub(spent))
}

impl GrpcVerifier {
    /// Converts, checks the size, verifies.
    async fn verify_one(
        &self,
        msg: pb::VerifyRequest,
        transport: &'static str,
        client_deadline: Option<Duration>,
    ) -> Result<pb::VerifyResponse, ServiceError> {
        let limit = self.state.config.server.max_request_bytes;
        let len = msg.encoded_len();
        let req = if len > limit {
            Err(ServiceError::invalid(
                "body",
                format!("message of {len} bytes is larger than {limit} bytes"),
            ))
        } else {
            VerifyRequest::try_from(msg).map_err(ServiceError::from)
        };
        let req = req.inspect_err(|e| metrics::record_rejection(e.cause()))?;
        let resp = compute::verify(&self.state, req, transport, client_deadline).await?;
        Ok(pb::VerifyResponse::from(&resp))
    }
}

type ReplyStream = Pin<Box<dyn Stream<Item = Result<pb::StreamReply, Status>> + Send>>;

#[tonic::async_trait]
impl pb::verifier_server::Verifier for GrpcVerifier {
    async fn verify(
        &self,
        request: Request<pb::VerifyRequest>,
    ) -> Result<Response<pb::VerifyResponse>, Status> {
        let deadline = client_deadline(&request);
        let resp = self
            .verify_one(request.into_inner(), "grpc", deadline)
            .await?;
        Ok(Response::new(resp))
    }

    type VerifyStreamStream = ReplyStream;

    async fn verify_stream(
        &self,
        request: Request<Streaming<pb::VerifyRequest>>,
    ) -> Result<Response<Self::VerifyStreamStream>, Status> {
        let mut incoming = request.into_inner();
        let (tx, rx) = mpsc::channel::<Result<pb::StreamReply, Status>>(4);
        let this = GrpcVerifier {
            state: self.state.clone(),
            stop: self.stop.clone(),
        };
        tokio::spawn(async move {
            let mut stop = this.stop.clone();
            loop {
                let next = tokio::select! {
                    m = incoming.next() => m,
                    _ = stop.wait_for(|s| *s) => None,
                };
                let msg = match next {
                    None => break,
                    Some(Err(status)) => {
                        // a broken incoming stream (e.g. a message over the
                        // size limit) ends the call with its status
                        let _ = tx.send(Err(status)).await;
                        break;
                    }
                    Some(Ok(m)) => m,
                };
                let outcome = match this.verify_one(msg, "stream", None).await {
                    Ok(r) => pb::stream_reply::Outcome::Response(r),
                    Err(e) => pb::stream_reply::Outcome::Error(pb::ErrorReply {
                        code: e.code_name().to_string(),
                        error: e.message(),
                        field: e.field().to_string(),
                    }),
                };
                let reply = pb::StreamReply {
                    outcome: Some(outcome),
                };
                if tx.send(Ok(reply)).await.is_err() {
                    break; // the client went away
                }
            }
        });
        Ok(Response::new(Box::pin(ReceiverStream::new(rx))))
    }

    async fn get_robot(
        &self,
        _request: Request<pb::GetRobotRequest>,
    ) -> Result<Response<pb::RobotInfo>, Status> {
        let engine = self.state.engine().ok_or(ServiceError::NotReady)?;
        Ok(Response::new(pb::RobotInfo::from(&engine.info)))
    }
}

#[cfg(test)]
mod tests {
    use super::parse_grpc_timeout;
    use std::time::Duration;

    #[test]
    fn grpc_timeouts_parse_per_the_spec() {
        assert_eq!(parse_grpc_timeout("100m"), Some(Duration::from_millis(100)));
        assert_eq!(parse_grpc_timeout("2S"), Some(Duration::from_secs(2)));
        assert_eq!(parse_grpc_timeout("1H"), Some(Duration::from_secs(3600)));
        assert_eq!(parse_grpc_timeout("5u"), Some(Duration::from_micros(5)));
        assert_eq!(parse_grpc_timeout("7n"), Some(Duration::from_nanos(7)));
        for bad in ["", "m", "10", "10x", "123456789S", "-1m"] {
            assert_eq!(parse_grpc_timeout(bad), None, "{bad}");
        }
    }
}
