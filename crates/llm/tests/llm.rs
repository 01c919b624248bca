//! Prompt construction, both response shapes and the option arithmetic, on responses in
//! the shapes the servers document (hand-written JSON, no server needed).

use clarifind_core::{Evidence, KnowledgeModel, Origin, Schema};
use clarifind_llm::http::{letter_scores, parse_top_logprobs, request_body, Api, HttpConfig};
use clarifind_llm::prompt::{build, build_choice, Prompt};
use clarifind_llm::{LetterEngine, LetterScores, LlmConfig, LlmError, LlmModel};
use std::sync::Mutex;
use std::time::Duration;

fn recorded(name: &str) -> serde_json::Value {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/recorded")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn letters(n: usize) -> Vec<String> {
    (0..n).map(clarifind_llm::prompt::letter).collect()
}

#[test]
fn chat_shape_merges_token_variants_and_bounds_missing_letters() {
    let top = parse_top_logprobs(&recorded("chat.json")).unwrap();
    let s = letter_scores(&top, &letters(3));
    // "B" and " B" are the same option: e^-0.105 + e^-4.0.
    let b = (-0.105f64).exp() + (-4.0f64).exp();
    assert!((s.probs[1].unwrap() - b).abs() < 1e-12);
    assert!((s.probs[0].unwrap() - (-2.5f64).exp()).abs() < 1e-12);
    // C is not listed: at most the smallest listed probability, e^-5.2.
    assert_eq!(s.probs[2], None);
    assert!((s.bound - (-5.2f64).exp()).abs() < 1e-12);
}

#[test]
fn legacy_completion_shape_is_read() {
    let top = parse_top_logprobs(&recorded("completions.json")).unwrap();
    let s = letter_scores(&top, &letters(3));
    assert!((s.probs[2].unwrap() - (-3.1f64).exp()).abs() < 1e-12);
    assert!((s.bound - (-6.0f64).exp()).abs() < 1e-12);
}

#[test]
fn a_server_without_logprobs_is_a_clear_error() {
    let e = parse_top_logprobs(&recorded("no_logprobs.json")).unwrap_err();
    assert!(e.contains("no logprobs"), "{e}");
    let e = parse_top_logprobs(&serde_json::json!({"error": "x"})).unwrap_err();
    assert!(e.contains("no choices"), "{e}");
}

#[test]
fn prompt_lists_options_and_answers_as_turns() {
    let s = Schema::default_schema();
    let mut e = Evidence::new().with_description("the silver fork");
    e.push(s.feature("class", "fork").unwrap(), Origin::Description);
    e.push(s.feature("cleanliness", "dirty").unwrap(), Origin::Answer);
    e.push(s.feature("colour", "black").unwrap(), Origin::Hypothetical);
    let n = s.num_values(s.room());
    let p = build(&s, &e, s.room(), &(0..n).collect::<Vec<_>>());
    let u = &p.user;
    assert!(u.contains("Description: the silver fork\n"), "{u}");
    // The parsed class is not repeated: the model reads the description.
    assert!(!u.contains("Question: class"), "{u}");
    assert!(u.contains("Question: cleanliness\nAnswer: dirty\n"), "{u}");
    assert!(u.contains("Question: colour\nAnswer: black\n"), "{u}");
    assert!(u.contains("A. bedroom\n"), "{u}");
    assert!(u.ends_with("Answer:"), "{u}");
    // One in-context example, before the object.
    assert_eq!(u.matches("Description:").count(), 2);
    let c = build_choice(&s, &e, s.room(), &[s.type_id("material").unwrap()]);
    assert!(
        c.user.contains("A. Ask \"What is it made of?\""),
        "{}",
        c.user
    );
    assert!(c.user.contains("B. Predict now"), "{}", c.user);
}

#[test]
fn request_bodies_ask_for_one_token_and_alternatives() {
    let cfg = HttpConfig {
        base_url: "http://127.0.0.1:1/v1".into(),
        model: "m".into(),
        api_key: None,
        api: Api::Chat,
        top_logprobs: 20,
        timeout: Duration::from_secs(1),
        attempts: 1,
        backoff: Duration::from_millis(1),
    };
    let p = Prompt {
        system: "sys".into(),
        user: "u".into(),
    };
    let b = request_body(&cfg, &p);
    assert_eq!(b["logprobs"], true);
    assert_eq!(b["top_logprobs"], 20);
    assert_eq!(b["max_tokens"], 1);
    assert_eq!(b["messages"][1]["content"], "u");
    let b = request_body(
        &HttpConfig {
            api: Api::Completions,
            ..cfg
        },
        &p,
    );
    assert_eq!(b["logprobs"], 20);
    assert_eq!(b["prompt"], "sys\n\nu");
}

#[test]
fn an_unreachable_server_is_an_error_not_a_hang() {
    let cfg = HttpConfig {
        base_url: "http://127.0.0.1:9/v1".into(),
        model: "m".into(),
        api_key: None,
        api: Api::Chat,
        top_logprobs: 5,
        timeout: Duration::from_secs(2),
        attempts: 2,
        backoff: Duration::from_millis(10),
    };
    let engine = clarifind_llm::http::HttpEngine::new(cfg).unwrap();
    let p = Prompt {
        system: "s".into(),
        user: "u".into(),
    };
    let e = engine
        .letter_scores(&p, &letters(2))
        .unwrap_err()
        .to_string();
    assert!(e.contains("127.0.0.1:9"), "{e}");
}

/// An engine that prefers a fixed letter, to check the option arithmetic.
struct Fixed {
    letter: usize,
    prompts: Mutex<Vec<String>>,
}

impl LetterEngine for Fixed {
    fn describe(&self) -> String {
        "fixed".into()
    }
    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError> {
        self.prompts
            .lock()
            .unwrap()
            .extend(prompts.iter().map(|p| p.user.clone()));
        Ok(prompts
            .iter()
            .map(|_| LetterScores {
                probs: (0..letters.len())
                    .map(|i| {
                        if i == self.letter {
                            Some(0.6)
                        } else if i == 0 {
                            Some(0.2)
                        } else {
                            None
                        }
                    })
                    .collect(),
                bound: 0.02,
                listed: 2,
            })
            .collect())
    }
}

#[test]
fn probabilities_renormalise_and_permutations_cancel_letter_bias() {
    let s = Schema::default_schema();
    let e = Evidence::new().with_description("a cup");
    let n = s.num_values(s.room());
    // Letter B always gets 0.6, A 0.2, every other letter half its bound (0.01).
    let m = LlmModel::new(
        s.clone(),
        Box::new(Fixed {
            letter: 1,
            prompts: Mutex::new(Vec::new()),
        }),
        LlmConfig::default(),
        "llm:test".into(),
    );
    let d = m.distribution(&e, s.room()).unwrap();
    let total = 0.6 + 0.2 + 0.01 * (n - 2) as f64;
    assert!((d.probs()[1] - 0.6 / total).abs() < 1e-12);
    assert!((d.probs().iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(m.bounded_letters(), n - 2);
    assert_eq!(m.default_threshold(), 0.99);
    // With every rotation the favourite letter lands on every value once: uniform.
    let cfg = LlmConfig {
        permutations: n,
        ..LlmConfig::default()
    };
    let m = LlmModel::new(
        s.clone(),
        Box::new(Fixed {
            letter: 1,
            prompts: Mutex::new(Vec::new()),
        }),
        cfg,
        "llm:test".into(),
    );
    let d = m.distribution(&e, s.room()).unwrap();
    for p in d.probs() {
        assert!((p - 1.0 / n as f64).abs() < 1e-12, "{:?}", d.probs());
    }
}

#[test]
fn the_model_chooses_a_question_or_to_predict() {
    let s = Schema::default_schema();
    let e = Evidence::new().with_description("a cup");
    let cands = [s.type_id("material").unwrap(), s.type_id("colour").unwrap()];
    let ask = LlmModel::new(
        s.clone(),
        Box::new(Fixed {
            letter: 1,
            prompts: Mutex::new(Vec::new()),
        }),
        LlmConfig::default(),
        "llm:test".into(),
    );
    assert_eq!(
        ask.choose_question(&e, s.room(), &cands).unwrap(),
        Some(cands[1])
    );
    let predict = LlmModel::new(
        s.clone(),
        Box::new(Fixed {
            letter: 2,
            prompts: Mutex::new(Vec::new()),
        }),
        LlmConfig::default(),
        "llm:test".into(),
    );
    assert_eq!(predict.choose_question(&e, s.room(), &cands).unwrap(), None);
}
