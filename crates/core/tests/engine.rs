//! Engine tests on small hand-built models, with hand-computed expectations.

use clarifind_core::clarify::{candidate_types, information_gains, most_informative};
use clarifind_core::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

const TOY: &str = r#"
name = "toy"
[[types]]
name = "class"
question = "What is it?"
queryable = true
values = [{ name = "cup" }, { name = "book" }]
[[types]]
name = "room"
question = "Which room?"
queryable = false
values = [{ name = "kitchen" }, { name = "office" }]
[[types]]
name = "location"
question = "Where?"
queryable = false
values = [{ name = "counter" }, { name = "shelf" }]
[[types]]
name = "colour"
question = "What colour is it?"
queryable = true
multi_valued = true
values = [{ name = "red" }, { name = "blue" }]
[[types]]
name = "fullness"
question = "Is it full or empty?"
queryable = true
values = [{ name = "full" }, { name = "empty" }]
"#;

type Rule = dyn Fn(&Schema, &Evidence, TypeId) -> Vec<f64> + Send + Sync;

/// A model defined by a closure; counts its calls so batching can be checked.
struct FnModel {
    schema: Schema,
    rule: Box<Rule>,
    calls: AtomicUsize,
}

impl FnModel {
    fn new(rule: impl Fn(&Schema, &Evidence, TypeId) -> Vec<f64> + Send + Sync + 'static) -> Self {
        Self::with_schema(Schema::from_toml(TOY).unwrap(), rule)
    }

    fn with_schema(
        schema: Schema,
        rule: impl Fn(&Schema, &Evidence, TypeId) -> Vec<f64> + Send + Sync + 'static,
    ) -> Self {
        Self {
            schema,
            rule: Box::new(rule),
            calls: AtomicUsize::new(0),
        }
    }
}

impl KnowledgeModel for FnModel {
    fn name(&self) -> String {
        "fn".into()
    }
    fn schema(&self) -> &Schema {
        &self.schema
    }
    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        Ok(evidence
            .iter()
            .map(|e| Distribution::from_scores((self.rule)(&self.schema, e, query)).unwrap())
            .collect())
    }
}

fn has(s: &Schema, e: &Evidence, t: &str, v: &str) -> bool {
    let f = s.feature(t, v).unwrap();
    e.features().any(|g| g == f)
}

/// Colour decides the room (red -> kitchen, blue -> office); fullness tells nothing.
/// Location: kitchen -> counter, office -> shelf, known only once the room is.
fn colour_decides(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
    if q == s.room() {
        match (has(s, e, "colour", "red"), has(s, e, "colour", "blue")) {
            (true, false) => vec![1.0, 0.0],
            (false, true) => vec![0.0, 1.0],
            _ => vec![0.5, 0.5],
        }
    } else if q == s.location() {
        if has(s, e, "room", "kitchen") {
            vec![0.9, 0.1]
        } else if has(s, e, "room", "office") {
            vec![0.1, 0.9]
        } else {
            vec![0.5, 0.5]
        }
    } else {
        vec![1.0; s.num_values(q)]
    }
}

fn toy(rule: fn(&Schema, &Evidence, TypeId) -> Vec<f64>) -> Arc<FnModel> {
    Arc::new(FnModel::new(rule))
}

#[test]
fn information_gain_picks_the_obvious_question() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let p = m.distribution(&e, s.room()).unwrap();
    let cands = candidate_types(&s, &e, &[]);
    // class is known, room/location are not queryable: colour and fullness remain.
    assert_eq!(
        cands,
        vec![s.type_id("colour").unwrap(), s.type_id("fullness").unwrap()]
    );
    let calls = m.calls.load(Ordering::SeqCst);
    let gains =
        information_gains(m.as_ref(), &e, s.room(), &p, &cands, AnswerPrior::Uniform).unwrap();
    // All four hypothetical evidence sets went to the model in one call.
    assert_eq!(m.calls.load(Ordering::SeqCst), calls + 1);
    // Colour: H = ln 2 before, 0 after either answer: I = ln 2. Fullness: I = 0.
    assert!((gains[0].gain - 2f64.ln()).abs() < 1e-12);
    assert!(gains[1].gain.abs() < 1e-12);
    assert_eq!(
        most_informative(&gains).unwrap().type_id,
        s.type_id("colour").unwrap()
    );
}

#[test]
fn information_gain_with_non_uniform_posteriors() {
    // Room given fullness: full -> (0.8, 0.2), empty -> (0.5, 0.5), unknown -> (0.65, 0.35).
    fn rule(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q != s.room() {
            return vec![1.0; s.num_values(q)];
        }
        if has(s, e, "fullness", "full") {
            vec![0.8, 0.2]
        } else if has(s, e, "fullness", "empty") {
            vec![0.5, 0.5]
        } else {
            vec![0.65, 0.35]
        }
    }
    let m = toy(rule);
    let s = m.schema().clone();
    let e = Evidence::new();
    let p = m.distribution(&e, s.room()).unwrap();
    let fullness = s.type_id("fullness").unwrap();
    let h = |a: f64, b: f64| -(a * a.ln() + b * b.ln());
    let g = information_gains(
        m.as_ref(),
        &e,
        s.room(),
        &p,
        &[fullness],
        AnswerPrior::Uniform,
    )
    .unwrap();
    let expected = h(0.65, 0.35) - 0.5 * h(0.8, 0.2) - 0.5 * h(0.5, 0.5);
    assert!(
        (g[0].gain - expected).abs() < 1e-12,
        "{} vs {expected}",
        g[0].gain
    );
    // With the model's own answer prior (uniform here, since the rule says nothing about
    // fullness), the gain is the same.
    let g2 = information_gains(
        m.as_ref(),
        &e,
        s.room(),
        &p,
        &[fullness],
        AnswerPrior::Model,
    )
    .unwrap();
    assert!((g2[0].gain - expected).abs() < 1e-12);
}

#[test]
fn model_answer_prior_weights_posteriors() {
    // The model thinks the object is full with probability 0.9.
    fn rule(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q == s.type_id("fullness").unwrap() {
            return vec![0.9, 0.1];
        }
        if q != s.room() {
            return vec![1.0; s.num_values(q)];
        }
        if has(s, e, "fullness", "full") {
            vec![0.5, 0.5]
        } else if has(s, e, "fullness", "empty") {
            vec![1.0, 0.0]
        } else {
            vec![0.55, 0.45]
        }
    }
    let m = toy(rule);
    let s = m.schema().clone();
    let e = Evidence::new();
    let p = m.distribution(&e, s.room()).unwrap();
    let fullness = s.type_id("fullness").unwrap();
    let h0 = -(0.55f64 * 0.55f64.ln() + 0.45f64 * 0.45f64.ln());
    let g = information_gains(
        m.as_ref(),
        &e,
        s.room(),
        &p,
        &[fullness],
        AnswerPrior::Model,
    )
    .unwrap();
    // 0.9 * ln 2 + 0.1 * 0.
    assert!((g[0].gain - (h0 - 0.9 * 2f64.ln())).abs() < 1e-12);
    let u = information_gains(
        m.as_ref(),
        &e,
        s.room(),
        &p,
        &[fullness],
        AnswerPrior::Uniform,
    )
    .unwrap();
    assert!((u[0].gain - (h0 - 0.5 * 2f64.ln())).abs() < 1e-12);
}

fn start(m: Arc<FnModel>, e: Evidence, c: DialogueConfig) -> (Dialogue, Step) {
    Dialogue::start(m, e, c).unwrap()
}

#[test]
fn full_dialogue_asks_colour_then_predicts_room_and_location() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (mut d, step) = start(m, e, DialogueConfig::paper(0.65));
    let Step::Ask(q) = step else {
        panic!("expected a question")
    };
    assert_eq!(q.type_name, "colour");
    assert_eq!(q.stage, Stage::Room);
    assert!((q.confidence - 0.5).abs() < 1e-12);
    let red = s.value_id(s.type_id("colour").unwrap(), "red").unwrap();
    let Step::Done(p) = d.answer(Answer::Values(vec![red])).unwrap() else {
        panic!("expected a prediction")
    };
    assert_eq!(p.room.predicted, "kitchen");
    assert_eq!(p.location.predicted, "counter");
    assert!((p.location.confidence - 0.9).abs() < 1e-12);
    assert_eq!(p.questions_asked, 1);
    assert_eq!(p.transcript.len(), 1);
    assert_eq!(p.transcript[0].answer, vec!["red"]);
    assert!(p.evidence.contains(&"room=kitchen".to_string()));
}

#[test]
fn threshold_boundary_confidence_equal_to_theta_asks() {
    let m = toy(colour_decides);
    let (_, step) = start(m.clone(), Evidence::new(), DialogueConfig::paper(0.5));
    assert!(matches!(step, Step::Ask(_)), "C == theta must ask");
    let (_, step) = start(m, Evidence::new(), DialogueConfig::paper(0.4999));
    assert!(matches!(step, Step::Done(_)), "C > theta must not ask");
}

#[test]
fn no_positive_gain_means_no_question() {
    fn ignorant(s: &Schema, _: &Evidence, q: TypeId) -> Vec<f64> {
        vec![1.0; s.num_values(q)]
    }
    let m = toy(ignorant);
    let (_, step) = start(m, Evidence::new(), DialogueConfig::paper(0.99));
    let Step::Done(p) = step else {
        panic!("no gain, no question")
    };
    assert_eq!(p.questions_asked, 0);
    // Random asks anyway: it does not look at gains.
    let mut c = DialogueConfig::paper(0.99);
    c.policy = Policy::Random;
    let (_, step) = start(toy(ignorant), Evidence::new(), c);
    assert!(matches!(step, Step::Ask(_)));
}

#[test]
fn budget_is_shared_by_both_stages() {
    // Location stays uncertain whatever is known: only the budget stops the questions.
    fn location_unsure(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q == s.location() {
            if has(s, e, "fullness", "full") {
                return vec![0.6, 0.4];
            }
            if has(s, e, "fullness", "empty") {
                return vec![0.4, 0.6];
            }
            return vec![0.5, 0.5];
        }
        colour_decides(s, e, q)
    }
    let m = toy(location_unsure);
    let s = m.schema().clone();
    let mut c = DialogueConfig::paper(0.95);
    c.max_questions = 1;
    let (mut d, step) = start(m.clone(), Evidence::new(), c.clone());
    let Step::Ask(q) = step else { panic!() };
    assert_eq!(q.stage, Stage::Room);
    let red = s.value_id(q.type_id, "red").unwrap();
    let Step::Done(p) = d.answer(Answer::Values(vec![red])).unwrap() else {
        panic!("budget of 1 is spent in the room stage")
    };
    assert_eq!(p.questions_asked, 1);
    assert_eq!(p.location.questions, 0);
    // With a budget of 2 the location stage asks fullness, about the room decided on.
    c.max_questions = 2;
    let (mut d, _) = start(m, Evidence::new(), c);
    assert!(d.decided_room().is_none(), "still finding the room");
    let Step::Ask(q) = d.answer(Answer::Values(vec![red])).unwrap() else {
        panic!()
    };
    assert_eq!(
        (q.stage, q.type_name.as_str()),
        (Stage::Location, "fullness")
    );
    let room = d.decided_room().expect("the room is decided");
    assert_eq!(room.predicted, "kitchen");
    assert!((room.confidence - 1.0).abs() < 1e-12, "{}", room.confidence);
    assert!(!room.stated);
}

#[test]
fn unknown_answer_is_skipped_and_next_type_asked() {
    // Colour is best, fullness second best; both help the room.
    fn two_clues(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q == s.room() {
            let mut k = 1.0;
            if has(s, e, "colour", "red") {
                k *= 9.0;
            }
            if has(s, e, "colour", "blue") {
                k /= 9.0;
            }
            if has(s, e, "fullness", "full") {
                k *= 2.0;
            }
            if has(s, e, "fullness", "empty") {
                k /= 2.0;
            }
            return vec![k, 1.0];
        }
        colour_decides(s, e, q)
    }
    let m = toy(two_clues);
    let (mut d, step) = start(m, Evidence::new(), DialogueConfig::paper(0.65));
    let Step::Ask(q) = step else { panic!() };
    assert_eq!(q.type_name, "colour");
    let Step::Ask(q2) = d.answer(Answer::Unknown).unwrap() else {
        panic!()
    };
    assert_eq!(
        q2.type_name, "fullness",
        "skipped colour, asked the next best"
    );
    // Class tells nothing about the room here, so no third question: the robot predicts.
    let Step::Done(p) = d.answer(Answer::Unknown).unwrap() else {
        panic!()
    };
    assert_eq!(
        p.questions_asked, 0,
        "skipped questions do not use the budget"
    );
    assert_eq!(p.transcript.len(), 2);
    assert!(p.transcript.iter().all(|t| t.answer.is_empty()));
}

#[test]
fn multi_value_answer_adds_every_value() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let (mut d, _) = start(m, Evidence::new(), DialogueConfig::paper(0.65));
    let colour = s.type_id("colour").unwrap();
    // "red and blue": both pairs join the evidence; the rule is then undecided and no
    // remaining type has positive gain, so the robot predicts.
    let Step::Done(p) = d
        .answer(Answer::Values(vec![ValueId(0), ValueId(1)]))
        .unwrap()
    else {
        panic!()
    };
    assert_eq!(d.evidence().values_of(colour).len(), 2);
    assert_eq!(p.transcript[0].answer, vec!["red", "blue"]);
    assert!(
        p.evidence.contains(&"colour=red".to_string())
            && p.evidence.contains(&"colour=blue".to_string())
    );
}

#[test]
fn out_of_range_answer_keeps_the_question_open() {
    let m = toy(colour_decides);
    let (mut d, _) = start(m, Evidence::new(), DialogueConfig::paper(0.65));
    let err = d.answer(Answer::Values(vec![ValueId(7)])).unwrap_err();
    assert!(matches!(err, DialogueError::BadValue { index: 7, .. }));
    assert!(d.open_question().is_some());
    assert!(d.answer(Answer::Unknown).is_ok());
}

#[test]
fn non_iterative_location_ignores_the_predicted_room() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("colour", "red").unwrap()]);
    let (_, step) = start(m.clone(), e.clone(), DialogueConfig::paper(0.65));
    let Step::Done(p) = step else { panic!() };
    assert_eq!(p.location.predicted, "counter");
    assert!((p.location.confidence - 0.9).abs() < 1e-12);
    let mut c = DialogueConfig::paper(0.65);
    c.iterative = false;
    c.policy = Policy::None;
    let (_, step) = start(m, e, c);
    let Step::Done(p) = step else { panic!() };
    assert_eq!(p.room.predicted, "kitchen");
    assert!(
        (p.location.confidence - 0.5).abs() < 1e-12,
        "no room in the evidence"
    );
}

#[test]
fn stated_room_is_used_not_predicted() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("room", "office").unwrap()]);
    let (_, step) = start(m, e, DialogueConfig::paper(0.65));
    let Step::Done(p) = step else {
        panic!("a stated room needs no question")
    };
    assert!(p.room.stated);
    assert_eq!(p.room.predicted, "office");
    assert_eq!(p.location.predicted, "shelf");
}

#[test]
fn random_policy_follows_its_seed() {
    let first = |seed: u64| {
        let mut c = DialogueConfig::paper(0.99);
        c.policy = Policy::Random;
        c.seed = seed;
        match start(toy(colour_decides), Evidence::new(), c).1 {
            Step::Ask(q) => q.type_name,
            Step::Done(_) => panic!("the random policy asks while unsure"),
        }
    };
    // The same seed, the same question...
    assert_eq!(first(42), first(42));
    // ...and the seed matters: three candidate types (class, colour, fullness), so 32
    // seeds that all drew the same one would mean the seed is ignored.
    let drawn: std::collections::BTreeSet<String> = (0..32).map(first).collect();
    assert!(drawn.len() >= 2, "every seed asked {drawn:?}");
}

/// P(room) = (0.9, 0.1) without fullness; (0.5, 0.5) if full, (1, 0) if empty.
fn fullness_misleads(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
    if q == s.room() {
        match (
            has(s, e, "fullness", "full"),
            has(s, e, "fullness", "empty"),
        ) {
            (true, _) => vec![0.5, 0.5],
            (_, true) => vec![1.0, 0.0],
            _ => vec![0.9, 0.1],
        }
    } else {
        vec![1.0; s.num_values(q)]
    }
}

#[test]
fn information_gain_can_be_negative_under_the_uniform_prior() {
    // The paper's p'(v) = 1/|V| need not agree with the model: here the uniform answer
    // prior weights "full" (which makes the room uncertain) far more than the model's
    // prior implies. I = H(0.9, 0.1) - (1/2 H(0.5, 0.5) + 1/2 H(1, 0))
    //   = 0.325083 - 0.346574 = -0.021491 nats.
    let m = toy(fullness_misleads);
    let s = m.schema().clone();
    let e = Evidence::new();
    let p = m.distribution(&e, s.room()).unwrap();
    let fullness = s.type_id("fullness").unwrap();
    let g = information_gains(
        m.as_ref(),
        &e,
        s.room(),
        &p,
        &[fullness],
        AnswerPrior::Uniform,
    )
    .unwrap();
    let expected = -(0.9f64 * 0.9f64.ln() + 0.1 * 0.1f64.ln()) - 0.5 * 2f64.ln();
    assert!((g[0].gain - expected).abs() < 1e-12, "{g:?}");
    assert!((g[0].gain - -0.021491).abs() < 1e-6);
    // A question that can only lose is never asked.
    assert_eq!(most_informative(&g), None);
}

#[test]
fn a_dialogue_state_round_trips_and_bad_ids_are_refused() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (d, step) = start(m.clone(), e, DialogueConfig::paper(0.65));
    assert!(matches!(step, Step::Ask(_)));
    let json = serde_json::to_string(d.state()).unwrap();
    let state: DialogueState = serde_json::from_str(&json).unwrap();
    let mut back = Dialogue::restore(m.clone(), state).unwrap();
    let red = s.value_id(s.type_id("colour").unwrap(), "red").unwrap();
    let Step::Done(p) = back.answer(Answer::Values(vec![red])).unwrap() else {
        panic!("one answer decides")
    };
    assert_eq!(p.room.predicted, "kitchen");
    // A value index past the type's values, as a corrupted store might hold it.
    let mut bad: serde_json::Value = serde_json::from_str(&json).unwrap();
    bad["evidence"]["items"][0]["feature"]["value"] = serde_json::json!(7);
    let bad: DialogueState = serde_json::from_value(bad).unwrap();
    assert!(matches!(
        Dialogue::restore(m.clone(), bad),
        Err(DialogueError::BadState(_))
    ));
    // So is a type index past the schema's types, in the open question.
    let mut bad: serde_json::Value = serde_json::from_str(&json).unwrap();
    bad["open"]["question"]["type_id"] = serde_json::json!(99);
    let bad: DialogueState = serde_json::from_value(bad).unwrap();
    assert!(matches!(
        Dialogue::restore(m, bad),
        Err(DialogueError::BadState(_))
    ));
}

#[test]
fn evidence_outside_the_schema_is_refused_at_start() {
    let m = toy(colour_decides);
    let e = Evidence::from_features([Feature::new(TypeId(0), ValueId(5))]);
    assert!(matches!(
        Dialogue::start(m.clone(), e, DialogueConfig::paper(0.65)),
        Err(DialogueError::BadEvidence(_))
    ));
    let e = Evidence::from_features([Feature::new(TypeId(42), ValueId(0))]);
    assert!(matches!(
        Dialogue::start(m, e, DialogueConfig::paper(0.65)),
        Err(DialogueError::BadEvidence(_))
    ));
}

#[test]
fn bad_threshold_is_rejected() {
    assert!(matches!(
        Dialogue::start(
            toy(colour_decides),
            Evidence::new(),
            DialogueConfig::paper(1.5)
        ),
        Err(DialogueError::BadThreshold(_))
    ));
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Entropy lies in [0, ln n] and probabilities sum to 1. (Information gain is not
        /// bounded below under the paper's uniform answer prior: see
        /// `information_gain_can_be_negative_under_the_uniform_prior`.)
        #[test]
        fn entropy_is_bounded(scores in proptest::collection::vec(0.0f64..10.0, 1..12)) {
            let d = Distribution::from_scores(scores.clone()).unwrap();
            let h = d.entropy();
            prop_assert!(h >= -1e-12);
            prop_assert!(h <= (scores.len() as f64).ln() + 1e-9);
            let total: f64 = d.probs().iter().sum();
            prop_assert!((total - 1.0).abs() < 1e-9);
        }

        /// Under the model's own answer prior, a model whose prior is the p'-weighted mean
        /// of its posteriors (a coherent one) never expects to lose: H is concave, so
        /// H(sum p' P_v) >= sum p' H(P_v).
        #[test]
        fn coherent_gain_is_never_negative(a in 0.01f64..0.99, r1 in 0.0f64..1.0, r2 in 0.0f64..1.0) {
            let rule = move |s: &Schema, e: &Evidence, q: TypeId| -> Vec<f64> {
                let full = vec![r1, 1.0 - r1];
                let empty = vec![r2, 1.0 - r2];
                if q == s.room() {
                    match (has(s, e, "fullness", "full"), has(s, e, "fullness", "empty")) {
                        (true, _) => full,
                        (_, true) => empty,
                        _ => vec![a * r1 + (1.0 - a) * r2, a * (1.0 - r1) + (1.0 - a) * (1.0 - r2)],
                    }
                } else if q == s.type_id("fullness").unwrap() {
                    vec![a, 1.0 - a]
                } else {
                    vec![1.0; s.num_values(q)]
                }
            };
            let m = FnModel::new(rule);
            let s = m.schema().clone();
            let e = Evidence::new();
            let p = m.distribution(&e, s.room()).unwrap();
            let fullness = s.type_id("fullness").unwrap();
            let g = information_gains(&m, &e, s.room(), &p, &[fullness], AnswerPrior::Model).unwrap();
            prop_assert!(g[0].gain >= -1e-12, "{:?}", g);
        }

        /// The dialogue never asks more than the budget, whatever the answers.
        #[test]
        fn budget_holds(budget in 0usize..4, answers in proptest::collection::vec(0usize..3, 0..8), theta in 0.0f64..1.0) {
            let m = toy(colour_decides);
            let mut c = DialogueConfig::paper(theta);
            c.max_questions = budget;
            let (mut d, mut step) = start(m, Evidence::new(), c);
            let mut asked = 0;
            let mut i = 0;
            while let Step::Ask(_) = step {
                asked += 1;
                let a = match answers.get(i) { Some(0) | None => Answer::Unknown, Some(&k) => Answer::Values(vec![ValueId(k - 1)]) };
                i += 1;
                step = d.answer(a).unwrap();
                prop_assert!(asked <= 16);
            }
            let Step::Done(p) = step else { unreachable!() };
            prop_assert!(p.questions_asked <= budget);
            let total: f64 = p.room.ranked.iter().map(|r| r.probability).sum();
            prop_assert!((total - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn a_restored_dialogue_continues_the_random_stream() {
    let mut c = DialogueConfig::paper(0.99);
    c.policy = Policy::Random;
    c.max_questions = 3;
    c.unknown_counts = true;
    for seed in 0..8 {
        c.seed = seed;
        let (mut straight, _) = start(toy(colour_decides), Evidence::new(), c.clone());
        let (stored, _) = start(toy(colour_decides), Evidence::new(), c.clone());
        let json = serde_json::to_string(stored.state()).unwrap();
        let mut back =
            Dialogue::restore(toy(colour_decides), serde_json::from_str(&json).unwrap()).unwrap();
        for _ in 0..2 {
            assert_eq!(
                straight.answer(Answer::Unknown).unwrap(),
                back.answer(Answer::Unknown).unwrap(),
                "seed {seed}"
            );
        }
    }
}

/// What the person ruled out ("not in the kitchen") gets no probability: the rest is
/// renormalised (0.5 / 0.3 / 0.2 without the first is 0 / 0.6 / 0.4), and with every
/// value ruled out nothing is left to renormalise, so the prediction stands.
#[test]
fn ruled_out_values_get_no_probability() {
    let s = Schema::from_toml(TOY).unwrap();
    let mut e = Evidence::new();
    let d = Distribution::from_scores(vec![0.5, 0.3, 0.2]).unwrap();
    assert_eq!(e.rule_out_in(s.room(), d.clone()), d);
    e.rule_out(Feature::new(s.room(), ValueId(0)));
    e.rule_out(Feature::new(s.room(), ValueId(0)));
    assert_eq!(e.ruled_out.len(), 1, "kept once");
    let got = e.rule_out_in(s.room(), d.clone());
    for (p, want) in got.probs().iter().zip([0.0, 0.6, 0.4]) {
        assert!((p - want).abs() < 1e-12, "{:?}", got.probs());
    }
    // Another type's prediction is untouched.
    assert_eq!(e.rule_out_in(s.location(), d.clone()), d);
    e.rule_out(Feature::new(s.room(), ValueId(1)));
    e.rule_out(Feature::new(s.room(), ValueId(2)));
    assert_eq!(e.rule_out_in(s.room(), d.clone()), d);
    // Stored evidence from before the field reads back with nothing ruled out, and
    // evidence with nothing ruled out is stored as before.
    let old: Evidence = serde_json::from_str(r#"{"description": null, "items": []}"#).unwrap();
    assert!(old.ruled_out.is_empty());
    assert!(!serde_json::to_string(&old).unwrap().contains("ruled_out"));
    // The paper protocol drops ruled-out rooms with the stated ones.
    assert!(e.without_types(&[s.room()]).ruled_out.is_empty());
}

/// A ruled-out room is kept out of the dialogue's prediction: with the kitchen ruled out
/// the toy model's even room split leaves the office, sure enough to ask nothing, and the
/// location follows it.
#[test]
fn a_ruled_out_room_is_never_predicted() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let mut e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    e.rule_out(s.feature("room", "kitchen").unwrap());
    let (_, step) = start(m, e, DialogueConfig::paper(0.65));
    let Step::Done(p) = step else {
        panic!("one room left: no question")
    };
    assert_eq!(p.room.predicted, "office");
    assert!((p.room.confidence - 1.0).abs() < 1e-12);
    assert_eq!(p.location.predicted, "shelf");
}

/// A ruled-out value is no hypothetical answer. Blue puts the object in the office for
/// sure, red leaves the rooms even: asking the colour gains ln 2 − ½·ln 2 = ½ ln 2 over
/// both answers, and ln 2 once red is ruled out (blue, the only answer left, settles it).
#[test]
fn a_ruled_out_value_is_no_answer_to_weigh() {
    fn blue_is_office(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q == s.room() && has(s, e, "colour", "blue") {
            vec![0.0, 1.0]
        } else {
            vec![1.0; s.num_values(q)]
        }
    }
    let m = toy(blue_is_office);
    let s = m.schema().clone();
    let colour = s.type_id("colour").unwrap();
    let mut e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let p = m.distribution(&e, s.room()).unwrap();
    let gain = |e: &Evidence| {
        information_gains(m.as_ref(), e, s.room(), &p, &[colour], AnswerPrior::Uniform).unwrap()[0]
            .gain
    };
    let ln2 = 2f64.ln();
    assert!((gain(&e) - 0.5 * ln2).abs() < 1e-12);
    e.rule_out(s.feature("colour", "red").unwrap());
    assert!((gain(&e) - ln2).abs() < 1e-12);
}

/// A question offers no value the person ruled out: with red ruled out, "What colour is
/// it?" offers blue alone.
#[test]
fn a_question_offers_no_ruled_out_value() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let mut e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    e.rule_out(s.feature("colour", "red").unwrap());
    let (_, step) = start(m, e, DialogueConfig::paper(0.65));
    let Step::Ask(q) = step else {
        panic!("the rooms are even: a question")
    };
    assert_eq!(q.type_name, "colour");
    assert_eq!(q.values, vec!["blue".to_string()]);
}

fn also(f: Feature) -> Said {
    Said {
        also: vec![f],
        ..Said::default()
    }
}

/// The room is the kitchen whatever is known; colour decides the location (red -> counter,
/// blue -> shelf).
fn colour_places(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
    if q == s.room() {
        vec![1.0, 0.0]
    } else if q == s.location() {
        match (has(s, e, "colour", "red"), has(s, e, "colour", "blue")) {
            (true, false) => vec![1.0, 0.0],
            (false, true) => vec![0.0, 1.0],
            _ => vec![0.5, 0.5],
        }
    } else {
        vec![1.0; s.num_values(q)]
    }
}

/// Asked its colour, the person says where the object is: that is taken as the answer,
/// the room stated, the question counted and not asked again.
#[test]
fn where_the_object_is_may_stand_in_for_an_answer() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (mut d, step) = start(m.clone(), e.clone(), DialogueConfig::paper(0.65));
    let Step::Ask(q) = step else { panic!() };
    assert_eq!(q.type_name, "colour");
    let office = s.feature("room", "office").unwrap();
    let Step::Done(p) = d
        .answer_with(Answer::Values(vec![]), &also(office))
        .unwrap()
    else {
        panic!("a stated room ends the room stage")
    };
    assert!(p.room.stated);
    assert_eq!(p.room.predicted, "office");
    assert_eq!(p.location.predicted, "shelf");
    assert_eq!(p.questions_asked, 1);
    assert!(p.transcript[0].answer.is_empty());
    assert_eq!(p.transcript[0].also, vec!["room=office"]);

    // A location said during the room stage is evidence too: the room is still predicted
    // (0.5, nothing left to ask), the location is the one said.
    let (mut d, _) = start(m, e, DialogueConfig::paper(0.65));
    let shelf = s.feature("location", "shelf").unwrap();
    let Step::Done(p) = d.answer_with(Answer::Unknown, &also(shelf)).unwrap() else {
        panic!()
    };
    assert!(!p.room.stated && p.location.stated);
    assert_eq!(p.location.predicted, "shelf");
    assert_eq!(p.questions_asked, 1, "an answer that says something counts");
    assert_eq!(p.transcript[0].also, vec!["location=shelf"]);
}

/// What else an answer says is evidence beside its value; a value of the asked type, or a
/// room once the room is predicted, is refused with the question left open.
#[test]
fn what_else_an_answer_says_is_taken_unless_it_contradicts() {
    let m = toy(colour_places);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (mut d, step) = start(m.clone(), e.clone(), DialogueConfig::paper(0.65));
    let Step::Ask(q) = step else { panic!() };
    assert_eq!((q.type_name.as_str(), q.stage), ("colour", Stage::Location));
    let red = s.value_id(s.type_id("colour").unwrap(), "red").unwrap();
    for bad in [
        s.feature("room", "office").unwrap(),
        s.feature("colour", "blue").unwrap(),
    ] {
        let err = d
            .answer_with(Answer::Values(vec![red]), &also(bad))
            .unwrap_err();
        assert!(matches!(err, DialogueError::NotAlso { .. }), "{bad:?}");
        assert!(d.open_question().is_some());
        assert!(d.transcript().is_empty());
        assert_eq!(d.evidence().features().count(), 1, "nothing applied");
    }
    let full = s.feature("fullness", "full").unwrap();
    let Step::Done(p) = d
        .answer_with(Answer::Values(vec![red]), &also(full))
        .unwrap()
    else {
        panic!()
    };
    assert_eq!(p.location.predicted, "counter");
    assert_eq!(p.transcript[0].answer, vec!["red"]);
    assert_eq!(p.transcript[0].also, vec!["fullness=full"]);
    assert!(
        p.evidence.contains(&"fullness=full".to_string()),
        "{:?}",
        p.evidence
    );

    // In the location stage a location stands in for the answer.
    let (mut d, _) = start(m, e, DialogueConfig::paper(0.65));
    let counter = s.feature("location", "counter").unwrap();
    let Step::Done(p) = d
        .answer_with(Answer::Values(vec![]), &also(counter))
        .unwrap()
    else {
        panic!()
    };
    assert_eq!(p.room.predicted, "kitchen");
    assert!(p.location.stated);
    assert_eq!(p.location.predicted, "counter");
}

/// What an answer says the object is not is ruled out, and may stand in for the answer.
#[test]
fn what_an_answer_rules_out_is_ruled_out() {
    let m = toy(colour_decides);
    let s = m.schema().clone();
    let e = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (mut d, _) = start(m, e, DialogueConfig::paper(0.65));
    let kitchen = s.feature("room", "kitchen").unwrap();
    let not_kitchen = Said {
        ruled_out: vec![kitchen],
        ..Said::default()
    };
    let Step::Done(p) = d.answer_with(Answer::Values(vec![]), &not_kitchen).unwrap() else {
        panic!("of two rooms one is left")
    };
    assert_eq!(p.room.predicted, "office");
    assert_eq!(p.room.ranked[1].probability, 0.0);
    assert_eq!(p.questions_asked, 1);
    assert_eq!(p.transcript[0].ruled_out, vec!["room=kitchen"]);
    assert!(p.transcript[0].also.is_empty());
}

/// The toy schema with fullness said only of cups (`of_classes`), as the open schema says
/// it only of containers.
fn toy_fullness_of_cups() -> Schema {
    let text = TOY.replace(
        "question = \"Is it full or empty?\"\n",
        "question = \"Is it full or empty?\"\nof_classes = [\"cup\"]\n",
    );
    assert_ne!(text, TOY, "the fixture's fullness type moved");
    Schema::from_toml(&text).unwrap()
}

#[test]
fn a_type_listed_for_some_classes_is_asked_only_of_them() {
    let s = toy_fullness_of_cups();
    let t = |n: &str| s.type_id(n).unwrap();
    let (cup, book) = (
        s.feature("class", "cup").unwrap(),
        s.feature("class", "book").unwrap(),
    );
    assert!(s.may_have(cup.value, t("fullness")));
    assert!(!s.may_have(book.value, t("fullness")));
    assert!(s.may_have(book.value, t("colour")));
    let of = |e: Evidence| candidate_types(&s, &e, &[]);
    assert_eq!(
        of(Evidence::from_features([cup])),
        vec![t("colour"), t("fullness")]
    );
    assert_eq!(of(Evidence::from_features([book])), vec![t("colour")]);
    // Nothing said of its class: it may be a cup.
    assert_eq!(
        of(Evidence::new()),
        vec![t("class"), t("colour"), t("fullness")]
    );
    // Either of two readings may be a cup.
    assert_eq!(
        of(Evidence::from_features([book, cup])),
        vec![t("colour"), t("fullness")]
    );
}

#[test]
fn no_fullness_question_about_a_book_however_informative() {
    // Only fullness tells the rooms apart; colour says nothing.
    fn fullness_decides(s: &Schema, e: &Evidence, q: TypeId) -> Vec<f64> {
        if q != s.room() {
            return vec![1.0; s.num_values(q)];
        }
        if has(s, e, "fullness", "full") {
            vec![0.9, 0.1]
        } else if has(s, e, "fullness", "empty") {
            vec![0.1, 0.9]
        } else {
            vec![0.5, 0.5]
        }
    }
    let s = toy_fullness_of_cups();
    let model = |s: &Schema| Arc::new(FnModel::with_schema(s.clone(), fullness_decides));
    let cup = Evidence::from_features([s.feature("class", "cup").unwrap()]);
    let (_, step) = Dialogue::start(model(&s), cup, DialogueConfig::paper(0.65)).unwrap();
    let Step::Ask(q) = step else {
        panic!("the cup is asked")
    };
    assert_eq!(q.type_name, "fullness");
    let book = Evidence::from_features([s.feature("class", "book").unwrap()]);
    let (_, step) = Dialogue::start(model(&s), book, DialogueConfig::paper(0.65)).unwrap();
    let Step::Done(p) = step else {
        panic!("no question fits a book")
    };
    assert_eq!(p.questions_asked, 0);
}

#[test]
fn a_type_listed_for_an_unknown_class_is_a_schema_error() {
    let text = TOY.replace(
        "question = \"Is it full or empty?\"\n",
        "question = \"Is it full or empty?\"\nof_classes = [\"mug\"]\n",
    );
    let e = Schema::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("'fullness' applies to class 'mug'"), "{e}");
}
