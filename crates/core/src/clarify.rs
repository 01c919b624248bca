//! Informative clarification: which question, if any, reduces the uncertainty most.
//!
//! I_t = H(P) - sum_v p'(v) H(P | evidence + (t, v)), in nats. p'(v) is uniform over the
//! type's values as in the paper, or the model's own predictive distribution
//! p'(v | evidence), which the paper did not try.

use crate::distribution::Distribution;
use crate::evidence::{Evidence, Origin};
use crate::knowledge::{KnowledgeError, KnowledgeModel};
use crate::schema::{Feature, Schema, TypeId, ValueId};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Gains at or below this are treated as zero: they come from floating-point noise, and
/// asking a question for them would only bother the person.
pub const MIN_GAIN: f64 = 1e-9;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AnswerPrior {
    /// p'(v) = 1 / |V_t| (the paper).
    #[default]
    Uniform,
    /// p'(v) = P(v | evidence) from the knowledge model.
    Model,
}

/// How the next question is chosen when the model is not confident.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Policy {
    /// The type with the highest expected information gain (the paper's method).
    Informative { prior: AnswerPrior },
    /// A uniformly random candidate type (the paper's ablation).
    Random,
    /// Never ask (the base models of the paper's tables).
    None,
    /// The model decides whether and what to ask (the paper's "Clar" with LLMs).
    ModelChosen,
}

impl Default for Policy {
    fn default() -> Self {
        Policy::Informative {
            prior: AnswerPrior::Uniform,
        }
    }
}

/// The expected information gain of asking one type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gain {
    pub type_id: TypeId,
    pub gain: f64,
}

/// Types that may be asked: queryable, not already in the evidence, not already asked,
/// and said of the described kind of thing. A fork is never full or empty: when the
/// schema lists the classes a type applies to ([`Schema::may_have`]) and every class the
/// evidence names is outside them, the question would only puzzle the person, whatever
/// gain a model computes for it.
pub fn candidate_types(schema: &Schema, evidence: &Evidence, asked: &[TypeId]) -> Vec<TypeId> {
    // A kind the description names ("the toiletries") says its classes, any one of them.
    let classes: Vec<ValueId> = schema
        .type_id(crate::schema::CLASS)
        .map(|c| {
            let stated = evidence.values_of(c);
            let kind = match evidence.open_one_of() {
                Some((t, values)) if stated.is_empty() && t == c => values,
                _ => Vec::new(),
            };
            stated.iter().chain(&kind).map(|f| f.value).collect()
        })
        .unwrap_or_default();
    schema
        .type_ids()
        .filter(|&t| {
            schema.feature_type(t).queryable
                && !evidence.has_type(t)
                && !asked.contains(&t)
                && (classes.is_empty() || classes.iter().any(|&c| schema.may_have(c, t)))
        })
        .collect()
}

/// A type with more values than this (the open class and reference-object vocabularies,
/// hundreds of values) is asked about through its most probable values under the model
/// only: the other answers are unlikely, and hundreds of hypothetical evidence sets per
/// type would make one decision cost hundreds of model calls. The paper's types have at
/// most 20 values (reference objects), so its protocol is unchanged.
pub const MAX_HYPOTHETICAL_ANSWERS: usize = 20;

/// The hypothetical answers of type `t`: every value, or the [`MAX_HYPOTHETICAL_ANSWERS`]
/// most probable under the model, with the model's probabilities when it was asked. A
/// model that cannot rank that many values (an LLM's 26 letters) gets the first ones in
/// schema order, which for the open vocabulary are the paper's own values.
fn hypothetical_answers(
    model: &dyn KnowledgeModel,
    evidence: &Evidence,
    t: TypeId,
) -> Result<(Vec<ValueId>, Option<Vec<f64>>), KnowledgeError> {
    let n = model.schema().num_values(t);
    // A value the person ruled out is no answer they would give.
    let open = |v: &usize| !evidence.is_ruled_out(Feature::new(t, ValueId(*v)));
    if n <= MAX_HYPOTHETICAL_ANSWERS {
        return Ok(((0..n).filter(open).map(ValueId).collect(), None));
    }
    if model.max_query_values().is_some_and(|m| m < n) {
        let first = (0..n).filter(open).take(MAX_HYPOTHETICAL_ANSWERS);
        return Ok((first.map(ValueId).collect(), None));
    }
    let p = model.distribution(evidence, t)?;
    // A value the model gives no probability (a class outside the kind the description
    // names) is no answer to expect.
    let mut order: Vec<usize> = (0..n).filter(|v| open(v) && p.probs()[*v] > 0.0).collect();
    if order.is_empty() {
        order = (0..n).filter(open).collect();
    }
    // Most probable first; ties in schema order, so the choice is deterministic.
    order.sort_by(|&a, &b| p.probs()[b].total_cmp(&p.probs()[a]).then(a.cmp(&b)));
    order.truncate(MAX_HYPOTHETICAL_ANSWERS);
    let probs = order.iter().map(|&v| p.probs()[v]).collect();
    Ok((order.into_iter().map(ValueId).collect(), Some(probs)))
}

/// The expected information gain of each candidate, given the current distribution
/// `current` of `query` under `evidence`. All hypothetical evidence sets of all
/// candidates go to the model in one batch.
pub fn information_gains(
    model: &dyn KnowledgeModel,
    evidence: &Evidence,
    query: TypeId,
    current: &Distribution,
    candidates: &[TypeId],
    prior: AnswerPrior,
) -> Result<Vec<Gain>, KnowledgeError> {
    let mut answers = Vec::with_capacity(candidates.len());
    let mut batch = Vec::new();
    for &t in candidates {
        let (values, probs) = hypothetical_answers(model, evidence, t)?;
        for &v in &values {
            batch.push(evidence.with(Feature::new(t, v), Origin::Hypothetical));
        }
        answers.push((values.len(), probs));
    }
    if batch.is_empty() {
        return Ok(Vec::new());
    }
    let posteriors = model.distributions(&batch, query)?;
    if posteriors.len() != batch.len() {
        return Err(KnowledgeError::BatchMismatch {
            model: model.name(),
            asked: batch.len(),
            got: posteriors.len(),
        });
    }
    let posteriors: Vec<Distribution> = posteriors
        .into_iter()
        .zip(&batch)
        .map(|(p, e)| e.rule_out_in(query, p))
        .collect();
    let h = current.entropy();
    let mut gains = Vec::with_capacity(candidates.len());
    let mut offset = 0;
    for (&t, (n, top_probs)) in candidates.iter().zip(answers) {
        let weights: Vec<f64> = match (prior, top_probs) {
            (AnswerPrior::Uniform, _) => vec![1.0 / n as f64; n],
            // The most probable values only: their probabilities, renormalised.
            (AnswerPrior::Model, Some(p)) => {
                let z: f64 = p.iter().sum();
                p.iter()
                    .map(|x| if z > 0.0 { x / z } else { 1.0 / n as f64 })
                    .collect()
            }
            (AnswerPrior::Model, None) if n == model.schema().num_values(t) => {
                model.distribution(evidence, t)?.probs().to_vec()
            }
            // The first values of a type the model cannot rank: nothing better than uniform.
            (AnswerPrior::Model, None) => vec![1.0 / n as f64; n],
        };
        let expected: f64 = posteriors[offset..offset + n]
            .iter()
            .zip(&weights)
            .map(|(p, w)| w * p.entropy())
            .sum();
        gains.push(Gain {
            type_id: t,
            gain: h - expected,
        });
        offset += n;
    }
    Ok(gains)
}

/// The most informative type with positive gain; the first in schema order wins ties.
pub fn most_informative(gains: &[Gain]) -> Option<Gain> {
    let mut best: Option<Gain> = None;
    for g in gains {
        if g.gain > MIN_GAIN && best.is_none_or(|b| g.gain > b.gain) {
            best = Some(*g);
        }
    }
    best
}

/// What the policy decided at one point of the dialogue.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub type_id: TypeId,
    /// The expected gain of the chosen type, when the policy computed it.
    pub gain: Option<f64>,
    /// All computed gains, for transcripts and debugging.
    pub gains: Vec<Gain>,
}

/// Applies `policy` to pick the next question, or `None` to predict now.
pub fn choose_question<R: Rng>(
    policy: Policy,
    model: &dyn KnowledgeModel,
    evidence: &Evidence,
    query: TypeId,
    current: &Distribution,
    candidates: &[TypeId],
    rng: &mut R,
) -> Result<Option<Choice>, KnowledgeError> {
    if candidates.is_empty() {
        return Ok(None);
    }
    match policy {
        Policy::None => Ok(None),
        Policy::Random => {
            let t = candidates[rng.gen_range(0..candidates.len())];
            Ok(Some(Choice {
                type_id: t,
                gain: None,
                gains: Vec::new(),
            }))
        }
        Policy::ModelChosen => {
            let chosen = model.own_question(evidence, query, candidates)?;
            match chosen {
                Some(t) if !candidates.contains(&t) => Err(KnowledgeError::Backend {
                    model: model.name(),
                    message: format!(
                        "chose type {} which may not be asked now",
                        model.schema().type_name(t)
                    ),
                }),
                Some(t) => Ok(Some(Choice {
                    type_id: t,
                    gain: None,
                    gains: Vec::new(),
                })),
                None => Ok(None),
            }
        }
        Policy::Informative { prior } => {
            let gains = information_gains(model, evidence, query, current, candidates, prior)?;
            Ok(most_informative(&gains).map(|g| Choice {
                type_id: g.type_id,
                gain: Some(g.gain),
                gains,
            }))
        }
    }
}
