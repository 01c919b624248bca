//! The real server on a loopback port, driven over HTTP as a robot's task manager would.

mod common;

use common::*;
use proptest::prelude::*;
use std::time::Duration;

/// A description that names a kind of thing says so in `understood`: every class it may
/// be, and how it was read.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_kind_of_thing_is_understood_as_any_of_its_classes() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let body = create(&c, &server.base, r#"{"description": "the toiletries"}"#).await;
    let kind = &body["understood"][0];
    assert_eq!(kind["type"], "class", "{body}");
    assert_eq!(
        kind["one_of"],
        serde_json::json!(["deodorant", "shampoo", "soap", "toilet paper", "toothbrush"]),
        "{body}"
    );
    assert_eq!(
        kind["value"],
        "any of deodorant, shampoo, soap, toilet paper, toothbrush"
    );
    assert_eq!(kind["backoff"], "any class of the kind ConceptNet names it");
    assert_eq!(kind["text"], "toiletries");
}

/// A thing made for another is looked for where that is, and `understood` says what the
/// thing itself is, for the robot to look for once there.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_thing_made_for_another_says_what_to_look_for() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let body = create(
        &c,
        &server.base,
        r#"{"description": "the toothbrush charger"}"#,
    )
    .await;
    let read = &body["understood"][0];
    assert_eq!(read["value"], "toothbrush", "{body}");
    assert_eq!(read["backoff"], "what it serves", "{body}");
    assert_eq!(read["object"], "battery charger", "{body}");
    assert_eq!(read["text"], "toothbrush charger", "{body}");
    // A plain reading has no object of its own.
    let body = create(&c, &server.base, r#"{"description": "the toothbrush"}"#).await;
    assert!(body["understood"][0].get("object").is_none(), "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_whole_dialogue_over_http() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let body = create(
        &c,
        b,
        r#"{"description": "the silver fork", "options": {"theta": 0.99}}"#,
    )
    .await;
    let id = body["session"].as_str().unwrap().to_string();
    assert_eq!(body["understood"][1]["value"], "fork");
    let ask = &body["next"]["ask"];
    assert!(ask["question"].as_str().unwrap().ends_with('?'), "{body}");
    let choices: Vec<String> = serde_json::from_value(ask["choices"].clone()).unwrap();

    // An answer that fits no value: 422 listing the accepted values, session unchanged.
    // (Words that name no value of any type: which question comes first is the model's
    // choice, and a reference-object question takes any object's name, a banana's too.)
    let (_, before) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    let (status, err) = post(
        &c,
        &format!("{b}/v1/sessions/{id}/answer"),
        r#"{"answer": "zzzq xqq"}"#,
    )
    .await;
    assert_eq!(status, 422, "{err}");
    assert_eq!(err["accepted"], serde_json::json!(choices));
    let (_, after) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(before, after);

    // Free text works; "don't know" moves on.
    let (status, body) = post(
        &c,
        &format!("{b}/v1/sessions/{id}/answer"),
        r#"{"answer": "I don't know"}"#,
    )
    .await;
    assert_eq!(status, 200, "{body}");
    let done = finish(&c, &[b], &id, body).await;
    let rooms = done["next"]["done"]["rooms"].as_array().unwrap();
    assert_eq!(rooms.len(), 7);
    let total: f64 = rooms.iter().map(|r| r[1].as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-9);

    let (status, state) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(status, 200);
    assert_eq!(state["status"], "done");
    assert!(!state["transcript"].as_array().unwrap().is_empty());
    // A finished session has nothing to answer.
    let (status, _) = post(
        &c,
        &format!("{b}/v1/sessions/{id}/answer"),
        r#"{"answer": "dirty"}"#,
    )
    .await;
    assert_eq!(status, 409);

    let r = c
        .delete(format!("{b}/v1/sessions/{id}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    let (status, err) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(status, 404);
    assert!(err["error"].as_str().unwrap().contains("no such session"));
    let r = c
        .delete(format!("{b}/v1/sessions/{id}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 404);

    // Every response carries a request id.
    let r = c.get(format!("{b}/healthz")).send().await.unwrap();
    assert!(r.headers().contains_key("x-request-id"));
    let metrics = text(&c, &format!("{b}/metrics")).await;
    assert!(
        metrics.contains("clarifind_requests_total{route=\"/v1/sessions\",status=\"201\"} 1"),
        "{metrics}"
    );
    assert!(metrics.contains("clarifind_request_duration_seconds_bucket"));
    assert!(metrics.contains("clarifind_open_sessions 0"));
    assert!(metrics.contains("clarifind_questions_asked_total"));
    let openapi = get(&c, &format!("{b}/openapi.json")).await.1;
    assert_eq!(openapi["openapi"], "3.1.0");
    assert!(openapi["paths"]["/v1/sessions/{id}/answer"].is_object());
}

/// A session on "the silver fork" that asks (θ 0.99), with its first question answered:
/// the session id and the answer's response.
async fn fork_answered(c: &reqwest::Client, b: &str, answer: &str) -> (String, serde_json::Value) {
    let body = create(
        c,
        b,
        r#"{"description": "the silver fork", "options": {"theta": 0.99}}"#,
    )
    .await;
    let id = body["session"].as_str().unwrap().to_string();
    assert_eq!(body["next"]["ask"]["stage"], "room", "{body}");
    assert!(body.get("also").is_none(), "{body}");
    let (status, body) = post(
        c,
        &format!("{b}/v1/sessions/{id}/answer"),
        &serde_json::json!({ "answer": answer }).to_string(),
    )
    .await;
    assert_eq!(status, 200, "{body}");
    (id, body)
}

/// An answer that names no value of the asked type but says where the object is: taken
/// as the answer, and the response says how it was read (`also`); what it says the object
/// is not comes back under `also_ruled_out`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_answer_that_says_where_the_object_is_is_taken() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let (id, body) = fork_answered(&c, b, "it's in the dining room").await;
    assert_eq!(body["also"], serde_json::json!(["room=dining room"]));
    let done = finish(&c, &[b], &id, body).await;
    assert_eq!(done["next"]["done"]["rooms"][0][0], "dining room", "{done}");
    let (_, state) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(
        state["transcript"][0]["also"],
        serde_json::json!(["room=dining room"]),
        "{state}"
    );

    let (id, body) = fork_answered(&c, b, "no idea, but it's not in the kitchen").await;
    assert_eq!(body["also_ruled_out"], serde_json::json!(["room=kitchen"]));
    assert!(body.get("also").is_none(), "{body}");
    let done = finish(&c, &[b], &id, body).await;
    let rooms = done["next"]["done"]["rooms"].as_array().unwrap();
    let kitchen = rooms.iter().find(|r| r[0] == "kitchen").unwrap();
    assert_eq!(kitchen[1].as_f64(), Some(0.0), "{done}");
}

/// A question about where in the room comes with the room decided on, so that the robot
/// may head there while it asks; a question about the room comes without one.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_location_question_says_the_room_decided_on() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let body = create(
        &c,
        b,
        r#"{"description": "the fork in the kitchen", "options": {"theta": 0.99}}"#,
    )
    .await;
    let ask = &body["next"]["ask"];
    assert_eq!(ask["stage"], "location", "{body}");
    assert_eq!(
        ask["room"],
        serde_json::json!({"name": "kitchen", "confidence": 1.0, "stated": true}),
        "{body}"
    );
    let id = body["session"].as_str().unwrap();
    let (status, stored) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(status, 200);
    assert_eq!(stored["next"]["ask"]["room"], ask["room"], "{stored}");
    let body = create(
        &c,
        b,
        r#"{"description": "the silver fork", "options": {"theta": 0.99}}"#,
    )
    .await;
    assert_eq!(body["next"]["ask"]["stage"], "room", "{body}");
    assert!(body["next"]["ask"].get("room").is_none(), "{body}");
}

/// Asked what the basket is next to, a thing no word list names is read by its WordNet
/// kin, and the response says how (`read_as`), as the stored transcript does.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_answer_no_word_list_names_is_read_by_its_kin() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let body = create(
        &c,
        b,
        r#"{"description": "the basket", "options": {"theta": 0.99}}"#,
    )
    .await;
    let id = body["session"].as_str().unwrap().to_string();
    assert_eq!(body["next"]["ask"]["type"], "reference object", "{body}");
    let answer = |text: &str| {
        let (c, url) = (c.clone(), format!("{b}/v1/sessions/{id}/answer"));
        let text = serde_json::json!({ "answer": text }).to_string();
        async move { post(&c, &url, &text).await }
    };
    let (status, body) = answer("the blorft").await;
    assert_eq!(status, 422, "{body}");
    let (status, body) = answer("the mop").await;
    assert_eq!(status, 200, "{body}");
    let read_as = "\"mop\" as broom by WordNet kin";
    assert_eq!(body["read_as"], read_as, "{body}");
    let (_, state) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(state["transcript"][0]["answer"][0], "broom", "{state}");
    assert_eq!(state["transcript"][0]["read_as"], read_as, "{state}");
}

/// What the description rules out comes back under `ruled_out`, stays with the stored
/// session, and gets no probability; a session that rules nothing out has no such field.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn what_the_description_rules_out_is_kept_out() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let body = create(
        &c,
        b,
        r#"{"description": "a fork that is not in the kitchen", "options": {"theta": 0.0}}"#,
    )
    .await;
    assert_eq!(body["ruled_out"][0]["type"], "room", "{body}");
    assert_eq!(body["ruled_out"][0]["value"], "kitchen", "{body}");
    let rooms = body["next"]["done"]["rooms"].as_array().unwrap();
    let kitchen = rooms.iter().find(|r| r[0] == "kitchen").unwrap();
    assert_eq!(kitchen[1].as_f64(), Some(0.0), "{body}");
    assert_ne!(rooms[0][0], "kitchen");
    let id = body["session"].as_str().unwrap();
    let (_, state) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(state["ruled_out"], body["ruled_out"]);
    let plain = create(&c, b, r#"{"description": "the fork"}"#).await;
    assert!(plain.get("ruled_out").is_none(), "{plain}");

    // A robot that searched a room in vain rules it out, in a session or a ranking.
    let body = create(
        &c,
        b,
        r#"{"description": "the fork", "options": {"theta": 0.0, "ruled_out": {"room": ["kitchen", "dining room"]}}}"#,
    )
    .await;
    assert_eq!(body["ruled_out"][1]["value"], "dining room", "{body}");
    assert_eq!(
        body["ruled_out"][1]["backoff"], "given by the caller",
        "{body}"
    );
    let (status, ranked) = post(
        &c,
        &format!("{b}/v1/predict"),
        r#"{"features": {"class": "fork"}, "ruled_out": {"room": "kitchen"}}"#,
    )
    .await;
    assert_eq!(status, 200, "{ranked}");
    assert_eq!(ranked["ruled_out"], serde_json::json!(["room=kitchen"]));
    let rooms = ranked["done"]["rooms"].as_array().unwrap();
    assert_ne!(rooms[0][0], "kitchen", "{ranked}");
    let (status, err) = post(
        &c,
        &format!("{b}/v1/predict"),
        r#"{"features": {"class": "fork"}, "ruled_out": {"room": "attic"}}"#,
    )
    .await;
    assert_eq!(status, 422, "{err}");
    assert!(
        err["error"]
            .as_str()
            .unwrap()
            .contains("ruled_out.room: 'attic' is not a room"),
        "{err}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_are_clear_and_never_5xx() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let cases: &[(&str, &str, u16, &str)] = &[
        ("/v1/sessions", "{not json", 400, "invalid request body"),
        (
            "/v1/sessions",
            r#"{"descripton": "fork"}"#,
            400,
            "unknown field `descripton`",
        ),
        (
            "/v1/sessions",
            r#"{"description": 5}"#,
            400,
            "description: invalid type",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork", "options": {"theta": "high"}}"#,
            400,
            "options.theta",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork", "options": {"theta": 2}}"#,
            400,
            "options.theta",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork", "options": {"policy": "loud"}}"#,
            400,
            "options.policy",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork", "options": {"policy": "model-chosen"}}"#,
            400,
            "does not choose",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork", "options": {"max_questions": 99}}"#,
            400,
            "max_questions",
        ),
        (
            "/v1/sessions",
            r#"{"description": ""}"#,
            422,
            "description is empty",
        ),
        (
            "/v1/sessions",
            r#"{"description": "the zorblaxian quux"}"#,
            422,
            "no word of the description is known",
        ),
        (
            "/v1/sessions",
            r#"{"description": "fork"} trailing"#,
            400,
            "trailing",
        ),
        (
            "/v1/predict",
            r#"{"features": {"class": "spaceship"}}"#,
            422,
            "'spaceship' is not a class",
        ),
        (
            "/v1/predict",
            r#"{"features": {"smell": "bad"}}"#,
            422,
            "no such feature type",
        ),
        (
            "/v1/predict",
            r#"{"features": {"colour": 3}}"#,
            400,
            "features.colour",
        ),
        (
            "/v1/sessions/nope/answer",
            r#"{"answer": "dirty"}"#,
            404,
            "no such session",
        ),
        (
            "/v1/sessions/nope/answer",
            r#"{"answer": 1}"#,
            400,
            "answer: invalid type",
        ),
        ("/v2/anything", "{}", 404, "no such endpoint"),
    ];
    for (path, body, want, needle) in cases {
        let (status, err) = post(&c, &format!("{b}{path}"), body).await;
        assert_eq!(status, *want, "{path} {body}: {err}");
        let msg = err["error"].as_str().unwrap_or_default();
        assert!(
            msg.contains(needle),
            "{path} {body}: '{msg}' lacks '{needle}'"
        );
    }
    let long = format!(r#"{{"description": "{}"}}"#, "fork ".repeat(200));
    let (status, err) = post(&c, &format!("{b}/v1/sessions"), &long).await;
    assert_eq!(status, 400, "{err}");
    assert!(err["error"].as_str().unwrap().contains("at most 500"));
    let huge = format!(r#"{{"description": "{}"}}"#, "x".repeat(64 * 1024));
    // On a client of its own: the server answers 413 without reading the body and closes
    // the connection, which a pooled client could otherwise pick for the next request
    // (a broken pipe, not an answer).
    let r = reqwest::Client::new()
        .post(format!("{b}/v1/sessions"))
        .body(huge)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 413);
    // Predict ranks without questions.
    let (status, p) = post(
        &c,
        &format!("{b}/v1/predict"),
        r#"{"features": {"class": "toothbrush", "colour": ["white", "blue"]}}"#,
    )
    .await;
    assert_eq!(status, 200, "{p}");
    assert_eq!(p["questions_asked"], serde_json::Value::Null);
    assert_eq!(p["done"]["questions_asked"], 0);
    assert!(p["done"]["rooms"][0][0].is_string());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_table_is_503_and_expired_sessions_are_404() {
    let server = start(memory_state(Duration::from_secs(3), 2)).await;
    let c = reqwest::Client::new();
    let b = &server.base;
    let body = r#"{"description": "the silver fork"}"#;
    let (s1, first) = post(&c, &format!("{b}/v1/sessions"), body).await;
    let (s2, _) = post(&c, &format!("{b}/v1/sessions"), body).await;
    let (s3, full) = post(&c, &format!("{b}/v1/sessions"), body).await;
    assert_eq!((s1, s2, s3), (201, 201, 503), "{full}");
    assert!(full["error"].as_str().unwrap().contains("full"));
    tokio::time::sleep(Duration::from_millis(3200)).await;
    let id = first["session"].as_str().unwrap();
    let (status, _) = get(&c, &format!("{b}/v1/sessions/{id}")).await;
    assert_eq!(status, 404);
    // Expired sessions make room again.
    let (status, _) = post(&c, &format!("{b}/v1/sessions"), body).await;
    assert_eq!(status, 201);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_answers_to_one_session_do_not_both_apply() {
    let server = start(memory_state(Duration::from_secs(60), 100)).await;
    let c = reqwest::Client::new();
    let b = server.base.clone();
    let (_, body) = post(
        &c,
        &format!("{b}/v1/sessions"),
        r#"{"description": "the silver fork", "options": {"max_questions": 5, "theta": 0.99}}"#,
    )
    .await;
    let id = body["session"].as_str().unwrap().to_string();
    race_answers(&c, std::slice::from_ref(&b), &id, 8).await;
}

#[test]
fn a_stale_version_is_a_conflict_in_the_store() {
    use clarifind_server::store::{MemoryStore, StoreError};
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let state = memory_state(Duration::from_secs(60), 10);
        let parser = std::sync::Arc::new(clarifind_parse::Parser::new(model().schema()));
        let (s, _) = clarifind_session::Session::start(
            model(),
            parser,
            "the fork",
            clarifind_session::SessionOptions::new(clarifind_core::DialogueConfig::paper(0.99)),
        )
        .unwrap();
        drop(state);
        let store = MemoryStore::new(Duration::from_secs(60), 10);
        let store = clarifind_server::store::Store::Memory(store);
        store.create("a", &s.state()).await.unwrap();
        store.update("a", 1, &s.state()).await.unwrap();
        assert!(matches!(
            store.update("a", 1, &s.state()).await,
            Err(StoreError::Conflict)
        ));
    });
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    /// Arbitrary bodies at every endpoint: never a crash, never a 5xx but the documented
    /// 503.
    #[test]
    fn arbitrary_bodies_never_break_the_server(
        body in prop_oneof![
            proptest::collection::vec(any::<u8>(), 0..300).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
            json_value().prop_map(|v| v.to_string()),
            json_value().prop_map(|v| serde_json::json!({"description": v}).to_string()),
            json_value().prop_map(|v| serde_json::json!({"description": "the fork", "options": v}).to_string()),
            json_value().prop_map(|v| serde_json::json!({"features": v}).to_string()),
            json_value().prop_map(|v| serde_json::json!({"answer": v}).to_string()),
        ],
        path in prop_oneof![
            Just("/v1/sessions"), Just("/v1/predict"), Just("/v1/sessions/x/answer"),
        ],
    ) {
        use tower::ServiceExt;
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        let status = rt.block_on(async {
            let app = clarifind_server::router(memory_state(Duration::from_secs(60), 100));
            let req = axum::http::Request::post(path)
                .header("content-type", "application/json")
                .body(axum::body::Body::from(body.clone()))
                .unwrap();
            app.oneshot(req).await.unwrap().status()
        });
        prop_assert!(!status.is_server_error() || status.as_u16() == 503, "{} on {}: {}", status, path, body);
    }
}

fn json_value() -> impl Strategy<Value = serde_json::Value> {
    let leaf = prop_oneof![
        Just(serde_json::Value::Null),
        any::<bool>().prop_map(serde_json::Value::from),
        any::<i64>().prop_map(serde_json::Value::from),
        any::<f64>()
            .prop_filter("finite", |f| f.is_finite())
            .prop_map(serde_json::Value::from),
        "[a-z ]{0,12}".prop_map(serde_json::Value::from),
        prop_oneof![
            Just("fork"),
            Just("dirty"),
            Just("class"),
            Just("colour"),
            Just("theta")
        ]
        .prop_map(serde_json::Value::from),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(serde_json::Value::from),
            proptest::collection::btree_map(
                prop_oneof![
                    Just("class".to_string()),
                    Just("colour".to_string()),
                    Just("theta".to_string()),
                    Just("policy".to_string()),
                    "[a-z]{1,6}"
                ],
                inner,
                0..4
            )
            .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
        ]
    })
}
