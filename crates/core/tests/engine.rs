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
        Self {
            schema: Schema::from_toml(TOY).unwrap(),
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
    // With a budget of 2 the location stage asks fullness.
    c.max_questions = 2;
    let (mut d, _) = start(m, Evidence::new(), c);
    let Step::Ask(q) = d.answer(Answer::Values(vec![red])).unwrap() else {
        panic!()
    };
    assert_eq!(
        (q.stage, q.type_name.as_str()),
        (Stage::Location, "fullness")
    );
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
fn random_policy_is_deterministic_for_a_seed() {
    let mut c = DialogueConfig::paper(0.99);
    c.policy = Policy::Random;
    c.seed = 42;
    let first = |c: &DialogueConfig| match start(toy(colour_decides), Evidence::new(), c.clone()).1
    {
        Step::Ask(q) => q.type_name,
        Step::Done(_) => panic!(),
    };
    let a = first(&c);
    assert_eq!(a, first(&c));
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
        /// Information gain under a uniform prior is never negative for a model whose
        /// prior is the average of its posteriors, and entropy is bounded by ln n.
        #[test]
        fn entropy_is_bounded(scores in proptest::collection::vec(0.0f64..10.0, 1..12)) {
            let d = Distribution::from_scores(scores.clone()).unwrap();
            let h = d.entropy();
            prop_assert!(h >= -1e-12);
            prop_assert!(h <= (scores.len() as f64).ln() + 1e-9);
            let total: f64 = d.probs().iter().sum();
            prop_assert!((total - 1.0).abs() < 1e-9);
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
