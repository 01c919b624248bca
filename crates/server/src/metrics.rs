//! The Prometheus counters behind `GET /metrics`.

use prometheus::{
    Encoder, HistogramOpts, HistogramVec, IntCounter, IntCounterVec, IntGauge, Opts, Registry,
    TextEncoder,
};

pub struct Metrics {
    registry: Registry,
    pub requests: IntCounterVec,
    pub latency: HistogramVec,
    pub open_sessions: IntGauge,
    pub sessions_started: IntCounter,
    pub questions_asked: IntCounter,
}

impl Metrics {
    pub fn new() -> Result<Self, prometheus::Error> {
        let registry = Registry::new();
        let requests = IntCounterVec::new(
            Opts::new(
                "clarifind_requests_total",
                "HTTP requests by route and status",
            ),
            &["route", "status"],
        )?;
        let latency = HistogramVec::new(
            HistogramOpts::new(
                "clarifind_request_duration_seconds",
                "Request latency by route",
            )
            .buckets(vec![
                0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0,
            ]),
            &["route"],
        )?;
        let open_sessions = IntGauge::new(
            "clarifind_open_sessions",
            "Sessions stored and not expired (counted when scraped)",
        )?;
        let sessions_started =
            IntCounter::new("clarifind_sessions_started_total", "Sessions started")?;
        let questions_asked = IntCounter::new(
            "clarifind_questions_asked_total",
            "Clarifying questions put to people",
        )?;
        registry.register(Box::new(requests.clone()))?;
        registry.register(Box::new(latency.clone()))?;
        registry.register(Box::new(open_sessions.clone()))?;
        registry.register(Box::new(sessions_started.clone()))?;
        registry.register(Box::new(questions_asked.clone()))?;
        Ok(Self {
            registry,
            requests,
            latency,
            open_sessions,
            sessions_started,
            questions_asked,
        })
    }

    /// The text exposition format.
    pub fn render(&self) -> Result<String, prometheus::Error> {
        let mut buf = Vec::new();
        TextEncoder::new().encode(&self.registry.gather(), &mut buf)?;
        Ok(String::from_utf8_lossy(&buf).into_owned())
    }
}
