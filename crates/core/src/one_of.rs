//! Evidence that names a kind of thing ("the toiletries", "the bedding"): the object is one
//! of several classes, and what is known of it is what is known of each, mixed.
//!
//! No model is trained on such evidence, so none reads it itself. [`OneOfMixture`] wraps
//! any model and asks it about each value in turn, as if the person had named that one,
//! in one batch; the answers are averaged with equal weights:
//!
//! P(room | kind, rest) = 1/n · Σ_c P(room | class = c, rest).
//!
//! Equal weights because the sources say where each class is kept, not how often people
//! ask for it: a model's own prior over classes counts which sources list an object, and
//! would let the most listed toiletry stand for all of them. Asked for the type of the
//! values themselves ("What is it?"), the wrapper answers with the values, uniformly, so
//! that a question over them offers exactly these as answers.

use std::sync::Arc;

use crate::distribution::Distribution;
use crate::evidence::{Evidence, Origin};
use crate::knowledge::{KnowledgeError, KnowledgeModel};
use crate::schema::{Schema, TypeId};

/// A model that reads [`Evidence::one_of`] by mixing its own answers for each value.
/// Evidence without an open one-of goes through unchanged, so wrapping twice (an ensemble
/// of wrapped members) asks the inner model the same questions as wrapping once.
pub struct OneOfMixture {
    inner: Arc<dyn KnowledgeModel>,
}

impl OneOfMixture {
    pub fn new(inner: Arc<dyn KnowledgeModel>) -> Self {
        Self { inner }
    }

    /// `inner`, wrapped, as the engine takes models.
    pub fn wrap(inner: Arc<dyn KnowledgeModel>) -> Arc<dyn KnowledgeModel> {
        Arc::new(Self::new(inner))
    }

    pub fn inner(&self) -> &Arc<dyn KnowledgeModel> {
        &self.inner
    }
}

/// What [`OneOfMixture`] answers, for a model held by reference: `inner`'s distributions,
/// with each evidence set that names a kind asked once per class and averaged.
pub fn mixed_distributions(
    inner: &dyn KnowledgeModel,
    evidence: &[Evidence],
    query: TypeId,
) -> Result<Vec<Distribution>, KnowledgeError> {
    // Nearly every batch names no kind: asked as it is, without copying it.
    if evidence.iter().all(|e| e.open_one_of().is_none()) {
        return inner.distributions(evidence, query);
    }
    let n_values = inner.schema().feature_type(query).values.len();
    let mut batch: Vec<Evidence> = Vec::with_capacity(evidence.len());
    let mut plans = Vec::with_capacity(evidence.len());
    for e in evidence {
        match e.open_one_of() {
            None => {
                plans.push(Plan::Direct(batch.len()));
                batch.push(e.clone());
            }
            Some((t, values)) if t == query => {
                let mut scores = vec![0.0; n_values];
                for f in &values {
                    if let Some(s) = scores.get_mut(f.value.0) {
                        *s = 1.0;
                    }
                }
                let d = Distribution::from_scores(scores).map_err(|source| {
                    KnowledgeError::Distribution {
                        model: inner.name(),
                        source,
                    }
                })?;
                plans.push(Plan::Values(d));
            }
            Some((_, values)) => {
                let start = batch.len();
                for f in values {
                    let mut one = e.with(f, Origin::Description);
                    one.one_of.clear();
                    batch.push(one);
                }
                plans.push(Plan::Mixed(start..batch.len()));
            }
        }
    }
    let answers = if batch.is_empty() {
        Vec::new()
    } else {
        inner.distributions(&batch, query)?
    };
    if answers.len() != batch.len() {
        return Err(KnowledgeError::BatchMismatch {
            model: inner.name(),
            asked: batch.len(),
            got: answers.len(),
        });
    }
    plans
        .into_iter()
        .map(|plan| match plan {
            Plan::Direct(i) => Ok(answers[i].clone()),
            Plan::Values(d) => Ok(d),
            Plan::Mixed(rows) => {
                let mut mixed = vec![0.0; n_values];
                for d in &answers[rows] {
                    for (m, p) in mixed.iter_mut().zip(d.probs()) {
                        *m += p;
                    }
                }
                Distribution::from_scores(mixed).map_err(|source| KnowledgeError::Distribution {
                    model: inner.name(),
                    source,
                })
            }
        })
        .collect()
}

/// How one evidence set of a batch is answered.
enum Plan {
    /// Asked as it is: the index of its row in the inner batch.
    Direct(usize),
    /// Asked once per value: the rows of the inner batch to average.
    Mixed(std::ops::Range<usize>),
    /// The query is the one-of's own type: uniform over the open values.
    Values(Distribution),
}

impl KnowledgeModel for OneOfMixture {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn schema(&self) -> &Schema {
        self.inner.schema()
    }

    fn default_threshold(&self) -> f64 {
        self.inner.default_threshold()
    }

    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        mixed_distributions(self.inner.as_ref(), evidence, query)
    }

    fn reads_evidence(&self) -> bool {
        self.inner.reads_evidence()
    }

    fn chooses_questions(&self) -> bool {
        self.inner.chooses_questions()
    }

    fn own_question(
        &self,
        evidence: &Evidence,
        query: TypeId,
        candidates: &[TypeId],
    ) -> Result<Option<TypeId>, KnowledgeError> {
        self.inner.own_question(evidence, query, candidates)
    }

    fn max_query_values(&self) -> Option<usize> {
        self.inner.max_query_values()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{Feature, ValueId};
    use std::sync::Mutex;

    /// A model whose room answer is fixed per class (class 0: all kitchen, class 1: half
    /// kitchen half bathroom, no class: uniform), and which records each batch's size.
    struct PerClass {
        schema: Schema,
        batches: Mutex<Vec<usize>>,
    }

    fn schema() -> Schema {
        let ty = |name: &str, queryable: bool, values: &[&str]| {
            format!(
                "[[types]]\nname = \"{name}\"\nquestion = \"?\"\nqueryable = {queryable}\n{}",
                values
                    .iter()
                    .map(|v| format!("[[types.values]]\nname = \"{v}\"\n"))
                    .collect::<String>()
            )
        };
        let text = format!(
            "name = \"test\"\n{}{}{}",
            ty("room", false, &["kitchen", "bathroom", "bedroom"]),
            ty("class", true, &["cup", "soap", "pillow"]),
            ty("location", false, &["counter"]),
        );
        Schema::from_toml(&text).expect("test schema")
    }

    impl KnowledgeModel for PerClass {
        fn name(&self) -> String {
            "per-class".into()
        }
        fn schema(&self) -> &Schema {
            &self.schema
        }
        fn distributions(
            &self,
            evidence: &[Evidence],
            query: TypeId,
        ) -> Result<Vec<Distribution>, KnowledgeError> {
            self.batches
                .lock()
                .expect("not poisoned")
                .push(evidence.len());
            let class = TypeId(1);
            Ok(evidence
                .iter()
                .map(|e| {
                    let scores = if query == class {
                        vec![0.5, 0.3, 0.2]
                    } else if query == TypeId(2) {
                        vec![1.0]
                    } else {
                        match e.values_of(class).first().map(|f| f.value.0) {
                            Some(0) => vec![1.0, 0.0, 0.0],
                            Some(1) => vec![0.5, 0.5, 0.0],
                            Some(_) => vec![0.0, 0.0, 1.0],
                            None => vec![1.0, 1.0, 1.0],
                        }
                    };
                    Distribution::from_scores(scores).expect("valid scores")
                })
                .collect())
        }
    }

    fn model() -> (Arc<PerClass>, OneOfMixture) {
        let inner = Arc::new(PerClass {
            schema: schema(),
            batches: Mutex::new(Vec::new()),
        });
        (inner.clone(), OneOfMixture::new(inner))
    }

    fn class(v: usize) -> Feature {
        Feature::new(TypeId(1), ValueId(v))
    }

    #[test]
    fn a_kind_is_the_equal_mixture_of_its_classes_in_one_batch() {
        let (inner, m) = model();
        let mut e = Evidence::new();
        e.set_one_of([class(0), class(1)]);
        let plain = Evidence::from_features([class(2)]);
        let d = m
            .distributions(&[e.clone(), plain], TypeId(0))
            .expect("answers");
        // (1, 0, 0) and (0.5, 0.5, 0) averaged: (0.75, 0.25, 0).
        assert_eq!(d[0].probs(), &[0.75, 0.25, 0.0]);
        assert_eq!(d[1].probs(), &[0.0, 0.0, 1.0]);
        // Two rows for the kind, one for the plain set, asked together.
        assert_eq!(*inner.batches.lock().expect("not poisoned"), vec![3]);
        // The single call agrees with the batch.
        assert_eq!(
            m.distribution(&e, TypeId(0)).expect("answer").probs(),
            d[0].probs()
        );
    }

    #[test]
    fn asked_what_it_is_the_kind_offers_its_open_classes() {
        let (_, m) = model();
        let mut e = Evidence::new();
        e.set_one_of([class(0), class(1), class(2)]);
        e.rule_out(class(2));
        let d = m.distribution(&e, TypeId(1)).expect("answer");
        assert_eq!(d.probs(), &[0.5, 0.5, 0.0]);
        // Ruled out, the pillow is no part of the room mixture either.
        let room = m.distribution(&e, TypeId(0)).expect("answer");
        assert_eq!(room.probs(), &[0.75, 0.25, 0.0]);
    }

    #[test]
    fn a_stated_class_replaces_the_kind() {
        let (inner, m) = model();
        let mut e = Evidence::new();
        e.set_one_of([class(0), class(1)]);
        e.push(class(2), Origin::Answer);
        assert!(e.open_one_of().is_none());
        let d = m.distribution(&e, TypeId(0)).expect("answer");
        assert_eq!(d.probs(), &[0.0, 0.0, 1.0]);
        // Asked for the class, the inner model answers: the kind no longer holds.
        let c = m.distribution(&e, TypeId(1)).expect("answer");
        assert_eq!(c.probs(), &[0.5, 0.3, 0.2]);
        assert_eq!(*inner.batches.lock().expect("not poisoned"), vec![1, 1]);
    }

    #[test]
    fn wrapping_twice_asks_the_same_as_once() {
        let (_, once) = model();
        let twice = OneOfMixture::new(Arc::new(model().1));
        let mut e = Evidence::new();
        e.set_one_of([class(1), class(2)]);
        for t in [TypeId(0), TypeId(1)] {
            assert_eq!(
                once.distribution(&e, t).expect("answer").probs(),
                twice.distribution(&e, t).expect("answer").probs()
            );
        }
    }

    #[test]
    fn a_dialogue_reads_a_kind_whatever_model_it_is_given() {
        use crate::clarify::Policy;
        use crate::dialogue::{Dialogue, DialogueConfig, Step};
        let (inner, _) = model();
        let mut e = Evidence::new();
        e.set_one_of([class(0), class(1)]);
        let config = DialogueConfig {
            policy: Policy::None,
            ..DialogueConfig::paper(0.9)
        };
        let (_, step) = Dialogue::start(inner, e, config).expect("starts");
        let Step::Done(p) = step else {
            panic!("no question under Policy::None");
        };
        assert_eq!(p.room.predicted, "kitchen");
        assert_eq!(p.room.distribution.probs(), &[0.75, 0.25, 0.0]);
    }

    #[test]
    fn evidence_with_every_value_ruled_out_is_asked_as_it_is() {
        let (_, m) = model();
        let mut e = Evidence::new();
        e.set_one_of([class(0)]);
        e.rule_out(class(0));
        assert!(e.open_one_of().is_none());
        let d = m.distribution(&e, TypeId(0)).expect("answer");
        let third = 1.0 / 3.0;
        assert_eq!(d.probs(), &[third, third, third]);
    }
}
