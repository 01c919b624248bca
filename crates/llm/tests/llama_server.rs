//! Against a real llama.cpp `llama-server` on loopback serving SmolLM2-135M-Instruct: the
//! HTTP engine's option probabilities come back, sum to one, and agree with the embedded
//! engine on the same prompts.
//!
//! The server comes from `common/server.rs` (built by `scripts/build-llama-server.sh`).

mod common;

use clarifind_core::{Evidence, KnowledgeModel, Origin, Schema, TypeId};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::http::{Api, HttpConfig, HttpEngine};
use clarifind_llm::prompt::{build, letter};
use clarifind_llm::{LetterEngine, LlmConfig, LlmModel};
use common::server::{self, LlamaServer};
use std::path::PathBuf;
use std::time::Duration;

/// How far two Q4_1 implementations (llama.cpp's kernels and candle's) may differ in one
/// option letter's next-token probability on the same prompt: both round the activations
/// to 8 bits for the dot products, in other orders and block layouts. Measured on the
/// three prompts below (AVX-512 build, 2 threads): 0.012, 0.028, 0.032 — the size of
/// candle's own difference between its one-row and many-row kernels (0.034,
/// `tests/embedded.rs`).
const LETTER_TOLERANCE: f64 = 0.06;

/// The same for the renormalised option distribution. Renormalising divides by the
/// letters' total mass (a quarter to all of it for SmolLM2 on these prompts), which
/// magnifies the kernel difference by as much. Measured: 0.054, 0.028, 0.030.
const OPTION_TOLERANCE: f64 = 0.1;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn start() -> Option<LlamaServer> {
    server::start(&root())
}

fn http(server: &LlamaServer, api: Api) -> HttpEngine {
    HttpEngine::new(HttpConfig {
        base_url: server.base_url.clone(),
        model: "smollm2".into(),
        api_key: None,
        api,
        top_logprobs: 20,
        timeout: Duration::from_secs(60),
        attempts: 2,
        backoff: Duration::from_millis(200),
    })
    .expect("an HTTP client")
}

/// Descriptions and answers of both stages, as the dialogue builds them.
fn cases(s: &Schema) -> Vec<(Evidence, TypeId)> {
    let fork = Evidence::new().with_description("the silver fork");
    let mut dirty_cup = Evidence::new().with_description("a cup with a chip on the rim");
    dirty_cup.push(
        s.feature("cleanliness", "dirty").expect("schema value"),
        Origin::Answer,
    );
    let mut remote = Evidence::new().with_description("the black remote control");
    remote.push(
        s.feature("room", "living room").expect("schema value"),
        Origin::Predicted,
    );
    vec![
        (fork, s.room()),
        (dirty_cup, s.room()),
        (remote, s.location()),
    ]
}

#[test]
fn option_probabilities_come_back_and_sum_to_one() {
    let Some(server) = start() else { return };
    let s = Schema::default_schema();
    for api in [Api::Chat, Api::Completions] {
        let engine = http(&server, api);
        for (e, query) in cases(&s) {
            let n = s.num_values(query);
            let letters: Vec<String> = (0..n).map(letter).collect();
            let order: Vec<usize> = (0..n).collect();
            let raw =
                LetterEngine::letter_scores(&engine, &[build(&s, &e, query, &order)], &letters)
                    .expect("llama-server answers with logprobs");
            let listed: f64 = raw[0].probs.iter().flatten().sum();
            assert!(
                listed > 0.0 && listed <= 1.0 + 1e-6,
                "{api:?}: letter mass {listed}"
            );
            assert_eq!(raw[0].listed, 20, "{api:?}: top_logprobs honoured");
        }
        let model = LlmModel::new(
            s.clone(),
            Box::new(http(&server, api)),
            LlmConfig::default(),
            "llm:http".into(),
        );
        for (e, query) in cases(&s) {
            let d = model.distribution(&e, query).expect("a distribution");
            let total: f64 = d.probs().iter().sum();
            assert!((total - 1.0).abs() < 1e-9, "{api:?}: sums to {total}");
            assert!(d.probs().iter().all(|p| p.is_finite() && *p >= 0.0));
        }
    }
}

#[test]
fn agrees_with_the_embedded_engine() {
    let Some(server) = start() else { return };
    let Some(path) = server::smollm2(&root()) else {
        return;
    };
    let s = Schema::default_schema();
    let served_engine = http(&server, Api::Chat);
    let embedded_engine = GgufEngine::load(&path).expect("SmolLM2 loads");
    let (mut worst_letter, mut worst_option) = (0.0f64, 0.0f64);
    for (e, query) in cases(&s) {
        let n = s.num_values(query);
        let letters: Vec<String> = (0..n).map(letter).collect();
        let prompt = [build(&s, &e, query, &(0..n).collect::<Vec<_>>())];
        let served = LetterEngine::letter_scores(&served_engine, &prompt, &letters)
            .expect("served")
            .swap_remove(0);
        let embedded = embedded_engine
            .letter_scores(&prompt, &letters)
            .expect("embedded")
            .swap_remove(0);
        // Every option letter was among the server's 20 alternatives on these prompts.
        let a: Vec<f64> = served.probs.iter().map(|p| p.expect("listed")).collect();
        let b: Vec<f64> = embedded.probs.iter().map(|p| p.expect("known")).collect();
        let max_diff = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
        };
        let renormalised = |x: &[f64]| {
            let t: f64 = x.iter().sum();
            x.iter().map(|p| p / t).collect::<Vec<_>>()
        };
        let (dl, d_o) = (
            max_diff(&a, &b),
            max_diff(&renormalised(&a), &renormalised(&b)),
        );
        eprintln!(
            "{:?} {}: letter mass served {:.3} embedded {:.3}; max difference {dl:.4} per letter, {d_o:.4} per option",
            e.description,
            s.type_name(query),
            a.iter().sum::<f64>(),
            b.iter().sum::<f64>(),
        );
        worst_letter = worst_letter.max(dl);
        worst_option = worst_option.max(d_o);
    }
    assert!(
        worst_letter < LETTER_TOLERANCE,
        "letter probabilities differ by {worst_letter}"
    );
    assert!(
        worst_option < OPTION_TOLERANCE,
        "option distributions differ by {worst_option}"
    );
}

/// Re-records `tests/recorded/llama-server-*.json` (read by the unit tests in `llm.rs`):
/// the engine's own request bodies for "the silver fork", room stage, on both endpoints.
#[test]
#[ignore = "writes tests/recorded; run `cargo test -p clarifind-llm --test llama_server -- --ignored`"]
fn record_responses() {
    let Some(server) = start() else { return };
    let s = Schema::default_schema();
    let (e, query) = cases(&s).swap_remove(0);
    let order: Vec<usize> = (0..s.num_values(query)).collect();
    let prompt = build(&s, &e, query, &order);
    let client = reqwest::blocking::Client::new();
    for (api, name, path) in [
        (Api::Chat, "llama-server-chat.json", "chat/completions"),
        (
            Api::Completions,
            "llama-server-completions.json",
            "completions",
        ),
    ] {
        let body = http(&server, api).body(&prompt);
        let mut v: serde_json::Value = client
            .post(format!("{}/{path}", server.base_url))
            .json(&body)
            .send()
            .and_then(|r| r.json())
            .expect("a JSON answer");
        // The local model path and timings say nothing about the shape.
        if let Some(o) = v.as_object_mut() {
            o.insert("model".into(), "SmolLM2-135M-Instruct.Q4_1.gguf".into());
            o.remove("timings");
        }
        let out = root().join("crates/llm/tests/recorded").join(name);
        let text = serde_json::to_string_pretty(&v).expect("JSON") + "\n";
        std::fs::write(&out, text).expect("write the recording");
        eprintln!("wrote {}", out.display());
    }
}
