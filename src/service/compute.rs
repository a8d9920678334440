//! Scheduling a computation: the concurrency limit (shed load, never queue
//! without bound), the rayon pool (never the async runtime's threads), the
//! deadline (no partial verdict) and panic isolation (an internal error for
//! that request only).

use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::{Semaphore, oneshot};

use super::error::ServiceError;
use super::metrics;
use super::state::AppState;
use crate::verify::{VerifyError, VerifyRequest, VerifyResponse};

/// Runs `job` on `pool` under a permit of `limiter`; `job` gets the deadline
/// instant. Sheds load with [`ServiceError::Overloaded`] when no permit is
/// free, answers [`ServiceError::DeadlineExceeded`] when the deadline passes,
/// and turns a panic into [`ServiceError::Internal`].
pub(crate) async fn run_limited<T, F>(
    pool: &rayon::ThreadPool,
    limiter: &Arc<Semaphore>,
    limit: usize,
    deadline: Duration,
    job: F,
) -> Result<T, ServiceError>
where
    T: Send + 'static,
    F: FnOnce(Instant) -> Result<T, ServiceError> + Send + 'static,
{
    let permit = limiter
        .clone()
        .try_acquire_owned()
        .map_err(|_| ServiceError::Overloaded { limit })?;
    let started = Instant::now();
    let until = started + deadline;
    let deadline_ms = deadline.as_secs_f64() * 1e3;
    let (tx, rx) = oneshot::channel();
    metrics::in_flight(1.0);
    pool.spawn(move || {
        // the permit is held until the work is done, not until the caller
        // stops waiting: the limit counts CPU work, not open requests
        let out = if Instant::now() >= until {
            Err(ServiceError::DeadlineExceeded { deadline_ms })
        } else {
            std::panic::catch_unwind(AssertUnwindSafe(|| job(until))).unwrap_or_else(|p| {
                let what = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                tracing::error!(panic = %what, "a computation panicked");
                Err(ServiceError::Internal(format!(
                    "the computation failed ({what}); no verdict"
                )))
            })
        };
        metrics::in_flight(-1.0);
        drop(permit);
        let _ = tx.send(out);
    });
    // answer at the deadline even if the computation has not noticed it yet
    // (it checks between spans and then ends; its permit is held until then)
    match tokio::time::timeout_at(until.into(), rx).await {
        Ok(Ok(out)) => out,
        Ok(Err(_)) => Err(ServiceError::Internal("the computation was lost".into())),
        Err(_) => Err(ServiceError::DeadlineExceeded { deadline_ms }),
    }
}

/// Verifies `req` on the service's pool; `client_deadline` (gRPC
/// `grpc-timeout`) can only shorten the configured deadline. Records metrics.
pub(crate) async fn verify(
    state: &Arc<AppState>,
    req: VerifyRequest,
    transport: &'static str,
    client_deadline: Option<Duration>,
) -> Result<VerifyResponse, ServiceError> {
    // (the deadline runs from here: the configured one from the parsed
    // request, a client's from its arrival — see `grpc::client_deadline`)
    let out = verify_inner(state, req, client_deadline).await;
    match &out {
        Ok((resp, took)) => metrics::record_response(transport, resp, *took),
        Err(e) => metrics::record_rejection(e.cause()),
    }
    out.map(|(r, _)| r)
}

async fn verify_inner(
    state: &Arc<AppState>,
    req: VerifyRequest,
    client_deadline: Option<Duration>,
) -> Result<(VerifyResponse, Duration), ServiceError> {
    let engine = state.engine().ok_or(ServiceError::NotReady)?.clone();
    let configured = Duration::from_millis(state.config.server.deadline_ms);
    let deadline = client_deadline.map_or(configured, |c| c.min(configured));
    let deadline_ms = deadline.as_secs_f64() * 1e3;
    let started = Instant::now();
    let resp = run_limited(
        &state.pool,
        &state.limiter,
        state.config.server.concurrency_limit,
        deadline,
        move |until| match engine.verifier.verify_until(&req, Some(until)) {
            Ok(r) => Ok(r),
            Err(VerifyError::DeadlineExceeded { .. }) => {
                Err(ServiceError::DeadlineExceeded { deadline_ms })
            }
            Err(e) => Err(e.into()),
        },
    )
    .await?;
    Ok((resp, started.elapsed()))
}

/// Runs a small computation (dynamics, cell lookup) on the pool with the
/// configured deadline and the concurrency limit.
pub(crate) async fn run<T, F>(state: &Arc<AppState>, job: F) -> Result<T, ServiceError>
where
    T: Send + 'static,
    F: FnOnce() -> Result<T, ServiceError> + Send + 'static,
{
    let out = run_limited(
        &state.pool,
        &state.limiter,
        state.config.server.concurrency_limit,
        Duration::from_millis(state.config.server.deadline_ms),
        move |_| job(),
    )
    .await;
    if let Err(e) = &out {
        metrics::record_rejection(e.cause());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool() -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
    }

    #[tokio::test]
    async fn a_panic_is_an_internal_error_and_the_pool_keeps_working() {
        let (pool, lim) = (pool(), Arc::new(Semaphore::new(2)));
        let d = Duration::from_secs(5);
        let r: Result<u32, _> = run_limited(&pool, &lim, 2, d, |_| panic!("boom")).await;
        match r {
            Err(ServiceError::Internal(m)) => assert!(m.contains("boom"), "{m}"),
            other => panic!("expected an internal error, got {other:?}"),
        }
        let ok = run_limited(&pool, &lim, 2, d, |_| Ok(7u32)).await;
        assert_eq!(ok, Ok(7));
        assert_eq!(lim.available_permits(), 2, "the permits came back");
    }

    #[tokio::test]
    async fn beyond_the_limit_requests_are_shed() {
        let (pool, lim) = (pool(), Arc::new(Semaphore::new(1)));
        let d = Duration::from_secs(5);
        let (go_tx, go_rx) = std::sync::mpsc::channel::<()>();
        let busy = {
            let (pool, lim) = (&pool, &lim);
            async move {
                run_limited(pool, lim, 1, d, move |_| {
                    go_rx.recv().ok();
                    Ok(1u32)
                })
                .await
            }
        };
        let second = async {
            // the first job holds the only permit until released
            tokio::time::sleep(Duration::from_millis(50)).await;
            let r = run_limited(&pool, &lim, 1, d, |_| Ok(2u32)).await;
            go_tx.send(()).unwrap();
            r
        };
        let (a, b) = tokio::join!(busy, second);
        assert_eq!(a, Ok(1));
        assert_eq!(b, Err(ServiceError::Overloaded { limit: 1 }));
    }

    #[tokio::test]
    async fn a_missed_deadline_is_reported_not_a_late_result() {
        let (pool, lim) = (pool(), Arc::new(Semaphore::new(2)));
        let r = run_limited(&pool, &lim, 2, Duration::from_millis(5), |_| {
            std::thread::sleep(Duration::from_millis(200));
            Ok(1u32)
        })
        .await;
        assert!(
            matches!(r, Err(ServiceError::DeadlineExceeded { .. })),
            "{r:?}"
        );
    }
}
