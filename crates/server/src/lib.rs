//! `clarifind serve`: the dialogue as an HTTP/JSON service for a robot's task manager.
//!
//! A request starts a [`Session`] from the person's description; the response carries the
//! robot's question or the result. Answers come back as free text. The model is loaded
//! once and shared; model calls run on the blocking pool, off the async threads. Sessions
//! live in memory (a TTL and a cap) or in Redis (`--sessions redis://HOST:PORT`), where
//! several replicas share them. Endpoints are documented in `openapi.json`, served at
//! `/openapi.json`.

pub mod error;
pub mod metrics;
pub mod store;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, MatchedPath, Path, Request, State};
use axum::http::{HeaderName, StatusCode};
use axum::middleware;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use clarifind_core::{
    Dialogue, DialogueConfig, Evidence, Feature, KnowledgeModel, Policy, Prediction, Question, Step,
};
use clarifind_parse::Parser;
use clarifind_session::{Session, SessionError, SessionOptions, Status, Understood};
use error::ApiError;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use store::{Store, StoreError, Stored};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

/// The OpenAPI description of every endpoint.
pub const OPENAPI: &str = include_str!("../openapi.json");

#[derive(Debug, Clone)]
pub struct Limits {
    /// Largest request body, in bytes (413 beyond).
    pub max_body: usize,
    /// Longest description, in characters (400 beyond).
    pub max_description: usize,
    /// Longest answer, in characters.
    pub max_answer: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_body: 16 * 1024,
            max_description: 500,
            max_answer: 200,
        }
    }
}

pub struct AppState {
    pub model: Arc<dyn KnowledgeModel>,
    pub parser: Arc<Parser>,
    pub store: Store,
    pub metrics: metrics::Metrics,
    pub limits: Limits,
}

impl AppState {
    pub fn new(
        model: Arc<dyn KnowledgeModel>,
        store: Store,
        limits: Limits,
    ) -> Result<Self, prometheus::Error> {
        let parser = Arc::new(Parser::new(model.schema()));
        Ok(Self {
            model,
            parser,
            store,
            metrics: metrics::Metrics::new()?,
            limits,
        })
    }

    /// The same state whose parser also reads a word no list names by its nearest class in
    /// word vectors ("the ipad" is a tablet), as `clarifind ask` does.
    pub fn with_word_vectors(mut self, vectors: clarifind_parse::vectors::WordVectors) -> Self {
        self.parser = Arc::new(Parser::new(self.model.schema()).with_vectors(vectors));
        self
    }
}

const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Every route, with the body limit, request ids, tracing and metrics.
pub fn router(state: Arc<AppState>) -> Router {
    let max_body = state.limits.max_body;
    Router::new()
        .route("/v1/sessions", post(create_session))
        .route(
            "/v1/sessions/{id}",
            get(get_session).delete(delete_session),
        )
        .route("/v1/sessions/{id}/answer", post(answer_session))
        .route("/v1/predict", post(predict))
        .route("/healthz", get(healthz))
        .route("/metrics", get(metrics_text))
        .route("/openapi.json", get(openapi))
        .fallback(not_found)
        .layer(middleware::from_fn_with_state(state.clone(), record))
        .layer(DefaultBodyLimit::max(max_body))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|req: &Request| {
                    let id = req
                        .headers()
                        .get(REQUEST_ID)
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("-");
                    tracing::info_span!("request", method = %req.method(), uri = %req.uri(), request_id = %id)
                })
                .on_response(
                    tower_http::trace::DefaultOnResponse::new()
                        .level(tracing::Level::INFO)
                        .latency_unit(tower_http::LatencyUnit::Micros),
                ),
        )
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        .with_state(state)
}

/// Counts and times every request by route.
async fn record(
    State(state): State<Arc<AppState>>,
    req: Request,
    next: middleware::Next,
) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_else(|| "unmatched".into());
    let start = Instant::now();
    let response = next.run(req).await;
    state
        .metrics
        .latency
        .with_label_values(&[&route])
        .observe(start.elapsed().as_secs_f64());
    state
        .metrics
        .requests
        .with_label_values(&[&route, response.status().as_str()])
        .inc();
    response
}

/// Binds `addr`, prints `listening on http://ADDR` (the port, when 0 was asked for, is the
/// one bound), and serves until SIGTERM or SIGINT, finishing the requests in flight.
pub async fn serve(state: Arc<AppState>, addr: SocketAddr) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await?;
    let bound = listener.local_addr()?;
    println!("listening on http://{bound}");
    use std::io::Write;
    std::io::stdout().flush()?;
    serve_on(state, listener, shutdown_signal()).await
}

/// Serves on a bound listener until `shutdown` completes (tests and benchmarks bind
/// their own loopback port).
pub async fn serve_on(
    state: Arc<AppState>,
    listener: tokio::net::TcpListener,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let bound = listener.local_addr()?;
    tracing::info!(
        "clarifind serve: model {}, sessions in {}, on {bound}",
        state.model.name(),
        state.store.kind()
    );
    axum::serve(listener, router(state))
        .with_graceful_shutdown(shutdown)
        .await?;
    tracing::info!("shut down");
    Ok(())
}

async fn shutdown_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
    tracing::info!("signal received: finishing requests in flight");
}

/// The body as `T`, or a 400 that names the offending field ("options.theta: invalid
/// type: string \"high\", expected f64").
fn parse_body<T: serde::de::DeserializeOwned>(body: &Bytes) -> Result<T, ApiError> {
    let mut de = serde_json::Deserializer::from_slice(body);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path.is_empty() || path == "." {
            ApiError::BadRequest(format!("invalid request body: {inner}"))
        } else {
            ApiError::BadRequest(format!("invalid request body: {path}: {inner}"))
        }
    })?;
    de.end()
        .map_err(|e| ApiError::BadRequest(format!("invalid request body: {e}")))?;
    Ok(value)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreateRequest {
    pub description: String,
    #[serde(default)]
    pub options: Options,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Ask while the confidence is at or below this; default: the model's.
    pub theta: Option<f64>,
    /// Most questions over both stages (default 2, at most 10).
    pub max_questions: Option<usize>,
    pub policy: Option<PolicyName>,
    /// Seed of the random policy.
    pub seed: Option<u64>,
    /// Type name -> the values the object is not (a value name or a list), besides what
    /// the description rules out: the rooms a robot has already searched, say.
    #[serde(default)]
    pub ruled_out: serde_json::Map<String, serde_json::Value>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PolicyName {
    Informative,
    Random,
    None,
    ModelChosen,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnswerRequest {
    pub answer: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictRequest {
    /// Type name -> value name, or a list of values for a multi-valued type.
    pub features: serde_json::Map<String, serde_json::Value>,
    /// Type name -> the values the object is not, in the same form: the rooms a robot has
    /// searched in vain, to rank the rest.
    #[serde(default)]
    pub ruled_out: serde_json::Map<String, serde_json::Value>,
}

/// The question as a robot says it, or the result.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Next {
    Ask {
        #[serde(rename = "type")]
        type_name: String,
        question: String,
        choices: Vec<String>,
        /// Of the choices, those the description's kind of thing names ("the toiletries"),
        /// to offer first; absent for other questions.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        offered: Vec<String>,
        stage: String,
        confidence: f64,
        /// In the location stage, the room decided on: the robot may head there while it
        /// asks where in it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        room: Option<DecidedRoom>,
    },
    Done {
        rooms: Vec<(String, f64)>,
        locations: Vec<(String, f64)>,
        questions_asked: usize,
    },
}

/// The room a dialogue decided on before asking about the location.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DecidedRoom {
    pub name: String,
    pub confidence: f64,
    /// Said by the person rather than predicted.
    pub stated: bool,
}

fn ask(q: &Question, room: Option<&clarifind_core::dialogue::StageResult>) -> Next {
    Next::Ask {
        type_name: q.type_name.clone(),
        question: q.text.clone(),
        choices: q.values.clone(),
        offered: q.offered.clone(),
        stage: match q.stage {
            clarifind_core::Stage::Room => "room".into(),
            clarifind_core::Stage::Location => "location".into(),
        },
        confidence: q.confidence,
        room: room.map(|r| DecidedRoom {
            name: r.predicted.clone(),
            confidence: r.confidence,
            stated: r.stated,
        }),
    }
}

fn done(p: &Prediction) -> Next {
    let ranked = |r: &clarifind_core::dialogue::StageResult| {
        r.ranked
            .iter()
            .map(|x| (x.value.clone(), x.probability))
            .collect()
    };
    Next::Done {
        rooms: ranked(&p.room),
        locations: ranked(&p.location),
        questions_asked: p.questions_asked,
    }
}

fn next_of(step: &Step, session: &Session) -> Next {
    match step {
        Step::Ask(q) => ask(q, session.decided_room()),
        Step::Done(p) => done(p),
    }
}

fn store_error(e: StoreError) -> ApiError {
    match e {
        StoreError::Full(_) | StoreError::Unavailable(_) => ApiError::Unavailable(e.to_string()),
        StoreError::NotFound(_) => ApiError::NotFound(e.to_string()),
        StoreError::Conflict => ApiError::Conflict(e.to_string()),
        StoreError::Corrupt(_) => ApiError::Internal(e.to_string()),
    }
}

fn session_error(e: SessionError) -> ApiError {
    match e {
        SessionError::Answer { source, accepted } => ApiError::Unprocessable {
            message: source.to_string(),
            accepted: Some(accepted),
        },
        SessionError::Description { .. } | SessionError::WrongType { .. } => {
            ApiError::Unprocessable {
                message: e.to_string(),
                accepted: None,
            }
        }
        SessionError::Finished => ApiError::Conflict(e.to_string()),
        SessionError::Dialogue(clarifind_core::DialogueError::BadThreshold(_)) => {
            ApiError::BadRequest(format!("options.theta: {e}"))
        }
        SessionError::ModelMismatch { .. } | SessionError::SchemaMismatch { .. } => {
            ApiError::Internal(e.to_string())
        }
        SessionError::Dialogue(_) => ApiError::Internal(e.to_string()),
    }
}

/// Runs CPU-bound model work on the blocking pool.
async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::Internal(format!("model call failed: {e}")))?
}

fn session_body(id: &str, session: &Session, next: &Next) -> serde_json::Value {
    let mut body = json!({
        "session": id,
        "understood": session.understood(),
        "not_understood": session.not_understood(),
        "not_used": session.not_used(),
        "next": next,
    });
    with_ruled_out(&mut body, session.ruled_out());
    body
}

/// What the description ("not in the kitchen") or the caller ruled out, under
/// `ruled_out`, when anything was.
fn with_ruled_out(body: &mut serde_json::Value, ruled_out: &[Understood]) {
    if let (false, Some(map)) = (ruled_out.is_empty(), body.as_object_mut()) {
        map.insert("ruled_out".into(), json!(ruled_out));
    }
}

async fn create_session(
    State(state): State<Arc<AppState>>,
    body: Bytes,
) -> Result<Response, ApiError> {
    let req: CreateRequest = parse_body(&body)?;
    let chars = req.description.chars().count();
    if chars > state.limits.max_description {
        return Err(ApiError::BadRequest(format!(
            "description: {chars} characters, at most {} are read",
            state.limits.max_description
        )));
    }
    let o = req.options;
    if let Some(m) = o.max_questions.filter(|&m| m > 10) {
        return Err(ApiError::BadRequest(format!(
            "options.max_questions: {m} is more than 10"
        )));
    }
    let threshold = o.theta.unwrap_or_else(|| state.model.default_threshold());
    if !(0.0..=1.0).contains(&threshold) {
        return Err(ApiError::BadRequest(format!(
            "options.theta: must lie in [0, 1], got {threshold}"
        )));
    }
    let policy = match o.policy.unwrap_or(PolicyName::Informative) {
        PolicyName::Informative => Policy::default(),
        PolicyName::Random => Policy::Random,
        PolicyName::None => Policy::None,
        PolicyName::ModelChosen if state.model.chooses_questions() => Policy::ModelChosen,
        PolicyName::ModelChosen => {
            return Err(ApiError::BadRequest(format!(
                "options.policy: model '{}' does not choose its own questions",
                state.model.name()
            )))
        }
    };
    let config = DialogueConfig {
        threshold,
        max_questions: o.max_questions.unwrap_or(2),
        policy,
        iterative: true,
        unknown_counts: false,
        seed: o.seed.unwrap_or(0),
    };
    let mut options = SessionOptions::new(config);
    options.ruled_out = features_of(state.model.as_ref(), "options.ruled_out", &o.ruled_out)?;
    let (model, parser) = (state.model.clone(), state.parser.clone());
    let description = req.description;
    let (session, step) = blocking(move || {
        Session::start(model, parser, &description, options).map_err(session_error)
    })
    .await?;
    let id = uuid::Uuid::new_v4().to_string();
    state
        .store
        .create(&id, &session.state())
        .await
        .map_err(store_error)?;
    state.metrics.sessions_started.inc();
    if matches!(step, Step::Ask(_)) {
        state.metrics.questions_asked.inc();
    }
    let next = next_of(&step, &session);
    Ok((
        StatusCode::CREATED,
        Json(session_body(&id, &session, &next)),
    )
        .into_response())
}

async fn answer_session(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    body: Bytes,
) -> Result<Json<serde_json::Value>, ApiError> {
    let req: AnswerRequest = parse_body(&body)?;
    let chars = req.answer.chars().count();
    if chars > state.limits.max_answer {
        return Err(ApiError::BadRequest(format!(
            "answer: {chars} characters, at most {} are read",
            state.limits.max_answer
        )));
    }
    let Stored {
        version,
        state: stored,
    } = state.store.get(&id).await.map_err(store_error)?;
    if matches!(stored.progress, Status::Done { .. }) {
        return Err(ApiError::Conflict(format!(
            "session {id} is finished: there is no question to answer"
        )));
    }
    let (model, parser) = (state.model.clone(), state.parser.clone());
    let (session, step) = blocking(move || {
        let mut session = Session::restore(model, parser, stored).map_err(session_error)?;
        // An answer that fits no value is a 422 here, before anything is written back:
        // the stored session stays as it was.
        let step = session.answer_text(&req.answer).map_err(session_error)?;
        Ok((session, step))
    })
    .await?;
    state
        .store
        .update(&id, version, &session.state())
        .await
        .map_err(store_error)?;
    if matches!(step, Step::Ask(_)) {
        state.metrics.questions_asked.inc();
    }
    let mut body = session_body(&id, &session, &next_of(&step, &session));
    // What else the answer said and was taken ("in the kitchen"), and how a thing no word
    // list names was read ("mop" as broom), so the robot can tell the person how it was
    // read.
    if let (Some(turn), Some(map)) = (session.transcript().last(), body.as_object_mut()) {
        if !turn.also.is_empty() {
            map.insert("also".into(), json!(turn.also));
        }
        if !turn.ruled_out.is_empty() {
            map.insert("also_ruled_out".into(), json!(turn.ruled_out));
        }
        if let Some(read_as) = &turn.read_as {
            map.insert("read_as".into(), json!(read_as));
        }
    }
    Ok(Json(body))
}

async fn get_session(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let Stored { version, state: s } = state.store.get(&id).await.map_err(store_error)?;
    let (status, next, transcript) = match &s.progress {
        Status::Asking { dialogue } => (
            "asking",
            dialogue
                .open
                .as_ref()
                .map(|o| ask(&o.question, dialogue.decided_room())),
            serde_json::to_value(&dialogue.transcript),
        ),
        Status::Done { result } => (
            "done",
            Some(done(result)),
            serde_json::to_value(&result.transcript),
        ),
    };
    let mut body = json!({
        "session": id,
        "version": version,
        "status": status,
        "description": s.description,
        "model": s.model,
        "threshold": s.threshold,
        "understood": s.understood,
        "not_understood": s.not_understood,
        "not_used": s.not_used,
        "next": next,
        "transcript": transcript.map_err(|e| ApiError::Internal(e.to_string()))?,
    });
    with_ruled_out(&mut body, &s.ruled_out);
    Ok(Json(body))
}

async fn delete_session(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> Result<StatusCode, ApiError> {
    if state.store.delete(&id).await.map_err(store_error)? {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(store_error(StoreError::NotFound(0)))
    }
}

/// Evidence from `{"class": "fork", "colour": ["black", "red"]}`, every name checked.
fn evidence_of(
    model: &dyn KnowledgeModel,
    features: &serde_json::Map<String, serde_json::Value>,
    ruled_out: &serde_json::Map<String, serde_json::Value>,
) -> Result<Evidence, ApiError> {
    let mut e = Evidence::new();
    for f in features_of(model, "features", features)? {
        e.push(f, clarifind_core::Origin::Description);
    }
    for f in features_of(model, "ruled_out", ruled_out)? {
        e.rule_out(f);
    }
    Ok(e)
}

/// The (type, value) pairs of a request's `field` (type name -> value name or list).
fn features_of(
    model: &dyn KnowledgeModel,
    field: &str,
    features: &serde_json::Map<String, serde_json::Value>,
) -> Result<Vec<Feature>, ApiError> {
    let s = model.schema();
    let mut out = Vec::new();
    for (type_name, value) in features {
        let Some(t) = s.type_id(type_name) else {
            return Err(ApiError::Unprocessable {
                message: format!("{field}.{type_name}: no such feature type"),
                accepted: Some(s.types().iter().map(|t| t.name.clone()).collect()),
            });
        };
        let names: Vec<&str> = match value {
            serde_json::Value::String(v) => vec![v.as_str()],
            serde_json::Value::Array(vs) => vs
                .iter()
                .map(|v| {
                    v.as_str().ok_or_else(|| {
                        ApiError::BadRequest(format!(
                            "{field}.{type_name}: values are strings, got {v}"
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
            other => {
                return Err(ApiError::BadRequest(format!(
                    "{field}.{type_name}: a value name or a list of them, got {other}"
                )))
            }
        };
        for name in names {
            let Some(v) = s.value_id(t, name) else {
                return Err(ApiError::Unprocessable {
                    message: format!("{field}.{type_name}: '{name}' is not a {type_name}"),
                    accepted: Some(
                        s.feature_type(t)
                            .values
                            .iter()
                            .map(|v| v.name.clone())
                            .collect(),
                    ),
                });
            };
            out.push(Feature::new(t, v));
        }
    }
    Ok(out)
}

async fn predict(
    State(state): State<Arc<AppState>>,
    body: Bytes,
) -> Result<Json<serde_json::Value>, ApiError> {
    let req: PredictRequest = parse_body(&body)?;
    let model = state.model.clone();
    let evidence = evidence_of(model.as_ref(), &req.features, &req.ruled_out)?;
    let ruled_out = evidence.describe_ruled_out(model.schema());
    let config = DialogueConfig {
        policy: Policy::None,
        ..DialogueConfig::paper(model.default_threshold())
    };
    let step = blocking(move || {
        Dialogue::start(model, evidence, config)
            .map(|(_, step)| step)
            .map_err(|e| ApiError::Internal(e.to_string()))
    })
    .await?;
    let Step::Done(p) = &step else {
        return Err(ApiError::Internal(
            "a dialogue without questions asked one".into(),
        ));
    };
    let mut out = serde_json::to_value(done(p)).map_err(|e| ApiError::Internal(e.to_string()))?;
    out["evidence"] = json!(p.evidence);
    if !ruled_out.is_empty() {
        out["ruled_out"] = json!(ruled_out);
    }
    Ok(Json(out))
}

async fn healthz(State(state): State<Arc<AppState>>) -> Json<serde_json::Value> {
    Json(json!({
        "status": "ok",
        "model": state.model.name(),
        "sessions": state.store.kind(),
    }))
}

async fn metrics_text(State(state): State<Arc<AppState>>) -> Result<Response, ApiError> {
    let open = state.store.count().await.map_err(store_error)?;
    state.metrics.open_sessions.set(open as i64);
    let text = state
        .metrics
        .render()
        .map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(([("content-type", "text/plain; version=0.0.4")], text).into_response())
}

async fn openapi() -> Response {
    ([("content-type", "application/json")], OPENAPI).into_response()
}

async fn not_found() -> ApiError {
    ApiError::NotFound("no such endpoint (see /openapi.json)".into())
}

/// The session store named by `--sessions`: `memory` or `redis://HOST:PORT`.
pub async fn open_store(spec: &str, ttl: Duration, cap: usize) -> Result<Store, StoreError> {
    if spec == "memory" {
        Ok(Store::Memory(store::MemoryStore::new(ttl, cap)))
    } else if spec.starts_with("redis://") || spec.starts_with("rediss://") {
        Ok(Store::Redis(store::RedisStore::connect(spec, ttl).await?))
    } else {
        Err(StoreError::Unavailable(format!(
            "--sessions must be `memory` or `redis://HOST:PORT`, not '{spec}'"
        )))
    }
}
