//! A whole session driven as a person drives it: description in, free-text answers,
//! result out; and a stored session restored, or refused when it does not fit.

use clarifind_core::*;
use clarifind_parse::Parser;
use clarifind_session::{Session, SessionError, SessionOptions, SessionState, StatedPlaces};
use std::sync::Arc;

const TOY: &str = r#"
name = "toy"
[[types]]
name = "class"
question = "What is it?"
queryable = true
values = [{ name = "cup", synonyms = ["mug"] }, { name = "book" }]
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
name = "cleanliness"
question = "Is it clean or dirty?"
queryable = true
values = [{ name = "clean" }, { name = "dirty" }]
"#;

/// The scores of a query's values for one evidence set.
type Rule = fn(&Schema, &Evidence, TypeId) -> Vec<f64>;

/// A model given by a rule.
struct RuleModel {
    name: &'static str,
    schema: Schema,
    rule: Rule,
}

impl RuleModel {
    fn on(schema: &str, name: &'static str, rule: Rule) -> (Arc<dyn KnowledgeModel>, Arc<Parser>) {
        let schema = Schema::from_toml(schema).unwrap();
        let parser = Arc::new(Parser::new(&schema));
        (Arc::new(Self { name, schema, rule }), parser)
    }
}

impl KnowledgeModel for RuleModel {
    fn name(&self) -> String {
        self.name.into()
    }
    fn schema(&self) -> &Schema {
        &self.schema
    }
    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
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

/// Red things are in the kitchen, blue ones in the office; the room decides the place.
fn colour_decides(s: &Schema, e: &Evidence, query: TypeId) -> Vec<f64> {
    if query == s.room() {
        match (has(s, e, "colour", "red"), has(s, e, "colour", "blue")) {
            (true, false) => vec![0.95, 0.05],
            (false, true) => vec![0.05, 0.95],
            _ => vec![0.5, 0.5],
        }
    } else if query == s.location() {
        if has(s, e, "room", "kitchen") {
            vec![0.9, 0.1]
        } else {
            vec![0.1, 0.9]
        }
    } else {
        vec![1.0; s.num_values(query)]
    }
}

fn setup() -> (Arc<dyn KnowledgeModel>, Arc<Parser>) {
    RuleModel::on(TOY, "toy", colour_decides)
}

fn options() -> SessionOptions {
    SessionOptions::new(DialogueConfig::paper(0.65))
}

#[test]
fn a_session_runs_from_text_to_result_on_free_text_answers() {
    let (model, parser) = setup();
    let (mut session, step) = Session::start(model, parser, "the mug", options()).unwrap();
    assert_eq!(session.understood()[0].value, "cup");
    assert_eq!(session.understood()[0].text, "mug");
    let Step::Ask(q) = step else {
        panic!("room 0.5/0.5 is below θ: a question")
    };
    // Colour decides the room; cleanliness decides nothing.
    assert_eq!(q.type_name, "colour");
    assert_eq!(session.question(), Some(&q));
    // An answer that fits no value: a typed error listing the choices, nothing lost.
    match session.answer_text("it is made of wood") {
        Err(SessionError::Answer { accepted, .. }) => assert_eq!(accepted, ["red", "blue"]),
        other => panic!("expected an answer error, got {other:?}"),
    }
    assert_eq!(session.question(), Some(&q));
    let Step::Done(p) = session.answer_text("it's red, I think").unwrap() else {
        panic!("red decides the room")
    };
    assert_eq!(p.room.predicted, "kitchen");
    assert_eq!(p.location.predicted, "counter");
    assert_eq!(session.result(), Some(&p));
    assert_eq!(session.transcript().len(), 1);
    assert_eq!(session.transcript()[0].answer, ["red"]);
    assert!(matches!(
        session.answer_text("blue"),
        Err(SessionError::Finished)
    ));
}

#[test]
fn a_stored_session_continues_where_it_stopped() {
    let (model, parser) = setup();
    let (mut straight, _) =
        Session::start(model.clone(), parser.clone(), "the cup", options()).unwrap();
    let direct = straight.answer_text("blue").unwrap();

    let (first, _) = Session::start(model.clone(), parser.clone(), "the cup", options()).unwrap();
    let json = serde_json::to_string(&first.state()).unwrap();
    drop(first);
    let state: SessionState = serde_json::from_str(&json).unwrap();
    let mut again = Session::restore(model, parser, state).unwrap();
    assert_eq!(again.description(), "the cup");
    assert_eq!(again.answer_text("blue").unwrap(), direct);
    // Finished sessions store and restore too (a GET after the last answer).
    let done: SessionState =
        serde_json::from_str(&serde_json::to_string(&again.state()).unwrap()).unwrap();
    let (model, parser) = setup();
    let back = Session::restore(model, parser, done).unwrap();
    assert!(back.question().is_none());
    assert!(back.result().is_some());
}

#[test]
fn a_stored_session_with_ids_outside_the_schema_is_a_typed_error() {
    let (model, parser) = setup();
    let (first, _) = Session::start(model.clone(), parser.clone(), "the cup", options()).unwrap();
    let mut v = serde_json::to_value(first.state()).unwrap();
    v["progress"]["dialogue"]["evidence"]["items"][0]["feature"]["value"] = serde_json::json!(99);
    let state: SessionState = serde_json::from_value(v).unwrap();
    assert!(matches!(
        Session::restore(model.clone(), parser.clone(), state),
        Err(SessionError::Dialogue(DialogueError::BadState(_)))
    ));
    let mut v = serde_json::to_value(first.state()).unwrap();
    v["progress"]["dialogue"]["asked"] = serde_json::json!([12]);
    let state: SessionState = serde_json::from_value(v).unwrap();
    assert!(Session::restore(model.clone(), parser.clone(), state).is_err());
    // A probability vector that is not one.
    let mut v = serde_json::to_value(first.state()).unwrap();
    v["progress"] =
        serde_json::json!({"status": "done", "result": {"room": {"probabilities": [0.7, 0.7]}}});
    assert!(serde_json::from_value::<SessionState>(v).is_err());
    // Another model's session.
    let mut v = serde_json::to_value(first.state()).unwrap();
    v["model"] = serde_json::json!("transformer");
    let state: SessionState = serde_json::from_value(v).unwrap();
    assert!(matches!(
        Session::restore(model, parser, state),
        Err(SessionError::ModelMismatch { .. })
    ));
}

#[test]
fn descriptions_that_say_nothing_known_are_refused_unless_lenient() {
    let (model, parser) = setup();
    let err = Session::start(model.clone(), parser.clone(), "the zorblax", options())
        .err()
        .expect("nothing known");
    assert!(
        err.to_string()
            .contains("no word of the description is known"),
        "{err}"
    );
    assert!(Session::start(model.clone(), parser.clone(), "  ", options()).is_err());
    let mut lenient = options();
    lenient.lenient = true;
    assert!(Session::start(model, parser, "the zorblax", lenient).is_ok());
}

#[test]
fn stated_places_are_evidence_unless_the_protocol_drops_them() {
    let (model, parser) = setup();
    let (_, step) = Session::start(
        model.clone(),
        parser.clone(),
        "the cup in the office",
        options(),
    )
    .unwrap();
    let Step::Done(p) = step else {
        panic!("the room was said: nothing to ask for it, and the place follows")
    };
    assert!(p.room.stated);
    assert_eq!(p.room.predicted, "office");
    let mut protocol = options();
    protocol.stated_places = StatedPlaces::Drop;
    let (_, step) = Session::start(model, parser, "the cup in the office", protocol).unwrap();
    assert!(
        matches!(step, Step::Ask(_)),
        "dropped: the room is predicted again"
    );
}

#[test]
fn answers_by_value_and_skips() {
    let (model, parser) = setup();
    let s = model.schema().clone();
    let (mut session, _) = Session::start(model, parser, "the cup", options()).unwrap();
    // A feature of another type than the one asked is refused.
    let dirty = s.feature("cleanliness", "dirty").unwrap();
    assert!(matches!(
        session.answer(dirty),
        Err(SessionError::WrongType { .. })
    ));
    // "don't know" drops colour; nothing else helps, so the result comes.
    let Step::Done(p) = session.skip().unwrap() else {
        panic!("no informative question is left")
    };
    assert_eq!(p.questions_asked, 0);
    assert_eq!(session.transcript()[0].answer, Vec::<String>::new());
}

/// Asked its colour, a person says where the mug is: read as a description is, that
/// answers the question; what says neither the colour nor where is still refused.
#[test]
fn an_answer_that_says_where_the_object_is_is_taken() {
    let (model, parser) = setup();
    let (mut session, step) =
        Session::start(model.clone(), parser.clone(), "the mug", options()).unwrap();
    let Step::Ask(q) = step else { panic!() };
    assert_eq!(q.type_name, "colour");
    let Step::Done(p) = session.answer_text("it's in the office").unwrap() else {
        panic!("a stated room ends the room stage, and the room decides the place")
    };
    assert!(p.room.stated);
    assert_eq!(p.room.predicted, "office");
    assert_eq!(p.location.predicted, "shelf");
    assert_eq!(p.questions_asked, 1);
    assert!(session.transcript()[0].answer.is_empty());
    assert_eq!(session.transcript()[0].also, ["room=office"]);
    // The stored form keeps it.
    let state = serde_json::to_string(&session.state()).unwrap();
    assert!(state.contains("room=office"), "{state}");

    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the mug", options()).unwrap();
    assert!(matches!(
        session.answer_text("somewhere, not sure"),
        Err(SessionError::Answer { .. })
    ));
    // No colour and nothing of where it is: a question misheard, asked again.
    assert!(matches!(
        session.answer_text("it's clean"),
        Err(SessionError::Answer { .. })
    ));
    assert!(session.transcript().is_empty());
    assert!(session.transcript().is_empty());
    let Step::Done(p) = session.answer_text("on the counter").unwrap() else {
        panic!()
    };
    assert!(p.location.stated && !p.room.stated);
    assert_eq!(session.transcript()[0].also, ["location=counter"]);

    // With a place, what else the answer says comes with it.
    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the mug", options()).unwrap();
    session.answer_text("it's clean, on the shelf").unwrap();
    assert!(session.transcript()[0].answer.is_empty());
    assert_eq!(
        session.transcript()[0].also,
        ["cleanliness=clean", "location=shelf"]
    );

    // What else an answer to its colour says is evidence too.
    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the mug", options()).unwrap();
    let Step::Done(p) = session.answer_text("red, and it is clean").unwrap() else {
        panic!()
    };
    assert_eq!(session.transcript()[0].answer, ["red"]);
    assert_eq!(session.transcript()[0].also, ["cleanliness=clean"]);
    assert!(p.evidence.contains(&"cleanliness=clean".to_string()));
    // Nothing the description said is taken twice, nor contradicted.
    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the dirty mug", options()).unwrap();
    session.answer_text("blue, it's dirty").unwrap();
    assert!(session.transcript()[0].also.is_empty());
    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the dirty mug", options()).unwrap();
    session.answer_text("blue and clean").unwrap();
    assert!(session.transcript()[0].also.is_empty());

    // Of two rooms, not the office is the kitchen, as in a description.
    let (mut session, _) = Session::start(model, parser, "the mug", options()).unwrap();
    let Step::Done(p) = session.answer_text("not in the office").unwrap() else {
        panic!()
    };
    assert_eq!(
        (p.room.predicted.as_str(), p.room.stated),
        ("kitchen", true)
    );
}

const WITH_REFERENCE: &str = r#"
name = "toy-ref"
[[types]]
name = "class"
question = "What is it?"
queryable = true
values = [{ name = "cup" }, { name = "jar" }]
[[types]]
name = "room"
question = "Which room?"
queryable = false
values = [{ name = "kitchen" }, { name = "office" }]
[[types]]
name = "location"
question = "Where?"
queryable = false
values = [{ name = "counter" }, { name = "shelf" }, { name = "floor" }]
[[types]]
name = "material"
question = "What is it made of?"
queryable = true
values = [{ name = "glass" }, { name = "plastic" }]
[[types]]
name = "reference object"
question = "What is it next to?"
queryable = true
values = [{ name = "cup" }, { name = "jar" }]
"#;

/// A jar decides the room (the kitchen), as `decider` (what the object is, or what it is
/// next to); nothing else is known.
fn jar_decides(s: &Schema, e: &Evidence, query: TypeId, decider: &str) -> Vec<f64> {
    if query == s.room() && has(s, e, decider, "jar") {
        vec![0.95, 0.05]
    } else if query == s.room() {
        vec![0.5, 0.5]
    } else {
        vec![1.0; s.num_values(query)]
    }
}

fn jar_next_to_it(s: &Schema, e: &Evidence, query: TypeId) -> Vec<f64> {
    jar_decides(s, e, query, "reference object")
}

fn jar_it_is(s: &Schema, e: &Evidence, query: TypeId) -> Vec<f64> {
    jar_decides(s, e, query, "class")
}

/// Asked what the cup is next to, an answer that names a thing describes that thing ("the
/// glass jar": the jar is glass, not the cup); one that names none describes the object
/// ("it's plastic, next to the jar").
#[test]
fn an_answer_naming_a_thing_describes_that_thing() {
    let (model, parser) = RuleModel::on(WITH_REFERENCE, "jar-next-to-it", jar_next_to_it);
    // What an answer says the object is not is ruled out, as in a description.
    let (mut session, _) =
        Session::start(model.clone(), parser.clone(), "the cup", options()).unwrap();
    let Step::Done(p) = session.answer_text("the jar, not on the counter").unwrap() else {
        panic!("the jar decides the room")
    };
    assert_eq!(session.transcript()[0].answer, ["jar"]);
    assert_eq!(session.transcript()[0].ruled_out, ["location=counter"]);
    let last = p.location.ranked.last().unwrap();
    assert_eq!((last.value.as_str(), last.probability), ("counter", 0.0));
    for (answer, also) in [
        ("the glass jar", vec![]),
        (
            "it's plastic, next to the jar",
            vec!["material=plastic".to_string()],
        ),
    ] {
        let (mut session, step) =
            Session::start(model.clone(), parser.clone(), "the cup", options()).unwrap();
        let Step::Ask(q) = step else { panic!() };
        assert_eq!(q.type_name, "reference object");
        session.answer_text(answer).unwrap();
        let turn = &session.transcript()[0];
        assert_eq!(turn.answer, ["jar"], "{answer}");
        assert_eq!(turn.also, also, "{answer}");
    }
}

/// Asked what the object is, the thing named is the object: "a glass jar" is glass. What
/// the description rules out is not taken back from an answer.
#[test]
fn asked_what_it_is_the_answer_describes_the_object() {
    let (model, parser) = RuleModel::on(WITH_REFERENCE, "jar-it-is", jar_it_is);
    let lenient = SessionOptions {
        lenient: true,
        ..options()
    };
    let (mut session, step) =
        Session::start(model.clone(), parser.clone(), "the thing", lenient.clone()).unwrap();
    let Step::Ask(q) = step else { panic!() };
    assert_eq!(q.type_name, "class");
    session.answer_text("a glass jar").unwrap();
    assert_eq!(session.transcript()[0].answer, ["jar"]);
    assert_eq!(session.transcript()[0].also, ["material=glass"]);

    let (mut session, _) =
        Session::start(model, parser, "the thing not on the counter", lenient).unwrap();
    session.answer_text("a jar, on the counter").unwrap();
    assert_eq!(session.transcript()[0].answer, ["jar"]);
    assert!(session.transcript()[0].also.is_empty());
}

/// On the shipped schema: a broom beside the object says the garage, and a broom is
/// the likeliest thing beside it; nothing else says anything.
fn broom_next_to_it(s: &Schema, e: &Evidence, query: TypeId) -> Vec<f64> {
    let n = s.num_values(query);
    let one = |name: &str, w: f64| {
        let v = s.value_id(query, name).unwrap().0;
        (0..n).map(|i| if i == v { w } else { 1.0 }).collect()
    };
    if query == s.room() && has(s, e, "reference object", "broom") {
        one("garage", 50.0)
    } else if Some(query) == s.type_id("reference object") {
        one("broom", 1000.0)
    } else {
        vec![1.0; n]
    }
}

/// Asked what the object is next to, a thing no word list names is read as the
/// description parser reads an unknown object (a mop is a broom's WordNet kin), and the
/// turn says how; a word nothing reads is still refused, and the question stays open.
#[test]
fn an_answer_no_word_list_names_backs_off_like_a_description() {
    let schema = include_str!("../../../data/schema.toml");
    let (model, parser) = RuleModel::on(schema, "broom-next-to-it", broom_next_to_it);
    let (mut session, step) = Session::start(model, parser, "the basket", options()).unwrap();
    let Step::Ask(q) = step else {
        panic!("uniform rooms: a question")
    };
    assert_eq!(q.type_name, "reference object");
    assert!(matches!(
        session.answer_text("the blorft"),
        Err(SessionError::Answer { .. })
    ));
    let Step::Done(p) = session.answer_text("the mop").unwrap() else {
        panic!("the broom decides the room")
    };
    assert_eq!(p.room.predicted, "garage");
    let turn = &session.transcript()[0];
    assert_eq!(turn.answer, ["broom"]);
    assert_eq!(
        turn.read_as.as_deref(),
        Some("\"mop\" as broom by WordNet kin")
    );
}
