//! One dialogue as a person meets it: their description is parsed into evidence, the
//! engine's [`Dialogue`] asks while it is unsure, free-text answers are read onto the asked
//! type's values, and the result is the ranked rooms and places.
//!
//! `clarifind ask` (a terminal), `clarifind eval expressions` (the paper's simulated user)
//! and an HTTP service all drive this one type, so what a person says is read the same way
//! everywhere. A session is a value: [`Session::state`] is plain serde data that a store can
//! keep between two answers, and [`Session::restore`] checks it against the model before
//! anything indexes with its ids.

use clarifind_core::{
    Answer, Dialogue, DialogueConfig, DialogueError, DialogueState, Evidence, Feature,
    KnowledgeModel, Prediction, Question, Said, Stage, Step, TypeId, ValueId,
};
use clarifind_parse::{parse_answer, AnswerError, Found, ParseError, Parsed, Parser};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// What the description's own room and location words do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StatedPlaces {
    /// They are evidence: "the fork in the kitchen" has said the room.
    #[default]
    Use,
    /// They are dropped, as in the paper's protocol, which scores the prediction of places
    /// the person did not say.
    Drop,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionOptions {
    pub dialogue: DialogueConfig,
    #[serde(default)]
    pub stated_places: StatedPlaces,
    /// Run even when no word of the description is known (the evaluation scores every
    /// expression). Otherwise such a description is an error the person can fix by
    /// rephrasing.
    #[serde(default)]
    pub lenient: bool,
    /// What the caller knows the object is not, besides what the description says: the
    /// rooms a robot has already searched, say. They are ruled out the way a negation in
    /// the description is ("not in the kitchen"), with no value read for what is left.
    #[serde(default)]
    pub ruled_out: Vec<Feature>,
}

/// The [`Understood::backoff`] of what the caller, not the description, ruled out.
pub const GIVEN_BY_CALLER: &str = "given by the caller";

impl SessionOptions {
    pub fn new(dialogue: DialogueConfig) -> Self {
        Self {
            dialogue,
            stated_places: StatedPlaces::Use,
            lenient: false,
            ruled_out: Vec::new(),
        }
    }
}

/// One feature read from the description, with the words it came from and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Understood {
    #[serde(rename = "type")]
    pub type_name: String,
    pub value: String,
    /// The words as written.
    pub text: String,
    /// Matched after correcting a typo.
    pub corrected: bool,
    /// Read through a back-off ("WordNet kin", "word vectors" or "head noun") because no
    /// word list names it as a class; or "compound modifier": a reference object read from
    /// a compound the schema lacks ("dish soap"), with the whole compound as `text`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backoff: Option<String>,
    /// For a kind of thing named instead of a thing ("the toiletries", backoff
    /// [`clarifind_parse::ANY_OF_CONCEPTNET_KIND`]): the values it may be, every one; `value` then
    /// says them in short ("any of deodorant, hair gel, ...").
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub one_of: Vec<String>,
    /// The thing itself when `value` is what it serves (backoff
    /// [`clarifind_parse::ACCESSORY_OF`]: "the toothbrush charger" is a battery charger,
    /// looked for where the toothbrush is): what to look for once there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
}

/// At most this many of a kind's classes are named in [`Understood::value`]; the rest are
/// counted ("and 4 more") and all are in [`Understood::one_of`].
const KIND_NAMED: usize = 6;

impl Understood {
    /// A kind read from the description: the object is one of its classes.
    fn of_kind(kind: &clarifind_parse::FoundKind, schema: &clarifind_core::Schema) -> Self {
        let one_of: Vec<String> = kind
            .values
            .iter()
            .map(|&f| schema.value_name(f).to_string())
            .collect();
        let mut value = format!(
            "any of {}",
            one_of[..one_of.len().min(KIND_NAMED)].join(", ")
        );
        if one_of.len() > KIND_NAMED {
            value.push_str(&format!(" and {} more", one_of.len() - KIND_NAMED));
        }
        Self {
            type_name: kind
                .values
                .first()
                .map(|f| schema.type_name(f.type_id).to_string())
                .unwrap_or_default(),
            value,
            text: kind.text.clone(),
            corrected: false,
            backoff: Some(kind.backoff.to_string()),
            one_of,
            object: None,
        }
    }
}

/// Where a session is: waiting for an answer, or finished with its result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)]
pub enum Status {
    Asking { dialogue: DialogueState },
    Done { result: Prediction },
}

/// A session as stored: the person's words, what was read from them, and the dialogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionState {
    pub description: String,
    /// The model's name and schema signature: a state is restored only with the model it
    /// was started with.
    pub model: String,
    pub schema: String,
    pub threshold: f64,
    pub understood: Vec<Understood>,
    /// Content words that matched nothing in the schema.
    pub not_understood: Vec<String>,
    /// Words recognised but not used, and why.
    pub not_used: Vec<String>,
    /// What the description ("not in the kitchen") or the caller says the object is not:
    /// ruled out of the predictions, not used as evidence.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ruled_out: Vec<Understood>,
    /// Not flattened into the state: the random policy's generator position is a u128,
    /// which serde's flattening cannot carry.
    pub progress: Status,
}

#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("cannot use the description \"{text}\": {source}")]
    Description {
        text: String,
        #[source]
        source: ParseError,
    },
    /// An answer that fits no value of the asked type; the question stays open.
    #[error("{source}")]
    Answer {
        #[source]
        source: AnswerError,
        /// The values the open question accepts.
        accepted: Vec<String>,
    },
    #[error("type '{got}' answers no open question (the question is about {asked})")]
    WrongType { got: String, asked: String },
    #[error("the session is finished: there is no question to answer")]
    Finished,
    #[error(
        "the model '{model}' uses schema '{model_schema}', the description parser '{parser_schema}'"
    )]
    SchemaMismatch {
        model: String,
        model_schema: String,
        parser_schema: String,
    },
    #[error("the stored session was started with model '{stored}', not '{given}'")]
    ModelMismatch { stored: String, given: String },
    #[error(transparent)]
    Dialogue(#[from] DialogueError),
}

/// One dialogue about one object.
pub struct Session {
    parser: Arc<Parser>,
    model: Arc<dyn KnowledgeModel>,
    description: String,
    threshold: f64,
    understood: Vec<Understood>,
    not_understood: Vec<String>,
    not_used: Vec<String>,
    ruled_out: Vec<Understood>,
    progress: Progress,
}

// The dialogue is the live case; boxing it would only move the allocation.
#[allow(clippy::large_enum_variant)]
enum Progress {
    Asking(Dialogue),
    Done(Prediction),
}

impl Session {
    /// Reads `text` and takes the first step: a question, or the result when the model is
    /// sure enough (or may not ask).
    pub fn start(
        model: Arc<dyn KnowledgeModel>,
        parser: Arc<Parser>,
        text: &str,
        options: SessionOptions,
    ) -> Result<(Self, Step), SessionError> {
        let (schema, parser_schema) = (model.schema(), parser.schema());
        if schema.signature() != parser_schema.signature() {
            return Err(SessionError::SchemaMismatch {
                model: model.name(),
                model_schema: schema.name().to_string(),
                parser_schema: parser_schema.name().to_string(),
            });
        }
        let parsed = if options.lenient {
            parser.parse_lenient(text)
        } else {
            parser
                .parse(text)
                .map_err(|source| SessionError::Description {
                    text: text.trim().to_string(),
                    source,
                })?
        };
        let mut evidence = parsed.evidence(text);
        if options.stated_places == StatedPlaces::Drop {
            evidence = evidence.without_types(&[schema.room(), schema.location()]);
        }
        let threshold = options.dialogue.threshold;
        let mut understood = understood(&parsed.features, &parser);
        if let Some(kind) = &parsed.kind {
            understood.insert(0, Understood::of_kind(kind, parser.schema()));
        }
        let mut ruled_out = understood_of(&parsed.ruled_out, &parser, &evidence);
        // Dialogue::start checks every id, the ruled-out ones too, before any is used.
        for &f in &options.ruled_out {
            if schema.check(f).is_err() {
                evidence.rule_out(f);
            } else if !evidence.is_ruled_out(f) {
                evidence.rule_out(f);
                let value = schema.value_name(f).to_string();
                ruled_out.push(Understood {
                    type_name: schema.type_name(f.type_id).to_string(),
                    text: value.clone(),
                    value,
                    corrected: false,
                    backoff: Some(GIVEN_BY_CALLER.to_string()),
                    one_of: Vec::new(),
                    object: None,
                });
            }
        }
        let (dialogue, step) = Dialogue::start(Arc::clone(&model), evidence, options.dialogue)?;
        let mut session = Self {
            description: text.to_string(),
            threshold,
            understood,
            not_understood: parsed.unrecognized,
            not_used: parsed.ignored,
            ruled_out,
            parser,
            model,
            progress: Progress::Asking(dialogue),
        };
        session.settle(&step);
        Ok((session, step))
    }

    /// A session from its stored state, with the model and parser it was started with.
    /// Every id in the state is checked against the model's schema.
    pub fn restore(
        model: Arc<dyn KnowledgeModel>,
        parser: Arc<Parser>,
        state: SessionState,
    ) -> Result<Self, SessionError> {
        if state.model != model.name() || state.schema != model.schema().signature() {
            return Err(SessionError::ModelMismatch {
                stored: state.model,
                given: model.name(),
            });
        }
        if model.schema().signature() != parser.schema().signature() {
            return Err(SessionError::SchemaMismatch {
                model: model.name(),
                model_schema: model.schema().name().to_string(),
                parser_schema: parser.schema().name().to_string(),
            });
        }
        let progress = match state.progress {
            Status::Asking { dialogue } => {
                Progress::Asking(Dialogue::restore(Arc::clone(&model), dialogue)?)
            }
            Status::Done { result } => {
                result.check(model.schema())?;
                Progress::Done(result)
            }
        };
        Ok(Self {
            parser,
            model,
            description: state.description,
            threshold: state.threshold,
            understood: state.understood,
            not_understood: state.not_understood,
            not_used: state.not_used,
            ruled_out: state.ruled_out,
            progress,
        })
    }

    /// The stored form of this session.
    pub fn state(&self) -> SessionState {
        SessionState {
            description: self.description.clone(),
            model: self.model.name(),
            schema: self.model.schema().signature(),
            threshold: self.threshold,
            understood: self.understood.clone(),
            not_understood: self.not_understood.clone(),
            not_used: self.not_used.clone(),
            ruled_out: self.ruled_out.clone(),
            progress: match &self.progress {
                Progress::Asking(d) => Status::Asking {
                    dialogue: d.state().clone(),
                },
                Progress::Done(p) => Status::Done { result: p.clone() },
            },
        }
    }

    /// The room decided on while the location is still being asked about; `None` before
    /// that and once the session is finished (the result holds both then).
    pub fn decided_room(&self) -> Option<&clarifind_core::dialogue::StageResult> {
        match &self.progress {
            Progress::Asking(d) => d.decided_room(),
            Progress::Done(_) => None,
        }
    }

    /// The question waiting for an answer; `None` once the session is finished.
    pub fn question(&self) -> Option<&Question> {
        match &self.progress {
            Progress::Asking(d) => d.open_question(),
            Progress::Done(_) => None,
        }
    }

    /// Answers the open question in the person's words ("it's dirty", "black and red",
    /// "don't know"). What else the answer says, read as a description is, is evidence
    /// too ([`Dialogue::answer_with`]; the turn's `also` lists it): where the object is
    /// ("in the kitchen", "on the counter"), and besides a value its other attributes and
    /// what it is next to ("plastic, next to the sink"). Asked what it is next to, an
    /// answer that names a thing describes that thing ("the glass jar"), so only where
    /// the object is is taken from it. What the answer says the object is not is ruled
    /// out, as a description's negation is (the turn's `ruled_out`: "dirty, not in the
    /// kitchen"). An answer with no value of the asked type but one that says where the
    /// object is, or is not, stands in for it ("in the kitchen" to "What is it next
    /// to?"), with the rest of what it says; any other answer that fits no value
    /// ("purple" to "Is it clean or dirty?") is an error that lists the accepted values,
    /// and the question stays open. Nothing the description already says is taken twice,
    /// and no value contradicts what it gave (a second value of a type with one value per
    /// object, a value it rules out, or a value it states ruled out).
    ///
    /// [`Dialogue::answer_with`]: clarifind_core::Dialogue::answer_with
    pub fn answer_text(&mut self, text: &str) -> Result<Step, SessionError> {
        let q = self.question().ok_or(SessionError::Finished)?;
        let (t, stage, accepted) = (q.type_id, q.stage, q.values.clone());
        let parsed = parse_answer(self.model.schema(), self.parser.lexicon(), t, text);
        // The answer read as a description, for what else it says and for a back-off.
        let described = self.parser.parse_lenient(text);
        let mut said = self.also_said(&described, t, stage);
        // A thing no word list names ("the fireplace" to "What is it next to?") is read
        // as the description parser reads an unknown object: by its WordNet kin, else
        // its word vector's nearest class.
        let parsed = match parsed {
            Err(e @ AnswerError::NoValue { .. }) => match self.backed_off_answer(t, &described) {
                Some((v, read_as)) => {
                    said.read_as = Some(read_as);
                    Ok(Answer::Values(vec![v]))
                }
                None => Err(e),
            },
            other => other,
        };
        let refused = |source| SessionError::Answer { source, accepted };
        // With no value of the asked type, where the object is (or is not) stands in for
        // one, and then the rest of what was said is taken with it ("dirty, and not in the
        // kitchen"); without a place, a bare "purple" to "Is it clean or dirty?" is more
        // likely a question misheard than a colour volunteered, and is asked again.
        let (answer, said) = match parsed {
            Ok(answer) => (answer, said),
            Err(source) => {
                let schema = self.model.schema();
                let place =
                    |f: &Feature| f.type_id == schema.room() || f.type_id == schema.location();
                if !said.also.iter().chain(&said.ruled_out).any(place) {
                    return Err(refused(source));
                }
                (Answer::Values(Vec::new()), said)
            }
        };
        let Progress::Asking(d) = &mut self.progress else {
            return Err(SessionError::Finished);
        };
        let step = d.answer_with(answer, &said)?;
        self.settle(&step);
        Ok(step)
    }

    /// The parser that reads the answers.
    pub fn parser(&self) -> &Arc<Parser> {
        &self.parser
    }

    /// Reads the answers from here on with `parser` (the same parser with its word
    /// vectors loaded, say, once an answer needs them); one of another schema is refused.
    pub fn set_parser(&mut self, parser: Arc<Parser>) -> Result<(), SessionError> {
        let (schema, given) = (self.model.schema(), parser.schema());
        if schema.signature() != given.signature() {
            return Err(SessionError::SchemaMismatch {
                model: self.model.name(),
                model_schema: schema.name().to_string(),
                parser_schema: given.name().to_string(),
            });
        }
        self.parser = parser;
        Ok(())
    }

    /// The value of the asked class or reference-object type that the answer, read as a
    /// description (`parsed`), names through a back-off of the description parser, with
    /// how it was read; none for any other type, or when the parser reads no thing.
    fn backed_off_answer(&self, asked: TypeId, parsed: &Parsed) -> Option<(ValueId, String)> {
        let schema = self.model.schema();
        let class = schema.type_id("class")?;
        if Some(asked) != schema.type_id("reference object") && asked != class {
            return None;
        }
        let found = parsed.features.iter().find(|f| {
            f.backoff.is_some() && (f.feature.type_id == class || f.feature.type_id == asked)
        })?;
        let name = schema.value_name(found.feature);
        let value = schema.value_id(asked, name)?;
        let how = found.backoff.unwrap_or_default();
        Some((value, format!("\"{}\" as {name} by {how}", found.text)))
    }

    /// What an answer read as a description (`parsed`) adds to an answer to a question
    /// about type `asked` (in `stage`) besides its value: see [`Session::answer_text`].
    fn also_said(&self, parsed: &Parsed, asked: TypeId, stage: Stage) -> Said {
        let schema = self.model.schema();
        let (class, reference) = (schema.type_id("class"), schema.type_id("reference object"));
        let Progress::Asking(d) = &self.progress else {
            return Said::default();
        };
        let evidence = d.evidence();
        // Asked what the object is next to, "the glass jar": the glass is the jar's; "it's
        // plastic, next to the sink": the plastic is the object's. Asked what the object
        // is, the thing named is the object, and so are its attributes.
        let describes_another = Some(asked) == reference
            && parsed
                .features
                .iter()
                .any(|f| Some(f.feature.type_id) == class);
        let taken = |t: TypeId| {
            let place = t == schema.location() || (t == schema.room() && stage == Stage::Room);
            t != asked
                && (place || (!describes_another && Some(t) != class && !schema.is_target(t)))
        };
        let stated = |f: Feature| evidence.features().any(|g| g == f);
        let mut said = Said::default();
        for f in parsed.features.iter().map(|f| f.feature) {
            let known = stated(f)
                || evidence.is_ruled_out(f)
                || (!schema.feature_type(f.type_id).multi_valued && evidence.has_type(f.type_id));
            if taken(f.type_id) && !known && !said.also.contains(&f) {
                said.also.push(f);
            }
        }
        for f in parsed.ruled_out.iter().map(|f| f.feature) {
            if taken(f.type_id)
                && !stated(f)
                && !evidence.is_ruled_out(f)
                && !said.ruled_out.contains(&f)
            {
                said.ruled_out.push(f);
            }
        }
        said
    }

    /// Answers the open question with one value of its type.
    pub fn answer(&mut self, feature: Feature) -> Result<Step, SessionError> {
        self.answer_values(feature.type_id, vec![feature.value])
    }

    /// Answers the open question of type `t` with several values ("black and red").
    pub fn answer_values(&mut self, t: TypeId, values: Vec<ValueId>) -> Result<Step, SessionError> {
        let q = self.question().ok_or(SessionError::Finished)?;
        if q.type_id != t {
            let schema = self.model.schema();
            let got = schema
                .check_type(t)
                .map(|t| schema.type_name(t).to_string())
                .unwrap_or_else(|_| format!("#{}", t.0));
            return Err(SessionError::WrongType {
                got,
                asked: q.type_name.clone(),
            });
        }
        self.respond(Answer::Values(values))
    }

    /// "I don't know": the question is dropped, the type not asked again.
    pub fn skip(&mut self) -> Result<Step, SessionError> {
        self.respond(Answer::Unknown)
    }

    /// Answers with an engine [`Answer`] (the simulated user's).
    pub fn respond(&mut self, answer: Answer) -> Result<Step, SessionError> {
        let Progress::Asking(d) = &mut self.progress else {
            return Err(SessionError::Finished);
        };
        let step = d.answer(answer)?;
        self.settle(&step);
        Ok(step)
    }

    fn settle(&mut self, step: &Step) {
        if let Step::Done(p) = step {
            self.progress = Progress::Done(p.clone());
        }
    }

    /// The result, once the session is finished.
    pub fn result(&self) -> Option<&Prediction> {
        match &self.progress {
            Progress::Done(p) => Some(p),
            Progress::Asking(_) => None,
        }
    }

    /// The questions and answers so far.
    pub fn transcript(&self) -> &[clarifind_core::dialogue::Turn] {
        match &self.progress {
            Progress::Asking(d) => d.transcript(),
            Progress::Done(p) => &p.transcript,
        }
    }

    pub fn description(&self) -> &str {
        &self.description
    }
    pub fn threshold(&self) -> f64 {
        self.threshold
    }
    pub fn understood(&self) -> &[Understood] {
        &self.understood
    }
    pub fn not_understood(&self) -> &[String] {
        &self.not_understood
    }
    pub fn not_used(&self) -> &[String] {
        &self.not_used
    }
    /// What the description or the caller ruled out and the dialogue keeps out of its
    /// predictions (a room or location the description rules out and the paper protocol
    /// drops with the stated ones is not listed).
    pub fn ruled_out(&self) -> &[Understood] {
        &self.ruled_out
    }
    pub fn model(&self) -> &Arc<dyn KnowledgeModel> {
        &self.model
    }
}

/// The ruled-out features the evidence kept.
fn understood_of(found: &[Found], parser: &Parser, evidence: &Evidence) -> Vec<Understood> {
    let kept: Vec<Found> = found
        .iter()
        .filter(|f| evidence.is_ruled_out(f.feature))
        .cloned()
        .collect();
    understood(&kept, parser)
}

fn understood(found: &[Found], parser: &Parser) -> Vec<Understood> {
    let schema = parser.schema();
    found
        .iter()
        .map(|f| Understood {
            type_name: schema.type_name(f.feature.type_id).to_string(),
            value: schema.value_name(f.feature).to_string(),
            text: f.text.clone(),
            corrected: f.corrected,
            backoff: f.backoff.map(str::to_string),
            one_of: Vec::new(),
            object: f.object.map(|o| schema.value_name(o).to_string()),
        })
        .collect()
}
