//! Why a request got no verdicts, and how each transport says so: one typed
//! error, converted to an HTTP response or a `tonic::Status` only here.
//!
//! | error | HTTP | gRPC |
//! |---|---|---|
//! | invalid request (field named) | 400 | `INVALID_ARGUMENT` |
//! | body or message too large | 400 (field `body`) | `INVALID_ARGUMENT` |
//! | not ready (table loading) | 503 | `UNAVAILABLE` |
//! | overloaded (concurrency limit) | 503 | `RESOURCE_EXHAUSTED` |
//! | deadline missed | 504 | `DEADLINE_EXCEEDED` |
//! | not found / disabled route | 404 | `UNIMPLEMENTED` |
//! | internal (incl. a panic) | 500 | `INTERNAL` |

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::list::ListError;
use crate::verify::{ValidationError, VerifyError};

/// A request the service could not answer with verdicts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ServiceError {
    /// The request breaks the contract.
    #[error("{field}: {message}")]
    Invalid {
        /// Path of the offending field (`candidates[1].trajectory.pieces[3].coeffs`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The cell table is still being loaded or built.
    #[error("not ready: the cell table is loading")]
    NotReady,
    /// Too many requests in flight.
    #[error("overloaded: {limit} verifications in flight, try again")]
    Overloaded {
        /// The concurrency limit.
        limit: usize,
    },
    /// The deadline passed before the verdicts were computed.
    #[error("deadline of {deadline_ms} ms exceeded; no verdict")]
    DeadlineExceeded {
        /// The deadline that applied, ms.
        deadline_ms: f64,
    },
    /// No such route, or a disabled one.
    #[error("{0}")]
    NotFound(String),
    /// A computation failed (never a partial verdict).
    #[error("internal error: {0}")]
    Internal(String),
}

impl ServiceError {
    /// A bad field.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ServiceError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The `cause` label of `reachguard_rejections_total`.
    pub fn cause(&self) -> &'static str {
        match self {
            ServiceError::Invalid { field, .. } if field == "body" => "too_large",
            ServiceError::Invalid { .. } => "invalid",
            ServiceError::NotReady => "not_ready",
            ServiceError::Overloaded { .. } => "overloaded",
            ServiceError::DeadlineExceeded { .. } => "deadline",
            ServiceError::NotFound(_) => "not_found",
            ServiceError::Internal(_) => "internal",
        }
    }

    /// The gRPC code.
    pub fn code(&self) -> tonic::Code {
        match self {
            ServiceError::Invalid { .. } => tonic::Code::InvalidArgument,
            ServiceError::NotReady => tonic::Code::Unavailable,
            ServiceError::Overloaded { .. } => tonic::Code::ResourceExhausted,
            ServiceError::DeadlineExceeded { .. } => tonic::Code::DeadlineExceeded,
            ServiceError::NotFound(_) => tonic::Code::Unimplemented,
            ServiceError::Internal(_) => tonic::Code::Internal,
        }
    }

    /// The HTTP status.
    pub fn http_status(&self) -> StatusCode {
        match self {
            ServiceError::Invalid { .. } => StatusCode::BAD_REQUEST,
            ServiceError::NotReady | ServiceError::Overloaded { .. } => {
                StatusCode::SERVICE_UNAVAILABLE
            }
            ServiceError::DeadlineExceeded { .. } => StatusCode::GATEWAY_TIMEOUT,
            ServiceError::NotFound(_) => StatusCode::NOT_FOUND,
            ServiceError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The offending field, empty when the error is not about one.
    pub fn field(&self) -> &str {
        match self {
            ServiceError::Invalid { field, .. } => field,
            _ => "",
        }
    }

    /// The message without the field prefix.
    pub fn message(&self) -> String {
        match self {
            ServiceError::Invalid { message, .. } => message.clone(),
            other => other.to_string(),
        }
    }

    /// The JSON body of the wire contract: `{"error": ..., "field": ...}`.
    pub fn body(&self) -> ErrorBody {
        ErrorBody {
            error: self.message(),
            field: self.field().to_string(),
            code: self.error_code(),
        }
    }

    /// The gRPC code of the JSON body.
    pub fn error_code(&self) -> ErrorCode {
        match self.code() {
            tonic::Code::InvalidArgument => ErrorCode::InvalidArgument,
            tonic::Code::Unavailable => ErrorCode::Unavailable,
            tonic::Code::ResourceExhausted => ErrorCode::ResourceExhausted,
            tonic::Code::DeadlineExceeded => ErrorCode::DeadlineExceeded,
            tonic::Code::Unimplemented => ErrorCode::Unimplemented,
            _ => ErrorCode::Internal,
        }
    }

    /// The gRPC code's canonical name (`INVALID_ARGUMENT`, …).
    pub fn code_name(&self) -> &'static str {
        self.error_code().as_str()
    }
}

impl From<ValidationError> for ServiceError {
    fn from(e: ValidationError) -> Self {
        ServiceError::Invalid {
            field: e.field,
            message: e.message,
        }
    }
}

/// A list in a query string: the field with the 0-based entry
/// (`q[2]: not a number: "x"`), as the other field errors name it.
impl From<ListError> for ServiceError {
    fn from(e: ListError) -> Self {
        match e {
            ListError::NotANumber { field, index, text } => ServiceError::invalid(
                format!("{field}[{index}]"),
                format!("not a number: {text:?}"),
            ),
            ListError::NotFinite {
                field,
                index,
                value,
            } => ServiceError::invalid(
                format!("{field}[{index}]"),
                format!("must be a finite number, got {value}"),
            ),
        }
    }
}

impl From<VerifyError> for ServiceError {
    fn from(e: VerifyError) -> Self {
        match e {
            VerifyError::Invalid(v) => v.into(),
            VerifyError::DeadlineExceeded { .. } => ServiceError::Internal(
                "deadline passed inside the verifier without a deadline set".into(),
            ),
            VerifyError::Internal(m) => ServiceError::Internal(m),
        }
    }
}

/// The JSON error body. Never accompanied by a verdict that was not computed.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, utoipa::ToSchema)]
pub struct ErrorBody {
    /// What is wrong.
    pub error: String,
    /// Path of the offending field, e.g.
    /// `candidates[1].trajectory.pieces[3].coeffs`, or `body` for an
    /// unreadable or too large body; empty when no single field is at fault.
    pub field: String,
    /// The gRPC status code of the same error.
    pub code: ErrorCode,
}

/// The gRPC status code of an error, as its canonical name: 400
/// `INVALID_ARGUMENT`, 503 `UNAVAILABLE` (not ready) or `RESOURCE_EXHAUSTED`
/// (overloaded), 504 `DEADLINE_EXCEEDED`, 404/405 `UNIMPLEMENTED`, 500
/// `INTERNAL`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum ErrorCode {
    /// Bad input.
    InvalidArgument,
    /// Not ready yet.
    Unavailable,
    /// Overloaded.
    ResourceExhausted,
    /// The deadline passed.
    DeadlineExceeded,
    /// No such route or method.
    Unimplemented,
    /// Something the service could not compute.
    Internal,
}

impl ErrorCode {
    /// The canonical name (`INVALID_ARGUMENT`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorCode::InvalidArgument => "INVALID_ARGUMENT",
            ErrorCode::Unavailable => "UNAVAILABLE",
            ErrorCode::ResourceExhausted => "RESOURCE_EXHAUSTED",
            ErrorCode::DeadlineExceeded => "DEADLINE_EXCEEDED",
            ErrorCode::Unimplemented => "UNIMPLEMENTED",
            ErrorCode::Internal => "INTERNAL",
        }
    }
}

impl IntoResponse for ServiceError {
    fn into_response(self) -> Response {
        let status = self.http_status();
        let mut resp = (status, axum::Json(self.body())).into_response();
        if matches!(
            self,
            ServiceError::Overloaded { .. } | ServiceError::NotReady
        ) {
            resp.headers_mut().insert(
                axum::http::header::RETRY_AFTER,
                axum::http::HeaderValue::from_static("1"),
            );
        }
        resp
    }
}

impl From<ServiceError> for tonic::Status {
    /// The code and `field: message`; for bad input also the field in the
    /// `reachguard-field` trailer and as a `google.rpc.BadRequest` field
    /// violation in the status details (the richer error model).
    fn from(e: ServiceError) -> Self {
        use tonic_types::{ErrorDetails, StatusExt};
        let mut metadata = tonic::metadata::MetadataMap::new();
        if e.field().is_empty() {
            return tonic::Status::new(e.code(), e.to_string());
        }
        if let Ok(v) = e.field().parse() {
            metadata.insert("reachguard-field", v);
        }
        tonic::Status::with_error_details_and_metadata(
            e.code(),
            e.to_string(),
            ErrorDetails::with_bad_request_violation(e.field(), e.message()),
            metadata,
        )
    }
}
