//! The paper's Algorithm 1 as an explicit state machine: room stage, then location stage.
//!
//! `Dialogue::start` and `Dialogue::answer` each return a [`Step`]: either a question for
//! the person or the final prediction. The CLI, the evaluator's simulated user and the
//! HTTP server all drive this same code.

use crate::clarify::{candidate_types, choose_question, Gain, Policy};
use crate::distribution::Distribution;
use crate::evidence::{Evidence, Origin};
use crate::knowledge::{KnowledgeError, KnowledgeModel};
use crate::schema::{Feature, Schema, TypeId, ValueId};
use rand::rngs::StdRng;
use rand::SeedableRng;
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
    /// The values an answer can take.
    pub values: Vec<String>,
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
    /// All gains computed for this decision, by type name.
    pub gains: Vec<(String, f64)>,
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
    #[serde(skip)]
    pub distribution: Option<Distribution>,
    /// True when the description stated this type, so nothing was predicted.
    pub stated: bool,
    /// Questions asked during this stage.
    pub questions: usize,
}

impl StageResult {
    pub fn distribution(&self) -> Option<&Distribution> {
        self.distribution.as_ref()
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
    #[error("internal dialogue error: {0}")]
    Internal(&'static str),
}

pub struct Dialogue {
    model: Arc<dyn KnowledgeModel>,
    config: DialogueConfig,
    /// Description pairs and answers (never the predicted room).
    evidence: Evidence,
    stage: Stage,
    predicted_room: Option<Feature>,
    room: Option<StageResult>,
    asked: Vec<TypeId>,
    questions_used: usize,
    stage_questions: usize,
    open: Option<(Question, Vec<Gain>)>,
    transcript: Vec<Turn>,
    rng: StdRng,
}

impl Dialogue {
    /// Starts a dialogue about one object and takes its first step.
    pub fn start(
        model: Arc<dyn KnowledgeModel>,
        evidence: Evidence,
        config: DialogueConfig,
    ) -> Result<(Self, Step), DialogueError> {
        if !(0.0..=1.0).contains(&config.threshold) {
            return Err(DialogueError::BadThreshold(config.threshold));
        }
        let rng = StdRng::seed_from_u64(config.seed);
        let mut d = Self {
            model,
            config,
            evidence,
            stage: Stage::Room,
            predicted_room: None,
            room: None,
            asked: Vec::new(),
            questions_used: 0,
            stage_questions: 0,
            open: None,
            transcript: Vec::new(),
            rng,
        };
        let step = d.advance()?;
        Ok((d, step))
    }

    /// The question waiting for an answer, if any.
    pub fn open_question(&self) -> Option<&Question> {
        self.open.as_ref().map(|(q, _)| q)
    }

    pub fn evidence(&self) -> &Evidence {
        &self.evidence
    }

    pub fn schema(&self) -> &Schema {
        self.model.schema()
    }

    /// Answers the open question and takes the next step.
    pub fn answer(&mut self, answer: Answer) -> Result<Step, DialogueError> {
        let (question, gains) = self.open.take().ok_or(DialogueError::NoOpenQuestion)?;
        let schema = self.model.schema();
        let t = question.type_id;
        let mut names = Vec::new();
        if let Answer::Values(values) = &answer {
            for &v in values {
                if v.0 >= schema.num_values(t) {
                    // Put the question back: a bad index must not lose the dialogue state.
                    let type_name = question.type_name.clone();
                    self.open = Some((question, gains));
                    return Err(DialogueError::BadValue {
                        type_name,
                        index: v.0,
                    });
                }
            }
            for &v in values {
                let f = Feature::new(t, v);
                names.push(schema.value_name(f).to_string());
                self.evidence.push(f, Origin::Answer);
            }
        }
        let counts = match &answer {
            Answer::Values(v) => !v.is_empty(),
            Answer::Unknown => self.config.unknown_counts,
        };
        if counts {
            self.questions_used += 1;
            self.stage_questions += 1;
        }
        self.asked.push(t);
        let gains = gains
            .iter()
            .map(|g| (schema.type_name(g.type_id).to_string(), g.gain))
            .collect();
        self.transcript.push(Turn {
            question,
            answer: names,
            gains,
        });
        self.advance()
    }

    fn query(&self) -> TypeId {
        let s = self.model.schema();
        match self.stage {
            Stage::Room => s.room(),
            Stage::Location => s.location(),
        }
    }

    /// The evidence the current stage predicts from.
    fn stage_evidence(&self) -> Evidence {
        let mut e = self.evidence.clone();
        if self.stage == Stage::Location && self.config.iterative {
            if let Some(room) = self.predicted_room {
                e.push(room, Origin::Predicted);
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
                (self.model.distribution(&evidence, query)?, false)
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
                && confidence <= self.config.threshold
                && self.questions_used < self.config.max_questions
            {
                let candidates = candidate_types(schema, &evidence, &self.asked);
                let choice = choose_question(
                    self.config.policy,
                    self.model.as_ref(),
                    &evidence,
                    query,
                    &distribution,
                    &candidates,
                    &mut self.rng,
                )?;
                if let Some(choice) = choice {
                    let ft = schema.feature_type(choice.type_id);
                    let q = Question {
                        type_id: choice.type_id,
                        type_name: ft.name.clone(),
                        text: ft.question.clone(),
                        stage: self.stage,
                        confidence,
                        gain: choice.gain,
                        values: ft.values.iter().map(|v| v.name.clone()).collect(),
                    };
                    self.open = Some((q.clone(), choice.gains));
                    return Ok(Step::Ask(q));
                }
            }
            let result = StageResult {
                stage: self.stage,
                predicted: schema
                    .value_name(Feature::new(query, distribution.argmax()))
                    .to_string(),
                confidence,
                ranked: distribution
                    .ranked()
                    .into_iter()
                    .map(|(v, p)| Ranked {
                        value: schema.value_name(Feature::new(query, v)).to_string(),
                        probability: p,
                    })
                    .collect(),
                distribution: Some(distribution.clone()),
                stated: is_stated,
                questions: self.stage_questions,
            };
            self.stage_questions = 0;
            match self.stage {
                Stage::Room => {
                    self.predicted_room = Some(Feature::new(query, distribution.argmax()));
                    self.room = Some(result);
                    self.stage = Stage::Location;
                }
                Stage::Location => {
                    let room = self
                        .room
                        .clone()
                        .ok_or(DialogueError::Internal("location stage without a room"))?;
                    return Ok(Step::Done(Prediction {
                        room,
                        location: result,
                        transcript: self.transcript.clone(),
                        questions_asked: self.questions_used,
                        evidence: self.stage_evidence().describe(schema),
                    }));
                }
            }
        }
    }
}
