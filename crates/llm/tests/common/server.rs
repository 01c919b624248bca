//! A real llama.cpp `llama-server` on a free loopback port, serving SmolLM2, for the LLM
//! integration tests (here and in `crates/cli/tests/llm.rs`, which includes this file).
//! Only the standard library: the CLI tests have no HTTP client.
//!
//! `.ci/run` builds the server (`scripts/build-llama-server.sh`), fetches the model
//! (`scripts/fetch-smollm2.sh`) and sets `CLARIFIND_REQUIRE_LLM_TESTS=1`, so there a
//! missing server or model fails the test; elsewhere the test skips with a message.
//! `CLARIFIND_LLAMA_SERVER=PATH` points the tests at another llama-server binary.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct LlamaServer {
    child: Child,
    /// The OpenAI-compatible base URL, e.g. `http://127.0.0.1:PORT/v1`.
    pub base_url: String,
    pub log: PathBuf,
}

impl Drop for LlamaServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Panics when `.ci/run` demands the LLM tests; otherwise says why they skip.
pub fn skip<T>(why: &str) -> Option<T> {
    assert!(
        !std::env::var("CLARIFIND_REQUIRE_LLM_TESTS").is_ok_and(|v| v == "1"),
        "CLARIFIND_REQUIRE_LLM_TESTS=1 but {why}"
    );
    eprintln!("skipped: {why}");
    None
}

/// SmolLM2 when fetched (`scripts/fetch-smollm2.sh`).
pub fn smollm2(root: &Path) -> Option<PathBuf> {
    let p = root.join("models/llm/SmolLM2-135M-Instruct.Q4_1.gguf");
    if p.exists() {
        Some(p)
    } else {
        skip(&format!(
            "{} absent (scripts/fetch-smollm2.sh)",
            p.display()
        ))
    }
}

fn healthy(port: u16) -> bool {
    let Ok(mut s) = std::net::TcpStream::connect(("127.0.0.1", port)) else {
        return false;
    };
    let _ = s.set_read_timeout(Some(Duration::from_secs(2)));
    let mut reply = String::new();
    s.write_all(b"GET /health HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n")
        .is_ok()
        && s.read_to_string(&mut reply).is_ok()
        && reply.starts_with("HTTP/1.1 200")
}

/// Starts `llama-server` with SmolLM2 and waits until it answers `/health`.
pub fn start(root: &Path) -> Option<LlamaServer> {
    let bin = std::env::var_os("CLARIFIND_LLAMA_SERVER")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/llama-server/bin/llama-server"));
    if !bin.exists() {
        return skip(&format!(
            "{} absent (scripts/build-llama-server.sh)",
            bin.display()
        ));
    }
    let model = smollm2(root)?;
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free loopback port");
    let log = std::env::temp_dir().join(format!("clarifind-llama-server-{port}.log"));
    let child = Command::new(&bin)
        .arg("--model")
        .arg(&model)
        .args(["--host", "127.0.0.1", "--port", &port.to_string()])
        .args(["--ctx-size", "4096", "--parallel", "1", "--threads", "2"])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("a log file"))
        .spawn()
        .expect("llama-server starts");
    let mut server = LlamaServer {
        child,
        base_url: format!("http://127.0.0.1:{port}/v1"),
        log,
    };
    let deadline = Instant::now() + Duration::from_secs(120);
    while !healthy(port) {
        if let Ok(Some(status)) = server.child.try_wait() {
            panic!(
                "llama-server exited ({status}); log: {}",
                server.log.display()
            );
        }
        assert!(
            Instant::now() < deadline,
            "llama-server not healthy within 120 s; log: {}",
            server.log.display()
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    Some(server)
}
