//! Two replicas sharing one real Redis (`redis-server`, which .ci/run installs).

mod common;

use clarifind_server::store::Store;
use clarifind_server::{AppState, Limits};
use common::*;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

struct RedisServer {
    child: Child,
    url: String,
}

impl Drop for RedisServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn redis_server() -> Option<RedisServer> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .ok()?
        .local_addr()
        .ok()?
        .port();
    let child = match Command::new("redis-server")
        .args([
            "--port",
            &port.to_string(),
            "--bind",
            "127.0.0.1",
            "--save",
            "",
            "--appendonly",
            "no",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => {
            eprintln!("skipped: cannot start redis-server ({e}); apt-get install redis-server");
            assert!(
                std::env::var("CI").is_err(),
                "CI must install redis-server (.ci/run does)"
            );
            return None;
        }
    };
    let deadline = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "redis-server did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    Some(RedisServer {
        child,
        url: format!("redis://127.0.0.1:{port}"),
    })
}

async fn replica(url: &str) -> Running {
    let store = clarifind_server::open_store(url, Duration::from_secs(60), 1000)
        .await
        .unwrap();
    assert!(matches!(store, Store::Redis(_)));
    start(Arc::new(
        AppState::new(model(), store, Limits::default()).unwrap(),
    ))
    .await
}

const START: &str =
    r#"{"description": "the silver fork", "options": {"theta": 0.99, "max_questions": 3}}"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn replicas_share_sessions_and_survive_each_other() {
    let Some(redis) = redis_server() else { return };
    let c = reqwest::Client::new();
    // One replica alone, for the reference result.
    let one = start(memory_state(Duration::from_secs(60), 100)).await;
    let (_, body) = post(&c, &format!("{}/v1/sessions", one.base), START).await;
    let id = body["session"].as_str().unwrap().to_string();
    let alone = finish(&c, &[&one.base], &id, body).await;

    let (a, b) = (replica(&redis.url).await, replica(&redis.url).await);
    let (status, body) = post(&c, &format!("{}/v1/sessions", a.base), START).await;
    assert_eq!(status, 201, "{body}");
    let id = body["session"].as_str().unwrap().to_string();
    // Begun on A, visible on B.
    let (status, _) = get(&c, &format!("{}/v1/sessions/{id}", b.base)).await;
    assert_eq!(status, 200);
    // Answers alternate B, A, B, ...: the same result as on one replica.
    let shared = finish(&c, &[&b.base, &a.base], &id, body).await;
    assert_eq!(shared["next"], alone["next"]);

    // A replica killed mid-dialogue loses nothing: the other carries on.
    let (_, body) = post(&c, &format!("{}/v1/sessions", a.base), START).await;
    let id = body["session"].as_str().unwrap().to_string();
    let first = body["next"]["ask"]["choices"][0]
        .as_str()
        .unwrap()
        .to_string();
    let (status, body) = post(
        &c,
        &format!("{}/v1/sessions/{id}/answer", a.base),
        &serde_json::json!({ "answer": first }).to_string(),
    )
    .await;
    assert_eq!(status, 200);
    drop(a);
    let survived = finish(&c, &[&b.base], &id, body).await;
    assert_eq!(survived["next"], alone["next"]);
    let metrics = text(&c, &format!("{}/metrics", b.base)).await;
    assert!(metrics.contains("clarifind_open_sessions 2"), "{metrics}");

    // Redis gone: a clear 503, quickly, not a hang or a panic.
    drop(redis);
    let t = Instant::now();
    let (status, err) = post(&c, &format!("{}/v1/sessions", b.base), START).await;
    assert_eq!(status, 503, "{err}");
    assert!(
        err["error"]
            .as_str()
            .unwrap()
            .contains("session store is unavailable"),
        "{err}"
    );
    let (status, _) = get(&c, &format!("{}/v1/sessions/{id}", b.base)).await;
    assert_eq!(status, 503);
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "took {:?}",
        t.elapsed()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_answers_through_two_replicas_apply_once() {
    let Some(redis) = redis_server() else { return };
    let c = reqwest::Client::new();
    let (a, b) = (replica(&redis.url).await, replica(&redis.url).await);
    let (_, body) = post(&c, &format!("{}/v1/sessions", a.base), START).await;
    let id = body["session"].as_str().unwrap().to_string();
    race_answers(&c, &[a.base.clone(), b.base.clone()], &id, 8).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_unreachable_redis_at_start_is_a_clear_error() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let err = clarifind_server::open_store(
        &format!("redis://127.0.0.1:{port}"),
        Duration::from_secs(60),
        10,
    )
    .await
    .err()
    .expect("nothing listens there");
    assert!(
        err.to_string().contains("session store is unavailable"),
        "{err}"
    );
    let err = clarifind_server::open_store("postgres://x", Duration::from_secs(60), 10)
        .await
        .err()
        .unwrap();
    assert!(err.to_string().contains("--sessions must be"), "{err}");
}
