//! Load test: many concurrent sessions through complete dialogues against a real server
//! on a loopback port, then throughput and latency percentiles.
//!
//!   cargo run --release -p clarifind-server --example loadtest -- [SESSIONS] [memory|redis://HOST:PORT] [MODEL]
//!
//! Defaults: 400 sessions, in memory, models/cooccur.json. Every session starts with
//! θ = 0.99 (so questions are asked), answers each question with its first choice, and
//! is checked at the end: its id in every response, one transcript turn per answer. The
//! run stops after 120 s whatever happens. A benchmark, not a test.

use clarifind_server::{AppState, Limits};
use std::sync::Arc;
use std::time::{Duration, Instant};

#[tokio::main(flavor = "multi_thread")]
async fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sessions: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(400);
    let store_spec = args.get(1).cloned().unwrap_or_else(|| "memory".into());
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model_path = args
        .get(2)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("models/cooccur.json"));
    let model = match clarifind_cooccur::CooccurModel::load(&model_path) {
        Ok(m) => Arc::new(m),
        Err(e) => {
            eprintln!("cannot load {}: {e}", model_path.display());
            std::process::exit(2);
        }
    };
    let store =
        match clarifind_server::open_store(&store_spec, Duration::from_secs(600), sessions * 2)
            .await
        {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
    let state = Arc::new(AppState::new(model, store, Limits::default()).expect("metrics"));
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("loopback");
    let base = format!("http://{}", listener.local_addr().expect("address"));
    tokio::spawn(clarifind_server::serve_on(
        state,
        listener,
        std::future::pending(),
    ));

    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(sessions)
        .build()
        .expect("client");
    let start = Instant::now();
    let deadline = start + Duration::from_secs(120);
    let tasks: Vec<_> = (0..sessions)
        .map(|_| {
            let (c, base) = (client.clone(), base.clone());
            tokio::spawn(async move { one_dialogue(&c, &base, deadline).await })
        })
        .collect();
    let mut latencies = Vec::new();
    let (mut failed, mut mixed, mut answers) = (0usize, 0usize, 0usize);
    for t in tasks {
        match t.await {
            Ok(Ok(r)) => {
                latencies.extend(r.latencies);
                answers += r.answers;
                if !r.consistent {
                    mixed += 1;
                }
            }
            Ok(Err(e)) => {
                failed += 1;
                eprintln!("session failed: {e}");
            }
            Err(e) => {
                failed += 1;
                eprintln!("task failed: {e}");
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    latencies.sort_by(|a, b| a.total_cmp(b));
    let pct = |p: f64| {
        latencies
            .get(((latencies.len() as f64 * p).ceil() as usize).saturating_sub(1))
            .copied()
            .unwrap_or(f64::NAN)
            * 1000.0
    };
    println!("| store | sessions | dialogue steps | answers | seconds | steps/s | p50 ms | p99 ms | failed | mixed up |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {sessions} | {} | {answers} | {elapsed:.2} | {:.0} | {:.2} | {:.2} | {failed} | {mixed} |",
        if store_spec == "memory" { "memory" } else { "redis" },
        latencies.len(),
        latencies.len() as f64 / elapsed,
        pct(0.50),
        pct(0.99),
    );
    if failed + mixed > 0 {
        std::process::exit(1);
    }
}

struct Outcome {
    latencies: Vec<f64>,
    answers: usize,
    consistent: bool,
}

async fn call(
    c: &reqwest::Client,
    url: String,
    body: String,
    lat: &mut Vec<f64>,
) -> Result<(u16, serde_json::Value), String> {
    let t = Instant::now();
    let r = c
        .post(url)
        .body(body)
        .send()
        .await
        .map_err(|e| e.to_string())?;
    let status = r.status().as_u16();
    let v = r.json().await.map_err(|e| e.to_string())?;
    lat.push(t.elapsed().as_secs_f64());
    Ok((status, v))
}

/// Start, answer until done, check: one dialogue.
async fn one_dialogue(
    c: &reqwest::Client,
    base: &str,
    deadline: Instant,
) -> Result<Outcome, String> {
    let mut lat = Vec::new();
    let (status, mut body) = call(
        c,
        format!("{base}/v1/sessions"),
        r#"{"description": "the silver fork", "options": {"theta": 0.99, "max_questions": 2}}"#
            .into(),
        &mut lat,
    )
    .await?;
    if status != 201 {
        return Err(format!("start: {status} {body}"));
    }
    let id = body["session"].as_str().ok_or("no session id")?.to_string();
    let mut answers = 0;
    let mut consistent = true;
    while let Some(ask) = body["next"].get("ask").cloned() {
        if Instant::now() > deadline {
            return Err("deadline passed".into());
        }
        let answer = ask["choices"][0]
            .as_str()
            .unwrap_or("don't know")
            .to_string();
        let (status, b) = call(
            c,
            format!("{base}/v1/sessions/{id}/answer"),
            serde_json::json!({ "answer": answer }).to_string(),
            &mut lat,
        )
        .await?;
        if status != 200 {
            return Err(format!("answer: {status} {b}"));
        }
        consistent &= b["session"] == serde_json::json!(id);
        body = b;
        answers += 1;
    }
    let t = Instant::now();
    let r = c
        .get(format!("{base}/v1/sessions/{id}"))
        .send()
        .await
        .map_err(|e| e.to_string())?;
    let state: serde_json::Value = r.json().await.map_err(|e| e.to_string())?;
    lat.push(t.elapsed().as_secs_f64());
    consistent &= state["transcript"].as_array().map(|a| a.len()) == Some(answers)
        && state["status"] == "done";
    Ok(Outcome {
        latencies: lat,
        answers,
        consistent,
    })
}
