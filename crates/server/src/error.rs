//! Every error a request can meet, and its status code: mapped in this one place.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::json;

#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The body is not JSON of the documented shape; the message names the field.
    #[error("{0}")]
    BadRequest(String),
    /// Unknown or expired session.
    #[error("{0}")]
    NotFound(String),
    /// Well-formed, but nothing can be done with it: a description with no known word, an
    /// answer that fits no value (with the values that would).
    #[error("{message}")]
    Unprocessable {
        message: String,
        accepted: Option<Vec<String>>,
    },
    /// Two answers to one session raced; this one lost and changed nothing.
    #[error("{0}")]
    Conflict(String),
    /// The session table is full, or the session store cannot be reached.
    #[error("{0}")]
    Unavailable(String),
    #[error("internal error: {0}")]
    Internal(String),
}

impl ApiError {
    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::BadRequest(_) => StatusCode::BAD_REQUEST,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Unprocessable { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::Conflict(_) => StatusCode::CONFLICT,
            ApiError::Unavailable(_) => StatusCode::SERVICE_UNAVAILABLE,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.status();
        if status.is_server_error() && status != StatusCode::SERVICE_UNAVAILABLE {
            tracing::error!("{self}");
        }
        let mut body = json!({ "error": self.to_string() });
        if let ApiError::Unprocessable {
            accepted: Some(a), ..
        } = &self
        {
            body["accepted"] = json!(a);
        }
        (status, Json(body)).into_response()
    }
}
