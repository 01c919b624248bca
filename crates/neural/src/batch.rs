//! Role-value evidence sets as padded index tensors.

use crate::Result;
use candle_core::{Device, Tensor};
use clarifind_core::{Evidence, Feature, Schema, TypeId};

/// Flat value indices: value `v` of type `t` is `offsets[t] + v`.
#[derive(Debug, Clone)]
pub struct Vocab {
    pub offsets: Vec<usize>,
    pub sizes: Vec<usize>,
    pub num_types: usize,
    pub num_values: usize,
}

impl Vocab {
    pub fn new(schema: &Schema) -> Self {
        let offsets = schema.value_offsets();
        let sizes = schema.type_ids().map(|t| schema.num_values(t)).collect();
        Self {
            offsets,
            sizes,
            num_types: schema.types().len(),
            num_values: schema.total_values(),
        }
    }

    pub fn flat(&self, f: Feature) -> usize {
        self.offsets[f.type_id.0] + f.value.0
    }

    /// The mask value token (one past the last value) and the padding tokens.
    pub fn mask_value(&self) -> usize {
        self.num_values
    }
    pub fn pad_value(&self) -> usize {
        self.num_values + 1
    }
    pub fn pad_type(&self) -> usize {
        self.num_types
    }
}

/// Token rows: the query token `(query, MASK)` first, then each known pair, padded.
pub struct Encoded {
    pub types: Tensor,
    pub values: Tensor,
    /// 0 for real tokens, a large negative number for padding: added to attention scores.
    pub key_bias: Tensor,
}

pub fn encode(vocab: &Vocab, rows: &[(Vec<Feature>, TypeId)], device: &Device) -> Result<Encoded> {
    let len = 1 + rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let b = rows.len();
    let mut types = vec![vocab.pad_type() as u32; b * len];
    let mut values = vec![vocab.pad_value() as u32; b * len];
    let mut bias = vec![-1e9f32; b * len];
    for (i, (features, query)) in rows.iter().enumerate() {
        types[i * len] = query.0 as u32;
        values[i * len] = vocab.mask_value() as u32;
        bias[i * len] = 0.0;
        for (j, f) in features.iter().enumerate() {
            types[i * len + 1 + j] = f.type_id.0 as u32;
            values[i * len + 1 + j] = vocab.flat(*f) as u32;
            bias[i * len + 1 + j] = 0.0;
        }
    }
    Ok(Encoded {
        types: Tensor::from_vec(types, (b, len), device)?,
        values: Tensor::from_vec(values, (b, len), device)?,
        key_bias: Tensor::from_vec(bias, (b, len), device)?,
    })
}

/// The known pairs of an evidence set, minus the query type (never its own evidence).
pub fn known(evidence: &Evidence, query: TypeId) -> Vec<Feature> {
    let mut v: Vec<Feature> = Vec::new();
    for f in evidence.features() {
        if f.type_id != query && !v.contains(&f) {
            v.push(f);
        }
    }
    v
}

/// Scores of the query type's values -> a distribution; scores must be positive.
pub fn normalise(
    model: &str,
    scores: &[f32],
) -> std::result::Result<clarifind_core::Distribution, clarifind_core::KnowledgeError> {
    let s: Vec<f64> = scores.iter().map(|&x| f64::from(x).max(1e-12)).collect();
    clarifind_core::Distribution::from_scores(s).map_err(|source| {
        clarifind_core::KnowledgeError::Distribution {
            model: model.to_string(),
            source,
        }
    })
}
