//! The paper's Algorithm 1 as an explicit state machine: room stage, then location stage.
//!
//! `Dialogue::start` and `Dialogue::answer` each return a [`Step`]: either a question for
//! the person or the final prediction. The CLI, the evaluator's simulated user and the
//! HTTP server all drive this same code.

use crate::clarify::{candidate_types, choose_question, Gain, Policy};
use crate::distribution::Distribution;
use crate::evidence::{label, Evidence, Origin};
use crate::knowledge::{KnowledgeError, KnowledgeModel};
use crate::one_of::OneOfMixture;
use crate::schema::{Feature, Schema, SchemaError, TypeId, ValueId};
use rand::SeedableRng;
// The standard generator (`rand::rngs::StdRng` is this type), named so that a stored
// dialogue can carry its position in the random stream.
use rand_chacha::ChaCha12Rng;

/// The random policy's generator, stored as its seed, stream and position. (rand_chacha's
/// own serde form holds the position as a u128, which JSON values and serde's tagged enums
/// cannot carry.)
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyRng(ChaCha12Rng);

impl PolicyRng {
    pub fn seeded(seed: u64) -> Self {
        Self(ChaCha12Rng::seed_from_u64(seed))
    }
}

#[derive(Serialize, Deserialize)]
struct StoredRng {
    seed: [u8; 32],
    stream: u64,
    /// The 68-bit word position, high and low halves.
    word_pos: [u64; 2],
}

impl Serialize for PolicyRng {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let pos = self.0.get_word_pos();
        StoredRng {
            seed: self.0.get_seed(),
            stream: self.0.get_stream(),
            word_pos: [(pos >> 64) as u64, pos as u64],
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for PolicyRng {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = StoredRng::deserialize(d)?;
        let mut rng = ChaCha12Rng::from_seed(r.seed);
        rng.set_stream(r.stream);
        rng.set_word_pos((u128::from(r.word_pos[0]) << 64) | u128::from(r.word_pos[1]));
        Ok(Self(rng))
    }
}
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DialogueConfig {
    /// Ask when the confidence C = max p is at or below this.
    pub threshold: f64,
    /// Questions per object over both stages together.
    pub max_questions: usize,
    pub policy: Policy,
    /// Add the predicted room to the evidence before the location stage (the paper's
    /// iterative prediction). `false` is the non-iterative ablation.
    pub iterative: bool,
    /// Whether a "don't know" answer uses up one question of the budget. The paper
    /// protocol skips such questions, so the default is `false`.
    pub unknown_counts: bool,
    /// Seed for the random policy.
    pub seed: u64,
}

impl DialogueConfig {
    /// The paper's settings with the given threshold: informative clarification with a
    /// uniform answer prior, at most two questions, iterative prediction.
    pub fn paper(threshold: f64) -> Self {
        Self {
            threshold,
            max_questions: 2,
            policy: Policy::default(),
            iterative: true,
            unknown_counts: false,
            seed: 0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    Room,
    Location,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Question {
    pub type_id: TypeId,
    pub type_name: String,
    /// The open-ended wording from the schema ("What is it made of?").
    pub text: String,
    pub stage: Stage,
    /// The confidence that made the robot ask.
    pub confidence: f64,
    /// Expected information gain of this question, when the policy computed one.
    pub gain: Option<f64>,
    /// The values an answer can take, less those the evidence rules out.
    pub values: Vec<String>,
    /// Of them, the ones the description's kind of thing names ("the toiletries":
    /// deodorant, hair gel, ...; [`Evidence::one_of`]), when the question is of its type:
    /// the answers to offer first. Any value may still be given.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub offered: Vec<String>,
}

/// A person's answer, already mapped onto the question type's values.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Answer {
    Values(Vec<ValueId>),
    /// "I don't know", `none`, `N/A`: adds nothing; the type is not asked again.
    Unknown,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Turn {
    pub question: Question,
    /// The answer's values, empty for "don't know".
    pub answer: Vec<String>,
    /// What else the answer said, taken as evidence, as `type=value`: besides a value of
    /// the asked type ("plastic, next to the sink": `reference object=sink`), or instead
    /// of one ("in the kitchen" to "What is it next to?": `room=kitchen`, with `answer`
    /// empty); see [`Dialogue::answer_with`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    /// What the answer said the object is not, ruled out as a description's negation is
    /// ("dirty, and not in the kitchen": `room=kitchen`); see [`Dialogue::answer_with`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ruled_out: Vec<String>,
    /// How words that no list names were read as the answer's value ("\"fireplace\" as
    /// wood fireplace by word vectors"), so the person sees what was understood.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub read_as: Option<String>,
    /// All gains computed for this decision, by type name.
    pub gains: Vec<(String, f64)>,
}

/// What an answer says besides a value of the asked type ([`Dialogue::answer_with`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Said {
    /// Values of other types, taken as evidence.
    pub also: Vec<Feature>,
    /// Values the object is not, ruled out.
    pub ruled_out: Vec<Feature>,
    /// How the answer's value was read when no word list names it ([`Turn::read_as`]).
    pub read_as: Option<String>,
}

impl Said {
    pub fn is_empty(&self) -> bool {
        self.also.is_empty() && self.ruled_out.is_empty()
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranked {
    pub value: String,
    pub probability: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageResult {
    pub stage: Stage,
    pub predicted: String,
    pub confidence: f64,
    /// All values, most probable first.
    pub ranked: Vec<Ranked>,
    /// The distribution over the type's values in schema order, from which `ranked` and
    /// every score are read.
    #[serde(rename = "probabilities")]
    pub distribution: Distribution,
    /// True when the description stated this type, so nothing was predicted.
    pub stated: bool,
    /// Questions asked during this stage.
    pub questions: usize,
}

impl StageResult {
    pub fn distribution(&self) -> &Distribution {
        &self.distribution
    }

    /// A stored result fits `schema` as the prediction of type `t`: its distribution has
    /// one probability per value of `t`.
    pub fn check(&self, schema: &Schema, t: TypeId) -> Result<(), DialogueError> {
        let n = schema.num_values(t);
        let got = self.distribution.probs().len();
        if got != n {
            return Err(DialogueError::BadState(format!(
                "the {} distribution has {got} values, type '{}' has {n}",
                schema.type_name(t),
                schema.type_name(t)
            )));
        }
        Ok(())
    }
}

impl Prediction {
    /// A stored prediction fits `schema` (see [`StageResult::check`]).
    pub fn check(&self, schema: &Schema) -> Result<(), DialogueError> {
        self.room.check(schema, schema.room())?;
        self.location.check(schema, schema.location())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub room: StageResult,
    pub location: StageResult,
    pub transcript: Vec<Turn>,
    /// Questions that got an answer counted against the budget.
    pub questions_asked: usize,
    /// The final evidence, as `type=value`.
    pub evidence: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Step {
    Ask(Question),
    Done(Prediction),
}

#[derive(Debug, thiserror::Error)]
pub enum DialogueError {
    #[error(transparent)]
    Knowledge(#[from] KnowledgeError),
    #[error("there is no open question to answer")]
    NoOpenQuestion,
    #[error("value index {index} is out of range for type '{type_name}'")]
    BadValue { type_name: String, index: usize },
    #[error("threshold must lie in [0, 1], got {0}")]
    BadThreshold(f64),
    #[error("evidence does not fit the model's schema: {0}")]
    BadEvidence(#[source] SchemaError),
    #[error("stored dialogue does not fit the model's schema: {0}")]
    BadState(String),
    #[error("{type_name} cannot be taken from this answer: it is the asked type, or a room once the room is predicted")]
    NotAlso { type_name: String },
}

/// Where the dialogue is. The location stage carries the room stage's result, so a
/// location stage without a room cannot be written down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)]
pub enum Phase {
    Room,
    Location {
        room: StageResult,
        /// The predicted room, added to the evidence when prediction is iterative.
        predicted_room: Feature,
    },
}

/// A question asked and not yet answered, with the gains that chose it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenQuestion {
    pub question: Question,
    pub gains: Vec<Gain>,
}

/// Everything a dialogue is, except the model: what a session store keeps between two
/// answers. [`Dialogue::restore`] checks it against the model's schema.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DialogueState {
    pub config: DialogueConfig,
    /// Description pairs and answers (never the predicted room).
    pub evidence: Evidence,
    pub phase: Phase,
    pub asked: Vec<TypeId>,
    pub questions_used: usize,
    pub stage_questions: usize,
    pub open: Option<OpenQuestion>,
    pub transcript: Vec<Turn>,
    /// The random policy's generator, at its position in the stream.
    pub rng: PolicyRng,
}

impl DialogueState {
    /// The room decided on, once the location is being found ([`Dialogue::decided_room`]).
    pub fn decided_room(&self) -> Option<&StageResult> {
        match &self.phase {
            Phase::Location { room, .. } => Some(room),
            Phase::Room => None,
        }
    }
}

pub struct Dialogue {
    model: Arc<dyn KnowledgeModel>,
    state: DialogueState,
}

impl Dialogue {
    /// Starts a dialogue about one object and takes its first step. Every evidence pair
    /// must exist in the model's schema.
    pub fn start(
        model: Arc<dyn KnowledgeModel>,
        evidence: Evidence,
        config: DialogueConfig,
    ) -> Result<(Self, Step), DialogueError> {
        if !(0.0..=1.0).contains(&config.threshold) {
            return Err(DialogueError::BadThreshold(config.threshold));
        }
        for f in evidence
            .features()
            .chain(evidence.ruled_out.iter().copied())
            .chain(evidence.one_of.iter().copied())
        {
            model
                .schema()
                .check(f)
                .map_err(DialogueError::BadEvidence)?;
        }
        let rng = PolicyRng::seeded(config.seed);
        let mut d = Self {
            // Evidence that names a kind of thing is read by asking the model about each
            // of its classes, whatever model it is (a wrapped one passes it through).
            model: OneOfMixture::wrap(model),
            state: DialogueState {
                config,
                evidence,
                phase: Phase::Room,
                asked: Vec::new(),
                questions_used: 0,
                stage_questions: 0,
                open: None,
                transcript: Vec::new(),
                rng,
            },
        };
        let step = d.advance()?;
        Ok((d, step))
    }

    /// A dialogue from its stored state (a session store, another replica), checked
    /// against the model's schema: every type and value id, the distributions' lengths,
    /// the threshold. A finished dialogue (no open question) is refused: there is nothing
    /// left to answer.
    pub fn restore(
        model: Arc<dyn KnowledgeModel>,
        state: DialogueState,
    ) -> Result<Self, DialogueError> {
        check_state(model.schema(), &state)?;
        Ok(Self {
            model: OneOfMixture::wrap(model),
            state,
        })
    }

    /// The stored form of this dialogue.
    pub fn state(&self) -> &DialogueState {
        &self.state
    }

    pub fn model(&self) -> &Arc<dyn KnowledgeModel> {
        &self.model
    }

    /// The room the dialogue decided on, once it is locating the object in that room;
    /// `None` while it is still finding the room.
    pub fn decided_room(&self) -> Option<&StageResult> {
        self.state.decided_room()
    }

    /// The question waiting for an answer, if any.
    pub fn open_question(&self) -> Option<&Question> {
        self.state.open.as_ref().map(|o| &o.question)
    }

    pub fn evidence(&self) -> &Evidence {
        &self.state.evidence
    }

    /// The questions and answers so far.
    pub fn transcript(&self) -> &[Turn] {
        &self.state.transcript
    }

    pub fn schema(&self) -> &Schema {
        self.model.schema()
    }

    /// Answers the open question and takes the next step.
    pub fn answer(&mut self, answer: Answer) -> Result<Step, DialogueError> {
        self.answer_with(answer, &Said::default())
    }

    /// Answers the open question with `answer` and with what else the person said
    /// (`said`): values of other types, taken as evidence ([`Turn::also`]), and values
    /// the object is not, ruled out ([`Turn::ruled_out`]). People answer with what they
    /// know: "plastic, and it's next to the sink" (asked its material), "in the kitchen"
    /// or "not in the kitchen" (asked what it is next to). With no value of the asked
    /// type, what else was said stands in for the answer: the question counts and is not
    /// asked again. A value of the asked type among them, or a room once the room is
    /// predicted (it would contradict the room already found), is refused
    /// ([`DialogueError::NotAlso`]); nothing is applied then and the question stays open.
    pub fn answer_with(&mut self, answer: Answer, said: &Said) -> Result<Step, DialogueError> {
        let open = self
            .state
            .open
            .as_ref()
            .ok_or(DialogueError::NoOpenQuestion)?;
        let schema = self.model.schema();
        let t = open.question.type_id;
        if let Answer::Values(values) = &answer {
            if let Some(v) = values.iter().find(|v| v.0 >= schema.num_values(t)) {
                return Err(DialogueError::BadValue {
                    type_name: open.question.type_name.clone(),
                    index: v.0,
                });
            }
        }
        for &f in said.also.iter().chain(&said.ruled_out) {
            schema.check(f).map_err(DialogueError::BadEvidence)?;
            let room_too_late =
                f.type_id == schema.room() && !matches!(self.state.phase, Phase::Room);
            if f.type_id == t || room_too_late {
                return Err(DialogueError::NotAlso {
                    type_name: schema.type_name(f.type_id).to_string(),
                });
            }
        }
        let Some(OpenQuestion { question, gains }) = self.state.open.take() else {
            return Err(DialogueError::NoOpenQuestion);
        };
        let mut names = Vec::new();
        if let Answer::Values(values) = &answer {
            for &v in values {
                let f = Feature::new(t, v);
                names.push(schema.value_name(f).to_string());
                self.state.evidence.push(f, Origin::Answer);
            }
        }
        let also: Vec<String> = said.also.iter().map(|&f| label(schema, f)).collect();
        let ruled_out: Vec<String> = said.ruled_out.iter().map(|&f| label(schema, f)).collect();
        for &f in &said.also {
            self.state.evidence.push(f, Origin::Answer);
        }
        for &f in &said.ruled_out {
            self.state.evidence.rule_out(f);
        }
        let counts = !said.is_empty()
            || match &answer {
                Answer::Values(v) => !v.is_empty(),
                Answer::Unknown => self.state.config.unknown_counts,
            };
        if counts {
            self.state.questions_used += 1;
            self.state.stage_questions += 1;
        }
        self.state.asked.push(t);
        let gains = gains
            .iter()
            .map(|g| (schema.type_name(g.type_id).to_string(), g.gain))
            .collect();
        self.state.transcript.push(Turn {
            question,
            answer: names,
            also,
            ruled_out,
            read_as: said.read_as.clone(),
            gains,
        });
        self.advance()
    }

    fn stage(&self) -> Stage {
        match self.state.phase {
            Phase::Room => Stage::Room,
            Phase::Location { .. } => Stage::Location,
        }
    }

    fn query(&self) -> TypeId {
        let s = self.model.schema();
        match self.state.phase {
            Phase::Room => s.room(),
            Phase::Location { .. } => s.location(),
        }
    }

    /// The evidence the current stage predicts from.
    fn stage_evidence(&self) -> Evidence {
        let mut e = self.state.evidence.clone();
        if let Phase::Location { predicted_room, .. } = &self.state.phase {
            if self.state.config.iterative {
                e.push(*predicted_room, Origin::Predicted);
            }
        }
        e
    }

    fn advance(&mut self) -> Result<Step, DialogueError> {
        loop {
            let query = self.query();
            let evidence = self.stage_evidence();
            let schema = self.model.schema();
            let stated = evidence.values_of(query);
            let (distribution, is_stated) = if stated.is_empty() {
                let d = self.model.distribution(&evidence, query)?;
                (evidence.rule_out_in(query, d), false)
            } else {
                // The person said where it is: that is evidence, not something to predict.
                let mut scores = vec![0.0; schema.num_values(query)];
                for f in &stated {
                    scores[f.value.0] = 1.0;
                }
                let d = Distribution::from_scores(scores).map_err(|source| {
                    KnowledgeError::Distribution {
                        model: self.model.name(),
                        source,
                    }
                })?;
                (d, true)
            };
            let confidence = distribution.confidence();
            if !is_stated
                && confidence <= self.state.config.threshold
                && self.state.questions_used < self.state.config.max_questions
            {
                let candidates = candidate_types(schema, &evidence, &self.state.asked);
                let choice = choose_question(
                    self.state.config.policy,
                    self.model.as_ref(),
                    &evidence,
                    query,
                    &distribution,
                    &candidates,
                    &mut self.state.rng.0,
                )?;
                if let Some(choice) = choice {
                    let ft = schema.feature_type(choice.type_id);
                    let q = Question {
                        type_id: choice.type_id,
                        type_name: ft.name.clone(),
                        text: ft.question.clone(),
                        stage: self.stage(),
                        confidence,
                        gain: choice.gain,
                        // What the person ruled out is no choice to offer them.
                        values: ft
                            .values
                            .iter()
                            .enumerate()
                            .filter(|(v, _)| {
                                !evidence.is_ruled_out(Feature::new(choice.type_id, ValueId(*v)))
                            })
                            .map(|(_, v)| v.name.clone())
                            .collect(),
                        offered: match evidence.open_one_of() {
                            Some((t, values)) if t == choice.type_id => values
                                .into_iter()
                                .map(|f| schema.value_name(f).to_string())
                                .collect(),
                            _ => Vec::new(),
                        },
                    };
                    self.state.open = Some(OpenQuestion {
                        question: q.clone(),
                        gains: choice.gains,
                    });
                    return Ok(Step::Ask(q));
                }
            }
            let argmax = Feature::new(query, distribution.argmax());
            let result = StageResult {
                stage: self.stage(),
                predicted: schema.value_name(argmax).to_string(),
                confidence,
                ranked: distribution
                    .ranked()
                    .into_iter()
                    .map(|(v, p)| Ranked {
                        value: schema.value_name(Feature::new(query, v)).to_string(),
                        probability: p,
                    })
                    .collect(),
                distribution,
                stated: is_stated,
                questions: self.state.stage_questions,
            };
            self.state.stage_questions = 0;
            match std::mem::replace(&mut self.state.phase, Phase::Room) {
                Phase::Room => {
                    self.state.phase = Phase::Location {
                        room: result,
                        predicted_room: argmax,
                    };
                }
                Phase::Location {
                    room,
                    predicted_room,
                } => {
                    self.state.phase = Phase::Location {
                        room: room.clone(),
                        predicted_room,
                    };
                    return Ok(Step::Done(Prediction {
                        room,
                        location: result,
                        transcript: self.state.transcript.clone(),
                        questions_asked: self.state.questions_used,
                        evidence: self.stage_evidence().describe(schema),
                    }));
                }
            }
        }
    }
}

/// Every id in a stored dialogue exists in `schema`, every distribution has the length of
/// its type, and the dialogue waits for an answer.
fn check_state(schema: &Schema, state: &DialogueState) -> Result<(), DialogueError> {
    let bad = |e: SchemaError| DialogueError::BadState(e.to_string());
    if !(0.0..=1.0).contains(&state.config.threshold) {
        return Err(DialogueError::BadThreshold(state.config.threshold));
    }
    for f in state
        .evidence
        .features()
        .chain(state.evidence.ruled_out.iter().copied())
        .chain(state.evidence.one_of.iter().copied())
    {
        schema.check(f).map_err(bad)?;
    }
    for &t in &state.asked {
        schema.check_type(t).map_err(bad)?;
    }
    if let Phase::Location {
        room,
        predicted_room,
    } = &state.phase
    {
        schema.check(*predicted_room).map_err(bad)?;
        if predicted_room.type_id != schema.room() {
            return Err(DialogueError::BadState(
                "the predicted room is not a room".into(),
            ));
        }
        room.check(schema, schema.room())?;
    }
    let Some(open) = &state.open else {
        return Err(DialogueError::BadState(
            "the dialogue has no open question: it is finished".into(),
        ));
    };
    schema.check_type(open.question.type_id).map_err(bad)?;
    for g in &open.gains {
        schema.check_type(g.type_id).map_err(bad)?;
    }
    for turn in &state.transcript {
        schema.check_type(turn.question.type_id).map_err(bad)?;
    }
    Ok(())
}
