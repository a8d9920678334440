//! The REST adapter (axum): the wire contract's JSON routes for debugging and
//! for clients without gRPC.
//!
//! `POST /v1/verify`, `GET /v1/robot`, `POST /v1/dynamics`, `GET /v1/cells`,
//! `GET /healthz`, `GET /readyz`, `GET /metrics`, `GET /v1/openapi.json`.
//! Unknown paths and methods answer a JSON error. The debug routes
//! (`/v1/dynamics`, `/v1/cells`) can be disabled by `server.debug_routes`.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::Json;
use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde::{Deserialize, Serialize};

use super::compute;
use super::error::ServiceError;
use super::metrics;
use super::state::AppState;
use crate::interval::Interval;
use crate::robot::{DynamicsReport, check_joint_vector};
use crate::verify::parse_request;

/// The REST routes over `state`.
pub(crate) fn router(state: Arc<AppState>) -> Router {
    let mut r = Router::new()
        .route("/v1/verify", post(verify))
        .route("/v1/robot", get(robot))
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics_text))
        .route("/v1/openapi.json", get(openapi));
    if state.config.server.debug_routes {
        r = r
            .route("/v1/dynamics", post(dynamics))
            .route("/v1/cells", get(cells));
    }
    r.method_not_allowed_fallback(method_not_allowed)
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
    axum::body::to_bytes(body, limit).await.map_err(|e| {
        let mut chain = e.to_string();
        let mut src = std::error::Error::source(&e);
        while let Some(s) = src {
            chain.push_str(&format!(": {s}"));
            src = s.source();
        }
        let too_large = chain.contains("length limit");
        if too_large {
            ServiceError::invalid("body", format!("request body larger than {limit} bytes"))
        } else {
            ServiceError::invalid("body", format!("cannot read the request body: {e}"))
        }
    })
}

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

async fn robot(State(state): State<Arc<AppState>>) -> Result<Response, ServiceError> {
    let engine = state.engine().ok_or(ServiceError::NotReady)?;
    Ok(Json(&engine.info).into_response())
}

#[derive(Serialize)]
struct Status {
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    detail: Option<String>,
}

async fn healthz() -> Json<Status> {
    Json(Status {
        status: "ok",
        detail: None,
    })
}

async fn readyz(State(state): State<Arc<AppState>>) -> Response {
    if state.engine().is_some() {
        return Json(Status {
            status: "ready",
            detail: None,
        })
        .into_response();
    }
    let failed = state.load_error.lock().map(|e| e.clone()).unwrap_or(None);
    let detail = match failed {
        Some(e) => Status {
            status: "failed",
            detail: Some(e),
        },
        None => {
            let (done, total) = (
                state.progress.0.load(Ordering::Relaxed),
                state.progress.1.load(Ordering::Relaxed),
            );
            Status {
                status: "loading",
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

async fn metrics_text() -> Response {
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        metrics::handle().render(),
    )
        .into_response()
}

async fn openapi() -> Json<serde_json::Value> {
    Json(super::openapi_document())
}

/// `POST /v1/dynamics` body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DynamicsIn {
    q: Vec<f64>,
    #[serde(default)]
    qd: Option<Vec<f64>>,
    #[serde(default)]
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

async fn dynamics(
    State(state): State<Arc<AppState>>,
    body: Body,
) -> Result<Json<DynamicsReport>, ServiceError> {
    let bytes = read_body(body, state.config.server.max_request_bytes).await?;
    let input: DynamicsIn = parse_json(&bytes)?;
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

/// Interval bounds of a matrix.
#[derive(Serialize)]
struct MatrixBounds {
    lo: Vec<Vec<f64>>,
    hi: Vec<Vec<f64>>,
}

/// Interval bounds of a vector.
#[derive(Serialize)]
struct VectorBounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// `GET /v1/cells` response: the table entry that holds `q`.
#[derive(Serialize)]
struct CellOut {
    q: Vec<f64>,
    cell: Vec<usize>,
    index: usize,
    gridded_joints: Vec<usize>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    inertia: MatrixBounds,
    gravity: VectorBounds,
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

/// Parses `a,b,c` for field `field`.
fn parse_list(field: &str, text: &str) -> Result<Vec<f64>, ServiceError> {
    text.split(',')
        .enumerate()
        .map(|(i, s)| {
            let s = s.trim();
            s.parse::<f64>().map_err(|_| {
                ServiceError::invalid(format!("{field}[{i}]"), format!("not a number: {s:?}"))
            })
        })
        .collect()
}

async fn cells(
    State(state): State<Arc<AppState>>,
    Query(query): Query<CellsQuery>,
) -> Result<Json<CellOut>, ServiceError> {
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
        Ok(CellOut {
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
