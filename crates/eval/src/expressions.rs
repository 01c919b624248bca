//! The Expression Dataset (Dogan et al. 2024) and the paper's user-experiment protocol.
//!
//! Layout as published: `expression_data/object<N>.txt`, one crowd-sourced description per
//! line, and `object_features_data.obj`, the Object Features Data as a pickle (read by the
//! restricted reader in [`crate::pickle`]). The upstream `process_data.py` filter skips
//! object 19 and drops every expression whose lower-cased text contains a room or place
//! string. Each kept expression is parsed once; then, for each condition, a dialogue runs
//! with a simulated user who answers from the object's features ("none"/"N/A": don't know,
//! which the paper protocol skips without using up a question).

use crate::pickle::{read_object_features, ObjectFeatureTable, PickleError};
use clarifind_core::{
    Answer, AnswerPrior, DialogueConfig, DialogueError, KnowledgeModel, Policy, Question, Schema,
    Step, TypeId, ValueId,
};
use clarifind_parse::Parser;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Object 19 is skipped upstream as noisy.
pub const SKIPPED_OBJECTS: &[u32] = &[19];
/// An expression containing one of these (lower-cased) is dropped upstream.
pub const ROOM_STRINGS: &[&str] = &[
    "living room",
    "bedroom",
    "bathroom",
    "office",
    "dining room",
    "kitchen",
    "garage",
];
pub const PLACE_STRINGS: &[&str] = &[
    "in sink",
    "on wall",
    "on shelf",
    "on countertop",
    "on floor",
    "on coffee table",
    "on kitchen table",
    "on bedside table",
];

const FEATURES_FILE: &str = "object_features_data.obj";
const EXPRESSION_DIR: &str = "expression_data";

/// Whether the upstream filter keeps an expression.
pub fn kept_by_protocol(text: &str) -> bool {
    let lower = text.to_lowercase();
    !ROOM_STRINGS
        .iter()
        .chain(PLACE_STRINGS)
        .any(|s| lower.contains(s))
}

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("Expression Dataset folder {0} does not exist (expected the upstream layout: expression_data/object<N>.txt and object_features_data.obj)")]
    Missing(String),
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Pickle {
        path: String,
        #[source]
        source: PickleError,
    },
    #[error("object {id} has features but no {path}")]
    NoExpressions { id: u32, path: String },
    #[error("feature mapping {path}: {message}")]
    Mapping { path: String, message: String },
}

/// How the Object Features Data's keys and strings map onto the schema (a data file).
#[derive(Debug, Clone, Deserialize)]
pub struct FeatureMapping {
    pub unknown: Vec<String>,
    pub strip_prefixes: Vec<String>,
    pub keys: BTreeMap<String, String>,
    #[serde(default)]
    pub values: BTreeMap<String, BTreeMap<String, String>>,
}

impl FeatureMapping {
    pub fn shipped() -> Self {
        // The shipped file is checked by a unit test; a parse failure here is a build bug.
        toml::from_str(include_str!(
            "../../../data/mappings/expression_dataset.toml"
        ))
        .unwrap_or_else(|e| panic!("data/mappings/expression_dataset.toml is invalid: {e}"))
    }

    pub fn load(path: &Path) -> Result<Self, DatasetError> {
        let text = std::fs::read_to_string(path).map_err(|source| DatasetError::Io {
            path: path.display().to_string(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| DatasetError::Mapping {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}

/// The ground truth of one object, on the schema. `None` = unknown ("none", "N/A").
#[derive(Debug, Clone, Serialize)]
pub struct ObjectTruth {
    pub raw: BTreeMap<String, String>,
    values: Vec<Option<Vec<ValueId>>>,
    /// Values the mapping does not name: read as a description reads them (a typo
    /// corrected: "dinning table"), or, when nothing reads them, left unknown. Each says
    /// which, so a new half of the data is scored and the gaps are listed, not hidden.
    pub notes: Vec<String>,
}

impl ObjectTruth {
    pub fn values(&self, t: TypeId) -> Option<&[ValueId]> {
        self.values.get(t.0).and_then(|v| v.as_deref())
    }

    /// What the simulated user says when asked about `t`.
    pub fn answer(&self, t: TypeId) -> Answer {
        match self.values(t) {
            Some(v) if !v.is_empty() => Answer::Values(v.to_vec()),
            _ => Answer::Unknown,
        }
    }

    /// Builds the truth from an upstream feature dict. A value neither the mapping nor the
    /// schema's words name is read as a description would read it (typos corrected); if
    /// that finds no value of the type either, the feature is unknown (the simulated user
    /// says "don't know", and an unknown room or location is not scored). Both are noted
    /// ([`ObjectTruth::notes`]), with the line to add to the mapping.
    pub fn from_raw(
        id: u32,
        raw: &BTreeMap<String, String>,
        schema: &Schema,
        parser: &Parser,
        mapping: &FeatureMapping,
    ) -> Result<Self, DatasetError> {
        let mut values: Vec<Option<Vec<ValueId>>> = vec![None; schema.types().len()];
        let mut notes = Vec::new();
        for (key, value) in raw {
            let Some(type_name) = mapping.keys.get(key) else {
                continue;
            };
            let t = schema
                .type_id(type_name)
                .ok_or_else(|| DatasetError::Mapping {
                    path: "expression_dataset.toml".into(),
                    message: format!("[keys] {key} -> '{type_name}' is not a schema type"),
                })?;
            let mut found = Vec::new();
            for part in value.split(',') {
                let mut p = part.trim().to_lowercase();
                if mapping.unknown.contains(&p) {
                    continue;
                }
                for prefix in &mapping.strip_prefixes {
                    if let Some(rest) = p.strip_prefix(prefix.as_str()) {
                        p = rest.trim().to_string();
                    }
                }
                let names = match mapping.values.get(type_name).and_then(|m| m.get(&p)) {
                    Some(target) => vec![target.clone()],
                    None => parser.values_named(&p, type_name),
                };
                let mut ids: Vec<ValueId> =
                    names.iter().filter_map(|n| schema.value_id(t, n)).collect();
                if ids.is_empty() {
                    ids = parser
                        .parse_lenient(&p)
                        .features
                        .iter()
                        .filter(|f| f.feature.type_id == t && f.backoff.is_none())
                        .map(|f| f.feature.value)
                        .collect();
                    let fix = format!("add it to [values.\"{type_name}\"] of data/mappings/expression_dataset.toml");
                    if ids.is_empty() {
                        notes.push(format!(
                            "object {id}: {key} '{p}' names no {type_name} of the schema and is taken as unknown; {fix}"
                        ));
                        continue;
                    }
                    let read: Vec<&str> = ids
                        .iter()
                        .map(|&v| schema.value_name(clarifind_core::Feature::new(t, v)))
                        .collect();
                    notes.push(format!(
                        "object {id}: {key} '{p}' read as {} (as a description reads it); {fix} to be sure",
                        read.join(", ")
                    ));
                }
                for v in ids {
                    if !found.contains(&v) {
                        found.push(v);
                    }
                }
            }
            if !found.is_empty() {
                values[t.0] = Some(found);
            }
        }
        Ok(Self {
            raw: raw.clone(),
            values,
            notes,
        })
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Expression {
    pub object: u32,
    /// 1-based line in `object<N>.txt`.
    pub line: usize,
    pub text: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct DatasetObject {
    pub id: u32,
    pub class_name: String,
    pub truth: ObjectTruth,
    pub expressions: Vec<Expression>,
    /// Expressions the upstream filter dropped (they name a room or place), and blank lines.
    pub dropped: Vec<Expression>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ExpressionDataset {
    pub root: PathBuf,
    pub objects: Vec<DatasetObject>,
}

impl ExpressionDataset {
    /// Every object's [`ObjectTruth::notes`]: the feature values the mapping lacks.
    pub fn notes(&self) -> Vec<&str> {
        self.objects
            .iter()
            .flat_map(|o| o.truth.notes.iter().map(String::as_str))
            .collect()
    }

    /// Reads the upstream layout under `root` and applies the upstream filter.
    pub fn load(
        root: &Path,
        schema: &Schema,
        mapping: &FeatureMapping,
    ) -> Result<Self, DatasetError> {
        if !root.is_dir() {
            return Err(DatasetError::Missing(root.display().to_string()));
        }
        let fpath = root.join(FEATURES_FILE);
        let bytes = std::fs::read(&fpath).map_err(|source| DatasetError::Io {
            path: fpath.display().to_string(),
            source,
        })?;
        let table: ObjectFeatureTable =
            read_object_features(&bytes).map_err(|source| DatasetError::Pickle {
                path: fpath.display().to_string(),
                source,
            })?;
        // Ground truth goes through the schema's own words only.
        let parser = Parser::with_sources(schema, clarifind_parse::LexiconSources::SCHEMA);
        let mut objects = Vec::new();
        for (&id, raw) in &table {
            if SKIPPED_OBJECTS.contains(&id) {
                continue;
            }
            let path = root.join(EXPRESSION_DIR).join(format!("object{id}.txt"));
            if !path.exists() {
                return Err(DatasetError::NoExpressions {
                    id,
                    path: path.display().to_string(),
                });
            }
            let text = std::fs::read_to_string(&path).map_err(|source| DatasetError::Io {
                path: path.display().to_string(),
                source,
            })?;
            let truth = ObjectTruth::from_raw(id, raw, schema, &parser, mapping)?;
            let mut expressions = Vec::new();
            let mut dropped = Vec::new();
            for (i, line) in text.lines().enumerate() {
                let e = Expression {
                    object: id,
                    line: i + 1,
                    text: line.trim().to_string(),
                };
                if !e.text.is_empty() && kept_by_protocol(&e.text) {
                    expressions.push(e);
                } else {
                    dropped.push(e);
                }
            }
            objects.push(DatasetObject {
                id,
                class_name: raw.get("class").cloned().unwrap_or_default(),
                truth,
                expressions,
                dropped,
            });
        }
        Ok(Self {
            root: root.to_path_buf(),
            objects,
        })
    }

    pub fn kept(&self) -> usize {
        self.objects.iter().map(|o| o.expressions.len()).sum()
    }

    pub fn object(&self, id: u32) -> Option<&DatasetObject> {
        self.objects.iter().find(|o| o.id == id)
    }
}

/// The paper's simulated user: answers from the Object Features Data.
pub struct SimulatedUser<'a> {
    pub truth: &'a ObjectTruth,
}

impl SimulatedUser<'_> {
    pub fn answer(&self, q: &Question) -> Answer {
        self.truth.answer(q.type_id)
    }
}

/// The inference conditions of the paper's Tables "MTurkResults_embedding" and "MTurkResults".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// No questions, location predicted from the description alone: the paper's base rows
    /// (ablation row 1).
    Base,
    /// No questions, predicted room added before the location stage (ablation row 2).
    Iterative,
    /// Random questions when unsure, iterative (ablation row 3).
    Random,
    /// Informative questions, iterative: `Inf_Clar` (ablation row 4).
    Informative,
    /// Informative questions without iterative prediction (not in the paper).
    InformativeNonIterative,
    /// The model chooses its own questions, iterative: the paper's `Clar` rows (LLMs only).
    ModelChosen,
}

impl Condition {
    pub const ALL: [Condition; 5] = [
        Condition::Base,
        Condition::Iterative,
        Condition::Random,
        Condition::Informative,
        Condition::InformativeNonIterative,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Condition::Base => "base",
            Condition::Iterative => "iterative",
            Condition::Random => "random",
            Condition::Informative => "informative",
            Condition::InformativeNonIterative => "informative-non-iterative",
            Condition::ModelChosen => "model-chosen",
        }
    }

    pub fn iterative(self) -> bool {
        !matches!(self, Condition::Base | Condition::InformativeNonIterative)
    }

    pub fn clarification(self) -> &'static str {
        match self {
            Condition::Base | Condition::Iterative => "none",
            Condition::Random => "random",
            Condition::Informative | Condition::InformativeNonIterative => "informative",
            Condition::ModelChosen => "model-chosen",
        }
    }

    pub fn config(self, options: &ExpressionOptions, threshold: f64) -> DialogueConfig {
        let policy = match self {
            Condition::Base | Condition::Iterative => Policy::None,
            Condition::Random => Policy::Random,
            Condition::Informative | Condition::InformativeNonIterative => Policy::Informative {
                prior: options.answer_prior,
            },
            Condition::ModelChosen => Policy::ModelChosen,
        };
        DialogueConfig {
            threshold,
            max_questions: options.max_questions,
            policy,
            iterative: self.iterative(),
            unknown_counts: false,
            seed: options.seed,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct ExpressionOptions {
    /// Overrides the model's own threshold.
    pub threshold: Option<f64>,
    pub max_questions: usize,
    pub answer_prior: AnswerPrior,
    /// Use room and location words of the description as evidence (the paper drops them).
    pub use_stated_places: bool,
    pub seed: u64,
}

impl Default for ExpressionOptions {
    fn default() -> Self {
        Self {
            threshold: None,
            max_questions: 2,
            answer_prior: AnswerPrior::Uniform,
            use_stated_places: false,
            seed: 0,
        }
    }
}

use clarifind_core::metrics::HitCounter;
pub use clarifind_core::metrics::HitScores;

/// What happened with one expression.
#[derive(Debug, Clone, Serialize)]
pub struct ExpressionOutcome {
    pub object: u32,
    pub line: usize,
    /// Pessimistic rank (1 = first) of the true room / location; `None` when unknown.
    pub room_rank: Option<usize>,
    pub location_rank: Option<usize>,
    pub predicted_room: String,
    pub predicted_location: String,
    /// Confidence of the final room and location predictions.
    pub room_confidence: f64,
    pub location_confidence: f64,
    pub questions: usize,
    /// Question types asked, with the answers ("" = don't know).
    pub asked: Vec<(String, String)>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ObjectScores {
    pub object: u32,
    pub class_name: String,
    pub expressions: usize,
    pub room: HitScores,
    pub location: HitScores,
    pub mean_questions: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ConditionResult {
    pub model: String,
    pub condition: Condition,
    pub threshold: f64,
    pub expressions: usize,
    pub room: HitScores,
    pub location: HitScores,
    pub mean_questions: f64,
    /// Expressions whose object has no true room / location to score against (the
    /// dataset gives none): counted here, in no HIT@k.
    pub unscored: Unscored,
    pub per_object: Vec<ObjectScores>,
    pub outcomes: Vec<ExpressionOutcome>,
}

#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq)]
pub struct Unscored {
    pub room: usize,
    pub location: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Dialogue(#[from] DialogueError),
    #[error(transparent)]
    Session(#[from] clarifind_session::SessionError),
    #[error("the dialogue asked more than {0} questions; the budget is broken")]
    Runaway(usize),
}

/// Runs one dialogue for one expression with the simulated user: the same
/// [`Session`](clarifind_session::Session) a person at `clarifind ask` meets, reading the
/// expression's text, with the protocol's options (lenient parsing, stated places dropped
/// unless `use_stated_places`).
pub fn run_expression(
    model: &Arc<dyn KnowledgeModel>,
    parser: &Arc<Parser>,
    expression: &Expression,
    truth: &ObjectTruth,
    config: DialogueConfig,
    use_stated_places: bool,
) -> Result<ExpressionOutcome, RunError> {
    use clarifind_session::{Session, SessionOptions, StatedPlaces};
    let schema = model.schema();
    let user = SimulatedUser { truth };
    let limit = schema.types().len() + config.max_questions + 1;
    let options = SessionOptions {
        dialogue: config,
        stated_places: if use_stated_places {
            StatedPlaces::Use
        } else {
            StatedPlaces::Drop
        },
        lenient: true,
        ruled_out: Vec::new(),
    };
    let (mut session, mut step) = Session::start(
        Arc::clone(model),
        Arc::clone(parser),
        &expression.text,
        options,
    )?;
    let mut turns = 0;
    let prediction = loop {
        match step {
            Step::Done(p) => break p,
            Step::Ask(q) => {
                turns += 1;
                if turns > limit {
                    return Err(RunError::Runaway(limit));
                }
                step = session.respond(user.answer(&q))?;
            }
        }
    };
    let rank = |r: &clarifind_core::dialogue::StageResult, t| {
        truth
            .values(t)
            .and_then(|v| clarifind_core::metrics::best_rank(r.distribution(), v))
    };
    Ok(ExpressionOutcome {
        object: expression.object,
        line: expression.line,
        room_rank: rank(&prediction.room, schema.room()),
        location_rank: rank(&prediction.location, schema.location()),
        predicted_room: prediction.room.predicted.clone(),
        predicted_location: prediction.location.predicted.clone(),
        room_confidence: prediction.room.confidence,
        location_confidence: prediction.location.confidence,
        questions: prediction.questions_asked,
        asked: prediction
            .transcript
            .iter()
            .map(|t| (t.question.type_name.clone(), t.answer.join(", ")))
            .collect(),
    })
}

/// Evaluates one model under one condition on every kept expression of `dataset`, in
/// dataset order. `progress` is called once per expression.
pub fn evaluate_expressions(
    model: &Arc<dyn KnowledgeModel>,
    dataset: &ExpressionDataset,
    condition: Condition,
    options: &ExpressionOptions,
    parser: &Arc<Parser>,
    progress: &mut dyn FnMut(),
) -> Result<ConditionResult, RunError> {
    // A parser of another schema than the model's is the session's SchemaMismatch.
    let threshold = options
        .threshold
        .unwrap_or_else(|| model.default_threshold());
    let mut outcomes = Vec::with_capacity(dataset.kept());
    let expressions = dataset
        .objects
        .iter()
        .flat_map(|o| o.expressions.iter().map(move |e| (o, e)));
    for (i, (object, e)) in expressions.enumerate() {
        let mut config = condition.config(options, threshold);
        // One seed per expression, so the random condition does not depend on the order.
        config.seed = options.seed.wrapping_add(i as u64);
        outcomes.push(run_expression(
            model,
            parser,
            e,
            &object.truth,
            config,
            options.use_stated_places,
        )?);
        progress();
    }
    // Each expression counts once (unweighted), as in the paper's tables.
    let summarise = |items: &[&ExpressionOutcome]| {
        let mut room = HitCounter::new();
        let mut location = HitCounter::new();
        let mut questions = 0usize;
        for o in items {
            if let Some(r) = o.room_rank {
                room.add_rank(r, o.room_confidence, 1.0);
            }
            if let Some(r) = o.location_rank {
                location.add_rank(r, o.location_confidence, 1.0);
            }
            questions += o.questions;
        }
        (
            room.scores(),
            location.scores(),
            questions as f64 / items.len().max(1) as f64,
        )
    };
    let all: Vec<&ExpressionOutcome> = outcomes.iter().collect();
    let (room, location, mean_questions) = summarise(&all);
    let per_object = dataset
        .objects
        .iter()
        .map(|o| {
            let items: Vec<&ExpressionOutcome> =
                outcomes.iter().filter(|x| x.object == o.id).collect();
            let (room, location, mean_questions) = summarise(&items);
            ObjectScores {
                object: o.id,
                class_name: o.class_name.clone(),
                expressions: items.len(),
                room,
                location,
                mean_questions,
            }
        })
        .collect();
    let unscored = Unscored {
        room: outcomes.iter().filter(|o| o.room_rank.is_none()).count(),
        location: outcomes
            .iter()
            .filter(|o| o.location_rank.is_none())
            .count(),
    };
    Ok(ConditionResult {
        model: model.name(),
        condition,
        threshold,
        expressions: outcomes.len(),
        room,
        location,
        mean_questions,
        unscored,
        per_object,
        outcomes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_drops_room_and_place_strings() {
        assert!(kept_by_protocol("The silver fork"));
        assert!(!kept_by_protocol("Silver fork on the KITCHEN counter"));
        assert!(!kept_by_protocol("the bottle on floor"));
        // "on the floor" is not the upstream string "on floor": kept.
        assert!(kept_by_protocol("the bottle on the floor"));
        assert!(!kept_by_protocol("notebook in the home office room"));
    }

    #[test]
    fn the_shipped_feature_mapping_parses() {
        let m = FeatureMapping::shipped();
        assert_eq!(m.keys["class2"], "reference object");
        assert_eq!(m.keys["purity"], "cleanliness");
        assert_eq!(m.keys["spatial_distribution"], "fullness");
        assert_eq!(m.keys["specific_place"], "location");
    }

    #[test]
    fn truth_maps_lists_unknowns_and_places() {
        let schema = Schema::default_schema();
        let parser = Parser::new(&schema);
        let raw: BTreeMap<String, String> = [
            ("class", "fork"),
            ("color", "black, red"),
            ("specific_place", "on countertop"),
            ("spatial_distribution", "N/A"),
            ("material", "none"),
            ("class2", "cup, knife, sink"),
        ]
        .into_iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
        let t =
            ObjectTruth::from_raw(1, &raw, &schema, &parser, &FeatureMapping::shipped()).unwrap();
        let colour = schema.type_id("colour").unwrap();
        let names: Vec<&str> = t
            .values(colour)
            .unwrap()
            .iter()
            .map(|&v| schema.value_name(clarifind_core::Feature::new(colour, v)))
            .collect();
        assert_eq!(names, ["black", "red"]);
        let loc = schema.location();
        assert_eq!(
            t.values(loc).map(|v| v.len()),
            Some(1),
            "'on countertop' is one location"
        );
        assert_eq!(
            schema.value_name(clarifind_core::Feature::new(loc, t.values(loc).unwrap()[0])),
            "counter"
        );
        let refs = schema.type_id("reference object").unwrap();
        assert_eq!(t.values(refs).unwrap().len(), 3);
        let fullness = schema.type_id("fullness").unwrap();
        assert_eq!(t.answer(fullness), Answer::Unknown);
        assert_eq!(
            t.answer(schema.type_id("material").unwrap()),
            Answer::Unknown
        );
        assert_eq!(t.answer(schema.room()), Answer::Unknown);
    }

    /// A value the mapping does not name is read as a description reads it, or else left
    /// unknown; either way it is noted, never dropped silently, and the object is kept.
    #[test]
    fn an_unmapped_value_is_read_or_unknown_and_noted() {
        let schema = Schema::default_schema();
        let parser = Parser::with_sources(&schema, clarifind_parse::LexiconSources::SCHEMA);
        let raw: BTreeMap<String, String> = [
            ("material".to_string(), "unobtainium".to_string()),
            ("specific_place".to_string(), "on dinning table".to_string()),
            ("color".to_string(), "red".to_string()),
        ]
        .into();
        let t =
            ObjectTruth::from_raw(4, &raw, &schema, &parser, &FeatureMapping::shipped()).unwrap();
        let material = schema.type_id("material").unwrap();
        assert_eq!(t.answer(material), Answer::Unknown);
        let location = schema.location();
        assert_eq!(
            t.values(location),
            Some(&[schema.value_id(location, "kitchen table").unwrap()][..])
        );
        assert_eq!(t.notes.len(), 2, "{:?}", t.notes);
        assert!(t.notes.iter().any(|n| n.contains("'unobtainium'")
            && n.contains("taken as unknown")
            && n.contains("expression_dataset.toml")));
        assert!(t
            .notes
            .iter()
            .any(|n| n.contains("'dinning table' read as kitchen table")));
    }
}
