//! NaLP (Guan et al., WWW 2019; paper section (iii)): the relatedness of all role-value
//! pairs of a fact.
//!
//! Each pair `(r_i, v_i)` is the `d × 2` matrix `[e_r, e_v]`; `n_f` convolution filters of
//! size `1 × 2` slide down it (a linear map of each row), then normalisation and ReLU give
//! the pair's feature `o_i`. The g-FCN reads every ordered pair of pair-features, the
//! element-wise minimum over all of them keeps what every pair agrees on, and the f-FCN
//! turns that into one relatedness score:
//!
//! ```text
//! o_i = ReLU(Norm(conv([e_{r_i}, e_{v_i}])))
//! g_ij = ReLU(W_g [o_i; o_j] + b_g)
//! score = W_f min_{i,j} g_ij + b_f
//! ```
//!
//! Loss: softplus(−y · score) on true facts (y = 1) and on negatives made by replacing one
//! value with another of the same type (y = −1, 10 per fact). To predict type `q`, every
//! candidate `v ∈ V_q` is appended to the evidence as `(q, v)`, scored, and the sigmoids of
//! the scores are normalised. Layer normalisation replaces batch normalisation so that a
//! fact's score does not depend on the other facts of the batch.

use crate::batch::{known, normalise, Vocab};
use crate::norm::{layer_norm, LayerNorm};
use crate::{knowledge_error, Network, Result};
use candle_core::{DType, Device, Module, Tensor, Var};
use candle_nn::{embedding, linear, Embedding, Linear, VarBuilder, VarMap};
use clarifind_core::corpus::Instance;
use clarifind_core::{
    Distribution, Evidence, Feature, KnowledgeError, KnowledgeModel, Schema, TypeId, ValueId,
};
use rand::rngs::StdRng;
use rand::Rng;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NalpConfig {
    pub dim: usize,
    pub filters: usize,
    pub g_hidden: usize,
    /// Negatives per true fact.
    pub negatives: usize,
}

impl Default for NalpConfig {
    /// Smaller than NaLP's published d = 100, n_f = 200, n_gFCN = 1200: with facts of up to
    /// eight pairs and ten negatives each, the g-FCN runs on 64 pairs of pairs for eleven
    /// facts per instance, and these sizes keep an epoch on two CPU cores near half a
    /// minute. The schema has 140 values, far fewer than NaLP's knowledge graphs.
    fn default() -> Self {
        Self {
            dim: 32,
            filters: 4,
            g_hidden: 64,
            negatives: 10,
        }
    }
}

pub struct Nalp {
    schema: Schema,
    vocab: Vocab,
    pub config: NalpConfig,
    threshold: f64,
    varmap: VarMap,
    device: Device,
    role_emb: Embedding,
    value_emb: Embedding,
    conv: Linear,
    norm: LayerNorm,
    g: Linear,
    f: Linear,
}

/// A true fact of the corpus.
#[derive(Debug, Clone)]
pub struct Fact {
    pub pairs: Vec<Feature>,
    pub weight: f32,
}

impl Nalp {
    pub fn new(schema: &Schema, config: NalpConfig, threshold: f64) -> Result<Self> {
        let device = Device::Cpu;
        let vocab = Vocab::new(schema);
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
        let d = config.dim;
        let nf = config.filters;
        Ok(Self {
            role_emb: embedding(vocab.num_types, d, vb.pp("role_emb"))?,
            value_emb: embedding(vocab.num_values, d, vb.pp("value_emb"))?,
            conv: linear(2, nf, vb.pp("conv"))?,
            norm: layer_norm(d * nf, 1e-5, vb.pp("norm"))?,
            g: linear(2 * d * nf, config.g_hidden, vb.pp("g"))?,
            f: linear(config.g_hidden, 1, vb.pp("f"))?,
            schema: schema.clone(),
            vocab,
            config,
            threshold,
            varmap,
            device,
        })
    }

    /// Relatedness scores of facts (each a set of pairs): `[facts]`.
    fn score(&self, facts: &[Vec<Feature>]) -> Result<Tensor> {
        let b = facts.len();
        let m = facts.iter().map(|f| f.len()).max().unwrap_or(1).max(1);
        let d = self.config.dim;
        let nf = self.config.filters;
        let mut roles = vec![0u32; b * m];
        let mut values = vec![0u32; b * m];
        // +inf (large) on pairs of pairs that involve padding, so min ignores them.
        let mut pad = vec![0f32; b * m * m];
        for (i, fact) in facts.iter().enumerate() {
            let n = fact.len().max(1);
            for (j, f) in fact.iter().enumerate() {
                roles[i * m + j] = f.type_id.0 as u32;
                values[i * m + j] = self.vocab.flat(*f) as u32;
            }
            for a in 0..m {
                for c in 0..m {
                    if a >= n || c >= n {
                        pad[(i * m + a) * m + c] = 1e9;
                    }
                }
            }
        }
        let r = self
            .role_emb
            .forward(&Tensor::from_vec(roles, (b, m), &self.device)?)?;
        let v = self
            .value_emb
            .forward(&Tensor::from_vec(values, (b, m), &self.device)?)?;
        // [b, m, d, 2] -> conv over the last axis -> [b, m, d * nf]
        let pair = Tensor::stack(&[&r, &v], 3)?.contiguous()?;
        let o = self.conv.forward(&pair)?.reshape((b, m, d * nf))?;
        let o = self.norm.forward(&o)?.relu()?;
        let k = d * nf;
        let oi = o.unsqueeze(2)?.broadcast_as((b, m, m, k))?;
        let oj = o.unsqueeze(1)?.broadcast_as((b, m, m, k))?;
        let pairs = Tensor::cat(&[&oi, &oj], 3)?
            .contiguous()?
            .reshape((b * m * m, 2 * k))?;
        let g = self
            .g
            .forward(&pairs)?
            .relu()?
            .reshape((b, m, m, self.config.g_hidden))?;
        let pad = Tensor::from_vec(pad, (b, m, m, 1), &self.device)?;
        let g = g.broadcast_add(&pad)?;
        let h = g.reshape((b, m * m, self.config.g_hidden))?.min(1)?;
        Ok(self.f.forward(&h)?.squeeze(1)?)
    }
}

/// softplus(x), stably.
fn softplus(x: &Tensor) -> Result<Tensor> {
    Ok((x.relu()? + (x.abs()?.neg()?.exp()? + 1.0)?.log()?)?)
}

impl Network for Nalp {
    type Example = Fact;

    fn parameters(&self) -> Vec<(String, Var)> {
        crate::sorted_parameters(&self.varmap)
    }

    fn examples(&self, instances: &[&Instance]) -> Vec<Fact> {
        instances
            .iter()
            .filter(|i| i.features.len() >= 2)
            .map(|i| Fact {
                pairs: i.features.clone(),
                weight: i.weight as f32,
            })
            .collect()
    }

    fn loss(&self, batch: &[Fact], rng: &mut StdRng) -> Result<Tensor> {
        let mut facts = Vec::new();
        let mut signs = Vec::new();
        let mut weights = Vec::new();
        for fact in batch {
            facts.push(fact.pairs.clone());
            signs.push(1f32);
            weights.push(fact.weight);
            for _ in 0..self.config.negatives {
                let mut neg = fact.pairs.clone();
                let j = rng.gen_range(0..neg.len());
                let t = neg[j].type_id;
                let n = self.vocab.sizes[t.0];
                if n < 2 {
                    continue;
                }
                // Another value of the same type, not already in the fact.
                let mut v = rng.gen_range(0..n - 1);
                if v >= neg[j].value.0 {
                    v += 1;
                }
                let corrupted = Feature::new(t, ValueId(v));
                if fact.pairs.contains(&corrupted) {
                    continue;
                }
                neg[j] = corrupted;
                facts.push(neg);
                signs.push(-1.0);
                weights.push(fact.weight / self.config.negatives as f32);
            }
        }
        let scores = self.score(&facts)?;
        let y = Tensor::from_vec(signs, facts.len(), &self.device)?;
        let per = softplus(&(scores * y)?.neg()?)?;
        crate::transformer::weighted_mean(&per, &weights, &self.device)
    }
}

impl KnowledgeModel for Nalp {
    fn name(&self) -> String {
        "nalp".into()
    }

    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn default_threshold(&self) -> f64 {
        self.threshold
    }

    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> std::result::Result<Vec<Distribution>, KnowledgeError> {
        let n = self.vocab.sizes[query.0];
        // Every candidate of every evidence set: one forward pass.
        let mut facts = Vec::with_capacity(evidence.len() * n);
        for e in evidence {
            let k = known(e, query);
            for v in 0..n {
                let mut f = k.clone();
                f.push(Feature::new(query, ValueId(v)));
                facts.push(f);
            }
        }
        if facts.is_empty() {
            return Ok(Vec::new());
        }
        let run = || -> Result<Vec<f32>> {
            let s = candle_nn::ops::sigmoid(&self.score(&facts)?)?;
            Ok(s.to_vec1::<f32>()?)
        };
        let scores = run().map_err(|e| knowledge_error("nalp", e))?;
        scores.chunks(n).map(|c| normalise("nalp", c)).collect()
    }
}
