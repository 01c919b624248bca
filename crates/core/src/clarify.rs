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

/// Types that may be asked: queryable, not already in the evidence, not already asked.
pub fn candidate_types(schema: &Schema, evidence: &Evidence, asked: &[TypeId]) -> Vec<TypeId> {
    schema
        .type_ids()
        .filter(|&t| {
            schema.feature_type(t).queryable && !evidence.has_type(t) && !asked.contains(&t)
        })
        .collect()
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
    let schema = model.schema();
    let mut batch = Vec::new();
    for &t in candidates {
        for v in 0..schema.num_values(t) {
            batch.push(evidence.with(Feature::new(t, ValueId(v)), Origin::Hypothetical));
        }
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
    let h = current.entropy();
    let mut gains = Vec::with_capacity(candidates.len());
    let mut offset = 0;
    for &t in candidates {
        let n = schema.num_values(t);
        let weights: Vec<f64> = match prior {
            AnswerPrior::Uniform => vec![1.0 / n as f64; n],
            AnswerPrior::Model => model.distribution(evidence, t)?.probs().to_vec(),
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
            let chosen = model.choose_question(evidence, query, candidates)?;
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
