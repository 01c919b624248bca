//! The (type, value) pairs known about one object, with where each came from.

use crate::distribution::Distribution;
use crate::schema::{Feature, Schema, TypeId, ValueId};
use serde::{Deserialize, Serialize};

/// Where a piece of evidence came from. LLM backends render each kind differently
/// (the description as-is, answers as question/answer turns, predictions as context).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// Extracted from the person's description.
    Description,
    /// Given as the answer to a clarifying question.
    Answer,
    /// Predicted by the robot in an earlier stage (the room, before the location stage).
    Predicted,
    /// A hypothetical answer considered while computing information gain.
    Hypothetical,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EvidenceItem {
    pub feature: Feature,
    pub origin: Origin,
}

/// Everything known about one object. Order is kept: it is the order of the dialogue.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Evidence {
    /// The person's own words, for backends that read text (LLMs) rather than features.
    pub description: Option<String>,
    pub items: Vec<EvidenceItem>,
    /// Values the person said it is not ("not in the kitchen", "not dirty"): no model
    /// reads them; a prediction of their type gives them no probability
    /// ([`Evidence::rule_out_in`]), and no question offers them as an answer.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ruled_out: Vec<Feature>,
    /// Values of one type the object has one of, when the description names a kind of
    /// thing rather than a thing ("the toiletries": a deodorant, a lotion, a perfume, ...).
    /// Models are asked about each in turn and their answers mixed
    /// ([`crate::one_of::OneOfMixture`]); a value of that type stated among the items (an
    /// answer to "What is it?") replaces them ([`Evidence::open_one_of`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub one_of: Vec<Feature>,
}

impl Evidence {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn from_features(features: impl IntoIterator<Item = Feature>) -> Self {
        let mut e = Self::new();
        for f in features {
            e.push(f, Origin::Description);
        }
        e
    }

    pub fn with_description(mut self, text: impl Into<String>) -> Self {
        self.description = Some(text.into());
        self
    }

    /// Adds a pair unless the same pair is already present.
    pub fn push(&mut self, feature: Feature, origin: Origin) {
        if !self.items.iter().any(|i| i.feature == feature) {
            self.items.push(EvidenceItem { feature, origin });
        }
    }

    /// A copy with one more pair: the hypothetical evidence set of information gain.
    pub fn with(&self, feature: Feature, origin: Origin) -> Self {
        let mut e = self.clone();
        e.push(feature, origin);
        e
    }

    /// Records that the object is not `feature` (kept once).
    pub fn rule_out(&mut self, feature: Feature) {
        if !self.ruled_out.contains(&feature) {
            self.ruled_out.push(feature);
        }
    }

    /// Records that the object is one of `values` (of one type; kept once each, in order).
    pub fn set_one_of(&mut self, values: impl IntoIterator<Item = Feature>) {
        self.one_of.clear();
        for f in values {
            if !self.one_of.contains(&f) {
                self.one_of.push(f);
            }
        }
    }

    /// The values the object may still be one of, with their type: none when no one-of
    /// was given, when a value of its type is stated (the answer to "What is it?" says
    /// which), or when the person has ruled every one out. Ruled-out values are left out.
    pub fn open_one_of(&self) -> Option<(TypeId, Vec<Feature>)> {
        let t = self.one_of.first()?.type_id;
        if self.has_type(t) {
            return None;
        }
        let open: Vec<Feature> = self
            .one_of
            .iter()
            .copied()
            .filter(|&f| f.type_id == t && !self.is_ruled_out(f))
            .collect();
        (!open.is_empty()).then_some((t, open))
    }

    pub fn is_ruled_out(&self, feature: Feature) -> bool {
        self.ruled_out.contains(&feature)
    }

    /// `d`, a prediction of type `t`, with the values ruled out of that type at zero and
    /// the rest renormalised. When every value is ruled out, or the model gave the others
    /// no probability, there is nothing left to renormalise: `d` is kept as it is.
    pub fn rule_out_in(&self, t: TypeId, d: Distribution) -> Distribution {
        if !self.ruled_out.iter().any(|f| f.type_id == t) {
            return d;
        }
        let scores: Vec<f64> = d
            .probs()
            .iter()
            .enumerate()
            .map(|(v, &p)| {
                if self.is_ruled_out(Feature::new(t, ValueId(v))) {
                    0.0
                } else {
                    p
                }
            })
            .collect();
        if scores.iter().sum::<f64>() <= 0.0 {
            return d;
        }
        Distribution::from_scores(scores).unwrap_or(d)
    }

    pub fn features(&self) -> impl Iterator<Item = Feature> + '_ {
        self.items.iter().map(|i| i.feature)
    }

    pub fn has_type(&self, t: TypeId) -> bool {
        self.items.iter().any(|i| i.feature.type_id == t)
    }

    pub fn values_of(&self, t: TypeId) -> Vec<Feature> {
        self.features().filter(|f| f.type_id == t).collect()
    }

    /// The same evidence without the pairs of the given types (the paper protocol drops
    /// room and location words from descriptions).
    pub fn without_types(&self, types: &[TypeId]) -> Self {
        Self {
            description: self.description.clone(),
            items: self
                .items
                .iter()
                .filter(|i| !types.contains(&i.feature.type_id))
                .cloned()
                .collect(),
            ruled_out: self
                .ruled_out
                .iter()
                .copied()
                .filter(|f| !types.contains(&f.type_id))
                .collect(),
            one_of: self
                .one_of
                .iter()
                .copied()
                .filter(|f| !types.contains(&f.type_id))
                .collect(),
        }
    }

    pub fn without_origin(&self, origin: Origin) -> Self {
        Self {
            description: self.description.clone(),
            items: self
                .items
                .iter()
                .filter(|i| i.origin != origin)
                .cloned()
                .collect(),
            ruled_out: self.ruled_out.clone(),
            one_of: self.one_of.clone(),
        }
    }

    /// No pair and no one-of: nothing is known of the object.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty() && self.one_of.is_empty()
    }

    /// `type=value` pairs for people to read.
    pub fn describe(&self, schema: &Schema) -> Vec<String> {
        self.features().map(|f| label(schema, f)).collect()
    }

    /// The ruled-out values as `type=value`, as [`Evidence::describe`] writes the pairs.
    pub fn describe_ruled_out(&self, schema: &Schema) -> Vec<String> {
        self.ruled_out.iter().map(|&f| label(schema, f)).collect()
    }
}

/// A pair as `type=value`.
pub(crate) fn label(schema: &Schema, f: Feature) -> String {
    format!("{}={}", schema.type_name(f.type_id), schema.value_name(f))
}
