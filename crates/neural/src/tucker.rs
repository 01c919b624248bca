//! TuckER+ (paper section (iv), after Liu et al.): TuckER (Balažević et al., 2019) trained on
//! every binary relation between the role-value entities of each instance, then used for
//! n-ary queries by averaging.
//!
//! Entities are the flat schema values; a relation is an ordered pair of types
//! (`colour -> room`). For a subject `s` and relation `r`, TuckER scores every object `o`:
//!
//! ```text
//! φ(s, r, o) = W ×₁ e_s ×₂ w_r ×₃ e_o
//! P(v | evidence) ∝ mean_{k ∈ evidence} σ(φ(k, (type k → q), v)),  v ∈ V_q
//! ```
//!
//! trained 1-N with binary cross-entropy and label smoothing, with TuckER's three dropouts.
//! Layer normalisation stands where TuckER has batch normalisation: it keeps a prediction
//! independent of the other rows of its batch, so batched and one-by-one inference agree
//! exactly.

use crate::batch::{known, normalise, Vocab};
use crate::init::dropout;
use crate::norm::{layer_norm, LayerNorm};
use crate::transformer::smoothed_bce;
use crate::{knowledge_error, Network, Result};
use candle_core::{DType, Device, Module, Tensor, Var};
use candle_nn::{embedding, Embedding, VarBuilder, VarMap};
use clarifind_core::corpus::Instance;
use clarifind_core::{Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId};
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuckerConfig {
    pub entity_dim: usize,
    pub relation_dim: usize,
    pub input_dropout: f64,
    pub hidden_dropout1: f64,
    pub hidden_dropout2: f64,
    pub label_smoothing: f64,
}

impl Default for TuckerConfig {
    /// TuckER's relation size and dropouts (d_r = 30, 0.3/0.4/0.5) with d_e = 100 instead of
    /// 200: the schema has 140 entities, and the core tensor (d_r × d_e²) dominates the
    /// cost of an epoch on a CPU.
    fn default() -> Self {
        Self {
            entity_dim: 100,
            relation_dim: 30,
            input_dropout: 0.3,
            hidden_dropout1: 0.4,
            hidden_dropout2: 0.5,
            label_smoothing: 0.1,
        }
    }
}

pub struct Tucker {
    schema: Schema,
    vocab: Vocab,
    pub config: TuckerConfig,
    threshold: f64,
    varmap: VarMap,
    device: Device,
    entity_emb: Embedding,
    relation_emb: Embedding,
    core: Tensor,
    norm0: LayerNorm,
    norm1: LayerNorm,
}

/// One (subject, relation) with all true objects of the instance.
#[derive(Debug, Clone)]
pub struct BinaryExample {
    pub subject: u32,
    pub relation: u32,
    pub objects: Vec<usize>,
    pub weight: f32,
}

impl Tucker {
    pub fn new(schema: &Schema, config: TuckerConfig, threshold: f64) -> Result<Self> {
        let device = Device::Cpu;
        let vocab = Vocab::new(schema);
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
        let (de, dr) = (config.entity_dim, config.relation_dim);
        let entity_emb = embedding(vocab.num_values, de, vb.pp("entity_emb"))?;
        let relation_emb = embedding(vocab.num_types * vocab.num_types, dr, vb.pp("relation_emb"))?;
        let core = vb.get_with_hints((dr, de * de), "core", candle_nn::Init::Const(0.0))?;
        let norm0 = layer_norm(de, 1e-5, vb.pp("norm0"))?;
        let norm1 = layer_norm(de, 1e-5, vb.pp("norm1"))?;
        Ok(Self {
            schema: schema.clone(),
            vocab,
            config,
            threshold,
            varmap,
            device,
            entity_emb,
            relation_emb,
            core,
            norm0,
            norm1,
        })
    }

    fn relation(&self, from: TypeId, to: TypeId) -> u32 {
        (from.0 * self.vocab.num_types + to.0) as u32
    }

    /// φ(s, r, ·) for every entity: `[batch, values]`.
    fn logits(
        &self,
        subjects: &[u32],
        relations: &[u32],
        mut rng: Option<&mut StdRng>,
    ) -> Result<Tensor> {
        let b = subjects.len();
        let de = self.config.entity_dim;
        let s = Tensor::from_vec(subjects.to_vec(), b, &self.device)?;
        let r = Tensor::from_vec(relations.to_vec(), b, &self.device)?;
        let mut drop = |x: Tensor, p: f64| -> Result<Tensor> {
            match rng.as_deref_mut() {
                Some(g) => dropout(&x, p, g),
                None => Ok(x),
            }
        };
        let e = self.norm0.forward(&self.entity_emb.forward(&s)?)?;
        let e = drop(e, self.config.input_dropout)?;
        let w = self
            .relation_emb
            .forward(&r)?
            .matmul(&self.core)?
            .reshape((b, de, de))?;
        let w = drop(w, self.config.hidden_dropout1)?;
        let x = e.unsqueeze(1)?.matmul(&w)?.squeeze(1)?;
        let x = self.norm1.forward(&x)?;
        let x = drop(x, self.config.hidden_dropout2)?;
        Ok(x.matmul(&self.entity_emb.embeddings().t()?)?)
    }
}

impl Network for Tucker {
    type Example = BinaryExample;

    fn parameters(&self) -> Vec<(String, Var)> {
        crate::sorted_parameters(&self.varmap)
    }

    fn examples(&self, instances: &[&Instance]) -> Vec<BinaryExample> {
        let mut out = Vec::new();
        for inst in instances {
            for &s in &inst.features {
                let mut to_types: Vec<TypeId> = inst
                    .features
                    .iter()
                    .map(|f| f.type_id)
                    .filter(|&t| t != s.type_id)
                    .collect();
                to_types.sort();
                to_types.dedup();
                for t in to_types {
                    out.push(BinaryExample {
                        subject: self.vocab.flat(s) as u32,
                        relation: self.relation(s.type_id, t),
                        objects: inst
                            .features
                            .iter()
                            .filter(|f| f.type_id == t)
                            .map(|&f| self.vocab.flat(f))
                            .collect(),
                        weight: inst.weight as f32,
                    });
                }
            }
        }
        out
    }

    fn loss(&self, batch: &[BinaryExample], rng: &mut StdRng) -> Result<Tensor> {
        let subjects: Vec<u32> = batch.iter().map(|e| e.subject).collect();
        let relations: Vec<u32> = batch.iter().map(|e| e.relation).collect();
        let logits = self.logits(&subjects, &relations, Some(rng))?;
        let targets: Vec<&[usize]> = batch.iter().map(|e| e.objects.as_slice()).collect();
        let weights: Vec<f32> = batch.iter().map(|e| e.weight).collect();
        smoothed_bce(
            &logits,
            &targets,
            &weights,
            self.config.label_smoothing,
            &self.device,
        )
    }
}

impl KnowledgeModel for Tucker {
    fn name(&self) -> String {
        "tucker+".into()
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
        let off = self.vocab.offsets[query.0];
        let n = self.vocab.sizes[query.0];
        // Every (evidence set, known feature) pair of the batch in one forward pass.
        let mut subjects = Vec::new();
        let mut relations = Vec::new();
        let mut owner = Vec::new();
        for (i, e) in evidence.iter().enumerate() {
            for f in known(e, query) {
                subjects.push(self.vocab.flat(f) as u32);
                relations.push(self.relation(f.type_id, query));
                owner.push(i);
            }
        }
        let mut sums = vec![vec![0f32; n]; evidence.len()];
        let mut counts = vec![0usize; evidence.len()];
        if !subjects.is_empty() {
            let run = || -> Result<Vec<Vec<f32>>> {
                let logits = self.logits(&subjects, &relations, None)?;
                let s = candle_nn::ops::sigmoid(&logits.narrow(1, off, n)?)?;
                Ok(s.to_vec2::<f32>()?)
            };
            let scores = run().map_err(|e| knowledge_error("tucker+", e))?;
            for (row, &i) in scores.iter().zip(&owner) {
                for (acc, x) in sums[i].iter_mut().zip(row) {
                    *acc += x;
                }
                counts[i] += 1;
            }
        }
        sums.iter()
            .zip(&counts)
            .map(|(s, &c)| {
                if c == 0 {
                    // Nothing known: no binary score to average, so every value is equal.
                    normalise("tucker+", &vec![1.0; n])
                } else {
                    normalise("tucker+", s)
                }
            })
            .collect()
    }
}
