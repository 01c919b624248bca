//! Prompt construction, both response shapes and the option arithmetic, no server needed.
//!
//! `tests/recorded/llama-server-*.json` were recorded from a real llama.cpp `llama-server`
//! (the tree of llama-cpp-python 0.3.36, `scripts/build-llama-server.sh`) serving
//! SmolLM2-135M-Instruct, asked with the engine's own request bodies for "the silver fork"
//! (room stage). `chat.json`, `completions.json` and `no_logprobs.json` are hand-written
//! in the shapes OpenAI and vLLM document (no such server is reachable from here).

use clarifind_core::{Evidence, KnowledgeModel, Origin, Schema};
use clarifind_llm::http::{letter_scores, parse_top_logprobs, request_body, Api, HttpConfig};
use clarifind_llm::prompt::{build, build_choice, Message, Prompt, Role};
use clarifind_llm::{LetterEngine, LetterScores, LlmConfig, LlmError, LlmModel};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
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

/// The option letters' probabilities in a recorded llama-server answer (20 alternatives).
fn recorded_letters(name: &str) -> LetterScores {
    let top = parse_top_logprobs(&recorded(name)).unwrap();
    assert_eq!(top.len(), 20, "{name}");
    letter_scores(&top, &letters(7))
}

#[test]
fn llama_server_chat_answer_is_read() {
    let s = recorded_letters("llama-server-chat.json");
    // All seven letters are listed; D (kitchen) leads with e^-2.4581360816955566.
    assert!(s.probs.iter().all(Option::is_some), "{s:?}");
    assert!((s.probs[3].unwrap() - 0.085_594).abs() < 1e-6, "{s:?}");
    // SmolLM2 would rather imitate the example's clarifying question ("Question" is the
    // first alternative) than answer: the letters hold a quarter of the mass, which the
    // model renormalises.
    let mass: f64 = s.probs.iter().flatten().sum();
    assert!((mass - 0.2525).abs() < 1e-3, "{mass}");
}

#[test]
fn llama_server_completions_answer_is_in_the_chat_shape() {
    // llama-server answers /v1/completions with `logprobs.content[0].top_logprobs`.
    let v = recorded("llama-server-completions.json");
    assert!(v
        .pointer("/choices/0/logprobs/content/0/top_logprobs")
        .is_some());
    let s = recorded_letters("llama-server-completions.json");
    // " D" (with its space) is option D: e^-3.0641133785247803.
    assert!((s.probs[3].unwrap() - 0.046_695).abs() < 1e-6, "{s:?}");
    // G is not among the 20: at most the smallest listed, e^-5.771... = 0.003115.
    assert_eq!(s.probs[6], None);
    assert!((s.bound - 0.003_115).abs() < 1e-6, "{}", s.bound);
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
    let roles: Vec<Role> = p.messages.iter().map(|m| m.role).collect();
    use Role::{Assistant as A, System as S, User as U};
    // System; the example (options, one clarification, the letter); the object's options;
    // one question/answer pair per clarification, the hypothetical one last.
    assert_eq!(roles, [S, U, A, U, A, U, A, U, A, U]);
    let example = &p.messages[1].content;
    assert!(
        example.starts_with("Description: a white towel"),
        "{example}"
    );
    assert_eq!(p.messages[4].content, "B");
    let object = &p.messages[5].content;
    assert!(
        object.starts_with("Description: the silver fork\n"),
        "{object}"
    );
    assert!(object.contains("\nA. bedroom\nB. bathroom\n"), "{object}");
    assert!(object.contains("\nG. dining room\n"), "{object}");
    let rest: Vec<&str> = p.messages[6..].iter().map(|m| m.content.as_str()).collect();
    // The parsed class is not repeated: the model reads the description.
    assert_eq!(
        rest,
        [
            "Question: cleanliness",
            "Answer: dirty",
            "Question: colour",
            "Answer: black"
        ]
    );
    // Two hypothetical answers share everything but the last turn.
    let other = build(
        &s,
        &e.items[..2]
            .iter()
            .fold(
                Evidence::new().with_description("the silver fork"),
                |mut x, i| {
                    x.push(i.feature, i.origin);
                    x
                },
            )
            .with(s.feature("colour", "white").unwrap(), Origin::Hypothetical),
        s.room(),
        &(0..n).collect::<Vec<_>>(),
    );
    assert_eq!(other.messages[..9], p.messages[..9]);
    assert_ne!(other.messages[9], p.messages[9]);
    let c = build_choice(&s, &e, s.room(), &[s.type_id("material").unwrap()]);
    let u = c.user_text();
    assert!(u.contains("A. Ask \"What is it made of?\""), "{u}");
    assert!(u.contains("B. Predict now"), "{u}");
    assert!(u.contains("Question: cleanliness\nAnswer: dirty\n"), "{u}");
}

/// The "Clar" prompt lists every answer of the paper's types (its 49 classes included, as
/// the paper does) and says the open vocabulary's thousand-odd classes are names.
#[test]
fn the_choice_prompt_lists_short_answer_sets_in_full() {
    let paper = Schema::paper();
    let class = paper.type_id("class").unwrap();
    let e = Evidence::new().with_description("the silver fork");
    let u = build_choice(&paper, &e, paper.room(), &[class]).user_text();
    let all: Vec<&str> = paper
        .feature_type(class)
        .values
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(all.len(), 49);
    assert!(u.contains(&format!("(answers: {})", all.join(", "))), "{u}");

    let open = Schema::default_schema();
    let class = open.type_id("class").unwrap();
    let reference = open.type_id("reference object").unwrap();
    let n = open.num_values(class);
    assert!(n > 49, "{n}");
    let u = build_choice(&open, &e, open.room(), &[class, reference]).user_text();
    assert!(
        u.contains(&format!(
            "A. Ask \"What kind of object is it?\" (answers: a name, one of {n})\n"
        )),
        "{u}"
    );
    assert!(
        u.contains("B. Ask \"What is it next to?\" (answers: a name, one of "),
        "{u}"
    );
    // A few hundred characters, where the full lists were tens of thousands.
    assert!(u.len() < 1_000, "{}", u.len());
}

#[test]
fn the_transcript_for_completion_endpoints_ends_at_the_assistant_turn() {
    let p = Prompt {
        messages: vec![
            Message::new(Role::System, "sys"),
            Message::new(Role::User, "options"),
            Message::new(Role::Assistant, "Question: fullness"),
            Message::new(Role::User, "Answer: full"),
        ],
    };
    assert_eq!(
        p.text(),
        "sys\n\nUser: options\n\nAssistant: Question: fullness\n\nUser: Answer: full\n\nAssistant:"
    );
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
        messages: vec![
            Message::new(Role::System, "sys"),
            Message::new(Role::User, "u"),
            Message::new(Role::Assistant, "Question: fullness"),
        ],
    };
    let b = request_body(&cfg, &p);
    assert_eq!(b["logprobs"], true);
    assert_eq!(b["top_logprobs"], 20);
    assert_eq!(b["max_tokens"], 1);
    assert_eq!(b["messages"][1]["content"], "u");
    assert_eq!(b["messages"][2]["role"], "assistant");
    let b = request_body(
        &HttpConfig {
            api: Api::Completions,
            ..cfg
        },
        &p,
    );
    assert_eq!(b["logprobs"], 20);
    assert_eq!(
        b["prompt"],
        "sys\n\nUser: u\n\nAssistant: Question: fullness\n\nAssistant:"
    );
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
        messages: vec![Message::new(Role::User, "u")],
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

fn fixed(s: &Schema, letter: usize, config: LlmConfig) -> LlmModel {
    LlmModel::new(
        s.clone(),
        Box::new(Fixed { letter }),
        config,
        "llm:test".into(),
    )
}

#[test]
fn probabilities_renormalise_and_permutations_cancel_letter_bias() {
    let s = Schema::default_schema();
    let e = Evidence::new().with_description("a cup");
    let n = s.num_values(s.room());
    // Letter B always gets 0.6, A 0.2, every other letter half its bound (0.01).
    let m = fixed(&s, 1, LlmConfig::default());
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
    let m = fixed(&s, 1, cfg);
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
    let ask = fixed(&s, 1, LlmConfig::default());
    assert_eq!(
        ask.own_question(&e, s.room(), &cands).unwrap(),
        Some(cands[1])
    );
    let predict = fixed(&s, 2, LlmConfig::default());
    assert_eq!(predict.own_question(&e, s.room(), &cands).unwrap(), None);
}

/// An engine that knows the answer: it reads the options and puts 0.9 on the room the
/// description names ("... in the bathroom"), 0.1 spread over the rest.
struct Reader;

impl LetterEngine for Reader {
    fn describe(&self) -> String {
        "reader".into()
    }
    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError> {
        Ok(prompts
            .iter()
            .map(|p| {
                // The object's turn is the last user turn with options.
                let turn = p
                    .messages
                    .iter()
                    .rev()
                    .find(|m| m.role == Role::User && m.content.contains("\nA. "))
                    .unwrap();
                let (desc, options) = turn.content.split_once('\n').unwrap();
                let probs = letters
                    .iter()
                    .map(|l| {
                        let name = options
                            .lines()
                            .find_map(|line| line.strip_prefix(&format!("{l}. ")))
                            .unwrap();
                        let p = if desc.ends_with(&format!("in the {name}")) {
                            0.9
                        } else {
                            0.1 / (letters.len() - 1) as f64
                        };
                        Some(p)
                    })
                    .collect();
                LetterScores {
                    probs,
                    bound: 0.0,
                    listed: letters.len(),
                }
            })
            .collect())
    }
}

#[test]
fn a_batch_with_several_option_orders_keeps_each_evidence_set_apart() {
    let s = Schema::default_schema();
    let cfg = LlmConfig {
        permutations: 3,
        ..LlmConfig::default()
    };
    let m = LlmModel::new(s.clone(), Box::new(Reader), cfg, "llm:test".into());
    let batch = [
        Evidence::new().with_description("a towel in the bathroom"),
        Evidence::new().with_description("a pan in the kitchen"),
        Evidence::new().with_description("a car key in the garage"),
    ];
    let ds = m.distributions(&batch, s.room()).unwrap();
    for (d, room) in ds.iter().zip(["bathroom", "kitchen", "garage"]) {
        let v = s.feature("room", room).unwrap().value;
        assert_eq!(d.argmax(), v, "{room}: {:?}", d.probs());
        assert!((d.probs()[v.0] - 0.9).abs() < 1e-12, "{:?}", d.probs());
    }
}

#[test]
fn more_options_than_letters_is_a_clear_error() {
    let s = Schema::default_schema();
    let m = LlmModel::new(
        s.clone(),
        Box::new(Reader),
        LlmConfig::default(),
        "llm:test".into(),
    );
    let class = s.type_id("class").unwrap();
    let e = m
        .distribution(&Evidence::new().with_description("a cup"), class)
        .unwrap_err()
        .to_string();
    let n = s.num_values(class).to_string();
    assert!(e.contains("at most 26 options") && e.contains(&n), "{e}");
}

/// An engine that counts the prompts it is asked to score, and prefers letter A.
struct Counting {
    prompts: Arc<AtomicUsize>,
}

impl LetterEngine for Counting {
    fn describe(&self) -> String {
        "counting".into()
    }
    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError> {
        self.prompts.fetch_add(prompts.len(), Ordering::Relaxed);
        Ok(prompts
            .iter()
            .map(|_| LetterScores {
                probs: (0..letters.len())
                    .map(|i| Some(if i == 0 { 0.5 } else { 0.1 }))
                    .collect(),
                bound: 0.0,
                listed: letters.len(),
            })
            .collect())
    }
}

/// A kind of thing is asked about once per class, each class added to the evidence as if
/// the description had named it; the LLM reads the description as written, so those rows
/// share one prompt, and the engine scores it once, not once per class.
#[test]
fn rows_with_the_same_prompt_are_scored_once() {
    let s = Schema::default_schema();
    let prompts = Arc::new(AtomicUsize::new(0));
    let engine = Counting {
        prompts: prompts.clone(),
    };
    let m = LlmModel::new(
        s.clone(),
        Box::new(engine),
        LlmConfig::default(),
        "llm:test".into(),
    );
    let mut e = Evidence::new().with_description("the toiletries");
    e.set_one_of(
        ["soap", "shampoo", "toothbrush"]
            .iter()
            .map(|c| s.feature("class", c).unwrap()),
    );
    let mixed = clarifind_core::one_of::mixed_distributions(&m, &[e], s.room()).unwrap();
    assert_eq!(prompts.load(Ordering::Relaxed), 1);
    // The same answer as the description asked alone.
    let plain = m
        .distribution(
            &Evidence::new().with_description("the toiletries"),
            s.room(),
        )
        .unwrap();
    for (a, b) in mixed[0].probs().iter().zip(plain.probs()) {
        assert!((a - b).abs() < 1e-12);
    }
    // Different prompts are still scored apart, each row with its own.
    let batch = [
        Evidence::new().with_description("a towel"),
        Evidence::new().with_description("a pan"),
        Evidence::new().with_description("a towel"),
    ];
    prompts.store(0, Ordering::Relaxed);
    assert_eq!(m.distributions(&batch, s.room()).unwrap().len(), 3);
    assert_eq!(prompts.load(Ordering::Relaxed), 2);
}
