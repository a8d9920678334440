//! The REST adapter (axum): the wire contract's JSON routes for debugging and
//! for clients without gRPC.
//!
//! `POST /v1/verify`, `GET /v1/robot`, `POST /v1/dynamics`, `GET /v1/cells`,
//! `GET /healthz`, `GET /readyz`, `GET /metrics`, `GET /v1/openapi.json`.
//! Unknown paths and methods answer a JSON error. The debug routes
//! (`/v1/dynamics`, `/v1/cells`) can be disabled by `server.debug_routes`.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::Extension;
use axum::Json;
use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::compute;
use super::error::ErrorBody;
use super::error::ServiceError;
use super::metrics;
use super::robot_info::RobotInfo;
use super::state::AppState;
use crate::interval::Interval;
use crate::list::parse_list;
use crate::robot::{DynamicsReport, check_joint_vector};
use crate::schema::{DynamicsJointVector, JointMatrix, JointVector};
use crate::verify::{VerifyRequest, VerifyResponse, parse_request};

/// The routes this service serves and their OpenAPI paths: one list, so
/// the document cannot describe a route the router does not have (or miss
/// one). The debug routes are included when `debug_routes` is set.
pub(crate) fn api(debug_routes: bool) -> OpenApiRouter<Arc<AppState>> {
    let mut r = OpenApiRouter::with_openapi(super::openapi::base())
        .routes(routes!(verify))
        .routes(routes!(robot))
        .routes(routes!(healthz))
        .routes(routes!(readyz))
        .routes(routes!(metrics_text))
        .routes(routes!(openapi));
    if debug_routes {
        r = r.routes(routes!(dynamics)).routes(routes!(cells));
    }
    r
}

/// The REST routes over `state`, serving the OpenAPI document of exactly
/// these routes for this robot at `GET /v1/openapi.json`.
pub(crate) fn router(state: Arc<AppState>) -> Router {
    let (router, doc) = api(state.config.server.debug_routes).split_for_parts();
    let doc = Arc::new(super::openapi::for_service(
        doc,
        &state.model,
        &state.config,
    ));
    router
        .layer(Extension(doc))
        .method_not_allowed_fallback(method_not_allowed)
        .with_state(state)
}

/// The JSON 404 for any path nobody serves.
pub(crate) async fn not_found(uri: axum::http::Uri) -> Response {
    ServiceError::NotFound(format!("no route {}", uri.path())).into_response()
}

async fn method_not_allowed(method: axum::http::Method, uri: axum::http::Uri) -> Response {
    let body = ServiceError::NotFound(String::new()).body();
    let body = super::error::ErrorBody {
        error: format!("method {method} is not allowed on {}", uri.path()),
        ..body
    };
    (StatusCode::METHOD_NOT_ALLOWED, Json(body)).into_response()
}

/// Reads the whole body, refusing more than `limit` bytes with a 400 that
/// names the body.
async fn read_body(body: Body, limit: usize) -> Result<Bytes, ServiceError> {
    use http_body_util::{BodyExt, Limited};
    match Limited::new(body, limit).collect().await {
        Ok(collected) => Ok(collected.to_bytes()),
        Err(e) if is_length_limit(e.as_ref()) => Err(ServiceError::invalid(
            "body",
            format!("request body larger than {limit} bytes"),
        )),
        Err(e) => Err(ServiceError::invalid(
            "body",
            format!("cannot read the request body: {e}"),
        )),
    }
}

/// Whether `e`, or an error it wraps, is a body's length limit (ours, or the
/// `server.max_request_bytes` layer's in front of it).
fn is_length_limit(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cur = Some(e);
    while let Some(e) = cur {
        if e.is::<http_body_util::LengthLimitError>() {
            return true;
        }
        cur = e.source();
    }
    false
}

/// Verify the candidates of one major cycle.
///
/// For every candidate the service appends a category-2 stop, searches the
/// braking time and checks Def. 3 (no collision with the human, joint,
/// velocity and torque limits) over every time interval from t_k until
/// stationary. The answer must arrive before t_k+1; any error or timeout
/// means "not verified". gRPC: `reachguard.v1.Verifier/Verify` with the same
/// fields. Rules a schema cannot state (continuity at the joins, the
/// candidate starting where `committed` ends, a stop candidate without a
/// trajectory, unit curtain normals) are checked by the service and
/// answered 400 naming the field.
#[utoipa::path(
    post,
    path = "/v1/verify",
    operation_id = "verify",
    request_body = VerifyRequest,
    responses(
        (status = 200, description = "One verdict per candidate.", body = VerifyResponse),
        (status = 400, description = "Bad input (gRPC `INVALID_ARGUMENT`): unparsable JSON, a wrong type, an unknown field, a value breaking the contract, or a body larger than `server.max_request_bytes` (`field`: `body`); `field` names the offending field.", body = ErrorBody),
        (status = 503, description = "Overloaded (`server.concurrency_limit` verifications in flight; gRPC `RESOURCE_EXHAUSTED`) or not ready yet (cell table loading; gRPC `UNAVAILABLE`); retry later.", body = ErrorBody),
        (status = 504, description = "The deadline (`server.deadline_ms`) was exceeded (gRPC `DEADLINE_EXCEEDED`); nothing was verified.", body = ErrorBody),
        (status = 500, description = "Internal error (gRPC `INTERNAL`); nothing was verified.", body = ErrorBody),
    )
)]
async fn verify(State(state): State<Arc<AppState>>, body: Body) -> Result<Response, ServiceError> {
    let bytes = read_body(body, state.config.server.max_request_bytes)
        .await
        .inspect_err(|e| metrics::record_rejection(e.cause()))?;
    let req = parse_request(&bytes)
        .map_err(ServiceError::from)
        .inspect_err(|e| metrics::record_rejection(e.cause()))?;
    let resp = compute::verify(&state, req, "rest", None).await?;
    Ok(Json(resp).into_response())
}

/// The robot model, limits, gains, verifier settings and table summary.
#[utoipa::path(
    get,
    path = "/v1/robot",
    operation_id = "robot",
    responses(
        (status = 200, description = "The robot the service verifies for.", body = RobotInfo),
        (status = 503, description = "Not ready yet (cell table loading).", body = ErrorBody),
    )
)]
async fn robot(State(state): State<Arc<AppState>>) -> Result<Response, ServiceError> {
    let engine = state.engine().ok_or(ServiceError::NotReady)?;
    Ok(Json(&engine.info).into_response())
}

/// Liveness.
#[derive(Serialize, ToSchema)]
struct Health {
    /// Always `ok`.
    status: HealthStatus,
}

/// The process serves requests.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
enum HealthStatus {
    /// Alive.
    Ok,
}

/// Readiness: `ready` once the cell table is loaded or built (200); `loading`
/// while it is loaded or built, `failed` when that failed (503).
#[derive(Serialize, ToSchema)]
struct Readiness {
    /// The state of the service.
    status: ReadyStatus,
    /// What is pending or what failed, e.g. `building the cell table:
    /// 3240/32400 cells`; absent when ready.
    #[serde(skip_serializing_if = "Option::is_none")]
    detail: Option<String>,
}

/// Whether verification requests are accepted.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
enum ReadyStatus {
    /// The cell table is ready.
    Ready,
    /// The cell table is being loaded or built.
    Loading,
    /// Loading or building the cell table failed.
    Failed,
}

/// Liveness: the process serves requests.
#[utoipa::path(
    get,
    path = "/healthz",
    operation_id = "healthz",
    responses((status = 200, description = "Alive.", body = Health))
)]
async fn healthz() -> Json<Health> {
    Json(Health {
        status: HealthStatus::Ok,
    })
}

/// Readiness: the cell table is loaded and verification requests are accepted.
#[utoipa::path(
    get,
    path = "/readyz",
    operation_id = "readyz",
    responses(
        (status = 200, description = "Ready (`status: ready`).", body = Readiness),
        (status = 503, description = "Not ready: `status` is `loading` (the cell table is being loaded or built) or `failed` (with `detail`).", body = Readiness),
    )
)]
async fn readyz(State(state): State<Arc<AppState>>) -> Response {
    if state.engine().is_some() {
        return Json(Readiness {
            status: ReadyStatus::Ready,
            detail: None,
        })
        .into_response();
    }
    let failed = state.load_error.lock().map(|e| e.clone()).unwrap_or(None);
    let detail = match failed {
        Some(e) => Readiness {
            status: ReadyStatus::Failed,
            detail: Some(e),
        },
        None => {
            let (done, total) = (
                state.progress.0.load(Ordering::Relaxed),
                state.progress.1.load(Ordering::Relaxed),
            );
            Readiness {
                status: ReadyStatus::Loading,
                detail: Some(if total > 0 {
                    format!("building the cell table: {done}/{total} cells")
                } else {
                    "loading the cell table".to_string()
                }),
            }
        }
    };
    (StatusCode::SERVICE_UNAVAILABLE, Json(detail)).into_response()
}

/// Prometheus metrics.
#[utoipa::path(
    get,
    path = "/metrics",
    operation_id = "metrics",
    responses((status = 200, description = "Prometheus text exposition format.", body = String, content_type = "text/plain"))
)]
async fn metrics_text() -> Response {
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        metrics::handle().render(),
    )
        .into_response()
}

/// This document.
#[utoipa::path(
    get,
    path = "/v1/openapi.json",
    operation_id = "openapi",
    responses((status = 200, description = "The OpenAPI 3.1 document of this service, for its robot.", body = Object))
)]
async fn openapi(Extension(doc): Extension<Arc<serde_json::Value>>) -> Json<serde_json::Value> {
    Json(doc.as_ref().clone())
}

/// A point state at which to evaluate the model. Unknown fields are rejected.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
struct DynamicsRequest {
    /// Joint positions, rad.
    #[schema(value_type = DynamicsJointVector)]
    q: Vec<f64>,
    /// Joint velocities, rad/s (zeros when absent).
    #[serde(default)]
    #[schema(value_type = Option<DynamicsJointVector>)]
    qd: Option<Vec<f64>>,
    /// Joint accelerations, rad/s² (zeros when absent).
    #[serde(default)]
    #[schema(value_type = Option<DynamicsJointVector>)]
    qdd: Option<Vec<f64>>,
}

fn parse_json<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, ServiceError> {
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        ServiceError::invalid(crate::verify::error_field(&path, &message), message)
    })
}

/// Evaluate the point dynamics (debugging).
///
/// Disabled (404) when `server.debug_routes` is false.
#[utoipa::path(
    post,
    path = "/v1/dynamics",
    operation_id = "dynamics",
    request_body = DynamicsRequest,
    responses(
        (status = 200, description = "Inertia, gravity, torque and link frames.", body = DynamicsReport),
        (status = 400, description = "Bad input: unparsable JSON, an unknown field, a wrong length or a non-finite value; `field` names it (`q`, `qd`, `qdd`, `q[3]`).", body = ErrorBody),
        (status = 503, description = "Overloaded.", body = ErrorBody),
        (status = 504, description = "The deadline was exceeded.", body = ErrorBody),
        (status = 500, description = "Internal error.", body = ErrorBody),
    )
)]
async fn dynamics(
    State(state): State<Arc<AppState>>,
    body: Body,
) -> Result<Json<DynamicsReport>, ServiceError> {
    let bytes = read_body(body, state.config.server.max_request_bytes).await?;
    let input: DynamicsRequest = parse_json(&bytes)?;
    let model = state.model.clone();
    let report = compute::run(&state, move || {
        let n = model.dof();
        let zeros = vec![0.0; n];
        let qd = input.qd.unwrap_or_else(|| zeros.clone());
        let qdd = input.qdd.unwrap_or(zeros);
        DynamicsReport::compute(&model, &input.q, &qd, &qdd)
            .map_err(|e| ServiceError::invalid(e.field, e.message))
    })
    .await?;
    Ok(Json(report))
}

/// `GET /v1/cells` query.
#[derive(Debug, Deserialize)]
struct CellsQuery {
    q: Option<String>,
}

/// Interval bounds of an n×n matrix.
#[derive(Serialize, ToSchema)]
struct MatrixBounds {
    /// Lower bounds (rows).
    #[schema(value_type = JointMatrix)]
    lo: Vec<Vec<f64>>,
    /// Upper bounds (rows).
    #[schema(value_type = JointMatrix)]
    hi: Vec<Vec<f64>>,
}

/// Interval bounds of a joint vector.
#[derive(Serialize, ToSchema)]
struct VectorBounds {
    /// Lower bounds.
    #[schema(value_type = JointVector)]
    lo: Vec<f64>,
    /// Upper bounds.
    #[schema(value_type = JointVector)]
    hi: Vec<f64>,
}

/// The cell-table entry that holds a configuration.
#[derive(Serialize, ToSchema)]
struct CellInfo {
    /// The configuration asked for, rad.
    #[schema(value_type = JointVector)]
    q: Vec<f64>,
    /// The cell's index along each gridded joint (same order as
    /// `gridded_joints`).
    cell: Vec<usize>,
    /// The cell's index in the table.
    index: usize,
    /// The joints the table grids (0-based); the others are enclosed over
    /// their whole range.
    gridded_joints: Vec<usize>,
    /// The cell's box: lower joint positions, rad (whole joint range for
    /// joints not gridded).
    #[schema(value_type = JointVector)]
    lo: Vec<f64>,
    /// The cell's box: upper joint positions, rad.
    #[schema(value_type = JointVector)]
    hi: Vec<f64>,
    /// Enclosure of `H(q)` over the cell, kg·m².
    inertia: MatrixBounds,
    /// Enclosure of `g(q)` over the cell, N·m.
    gravity: VectorBounds,
    /// Enclosure of `H(q)⁻¹` over the cell, 1/(kg·m²).
    inertia_inverse: MatrixBounds,
}

fn matrix_bounds(m: &crate::interval::IntervalMatrix) -> MatrixBounds {
    let rows = |f: fn(&Interval) -> f64| {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| f(&m[(i, j)])).collect())
            .collect()
    };
    MatrixBounds {
        lo: rows(|x| x.lo()),
        hi: rows(|x| x.hi()),
    }
}

/// The cell-table entry that holds a configuration (debugging).
///
/// Disabled (404) when `server.debug_routes` is false.
#[utoipa::path(
    get,
    path = "/v1/cells",
    operation_id = "cells",
    params(
        ("q" = JointVector, Query, style = Form, explode = false,
         description = "Joint positions, rad, comma-separated (`q=a,b,c,d,e,f`), one per joint, within the joint limits."),
    ),
    responses(
        (status = 200, description = "The cell and its enclosures.", body = CellInfo),
        (status = 400, description = "Bad `q` (missing, wrong length, not a number, or outside the joint limits); `field` is `q` or `q[i]`.", body = ErrorBody),
        (status = 503, description = "Not ready yet (cell table loading), or overloaded.", body = ErrorBody),
        (status = 504, description = "The deadline was exceeded.", body = ErrorBody),
        (status = 500, description = "Internal error.", body = ErrorBody),
    )
)]
async fn cells(
    State(state): State<Arc<AppState>>,
    Query(query): Query<CellsQuery>,
) -> Result<Json<CellInfo>, ServiceError> {
    let text = query
        .q
        .ok_or_else(|| ServiceError::invalid("q", "required: ?q=a,b,c,... (rad, one per joint)"))?;
    let q = parse_list("q", &text)?;
    check_joint_vector("q", &q, state.model.dof())
        .map_err(|e| ServiceError::invalid(e.field, e.message))?;
    let engine = state.engine().ok_or(ServiceError::NotReady)?.clone();
    let out = compute::run(&state, move || {
        let table = &engine.table;
        let loc = table
            .locate(&q)
            .map_err(|e| ServiceError::invalid("q", e.to_string()))?;
        let enc = table
            .cell(loc.index)
            .ok_or_else(|| ServiceError::Internal("cell index out of range".into()))?;
        Ok(CellInfo {
            cell: loc.per_joint,
            index: loc.index,
            gridded_joints: loc.gridded_joints,
            lo: loc.cell_box.iter().map(|x| x.lo()).collect(),
            hi: loc.cell_box.iter().map(|x| x.hi()).collect(),
            inertia: matrix_bounds(&enc.h),
            gravity: VectorBounds {
                lo: enc.g.iter().map(|x| x.lo()).collect(),
                hi: enc.g.iter().map(|x| x.hi()).collect(),
            },
            inertia_inverse: matrix_bounds(&enc.h_inv),
            q,
        })
    })
    .await?;
    Ok(Json(out))
}
