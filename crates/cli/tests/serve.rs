//! `clarifind serve` as a process: it says where it listens, serves a dialogue, and stops
//! cleanly on SIGTERM.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

#[test]
fn serve_answers_and_shuts_down_on_sigterm() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut child = Command::new(env!("CARGO_BIN_EXE_clarifind"))
        .current_dir(&root)
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--model",
            "models/cooccur.json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let base = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("first line: {line}"))
        .to_string();
    let c = reqwest::blocking::Client::new();
    let r = c
        .post(format!("{base}/v1/sessions"))
        .body(r#"{"description": "a dirty frying pan", "options": {"theta": 0.99}}"#)
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let body: serde_json::Value = r.json().unwrap();
    assert_eq!(body["understood"][1]["value"], "skillet", "{body}");
    // With the word vectors fetched (CI fetches them) the service reads a word no list
    // names as `ask` does, and what the object is by stays a reference object.
    if clarifind_parse::vectors::default_dir().is_some() {
        let r = c
            .post(format!("{base}/v1/sessions"))
            .body(r#"{"description": "the ipad on the desk"}"#)
            .send()
            .unwrap();
        assert_eq!(r.status().as_u16(), 201);
        let body: serde_json::Value = r.json().unwrap();
        let understood: Vec<String> = body["understood"]
            .as_array()
            .unwrap_or_else(|| panic!("{body}"))
            .iter()
            .map(|f| {
                format!(
                    "{}={}",
                    f["type"].as_str().unwrap_or(""),
                    f["value"].as_str().unwrap_or("")
                )
            })
            .collect();
        assert_eq!(
            understood,
            ["class=tablet", "reference object=desk"],
            "{body}"
        );
    } else if std::env::var("CI").is_ok() {
        panic!("CI must fetch the GloVe vectors (scripts/fetch-glove.sh)");
    }
    let health: serde_json::Value = c
        .get(format!("{base}/healthz"))
        .send()
        .unwrap()
        .json()
        .unwrap();
    assert_eq!(health["status"], "ok");
    assert_eq!(health["sessions"], "memory");

    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "exit {:?}", out.status);
    let log = String::from_utf8_lossy(&out.stderr);
    // Structured logs carry the request id of every request.
    assert!(log.contains("request_id="), "{log}");
    assert!(log.contains("shut down"), "{log}");
}
