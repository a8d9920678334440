//! Starting and stopping the service: `Server::new(config).run(listener,
//! rest_listener, shutdown)`. The binary binds and passes the listeners in;
//! tests bind `127.0.0.1:0` the same way.
//!
//! Start-up: the robot is loaded, the listeners serve at once (`/healthz`
//! answers, `/readyz` and `grpc.health.v1` say "not serving"), and the cell
//! table is loaded — or built and saved — on the compute pool, progress
//! logged. Once it is ready the verifier is built and the service reports
//! ready. A table that cannot be loaded or built stops the service with the
//! key named. Shutdown (the `shutdown` future: SIGTERM or Ctrl-C in the
//! binary) stops accepting, lets in-flight requests finish, ends open
//! streams after their current response, and waits at most
//! [`SHUTDOWN_GRACE`] (`docs/design.md` §5: transports, readiness,
//! operations).
//!
//! Every task the service starts is owned by a `tokio::task::JoinSet`: the
//! servers (one per listener) in `Servers`, the metrics upkeep and the
//! table loader in `Running`; none outlives [`Server::run`].

use std::future::Future;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::net::TcpListener;
use tokio::sync::{mpsc, watch};
use tokio::task::JoinSet;
use tonic::service::Routes;
use tonic::transport::ServerTlsConfig;
use tonic::transport::server::TcpIncoming;
use tonic_health::server::HealthReporter;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

use super::config::ServiceConfig;
use super::grpc::GrpcVerifier;
use super::proto::v1::verifier_server::VerifierServer;
use super::robot_info::TableSource;
use super::state::{AppState, load_or_build_table, summary};
use super::{metrics, rest, tls};
use crate::cells::CellTable;
use crate::robot::RobotModel;

/// Longest wait for in-flight requests and streams at shutdown.
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(10);

/// Why the service stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// A setting is unusable (the key is named).
    #[error("{0}")]
    Config(String),
    /// The cell table could not be loaded or built.
    #[error("{0}")]
    Table(String),
    /// The transport failed.
    #[error("transport: {0}")]
    Transport(String),
}

/// A configured service, not yet running.
pub struct Server {
    config: ServiceConfig,
    model: Option<Arc<RobotModel>>,
    table: Option<Arc<CellTable>>,
}

impl Server {
    /// A service with `config` (robot and table from the config).
    pub fn new(config: ServiceConfig) -> Server {
        Server {
            config,
            model: None,
            table: None,
        }
    }

    /// Uses this robot instead of `robot.file`.
    pub fn with_model(mut self, model: Arc<RobotModel>) -> Server {
        self.model = Some(model);
        self
    }

    /// Uses this cell table instead of loading or building one (it must fit
    /// the robot).
    pub fn with_table(mut self, table: Arc<CellTable>) -> Server {
        self.table = Some(table);
        self
    }

    /// Loads what the configuration names (the robot file, the TLS files)
    /// without serving: the binary calls this before binding, so a bad file
    /// is reported as such, not as a busy port.
    pub fn check(&mut self) -> Result<(), ServeError> {
        if self.model.is_none() {
            self.model = Some(Arc::new(load_robot(&self.config)?));
        }
        if let Some(model) = &self.model {
            check_settings_for(&self.config, model)?;
        }
        tls::server_tls(&self.config.tls).map_err(ServeError::Config)?;
        Ok(())
    }

    /// Serves on `listener` (gRPC and REST together, or gRPC only when
    /// `rest_listener` is given, which then serves REST) until `shutdown`
    /// completes.
    ///
    /// In steps: the shared state, metrics and health (`Running::start`);
    /// the table loader (`Running::spawn_loader`); the gRPC routes
    /// (`Running::grpc_routes`); one server task per listener
    /// (`Running::bind`); then, on `shutdown` or a table that cannot be
    /// had, the drain (`Running::drain`). A server that ends by itself is a
    /// transport failure.
    pub async fn run(
        self,
        listener: TcpListener,
        rest_listener: Option<TcpListener>,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> Result<(), ServeError> {
        let Server {
            config,
            model,
            table,
        } = self;
        let model = match model {
            Some(m) => m,
            None => Arc::new(load_robot(&config)?),
        };
        check_settings_for(&config, &model)?;
        let tls = tls::server_tls(&config.tls).map_err(ServeError::Config)?;
        let state = Arc::new(
            AppState::new(config, model)
                .map_err(|e| ServeError::Config(format!("server.worker_threads: {e}")))?,
        );
        let (mut running, health_routes) = Running::start(state).await;
        let mut fatal = running.spawn_loader(table);
        let grpc_routes = running.grpc_routes(health_routes)?;
        let mut servers = running.bind(&grpc_routes, listener, rest_listener, tls);

        tokio::pin!(shutdown);
        let outcome = tokio::select! {
            _ = &mut shutdown => Ok(()),
            Some(e) = fatal.recv() => Err(ServeError::Table(e)),
            r = servers.finished() => {
                // a server ended by itself: a transport failure
                running.background.abort_all();
                r?;
                return Err(ServeError::Transport("the server stopped".into()));
            }
        };
        running.drain(servers).await?;
        outcome
    }
}

/// A service while it runs: the shared state, the health reporter, the stop
/// signal that the servers and open streams wait for, and the background
/// tasks (the metrics upkeep and the table loader; aborted when it stops).
struct Running {
    state: Arc<AppState>,
    health: HealthReporter,
    /// Turns true at shutdown.
    stop: watch::Sender<bool>,
    /// Its first receiver; the servers and streams wait on clones.
    stopped: watch::Receiver<bool>,
    background: JoinSet<()>,
}

impl Running {
    /// The metrics recorder up (table not ready) and its upkeep running, the
    /// health "not serving"; also the gRPC routes so far: the health
    /// service.
    async fn start(state: Arc<AppState>) -> (Running, Routes) {
        metrics::handle();
        metrics::gauge_table_ready(0.0);
        let mut background = JoinSet::new();
        background.spawn(metrics::upkeep_forever());

        let (health, health_service) = tonic_health::server::health_reporter();
        set_health(&health, false).await;
        let (stop, stopped) = watch::channel(false);
        let running = Running {
            state,
            health,
            stop,
            stopped,
            background,
        };
        (running, Routes::new(health_service))
    }

    /// Loads or builds the table off the async threads ([`load_table`]; the
    /// injected `table` if any), then reports ready. A table that cannot be
    /// had is logged, kept for `/readyz`, and sent on the returned channel,
    /// which stops the service.
    fn spawn_loader(&mut self, table: Option<Arc<CellTable>>) -> mpsc::Receiver<String> {
        let (fatal_tx, fatal_rx) = mpsc::channel::<String>(1);
        let state = self.state.clone();
        let health = self.health.clone();
        self.background.spawn(async move {
            let st = state.clone();
            let loaded = tokio::task::spawn_blocking(move || load_table(&st, table))
                .await
                .unwrap_or_else(|e| Err(format!("table: the loader failed: {e}")));
            match loaded {
                Ok(()) => {
                    set_health(&health, true).await;
                    tracing::info!("ready");
                }
                Err(e) => {
                    tracing::error!(error = %e, "cannot load the cell table; stopping");
                    if let Ok(mut slot) = state.load_error.lock() {
                        *slot = Some(e.clone());
                    }
                    let _ = fatal_tx.send(e).await;
                }
            }
        });
        fatal_rx
    }

    /// `health` (the routes so far) with the `Verifier` (messages limited to
    /// `server.max_request_bytes`) and server reflection, v1 and v1alpha.
    fn grpc_routes(&self, health: Routes) -> Result<Routes, ServeError> {
        let limit = self.state.config.server.max_request_bytes;
        let grpc = VerifierServer::new(GrpcVerifier::new(self.state.clone(), self.stopped.clone()))
            .max_decoding_message_size(limit)
            .max_encoding_message_size(64 << 20);
        // reflection v1 and v1alpha: Python's grpcio-reflection, Postman,
        // evans and older grpcurl builds ask v1alpha only
        let reflection = || {
            tonic_reflection::server::Builder::configure()
                .register_encoded_file_descriptor_set(super::proto::FILE_DESCRIPTOR_SET)
                .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        };
        let reflection_v1 = reflection()
            .build_v1()
            .map_err(|e| ServeError::Config(format!("reflection: {e}")))?;
        let reflection_v1alpha = reflection()
            .build_v1alpha()
            .map_err(|e| ServeError::Config(format!("reflection v1alpha: {e}")))?;
        Ok(health
            .add_service(reflection_v1)
            .add_service(reflection_v1alpha)
            .add_service(grpc))
    }

    /// One server task per listener: gRPC and REST merged on `listener`, or
    /// gRPC there and REST alone on `rest_listener`; unknown paths get the
    /// JSON 404 on each. Every server stops accepting at the stop signal.
    fn bind(
        &self,
        grpc_routes: &Routes,
        listener: TcpListener,
        rest_listener: Option<TcpListener>,
        tls: Option<ServerTlsConfig>,
    ) -> Servers {
        let grpc_router = || {
            grpc_routes
                .clone()
                .into_axum_router()
                .layer(axum::middleware::from_fn(super::grpc::record_arrival))
        };
        let mut servers = Servers::default();
        match rest_listener {
            None => {
                let app = grpc_router()
                    .merge(rest::router(self.state.clone()))
                    .fallback(rest::not_found);
                servers.spawn(serve(app, listener, tls.clone(), self.stop_signal()));
            }
            Some(rest_l) => {
                let g = grpc_router().fallback(rest::not_found);
                servers.spawn(serve(g, listener, tls.clone(), self.stop_signal()));
                let r = rest::router(self.state.clone()).fallback(rest::not_found);
                servers.spawn(serve(r, rest_l, tls, self.stop_signal()));
            }
        }
        servers
    }

    /// Completes when the stop signal turns true.
    fn stop_signal(&self) -> impl Future<Output = ()> + Send + 'static {
        let mut stop = self.stopped.clone();
        async move {
            let _ = stop.wait_for(|s| *s).await;
        }
    }

    /// Shutdown: the servers stop accepting and open streams end after their
    /// current reply, health says "not serving", in-flight requests get at
    /// most [`SHUTDOWN_GRACE`] to finish; then the background tasks stop.
    async fn drain(mut self, mut servers: Servers) -> Result<(), ServeError> {
        tracing::info!("shutting down: finishing in-flight requests");
        let _ = self.stop.send(true);
        set_health(&self.health, false).await;
        match tokio::time::timeout(SHUTDOWN_GRACE, servers.finished()).await {
            Ok(r) => r?,
            Err(_) => {
                tracing::warn!("shutdown grace period over; closing open connections");
                servers.tasks.abort_all();
            }
        }
        self.background.abort_all();
        tracing::info!("stopped");
        Ok(())
    }
}

/// Loads or builds the cell table and marks the service ready, on the
/// calling (blocking) thread: the injected `table` (checked against the
/// robot), else the one at `table.path` or built over `table.grid` on the
/// compute pool. Errors name the key.
fn load_table(st: &AppState, table: Option<Arc<CellTable>>) -> Result<(), String> {
    let started = Instant::now();
    // the verifier's model-only set-up on the compute pool
    // while this thread reads the table
    let model = st.model.clone();
    st.pool
        .spawn(move || crate::reach::SampledControl::prepare(&model));
    let (table, summary) = match table {
        Some(t) => {
            t.check_model(&st.model)
                .map_err(|e| format!("table: {e}"))?;
            let s = summary(&t, TableSource::Provided, 0.0, None);
            (t, s)
        }
        None => {
            let cfg = &st.config.table;
            let (t, s) = st.pool.install(|| {
                let path = (!cfg.path.as_os_str().is_empty()).then_some(cfg.path.as_path());
                load_or_build_table(&st.model, path, &cfg.grid, &st.progress)
            })?;
            (Arc::new(t), s)
        }
    };
    metrics::gauge_table_build(started.elapsed().as_secs_f64());
    st.set_ready(table, summary)
}

/// The server tasks, one per listener, and how each ended.
#[derive(Default)]
struct Servers {
    tasks: JoinSet<Result<(), ServeError>>,
    /// The tasks' ids in listener order (gRPC, or both, first; then REST).
    order: Vec<tokio::task::Id>,
    /// How each task ended, in listener order; `None` while it runs.
    ended: Vec<Option<Result<(), ServeError>>>,
}

impl Servers {
    /// Runs `server` as a task of its own.
    fn spawn(&mut self, server: impl Future<Output = Result<(), ServeError>> + Send + 'static) {
        let task = self.tasks.spawn(server);
        self.order.push(task.id());
        self.ended.push(None);
    }

    /// Waits until every server has ended, and returns the first error in
    /// listener order (a task that panicked or was cancelled is a transport
    /// error). Cancel-safe: what ended before a cancelled wait is kept for
    /// the next.
    async fn finished(&mut self) -> Result<(), ServeError> {
        while let Some(joined) = self.tasks.join_next_with_id().await {
            let (id, result) = match joined {
                Ok((id, result)) => (id, result),
                Err(e) => (e.id(), Err(ServeError::Transport(e.to_string()))),
            };
            if let Some(i) = self.order.iter().position(|&o| o == id) {
                self.ended[i] = Some(result);
            }
        }
        for result in std::mem::take(&mut self.ended).into_iter().flatten() {
            result?;
        }
        Ok(())
    }
}

/// Sets the `grpc.health.v1` status of the whole server (`""`, what probes
/// ask by default) and of `reachguard.v1.Verifier`.
async fn set_health(health: &HealthReporter, serving: bool) {
    use tonic_health::ServingStatus;
    let status = if serving {
        ServingStatus::Serving
    } else {
        ServingStatus::NotServing
    };
    health.set_service_status("", status).await;
    if serving {
        health.set_serving::<VerifierServer<GrpcVerifier>>().await;
    } else {
        health
            .set_not_serving::<VerifierServer<GrpcVerifier>>()
            .await;
    }
}

/// The robot's drive against what the proof covers, and the verifier
/// settings that depend on the robot (the grid against the drive's minor
/// cycle), checked before anything binds or builds.
fn check_settings_for(config: &ServiceConfig, model: &RobotModel) -> Result<(), ServeError> {
    crate::verify::check_drive_modelled(&model.controller)
        .map_err(|e| ServeError::Config(format!("robot.file: {e}")))?;
    config
        .verifier
        .check_for(model)
        .map_err(|e| ServeError::Config(format!("verifier.{e}")))
}

/// The robot of `robot.file`, or the built-in PUMA 560.
fn load_robot(config: &ServiceConfig) -> Result<RobotModel, ServeError> {
    match config.robot.file.as_deref() {
        Some(p) => {
            RobotModel::from_file(p).map_err(|e| ServeError::Config(format!("robot.file: {e}")))
        }
        None => Ok(RobotModel::puma560()),
    }
}

/// Serves `app` on `listener` (HTTP/1.1 and HTTP/2, TLS when configured),
/// with a request id (`x-request-id`, generated when absent) and a tracing
/// span per request.
fn serve(
    app: axum::Router,
    listener: TcpListener,
    tls: Option<ServerTlsConfig>,
    signal: impl Future<Output = ()> + Send + 'static,
) -> impl Future<Output = Result<(), ServeError>> + Send {
    let app = app
        .layer(PropagateRequestIdLayer::x_request_id())
        .layer(TraceLayer::new_for_http().make_span_with(
            |req: &axum::http::Request<axum::body::Body>| {
                let id = req
                    .headers()
                    .get("x-request-id")
                    .and_then(|v| v.to_str().ok())
                    .unwrap_or("-");
                tracing::info_span!("request", id = %id, method = %req.method(), path = %req.uri().path())
            },
        )
        // 503 while loading or shedding and 504 on a deadline are answers,
        // counted in `reachguard_rejections_total`, not server faults
        .on_failure(
            tower_http::trace::DefaultOnFailure::new().level(tracing::Level::DEBUG),
        ))
        .layer(SetRequestIdLayer::x_request_id(MakeRequestUuid));
    async move {
        let mut builder = tonic::transport::Server::builder().accept_http1(true);
        if let Some(tls) = tls {
            builder = builder
                .tls_config(tls)
                .map_err(|e| ServeError::Config(format!("tls: {e}")))?;
        }
        let incoming = TcpIncoming::from(listener).with_nodelay(Some(true));
        builder
            .add_routes(Routes::from(app))
            .serve_with_incoming_shutdown(incoming, signal)
            .await
            .map_err(|e| ServeError::Transport(e.to_string()))
    }
}
