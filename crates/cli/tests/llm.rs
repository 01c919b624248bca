//! `clarifind ask --model llm:...` as a user runs it: against a real llama.cpp
//! `llama-server` on loopback (the HTTP engine) and with the embedded GGUF engine, both on
//! SmolLM2-135M-Instruct. Skips where the server or the model is absent, except under
//! `.ci/run` (`CLARIFIND_REQUIRE_LLM_TESTS=1`).

mod common;
#[path = "../../llm/tests/common/server.rs"]
mod server;

use common::{dataset, root};
use std::process::Command;

fn ask(args: &[&str], env: &[(&str, &str)]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_clarifind"))
        .current_dir(root())
        .args(["ask", "the silver fork", "--json"])
        .args([
            "--answers",
            "material=metal,cleanliness=clean,fullness=empty,reference object=knife",
        ])
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("clarifind runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON document")
}

/// A finished dialogue: the room is one of the seven, ranked with probabilities summing
/// to one, after at most two questions (a "don't know" does not use one up).
fn check(v: &serde_json::Value) {
    let p = &v["prediction"];
    let ranked = p["room"]["ranked"].as_array().expect("ranked rooms");
    assert_eq!(ranked.len(), 7, "{v}");
    let total: f64 = ranked
        .iter()
        .filter_map(|r| r["probability"].as_f64())
        .sum();
    assert!((total - 1.0).abs() < 1e-9, "{total}");
    assert!(p["location"]["predicted"].is_string(), "{v}");
    let asked = p["questions_asked"].as_u64().expect("questions_asked");
    assert!(asked <= 2, "{v}");
}

#[test]
fn ask_through_llama_server() {
    let Some(server) = server::start(&root()) else {
        return;
    };
    let env = [
        ("CLARIFIND_LLM_BASE_URL", server.base_url.as_str()),
        ("CLARIFIND_LLM_MODEL", "SmolLM2-135M-Instruct-Q4_1"),
    ];
    let v = ask(&["--model", "llm:http"], &env);
    check(&v);
    // θ = 0.99 and a 135M model is never that sure: both questions are asked.
    assert_eq!(v["prediction"]["questions_asked"], 2, "{v}");
    // The paper's "Clar": the model picks its own questions, or predicts at once.
    let v = ask(&["--model", "llm:http", "--policy", "model-chosen"], &env);
    check(&v);
    // Completions endpoint, with letters averaged over two option orders (one question,
    // to keep the test short).
    let v = ask(
        &["--model", "llm:http", "--max-questions", "1"],
        &[
            env[0],
            env[1],
            ("CLARIFIND_LLM_API", "completions"),
            ("CLARIFIND_LLM_PERMUTATIONS", "2"),
        ],
    );
    check(&v);
}

#[test]
fn ask_with_the_embedded_engine() {
    if server::smollm2(&root()).is_none() {
        return;
    }
    // One question keeps this test short.
    let v = ask(&["--model", "llm:smollm2", "--max-questions", "1"], &[]);
    check(&v);
}

/// `eval expressions` on the 5-expression fixture: one table row per condition.
fn eval(args: &[&str], env: &[(&str, &str)], rows: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let o = Command::new(env!("CARGO_BIN_EXE_clarifind"))
        .current_dir(root())
        .args(["eval", "expressions", "--data"])
        .arg(&data)
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("clarifind runs");
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{out}\n{err}");
    for row in rows {
        assert!(out.contains(row), "missing {row:?} in\n{out}");
    }
}

#[test]
fn eval_through_llama_server() {
    let Some(server) = server::start(&root()) else {
        return;
    };
    eval(
        &[
            "--model",
            "llm:http",
            "--condition",
            "base",
            "--condition",
            "informative",
            "--condition",
            "model-chosen",
        ],
        &[
            ("CLARIFIND_LLM_BASE_URL", server.base_url.as_str()),
            ("CLARIFIND_LLM_MODEL", "SmolLM2"),
        ],
        &[
            "| llm:SmolLM2 | ",
            "| llm:SmolLM2 Inf_Clar (θ=0.99) | ",
            "| llm:SmolLM2 Clar | ",
        ],
    );
}

#[test]
fn eval_with_the_embedded_engine() {
    if server::smollm2(&root()).is_none() {
        return;
    }
    // No information gain here (the KV-reuse path is tested above and in crates/llm).
    eval(
        &[
            "--model",
            "llm:smollm2",
            "--condition",
            "base",
            "--condition",
            "model-chosen",
        ],
        &[],
        &[
            "| llm:SmolLM2-135M-Instruct.Q4_1 | ",
            "| llm:SmolLM2-135M-Instruct.Q4_1 Clar | ",
        ],
    );
}

#[test]
fn an_unreachable_server_is_a_clear_error() {
    let o = Command::new(env!("CARGO_BIN_EXE_clarifind"))
        .args([
            "ask",
            "the silver fork",
            "--answers",
            "",
            "--model",
            "llm:http",
        ])
        .env("CLARIFIND_LLM_BASE_URL", "http://127.0.0.1:9/v1")
        .output()
        .expect("clarifind runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("127.0.0.1:9"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
