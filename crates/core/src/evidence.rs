//! The (type, value) pairs known about one object, with where each came from.

use crate::schema::{Feature, Schema, TypeId};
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
        }
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// `type=value` pairs for people to read.
    pub fn describe(&self, schema: &Schema) -> Vec<String> {
        self.features()
            .map(|f| format!("{}={}", schema.type_name(f.type_id), schema.value_name(f)))
            .collect()
    }
}
