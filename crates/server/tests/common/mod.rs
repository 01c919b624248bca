//! A real server on a loopback port, with the shipped Co-Occur model.

#![allow(dead_code)]

use clarifind_core::KnowledgeModel;
use clarifind_server::store::{MemoryStore, Store};
use clarifind_server::{AppState, Limits};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped Co-Occur model, loaded once per test binary.
pub fn model() -> Arc<dyn KnowledgeModel> {
    static M: OnceLock<Arc<dyn KnowledgeModel>> = OnceLock::new();
    M.get_or_init(|| {
        Arc::new(
            clarifind_cooccur::CooccurModel::load(&root().join("models/cooccur.json"))
                .expect("models/cooccur.json loads"),
        )
    })
    .clone()
}

pub fn memory_state(ttl: Duration, cap: usize) -> Arc<AppState> {
    Arc::new(
        AppState::new(
            model(),
            Store::Memory(MemoryStore::new(ttl, cap)),
            Limits::default(),
        )
        .unwrap(),
    )
}

/// A running server; dropped, it stops.
pub struct Running {
    pub base: String,
    pub task: tokio::task::JoinHandle<()>,
}

impl Drop for Running {
    fn drop(&mut self) {
        self.task.abort();
    }
}

pub async fn start(state: Arc<AppState>) -> Running {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let task = tokio::spawn(async move {
        clarifind_server::serve_on(state, listener, std::future::pending())
            .await
            .unwrap();
    });
    Running { base, task }
}

pub async fn post(c: &reqwest::Client, url: &str, body: &str) -> (u16, serde_json::Value) {
    let r = c
        .post(url)
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = r.status().as_u16();
    let text = r.text().await.unwrap();
    (
        status,
        serde_json::from_str(&text).unwrap_or(serde_json::Value::Null),
    )
}

/// Starts a session with `body`; its 201 response.
pub async fn create(c: &reqwest::Client, base: &str, body: &str) -> serde_json::Value {
    let (status, v) = post(c, &format!("{base}/v1/sessions"), body).await;
    assert_eq!(status, 201, "{v}");
    v
}

pub async fn get(c: &reqwest::Client, url: &str) -> (u16, serde_json::Value) {
    let r = c.get(url).send().await.unwrap();
    let status = r.status().as_u16();
    let text = r.text().await.unwrap();
    (
        status,
        serde_json::from_str(&text).unwrap_or(serde_json::Value::Null),
    )
}

/// The body of a GET as text (`/metrics`).
pub async fn text(c: &reqwest::Client, url: &str) -> String {
    c.get(url).send().await.unwrap().text().await.unwrap()
}

/// Answers every question with the first listed choice until the result comes; returns
/// the final body.
pub async fn finish(
    c: &reqwest::Client,
    bases: &[&str],
    id: &str,
    mut body: serde_json::Value,
) -> serde_json::Value {
    let mut turn = 0;
    while let Some(ask) = body["next"].get("ask") {
        let answer = ask["choices"][0].as_str().unwrap().to_string();
        let base = bases[turn % bases.len()];
        let (status, b) = post(
            c,
            &format!("{base}/v1/sessions/{id}/answer"),
            &serde_json::json!({ "answer": answer }).to_string(),
        )
        .await;
        assert_eq!(status, 200, "{b}");
        body = b;
        turn += 1;
        assert!(turn < 10, "the dialogue does not end");
    }
    body
}

/// Sends `n` "don't know" answers to session `id` at once, spread over `bases`, and checks
/// that each one that got 200 applied exactly once: one transcript turn each, the version
/// one past each. The others may only lose the race (409).
pub async fn race_answers(c: &reqwest::Client, bases: &[String], id: &str, n: usize) {
    let tasks: Vec<_> = (0..n)
        .map(|i| {
            let (c, base, id) = (c.clone(), bases[i % bases.len()].clone(), id.to_string());
            tokio::spawn(async move {
                post(
                    &c,
                    &format!("{base}/v1/sessions/{id}/answer"),
                    r#"{"answer": "don't know"}"#,
                )
                .await
                .0
            })
        })
        .collect();
    let mut ok = 0;
    for t in tasks {
        match t.await.unwrap() {
            200 => ok += 1,
            // Lost a race, or the dialogue ended before this answer came.
            409 => {}
            other => panic!("status {other}"),
        }
    }
    let (_, state) = get(c, &format!("{}/v1/sessions/{id}", bases[0])).await;
    assert_eq!(state["transcript"].as_array().unwrap().len(), ok, "{state}");
    assert_eq!(state["version"], serde_json::json!(1 + ok));
}
