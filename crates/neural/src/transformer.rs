//! The masked role-value Transformer of LINK (Liu et al., RSS 2021), as used by the paper.
//!
//! One token per known (type, value) pair, embedded as `type_emb(t) + value_emb(v)`, and one
//! query token `(query type, MASK)`; no positional embedding, since a set of features has no
//! order. A post-norm encoder (2 layers, 4 heads, d = 200, feed-forward 512, ReLU, dropout
//! 0.1) reads them; the output at the mask goes through a linear layer and is scored
//! against every value embedding by dot product, and a sigmoid gives each value's score:
//!
//! ```text
//! h = Encoder([e(q, MASK); e(t_1, v_1); ...])_0
//! s_v = σ( (W h + b) · value_emb(v) + c_v )
//! P(v | evidence) = s_v / Σ_{u ∈ V_q} s_u
//! ```
//!
//! Training masks each type of each instance in turn (several values = several positive
//! targets) with binary cross-entropy on smoothed labels.

use crate::batch::{encode, known, normalise, Encoded, Vocab};
use crate::dense::Threads;
use crate::fast;
use crate::init::dropout;
use crate::norm::{layer_norm, LayerNorm};
use crate::{knowledge_error, Network, Result};
use candle_core::backprop::GradStore;
use candle_core::{DType, Device, Module, Tensor, Var, D};
use candle_nn::{embedding, linear, Embedding, Linear, VarBuilder, VarMap};
use clarifind_core::corpus::Instance;
use clarifind_core::{
    Distribution, Evidence, Feature, KnowledgeError, KnowledgeModel, Schema, TypeId, ValueId,
};
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformerConfig {
    pub d_model: usize,
    pub heads: usize,
    pub layers: usize,
    pub feed_forward: usize,
    pub dropout: f64,
    pub label_smoothing: f64,
    /// Sparse views per masked example: besides the full evidence, this many copies that
    /// keep the class and a random 0 to 3 of the other known features, as people
    /// describe things ("the toothbrush", "the white book"). 0 is LINK's training (full
    /// evidence only); files written before this option read as 0.
    #[serde(default)]
    pub sparse_views: usize,
    /// Types (by name) that a sparse view of an instance lacking them may state anyway,
    /// each with probability 1/2, drawn from the training instances' distribution of that
    /// type for the instance's class. Why: the corpus's sources state colours and
    /// materials per class (ViComTe) apart from rooms, and only AI2-THOR (four room types)
    /// and TidyBot state them with a room. Trained on the instances as they are, a colour
    /// in the evidence tells the network which source an instance came from, and "the blue
    /// chair" is kept out of a garage; people describe colours and materials wherever the
    /// thing is. Off by default: `["colour", "material"]` lost on validation
    /// (docs/models.md). Files written before this option read as none.
    #[serde(default)]
    pub impute_from_class: Vec<String>,
}

impl Default for TransformerConfig {
    /// LINK's published settings, plus one sparse view per example.
    fn default() -> Self {
        Self {
            d_model: 200,
            heads: 4,
            layers: 2,
            feed_forward: 512,
            dropout: 0.1,
            label_smoothing: 0.1,
            sparse_views: 1,
            impute_from_class: Vec::new(),
        }
    }
}

/// The known features a person might give: the class (when known and not the query) and
/// a random 0 to 3 of the rest, drawn with `rng`.
pub fn sparse_view(known: &[Feature], class: Option<TypeId>, rng: &mut StdRng) -> Vec<Feature> {
    use rand::seq::SliceRandom;
    use rand::Rng;
    let (mut keep, mut rest): (Vec<Feature>, Vec<Feature>) =
        known.iter().partition(|f| Some(f.type_id) == class);
    let k = rng.gen_range(0..=rest.len().min(3));
    rest.shuffle(rng);
    keep.extend(rest.into_iter().take(k));
    keep.sort();
    keep
}

/// Per class, the weighted values of the imputed types that the training instances
/// state with it (`TransformerConfig::impute_from_class`).
pub struct ClassAttributes {
    class: Option<TypeId>,
    /// (class value, type) → its values with their summed instance weight.
    table: std::collections::HashMap<(ValueId, TypeId), Vec<(ValueId, f64)>>,
    /// The imputed types, in the order they are tried.
    types: Vec<TypeId>,
}

impl ClassAttributes {
    /// Counts `types` (names; `Transformer::new` refuses those the schema lacks, and
    /// the class) per class over `instances`.
    pub fn count(
        schema: &Schema,
        class: Option<TypeId>,
        types: &[String],
        instances: &[&Instance],
    ) -> Self {
        let mut types: Vec<TypeId> = types
            .iter()
            .filter_map(|t| schema.type_id(t))
            .filter(|&t| Some(t) != class)
            .collect();
        types.sort();
        types.dedup();
        let mut table: std::collections::HashMap<(ValueId, TypeId), Vec<(ValueId, f64)>> =
            Default::default();
        for inst in instances {
            let classes = inst.features.iter().filter(|f| Some(f.type_id) == class);
            for c in classes {
                for f in inst.features.iter().filter(|f| types.contains(&f.type_id)) {
                    let row = table.entry((c.value, f.type_id)).or_default();
                    match row.iter_mut().find(|(v, _)| *v == f.value) {
                        Some((_, w)) => *w += inst.weight,
                        None => row.push((f.value, inst.weight)),
                    }
                }
            }
        }
        // A stable order, so that draws do not depend on the instances' order.
        for row in table.values_mut() {
            row.sort_by_key(|(v, _)| *v);
        }
        Self {
            class,
            table,
            types,
        }
    }

    /// Adds to `view`, for each imputed type that `features` (the instance) does not state
    /// and that is not `hidden`, with probability 1/2, one value drawn from the class's
    /// distribution of that type.
    pub fn add_to(
        &self,
        view: &mut Vec<Feature>,
        features: &[Feature],
        hidden: &[TypeId],
        rng: &mut StdRng,
    ) {
        use rand::Rng;
        let Some(c) = features.iter().find(|f| Some(f.type_id) == self.class) else {
            return;
        };
        if !view.contains(c) {
            return;
        }
        for &t in &self.types {
            if hidden.contains(&t) || features.iter().any(|f| f.type_id == t) {
                continue;
            }
            let Some(row) = self.table.get(&(c.value, t)) else {
                continue;
            };
            if !rng.gen_bool(0.5) {
                continue;
            }
            let total: f64 = row.iter().map(|(_, w)| w).sum();
            let mut pick = rng.gen_range(0.0..1.0) * total;
            let mut chosen = row[row.len() - 1].0;
            for &(v, w) in row {
                if pick < w {
                    chosen = v;
                    break;
                }
                pick -= w;
            }
            view.push(Feature::new(t, chosen));
        }
        view.sort();
    }
}

struct EncoderLayer {
    qkv: Linear,
    out: Linear,
    norm1: LayerNorm,
    ff1: Linear,
    ff2: Linear,
    norm2: LayerNorm,
    heads: usize,
}

impl EncoderLayer {
    fn new(c: &TransformerConfig, vb: VarBuilder) -> candle_core::Result<Self> {
        let d = c.d_model;
        Ok(Self {
            qkv: linear(d, 3 * d, vb.pp("qkv"))?,
            out: linear(d, d, vb.pp("out"))?,
            norm1: layer_norm(d, 1e-5, vb.pp("norm1"))?,
            ff1: linear(d, c.feed_forward, vb.pp("ff1"))?,
            ff2: linear(c.feed_forward, d, vb.pp("ff2"))?,
            norm2: layer_norm(d, 1e-5, vb.pp("norm2"))?,
            heads: c.heads,
        })
    }

    /// x = LN(x + Drop(MHA(x))); x = LN(x + Drop(W2 Drop(ReLU(W1 x)))).
    fn forward(
        &self,
        x: &Tensor,
        key_bias: &Tensor,
        p: f64,
        rng: &mut Option<&mut StdRng>,
    ) -> Result<Tensor> {
        let (b, l, d) = x.dims3()?;
        let h = self.heads;
        let dh = d / h;
        let qkv = self
            .qkv
            .forward(x)?
            .reshape((b, l, 3, h, dh))?
            .permute((2, 0, 3, 1, 4))?;
        let q = qkv.get(0)?.contiguous()?;
        let k = qkv.get(1)?.contiguous()?;
        let v = qkv.get(2)?.contiguous()?;
        let scores = (q.matmul(&k.t()?)? / (dh as f64).sqrt())?
            .broadcast_add(&key_bias.reshape((b, 1, 1, l))?)?;
        // The composed softmax: its backward pass is autograd's own.
        let attn = candle_nn::ops::softmax(&scores, D::Minus1)?;
        let a = attn.matmul(&v)?.transpose(1, 2)?.reshape((b, l, d))?;
        let a = self.out.forward(&a)?;
        let a = drop(a, p, rng)?;
        let x = self.norm1.forward(&(x + a)?)?;
        let f = drop(self.ff1.forward(&x)?.relu()?, p, rng)?;
        let f = drop(self.ff2.forward(&f)?, p, rng)?;
        Ok(self.norm2.forward(&(x + f)?)?)
    }
}

fn drop(x: Tensor, p: f64, rng: &mut Option<&mut StdRng>) -> Result<Tensor> {
    match rng {
        Some(r) => dropout(&x, p, r),
        None => Ok(x),
    }
}

pub struct Transformer {
    schema: Schema,
    vocab: Vocab,
    pub config: TransformerConfig,
    threshold: f64,
    varmap: VarMap,
    device: Device,
    type_emb: Embedding,
    value_emb: Embedding,
    layers: Vec<EncoderLayer>,
    head: Linear,
    value_bias: Tensor,
}

/// One masked instance: the other known pairs, the masked type and its true values.
#[derive(Debug, Clone)]
pub struct MaskedExample {
    pub known: Vec<Feature>,
    pub query: TypeId,
    pub targets: Vec<usize>,
    pub weight: f32,
}

impl Transformer {
    pub fn new(schema: &Schema, config: TransformerConfig, threshold: f64) -> Result<Self> {
        if config.heads == 0 || !config.d_model.is_multiple_of(config.heads) {
            return Err(crate::NeuralError::Training(format!(
                "d_model {} is not a multiple of heads {}",
                config.d_model, config.heads
            )));
        }
        let class = schema.type_id("class");
        if let Some(t) = config
            .impute_from_class
            .iter()
            .find(|t| schema.type_id(t).is_none() || schema.type_id(t) == class)
        {
            return Err(crate::NeuralError::Training(format!(
                "impute_from_class names '{t}', which is not an attribute type of the schema \
                 (one of: {})",
                schema
                    .types()
                    .iter()
                    .filter(|x| schema.type_id(&x.name) != class)
                    .map(|x| x.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let device = Device::Cpu;
        let vocab = Vocab::new(schema);
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
        let d = config.d_model;
        let type_emb = embedding(vocab.num_types + 1, d, vb.pp("type_emb"))?;
        let value_emb = embedding(vocab.num_values + 2, d, vb.pp("value_emb"))?;
        let layers = (0..config.layers)
            .map(|i| EncoderLayer::new(&config, vb.pp(format!("layers.{i}"))))
            .collect::<candle_core::Result<Vec<_>>>()?;
        let head = linear(d, d, vb.pp("head"))?;
        let value_bias =
            vb.get_with_hints(vocab.num_values, "value_bias", candle_nn::Init::Const(0.0))?;
        Ok(Self {
            schema: schema.clone(),
            vocab,
            config,
            threshold,
            varmap,
            device,
            type_emb,
            value_emb,
            layers,
            head,
            value_bias,
        })
    }

    /// Scores (logits) of every value for each row: `[batch, values]`.
    fn logits(&self, enc: &Encoded, mut rng: Option<&mut StdRng>) -> Result<Tensor> {
        let p = self.config.dropout;
        let x = (self.type_emb.forward(&enc.types)? + self.value_emb.forward(&enc.values)?)?;
        let mut x = drop(x, p, &mut rng)?;
        for layer in &self.layers {
            x = layer.forward(&x, &enc.key_bias, p, &mut rng)?;
        }
        let h = x.narrow(1, 0, 1)?.squeeze(1)?;
        let h = self.head.forward(&h)?;
        let values = self
            .value_emb
            .embeddings()
            .narrow(0, 0, self.vocab.num_values)?;
        Ok(h.matmul(&values.t()?)?.broadcast_add(&self.value_bias)?)
    }

    /// The sigmoid scores of the query type's values for each row, by the hand-written
    /// forward pass ([`crate::fast`]).
    fn scores(&self, rows: &[(Vec<Feature>, TypeId)], query: TypeId) -> Result<Vec<Vec<f32>>> {
        let packed = self.pack(rows)?;
        let off = self.vocab.offsets[query.0];
        let range = off..off + self.vocab.sizes[query.0];
        fast::with_weights(
            &self.parameter_tensors()?,
            self.config.d_model,
            self.config.heads,
            |w| Ok(fast::scores(w, &packed, range, Threads::from_env())),
        )
    }

    /// The same scores through candle's generic ops ([`Transformer::logits`]): the
    /// readable form of the network, which the tests hold the fast path to.
    pub fn reference_scores(
        &self,
        rows: &[(Vec<Feature>, TypeId)],
        query: TypeId,
    ) -> Result<Vec<Vec<f32>>> {
        let enc = encode(&self.vocab, rows, &self.device)?;
        let logits = self.logits(&enc, None)?;
        let off = self.vocab.offsets[query.0];
        let n = self.vocab.sizes[query.0];
        let s = candle_nn::ops::sigmoid(&logits.narrow(1, off, n)?)?;
        Ok(s.to_vec2::<f32>()?)
    }

    /// Every parameter in the order [`crate::fast`] reads them: the embeddings, the head,
    /// the value bias, then each layer's twelve.
    fn parameter_tensors(&self) -> Result<Vec<&Tensor>> {
        fn bias(l: &Linear) -> Result<&Tensor> {
            l.bias()
                .ok_or_else(|| crate::NeuralError::Training("linear layer without bias".into()))
        }
        let mut t = vec![
            self.type_emb.embeddings(),
            self.value_emb.embeddings(),
            self.head.weight(),
            bias(&self.head)?,
            &self.value_bias,
        ];
        for l in &self.layers {
            t.extend([
                l.qkv.weight(),
                bias(&l.qkv)?,
                l.out.weight(),
                bias(&l.out)?,
                l.norm1.weight(),
                l.norm1.bias(),
                l.ff1.weight(),
                bias(&l.ff1)?,
                l.ff2.weight(),
                bias(&l.ff2)?,
                l.norm2.weight(),
                l.norm2.bias(),
            ]);
        }
        Ok(t)
    }

    /// Rows of (known features, query) as packed token ids: the query token first.
    fn pack(&self, rows: &[(Vec<Feature>, TypeId)]) -> Result<fast::Rows> {
        let mut packed = fast::Rows {
            types: Vec::new(),
            values: Vec::new(),
            starts: vec![0],
        };
        let outside = |e: clarifind_core::SchemaError| crate::NeuralError::Training(e.to_string());
        for (features, query) in rows {
            self.schema.check_type(*query).map_err(outside)?;
            packed.types.push(query.0);
            packed.values.push(self.vocab.mask_value());
            for f in features {
                self.schema.check(*f).map_err(outside)?;
                packed.types.push(f.type_id.0);
                packed.values.push(self.vocab.flat(*f));
            }
            packed.starts.push(packed.types.len());
        }
        Ok(packed)
    }
}

/// Binary cross-entropy with logits, element-wise: softplus(x) − y·x, computed stably.
pub(crate) fn bce_with_logits(x: &Tensor, y: &Tensor) -> Result<Tensor> {
    let softplus = (x.relu()? + (x.abs()?.neg()?.exp()? + 1.0)?.log()?)?;
    Ok((softplus - (x * y)?)?)
}

/// Binary cross-entropy of `[rows, values]` logits against multi-hot targets smoothed by
/// `eps` (positives 1 − ε + ε/V, negatives ε/V), averaged per row, then weighted over rows.
pub(crate) fn smoothed_bce(
    logits: &Tensor,
    targets: &[&[usize]],
    weights: &[f32],
    eps: f64,
    device: &Device,
) -> Result<Tensor> {
    let (rows, v) = logits.dims2()?;
    let mut y = vec![(eps / v as f64) as f32; rows * v];
    for (i, t) in targets.iter().enumerate() {
        for &j in *t {
            y[i * v + j] = (1.0 - eps + eps / v as f64) as f32;
        }
    }
    let y = Tensor::from_vec(y, (rows, v), device)?;
    let per_row = bce_with_logits(logits, &y)?.mean(D::Minus1)?;
    weighted_mean(&per_row, weights, device)
}

/// Mean over rows of per-row losses, weighted.
pub(crate) fn weighted_mean(per_row: &Tensor, weights: &[f32], device: &Device) -> Result<Tensor> {
    let w = Tensor::from_vec(weights.to_vec(), weights.len(), device)?;
    let total: f32 = weights.iter().sum::<f32>().max(1e-12);
    Ok(((per_row * &w)?.sum_all()? / f64::from(total))?)
}

impl Network for Transformer {
    type Example = MaskedExample;

    fn parameters(&self) -> Vec<(String, Var)> {
        crate::sorted_parameters(&self.varmap)
    }

    fn examples(&self, instances: &[&Instance]) -> Vec<MaskedExample> {
        use rand::SeedableRng;
        let s = &self.schema;
        let class = s.type_id("class");
        let imputed = ClassAttributes::count(s, class, &self.config.impute_from_class, instances);
        let mut out = Vec::new();
        // Seeded per instance position, so the views do not depend on batch order.
        for (i, inst) in instances.iter().enumerate() {
            let mut rng = StdRng::seed_from_u64(0x5eed_0000 + i as u64);
            let mut types: Vec<TypeId> = inst.features.iter().map(|f| f.type_id).collect();
            types.dedup();
            types.sort();
            types.dedup();
            for &t in &types {
                // The room is predicted before the location is known: hide both.
                let hidden: Vec<TypeId> = if t == s.room() {
                    vec![t, s.location()]
                } else {
                    vec![t]
                };
                let known: Vec<Feature> = inst
                    .features
                    .iter()
                    .copied()
                    .filter(|f| !hidden.contains(&f.type_id))
                    .collect();
                let targets: Vec<usize> = inst
                    .features
                    .iter()
                    .filter(|f| f.type_id == t)
                    .map(|&f| self.vocab.flat(f))
                    .collect();
                let mut sorted = known.clone();
                sorted.sort();
                for _ in 0..self.config.sparse_views {
                    let mut view = sparse_view(&known, class, &mut rng);
                    imputed.add_to(&mut view, &inst.features, &hidden, &mut rng);
                    if view != sorted {
                        out.push(MaskedExample {
                            known: view,
                            query: t,
                            targets: targets.clone(),
                            weight: inst.weight as f32,
                        });
                    }
                }
                out.push(MaskedExample {
                    known,
                    query: t,
                    targets,
                    weight: inst.weight as f32,
                });
            }
        }
        out
    }

    /// The loss in candle's ops, differentiated by autograd: the reference that
    /// [`Network::loss_and_gradients`] (by hand) is tested against.
    fn loss(&self, batch: &[MaskedExample], rng: &mut StdRng) -> Result<Tensor> {
        let rows: Vec<(Vec<Feature>, TypeId)> =
            batch.iter().map(|e| (e.known.clone(), e.query)).collect();
        let enc = encode(&self.vocab, &rows, &self.device)?;
        let logits = self.logits(&enc, Some(rng))?;
        let targets: Vec<&[usize]> = batch.iter().map(|e| e.targets.as_slice()).collect();
        let weights: Vec<f32> = batch.iter().map(|e| e.weight).collect();
        smoothed_bce(
            &logits,
            &targets,
            &weights,
            self.config.label_smoothing,
            &self.device,
        )
    }

    fn loss_and_gradients(
        &self,
        batch: &[MaskedExample],
        rng: &mut StdRng,
    ) -> Result<(f64, GradStore)> {
        self.fast_loss_and_gradients(batch, rng)
    }
}

impl Transformer {
    /// The hand-written loss and backward pass ([`crate::fast`]), as `GradStore` for Adam.
    fn fast_loss_and_gradients(
        &self,
        batch: &[MaskedExample],
        rng: &mut StdRng,
    ) -> Result<(f64, GradStore)> {
        let rows: Vec<(Vec<Feature>, TypeId)> =
            batch.iter().map(|e| (e.known.clone(), e.query)).collect();
        let packed = self.pack(&rows)?;
        let targets: Vec<&[usize]> = batch.iter().map(|e| e.targets.as_slice()).collect();
        let weights: Vec<f32> = batch.iter().map(|e| e.weight).collect();
        let params = self.parameter_tensors()?;
        let g = fast::with_weights(&params, self.config.d_model, self.config.heads, |w| {
            let targets = fast::Targets {
                values: &targets,
                weights: &weights,
                smoothing: self.config.label_smoothing,
            };
            Ok(fast::loss_and_gradients(
                w,
                &packed,
                &targets,
                self.config.dropout,
                rng,
                Threads::from_env(),
            ))
        })?;
        let mut store = GradStore::default();
        for (p, grad) in params.into_iter().zip(g.tensors) {
            store.insert(p, Tensor::from_vec(grad, p.dims(), &self.device)?);
        }
        Ok((g.loss, store))
    }
}

impl KnowledgeModel for Transformer {
    fn name(&self) -> String {
        "transformer".into()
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
        if evidence.is_empty() {
            return Ok(Vec::new());
        }
        let rows: Vec<(Vec<Feature>, TypeId)> =
            evidence.iter().map(|e| (known(e, query), query)).collect();
        let scores = self
            .scores(&rows, query)
            .map_err(|e| knowledge_error("transformer", e))?;
        scores.iter().map(|s| normalise("transformer", s)).collect()
    }
}
