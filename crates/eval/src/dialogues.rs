//! Dialogues on a corpus split: the paper's user experiment played on held-out corpus
//! instances instead of the Expression Dataset's 349 descriptions.
//!
//! Each scored instance of the split with a room and a class is an object a person asks
//! for by its class alone ("the mug"), the sparsest description people give. The
//! simulated user answers every question from the instance's own features, "don't know"
//! for a type it does not state (which, as in the paper's protocol, uses up no question).
//! Three runs per model, as the expression tables' `base`, random and `Inf_Clar` rows: no
//! question and the location from the class alone, then random or informative questions
//! below the model's θ with the predicted room added before the location. Room and
//! location HIT@k are weighted by instance weight, as `eval corpus` weighs them.
//!
//! Why: the development half is 10 objects, and its room HIT@1 after questions moves by
//! whole objects (35–40 expressions each); the validation split has thousands of objects
//! never trained on, so it can tell two models' dialogues apart where the half cannot, and
//! without looking at the evaluation data. Most answers it gives are what a thing is next
//! to (the sources state reference objects far more often than colours or materials), so
//! it measures above all how a model uses that answer.

use crate::expressions::RunError;
use crate::scored;
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::dialogue::{Answer, Dialogue, DialogueConfig, Step};
use clarifind_core::metrics::{best_rank, HitCounter, HitScores};
use clarifind_core::{AnswerPrior, Evidence, KnowledgeModel, Origin, Policy, TypeId, ValueId};
use serde::Serialize;
use std::sync::Arc;

/// One run's scores over the split.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DialogueScores {
    pub room: HitScores,
    pub location: HitScores,
    /// Weighted mean of the questions asked per dialogue.
    pub mean_questions: f64,
}

/// The three runs on one set of dialogues.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Runs {
    /// Dialogues played.
    pub dialogues: usize,
    /// From the class alone, no question (the `base` condition).
    pub class_alone: DialogueScores,
    /// Random questions below θ, at most `max_questions`, iterative (the paper's ablation
    /// row 3); seeded by the dialogue's position, so the same command gives the same run.
    pub random: DialogueScores,
    /// Informative questions below θ, at most `max_questions`, iterative (`Inf_Clar`).
    pub informative: DialogueScores,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DialogueEval {
    pub model: String,
    pub split: String,
    pub threshold: f64,
    /// Every scored instance with a room and a class.
    pub all: Runs,
    /// Those of them that state some type a question could ask about (not the class, the
    /// room or the location): where a question can be answered at all.
    pub answerable: Runs,
    /// The answerable dialogues of each source, by source name: where the questions help.
    pub answerable_by_source: std::collections::BTreeMap<String, Runs>,
}

#[derive(Debug, Clone, Copy)]
pub struct DialogueOptions {
    /// Overrides the model's own θ.
    pub threshold: Option<f64>,
    pub max_questions: usize,
    pub answer_prior: AnswerPrior,
}

impl Default for DialogueOptions {
    fn default() -> Self {
        Self {
            threshold: None,
            max_questions: 2,
            answer_prior: AnswerPrior::Uniform,
        }
    }
}

/// The instance's values of `t`, as the simulated user gives them.
fn answer_from(inst: &Instance, t: TypeId) -> Answer {
    let values: Vec<ValueId> = inst
        .features
        .iter()
        .filter(|f| f.type_id == t)
        .map(|f| f.value)
        .collect();
    if values.is_empty() {
        Answer::Unknown
    } else {
        Answer::Values(values)
    }
}

struct Played {
    room_rank: Option<usize>,
    room_confidence: f64,
    location_rank: Option<usize>,
    location_confidence: f64,
    questions: usize,
}

fn play(
    model: &Arc<dyn KnowledgeModel>,
    inst: &Instance,
    class: TypeId,
    config: DialogueConfig,
) -> Result<Played, RunError> {
    let schema = model.schema();
    let mut evidence = Evidence::new();
    for f in inst.features.iter().filter(|f| f.type_id == class) {
        evidence.push(*f, Origin::Description);
    }
    // Every type can be asked at most once, so a dialogue has at most that many turns.
    let limit = schema.types().len() + 1;
    let (mut dialogue, mut step) = Dialogue::start(Arc::clone(model), evidence, config)?;
    let mut turns = 0;
    let prediction = loop {
        match step {
            Step::Done(p) => break p,
            Step::Ask(q) => {
                turns += 1;
                if turns > limit {
                    return Err(RunError::Runaway(limit));
                }
                step = dialogue.answer(answer_from(inst, q.type_id))?;
            }
        }
    };
    let rank = |d: &clarifind_core::Distribution, t: TypeId| {
        let truths = crate::truths(inst, t);
        best_rank(d, &truths)
    };
    Ok(Played {
        room_rank: rank(prediction.room.distribution(), schema.room()),
        room_confidence: prediction.room.confidence,
        location_rank: rank(prediction.location.distribution(), schema.location()),
        location_confidence: prediction.location.confidence,
        questions: prediction.questions_asked,
    })
}

/// The instances [`evaluate_dialogues`] plays: the scored instances of `split` with a room
/// and a class (none when the schema has no class type).
pub fn dialogue_instances<'a>(
    instances: &'a [Instance],
    split: Split,
    schema: &clarifind_core::Schema,
) -> Vec<&'a Instance> {
    let Some(class) = schema.type_id("class") else {
        return Vec::new();
    };
    let has = |i: &Instance, t: TypeId| i.features.iter().any(|f| f.type_id == t);
    instances
        .iter()
        .filter(|i| scored(i, split) && has(i, schema.room()) && has(i, class))
        .collect()
}

/// Plays the three runs on every scored instance of `split` that has a room and a class, in
/// corpus order. `progress` is called once per instance.
pub fn evaluate_dialogues(
    model: &Arc<dyn KnowledgeModel>,
    instances: &[Instance],
    split: Split,
    options: &DialogueOptions,
    progress: &mut dyn FnMut(),
) -> Result<DialogueEval, RunError> {
    let schema = model.schema();
    let threshold = options
        .threshold
        .unwrap_or_else(|| model.default_threshold());
    let (room, location) = (schema.room(), schema.location());
    let chosen = dialogue_instances(instances, split, schema);
    let class = schema.type_id("class").unwrap_or(room);
    let is_answerable = |i: &Instance| {
        i.features
            .iter()
            .any(|f| ![class, room, location].contains(&f.type_id))
    };
    let runs = [
        DialogueConfig {
            threshold,
            max_questions: 0,
            policy: Policy::None,
            iterative: false,
            unknown_counts: false,
            seed: 0,
        },
        DialogueConfig {
            threshold,
            max_questions: options.max_questions,
            policy: Policy::Random,
            iterative: true,
            unknown_counts: false,
            seed: 0,
        },
        DialogueConfig {
            threshold,
            max_questions: options.max_questions,
            policy: Policy::Informative {
                prior: options.answer_prior,
            },
            iterative: true,
            unknown_counts: false,
            seed: 0,
        },
    ];
    // [set][run]: set 0 every dialogue, set 1 the answerable ones; by source, the
    // answerable ones of each.
    let mut tallies: [[Tally; 3]; 2] = Default::default();
    let mut by_source: std::collections::BTreeMap<String, [Tally; 3]> = Default::default();
    for (i, inst) in chosen.iter().enumerate() {
        let answerable = is_answerable(inst);
        for (run, config) in runs.iter().enumerate() {
            let mut config = config.clone();
            config.seed = i as u64;
            let played = play(model, inst, class, config)?;
            tallies[0][run].add(&played, inst.weight);
            if answerable {
                tallies[1][run].add(&played, inst.weight);
                by_source.entry(inst.source.clone()).or_default()[run].add(&played, inst.weight);
            }
        }
        progress();
    }
    let [all, answerable] = tallies.map(Tally::runs);
    Ok(DialogueEval {
        model: model.name(),
        split: split.name().to_string(),
        threshold,
        all,
        answerable,
        answerable_by_source: by_source
            .into_iter()
            .map(|(source, t)| (source, Tally::runs(t)))
            .collect(),
    })
}

#[derive(Default)]
struct Tally {
    room: HitCounter,
    location: HitCounter,
    questions: f64,
    weight: f64,
    dialogues: usize,
}

impl Tally {
    fn add(&mut self, played: &Played, weight: f64) {
        if let Some(rank) = played.room_rank {
            self.room.add_rank(rank, played.room_confidence, weight);
        }
        if let Some(rank) = played.location_rank {
            self.location
                .add_rank(rank, played.location_confidence, weight);
        }
        self.questions += played.questions as f64 * weight;
        self.weight += weight;
        self.dialogues += 1;
    }

    /// The class-alone, random and informative tallies of one set of dialogues.
    fn runs([class_alone, random, informative]: [Tally; 3]) -> Runs {
        Runs {
            dialogues: class_alone.dialogues,
            class_alone: class_alone.scores(),
            random: random.scores(),
            informative: informative.scores(),
        }
    }

    fn scores(&self) -> DialogueScores {
        DialogueScores {
            room: self.room.scores(),
            location: self.location.scores(),
            mean_questions: if self.weight > 0.0 {
                self.questions / self.weight
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::inst;
    use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
    use clarifind_core::Schema;

    /// Cups are kitchen things, but the one by a toothbrush is in the bathroom. By hand,
    /// Co-Occur product, α = 1, two training instances in each room (equal priors), each
    /// factor (N(f, r) + 1) / (2 + |T|) with the same denominator in both rooms: from the
    /// class alone the kitchen leads 3 to 2 (cups 2 against 1), so the validation cup in
    /// the bathroom is missed and the one in the kitchen found. Asked what it is next to,
    /// the bathroom cup's user says a toothbrush: kitchen 3 · 1 against bathroom 2 · 3, and
    /// it is found. The kitchen cup states nothing a question asks about: every answer is
    /// "don't know", none is counted, and it stays found. So 1 of 2 rooms from the class
    /// alone and 2 of 2 after 0.5 questions in all; on the one answerable dialogue 0 of 1,
    /// then 1 of 1 after one question.
    #[test]
    fn questions_answered_from_the_instance_find_the_room_by_hand() {
        let s = Schema::default_schema();
        let train = [
            &[
                ("class", "cup"),
                ("room", "kitchen"),
                ("reference object", "sink"),
            ][..],
            &[
                ("class", "cup"),
                ("room", "kitchen"),
                ("reference object", "sink"),
            ],
            &[
                ("class", "cup"),
                ("room", "bathroom"),
                ("reference object", "toothbrush"),
            ],
            &[
                ("class", "bottle"),
                ("room", "bathroom"),
                ("reference object", "toothbrush"),
            ],
        ];
        let mut instances: Vec<Instance> =
            train.iter().map(|p| inst(&s, p, Split::Train)).collect();
        let model = CooccurModel::build(
            s.clone(),
            &instances,
            CooccurConfig {
                combine: Combine::Product,
                smoothing: 1.0,
                threshold: 0.99,
                ..Default::default()
            },
        )
        .unwrap();
        let model: Arc<dyn KnowledgeModel> = Arc::new(model);
        instances.push(inst(
            &s,
            &[
                ("class", "cup"),
                ("room", "bathroom"),
                ("reference object", "toothbrush"),
            ],
            Split::Validation,
        ));
        instances.push(inst(
            &s,
            &[("class", "cup"), ("room", "kitchen")],
            Split::Validation,
        ));
        // No room: not a dialogue. Another split: not played.
        instances.push(inst(&s, &[("class", "cup")], Split::Validation));
        instances.push(inst(
            &s,
            &[("class", "cup"), ("room", "kitchen")],
            Split::Test,
        ));
        let mut calls = 0;
        let r = evaluate_dialogues(
            &model,
            &instances,
            Split::Validation,
            &DialogueOptions::default(),
            &mut || calls += 1,
        )
        .unwrap();
        assert_eq!(calls, 2);
        assert_eq!((r.all.dialogues, r.answerable.dialogues), (2, 1));
        assert_eq!(r.threshold, 0.99);
        assert_eq!(r.all.class_alone.room.hit1, 0.5);
        assert_eq!(r.all.class_alone.mean_questions, 0.0);
        assert_eq!(r.all.informative.room.hit1, 1.0);
        assert_eq!(r.all.informative.mean_questions, 0.5);
        assert_eq!(r.answerable.class_alone.room.hit1, 0.0);
        assert_eq!(r.answerable.informative.room.hit1, 1.0);
        assert_eq!(r.answerable.informative.mean_questions, 1.0);
        // Every test instance is of source "t": its answerable dialogues are all of them.
        assert_eq!(r.answerable_by_source.len(), 1);
        assert_eq!(r.answerable_by_source["t"], r.answerable);
        // No instance states a location: none is scored.
        assert_eq!(r.all.informative.location.n, 0);
        // A threshold of 0 asks nothing: the informative run is the class alone, iterative.
        let never = DialogueOptions {
            threshold: Some(0.0),
            ..Default::default()
        };
        let r =
            evaluate_dialogues(&model, &instances, Split::Validation, &never, &mut || {}).unwrap();
        assert_eq!(r.all.informative.room.hit1, 0.5);
        assert_eq!(r.all.informative.mean_questions, 0.0);
    }
}
