//! Evaluation of knowledge models on corpus splits: HIT@1/@3 for room and location (the
//! analogue of the paper's Table "semantic_results") and the confidence analysis of its
//! section "Confidence Values and Thresholds", from which theta is chosen.
//!
//! Protocol: for the room, the evidence is every feature of the instance except room and
//! location; for the location, every feature except the location (the room included,
//! as in iterative prediction). Instances without the target type are skipped. Scores
//! are weighted by instance weight (Housekeep rows carry their votes) and ties are
//! ranked pessimistically.

pub mod compounds;
pub mod dialogues;
pub mod everyday;
pub mod expressions;
pub mod parser_eval;
pub mod pickle;

use clarifind_core::corpus::{Instance, Split};
use clarifind_core::{Evidence, KnowledgeError, KnowledgeModel, TypeId};
use serde::Serialize;

use clarifind_core::metrics::HitCounter;
pub use clarifind_core::metrics::MeanStd;

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct TargetEval {
    pub instances: usize,
    pub hit1: f64,
    pub hit3: f64,
    /// Confidence C of correct (HIT@1) and incorrect predictions.
    pub confidence_correct: MeanStd,
    pub confidence_incorrect: MeanStd,
}

impl TargetEval {
    /// The threshold halfway between the mean confidences of correct and incorrect
    /// predictions: below it a prediction is more likely wrong than right.
    pub fn midpoint_threshold(&self) -> f64 {
        (self.confidence_correct.mean + self.confidence_incorrect.mean) / 2.0
    }
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct CorpusEval {
    pub model: String,
    pub split: String,
    pub room: TargetEval,
    pub location: TargetEval,
}

impl TargetEval {
    pub fn scores(&self) -> clarifind_core::metrics::HitScores {
        clarifind_core::metrics::HitScores {
            n: self.instances,
            hit1: self.hit1,
            hit3: self.hit3,
        }
    }
}

impl CorpusEval {
    /// Room and location HIT@k, as training's validation reads them.
    pub fn scores(&self) -> clarifind_core::metrics::StageScores {
        clarifind_core::metrics::StageScores {
            room: self.room.scores(),
            location: self.location.scores(),
        }
    }
}

const BATCH: usize = 256;

/// One scored question of the protocol: the evidence, the true values, the weight.
pub type ProtocolRow = (Evidence, Vec<clarifind_core::ValueId>, f64);

/// The values of `target` that `inst` states: any of them is a right answer.
pub fn truths(inst: &Instance, target: TypeId) -> Vec<clarifind_core::ValueId> {
    inst.features
        .iter()
        .filter(|f| f.type_id == target)
        .map(|f| f.value)
        .collect()
}

/// The protocol's questions for `target` (see the crate comment): evidence is every
/// feature but the `drop` types; instances without the target are skipped.
pub fn protocol_rows(instances: &[&Instance], target: TypeId, drop: &[TypeId]) -> Vec<ProtocolRow> {
    let mut rows = Vec::new();
    for inst in instances {
        let truths = truths(inst, target);
        if truths.is_empty() {
            continue;
        }
        let evidence = Evidence::from_features(
            inst.features
                .iter()
                .copied()
                .filter(|f| !drop.contains(&f.type_id)),
        );
        rows.push((evidence, truths, inst.weight));
    }
    rows
}

/// Whether `inst` is scored on `split`: one of its instances, and observed. Derived
/// instances (`near`, `hop`, `kin`) are the corpus's own inferences; a model that agrees with
/// them has learnt the inference, not where things are, so they train but never judge.
pub fn scored(inst: &Instance, split: Split) -> bool {
    inst.split == Some(split)
        && !clarifind_core::corpus::DERIVED_SOURCES.contains(&inst.source.as_str())
}

/// The room rows, then the location rows, of the scored instances of `split`.
pub fn split_rows(
    instances: &[Instance],
    split: Split,
    schema: &clarifind_core::Schema,
) -> Vec<(TypeId, ProtocolRow)> {
    let chosen: Vec<&Instance> = instances.iter().filter(|i| scored(i, split)).collect();
    let (room, loc) = (schema.room(), schema.location());
    let mut out: Vec<(TypeId, ProtocolRow)> = protocol_rows(&chosen, room, &[room, loc])
        .into_iter()
        .map(|r| (room, r))
        .collect();
    out.extend(
        protocol_rows(&chosen, loc, &[loc])
            .into_iter()
            .map(|r| (loc, r)),
    );
    out
}

fn evaluate_target(
    model: &dyn KnowledgeModel,
    instances: &[&Instance],
    target: TypeId,
    drop: &[TypeId],
) -> Result<TargetEval, KnowledgeError> {
    let rows = protocol_rows(instances, target, drop);
    let mut hits = HitCounter::new();
    for chunk in rows.chunks(BATCH) {
        let evidence: Vec<Evidence> = chunk.iter().map(|r| r.0.clone()).collect();
        let dists = model.distributions(&evidence, target)?;
        for ((_, truths, w), d) in chunk.iter().zip(&dists) {
            // An instance with several true values (rare) counts a hit for any of them;
            // protocol rows always have at least one.
            hits.add(d, truths, *w);
        }
    }
    let scores = hits.scores();
    Ok(TargetEval {
        instances: rows.len(),
        hit1: scores.hit1,
        hit3: scores.hit3,
        confidence_correct: hits.confidence_correct(),
        confidence_incorrect: hits.confidence_incorrect(),
    })
}

/// HIT@k and confidence analysis of `model` on the instances of `split`.
pub fn evaluate_corpus(
    model: &dyn KnowledgeModel,
    instances: &[Instance],
    split: Split,
) -> Result<CorpusEval, KnowledgeError> {
    let s = model.schema();
    let chosen: Vec<&Instance> = instances.iter().filter(|i| scored(i, split)).collect();
    Ok(CorpusEval {
        model: model.name(),
        split: split.name().to_string(),
        room: evaluate_target(model, &chosen, s.room(), &[s.room(), s.location()])?,
        location: evaluate_target(model, &chosen, s.location(), &[s.location()])?,
    })
}

/// The majority-class baseline: always the most frequent value of the training split.
pub struct Majority {
    schema: clarifind_core::Schema,
    counts: Vec<Vec<f64>>,
}

impl Majority {
    pub fn new(schema: clarifind_core::Schema, instances: &[Instance]) -> Self {
        let mut counts: Vec<Vec<f64>> = schema
            .type_ids()
            .map(|t| vec![0.0; schema.num_values(t)])
            .collect();
        for i in instances
            .iter()
            .filter(|i| i.split.is_none_or(|s| s == Split::Train))
        {
            for f in &i.features {
                counts[f.type_id.0][f.value.0] += i.weight;
            }
        }
        Self { schema, counts }
    }
}

impl KnowledgeModel for Majority {
    fn name(&self) -> String {
        "majority".into()
    }
    fn reads_evidence(&self) -> bool {
        false
    }
    fn schema(&self) -> &clarifind_core::Schema {
        &self.schema
    }
    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<clarifind_core::Distribution>, KnowledgeError> {
        let c = &self.counts[query.0];
        // A point mass on the most frequent value, so HIT@3 is not flattered by ties.
        let best = c
            .iter()
            .enumerate()
            .fold(0, |b, (i, &x)| if x > c[b] { i } else { b });
        let mut scores = vec![0.0; c.len()];
        scores[best] = 1.0;
        let d = clarifind_core::Distribution::from_scores(scores).map_err(|source| {
            KnowledgeError::Distribution {
                model: self.name(),
                source,
            }
        })?;
        Ok(vec![d; evidence.len()])
    }
}

/// Instances for the unit tests of this crate.
#[cfg(test)]
pub(crate) mod test_support {
    use clarifind_core::corpus::{Instance, InstanceRecord, Split};
    use clarifind_core::Schema;

    /// One instance of weight 1 on `split` from `(type, value)` names.
    pub fn inst(s: &Schema, pairs: &[(&str, &str)], split: Split) -> Instance {
        let mut r = InstanceRecord::new(
            pairs
                .iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect(),
            1.0,
            "t",
            "x",
        );
        r.split = Some(split);
        r.resolve(s, "t", 1).unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::inst;
    use super::*;
    use clarifind_core::Schema;

    #[test]
    fn hit_at_k_by_hand() {
        let s = Schema::default_schema();
        let train = vec![
            inst(
                &s,
                &[
                    ("class", "fork"),
                    ("room", "kitchen"),
                    ("location", "counter"),
                ],
                Split::Train,
            ),
            inst(
                &s,
                &[
                    ("class", "fork"),
                    ("room", "kitchen"),
                    ("location", "counter"),
                ],
                Split::Train,
            ),
            inst(
                &s,
                &[("class", "book"), ("room", "office"), ("location", "shelf")],
                Split::Train,
            ),
        ];
        let test = vec![
            inst(
                &s,
                &[("class", "fork"), ("room", "kitchen"), ("location", "sink")],
                Split::Test,
            ),
            inst(
                &s,
                &[
                    ("class", "book"),
                    ("room", "bedroom"),
                    ("location", "shelf"),
                ],
                Split::Test,
            ),
        ];
        let cfg = clarifind_cooccur::CooccurConfig {
            smoothing: 0.0,
            ..Default::default()
        };
        let m = clarifind_cooccur::CooccurModel::build(s.clone(), &train, cfg).unwrap();
        let all: Vec<Instance> = train.into_iter().chain(test).collect();
        let e = evaluate_corpus(&m, &all, Split::Test).unwrap();
        // Room: fork -> kitchen (hit), book -> office (miss; bedroom has p = 0 and ties
        // with five other rooms at 0, so its pessimistic rank is 7: no HIT@3 either).
        assert_eq!(e.room.instances, 2);
        assert!((e.room.hit1 - 0.5).abs() < 1e-12);
        assert!((e.room.hit3 - 0.5).abs() < 1e-12);
        assert!((e.room.confidence_correct.mean - 1.0).abs() < 1e-12);
        // Location: fork+kitchen -> counter (sink misses), book+bedroom -> shelf (hit).
        assert!((e.location.hit1 - 0.5).abs() < 1e-12);
        let maj = Majority::new(s.clone(), &all);
        let b = evaluate_corpus(&maj, &all, Split::Test).unwrap();
        assert!(
            (b.room.hit1 - 0.5).abs() < 1e-12,
            "kitchen is the majority room"
        );
        // A derived instance in the test split is never scored: the same numbers, and
        // no validation row for the ensemble fit either.
        let mut derived = inst(&s, &[("class", "fork"), ("room", "garage")], Split::Test);
        derived.source = clarifind_core::corpus::HOP_SOURCE.into();
        let mut with_derived = all.clone();
        with_derived.push(derived.clone());
        assert_eq!(evaluate_corpus(&m, &with_derived, Split::Test).unwrap(), e);
        derived.split = Some(Split::Validation);
        assert!(split_rows(&[derived.clone()], Split::Validation, &s).is_empty());
        // Left out with its source: a hop instance by its id, a kin instance (it mixes
        // every source's rooms) with any source.
        derived.source_id = "tidybot/fork/train/garage".into();
        assert!(from_source(&derived, "tidybot") && !from_source(&derived, "coco"));
        derived.source = clarifind_core::corpus::KIN_SOURCE.into();
        derived.source_id = "wordnet/cutlery.03154073/fork/garage".into();
        assert!(from_source(&derived, "tidybot") && from_source(&derived, "coco"));
        derived.source = clarifind_core::corpus::NEIGHBOUR_SOURCE.into();
        derived.source_id = "vectors/fork/garage".into();
        assert!(from_source(&derived, "tidybot") && from_source(&derived, "coco"));
    }
}

/// Class-only prediction on one source's test instances, by a model trained without that
/// source (`clarifind eval corpus --leave-out`): how well knowledge carries over to a
/// source, and so a kind of house, that training never saw.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct LeaveOut {
    pub source: String,
    /// Scored from the class alone by the model trained on every other source.
    pub without: CorpusEval,
    /// The same instances, by the model trained on every source's training split.
    pub with: CorpusEval,
}

/// Whether `inst` is of `source` or derived from one of its instances (the corpus's
/// derived `near` and `hop` instances have ids `<source>/<id of the original>`; a `kin` or
/// `neighbour` instance mixes every source's, so it counts as every source's).
pub fn from_source(inst: &Instance, source: &str) -> bool {
    inst.source == source
        || clarifind_core::corpus::mixes_every_source(&inst.source)
        || clarifind_core::corpus::original_source(&inst.source, &inst.source_id) == source
}

/// Room and location HIT@k from the class alone, on `instances` (all of them).
pub fn evaluate_class_only(
    model: &dyn KnowledgeModel,
    instances: &[&Instance],
) -> Result<CorpusEval, KnowledgeError> {
    let s = model.schema();
    let Some(class) = s.type_id("class") else {
        return Err(KnowledgeError::UnsupportedQuery {
            model: model.name(),
            query: "class".into(),
        });
    };
    let drop: Vec<TypeId> = s.type_ids().filter(|&t| t != class).collect();
    let with_class: Vec<&Instance> = instances
        .iter()
        .copied()
        .filter(|i| i.features.iter().any(|f| f.type_id == class))
        .collect();
    Ok(CorpusEval {
        model: model.name(),
        split: "class only".into(),
        room: evaluate_target(model, &with_class, s.room(), &drop)?,
        location: evaluate_target(model, &with_class, s.location(), &drop)?,
    })
}
