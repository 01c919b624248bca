//! The Transformer's forward and backward pass written out over [`crate::dense`], for the
//! two paths people wait on: the information-gain decision (a batch of short evidence sets)
//! and the training step. [`crate::transformer`] keeps the same network in candle ops as
//! the readable form and as the oracle the tests compare these gradients with.
//!
//! What the hand-written pass does that the generic one cannot:
//! - rows are packed without padding (a row of 3 tokens costs 3 tokens, not the batch's
//!   longest), and attention runs within each row;
//! - only the mask token's output is read, so the last layer computes keys and values for
//!   every token but queries, attention, the feed-forward block and the norms for the mask
//!   token alone;
//! - a decision scores only the query type's values, not all of them;
//! - the weights are read in place from candle's storage (no copy per call).
//!
//! Layer equations (post-norm, as LINK and `transformer.rs`):
//! x₁ = LN₁(x + Drop(W_o MHA(x) + b_o)), x₂ = LN₂(x₁ + Drop(W₂ Drop(ReLU(W₁ x₁ + b₁)) + b₂)).

use crate::dense::{
    add_column_sums, dot, layer_norm, layer_norm_backward, linear, matmul, softmax, Mat,
    Normalised, Threads,
};
use crate::{NeuralError, Result};
use candle_core::{Storage, Tensor};
use rand::rngs::StdRng;
use rand::RngCore;

const LAYER_NORM_EPS: f32 = 1e-5;

/// Parameters of one encoder layer, borrowed.
pub(crate) struct LayerWeights<'a> {
    pub qkv_w: &'a [f32],
    pub qkv_b: &'a [f32],
    pub out_w: &'a [f32],
    pub out_b: &'a [f32],
    pub norm1_w: &'a [f32],
    pub norm1_b: &'a [f32],
    pub ff1_w: &'a [f32],
    pub ff1_b: &'a [f32],
    pub ff2_w: &'a [f32],
    pub ff2_b: &'a [f32],
    pub norm2_w: &'a [f32],
    pub norm2_b: &'a [f32],
}

/// Every parameter of the network, borrowed, in [`Weights::ORDER`] order.
pub(crate) struct Weights<'a> {
    pub type_emb: &'a [f32],
    pub value_emb: &'a [f32],
    pub head_w: &'a [f32],
    pub head_b: &'a [f32],
    pub value_bias: &'a [f32],
    pub layers: Vec<LayerWeights<'a>>,
    pub d: usize,
    pub heads: usize,
}

impl<'a> Weights<'a> {
    /// Slices in the order of `Transformer::parameter_tensors`: the five network-wide
    /// tensors, then twelve per layer.
    fn from_slices(s: &[&'a [f32]], d: usize, heads: usize) -> Result<Self> {
        if s.len() < 5 || !(s.len() - 5).is_multiple_of(12) {
            return Err(NeuralError::Training(format!(
                "{} parameter tensors do not make a Transformer",
                s.len()
            )));
        }
        let layers = s[5..]
            .chunks_exact(12)
            .map(|l| LayerWeights {
                qkv_w: l[0],
                qkv_b: l[1],
                out_w: l[2],
                out_b: l[3],
                norm1_w: l[4],
                norm1_b: l[5],
                ff1_w: l[6],
                ff1_b: l[7],
                ff2_w: l[8],
                ff2_b: l[9],
                norm2_w: l[10],
                norm2_b: l[11],
            })
            .collect();
        Ok(Self {
            type_emb: s[0],
            value_emb: s[1],
            head_w: s[2],
            head_b: s[3],
            value_bias: s[4],
            layers,
            d,
            heads,
        })
    }
}

/// Runs `f` over the parameters read in place from candle's CPU storage. The read locks
/// are held while `f` runs, so nothing can change the weights under it.
pub(crate) fn with_weights<R>(
    tensors: &[&Tensor],
    d: usize,
    heads: usize,
    f: impl FnOnce(&Weights) -> Result<R>,
) -> Result<R> {
    let guards: Vec<_> = tensors.iter().map(|t| t.storage_and_layout()).collect();
    let mut slices = Vec::with_capacity(tensors.len());
    for (t, (storage, layout)) in tensors.iter().zip(&guards) {
        let Storage::Cpu(cpu) = &**storage else {
            return Err(NeuralError::Training(
                "the fast path reads CPU tensors only".into(),
            ));
        };
        if !layout.is_contiguous() {
            return Err(NeuralError::Training(format!(
                "parameter of shape {:?} is not contiguous",
                t.dims()
            )));
        }
        let all = cpu.as_slice::<f32>()?;
        let start = layout.start_offset();
        let part = all.get(start..start + t.elem_count()).ok_or_else(|| {
            NeuralError::Training(format!(
                "parameter of shape {:?} out of its storage",
                t.dims()
            ))
        })?;
        slices.push(part);
    }
    f(&Weights::from_slices(&slices, d, heads)?)
}

/// A batch of token rows packed end to end: row `r` is tokens `starts[r]..starts[r + 1]`,
/// its first token the query `(query type, MASK)`.
pub(crate) struct Rows {
    pub types: Vec<usize>,
    pub values: Vec<usize>,
    pub starts: Vec<usize>,
}

impl Rows {
    pub fn len(&self) -> usize {
        self.starts.len() - 1
    }
    fn tokens(&self) -> usize {
        self.types.len()
    }

    /// Rows `0..at` and `at..`, each packed on its own.
    fn split(&self, at: usize) -> (Rows, Rows) {
        let cut = self.starts[at];
        let first = Rows {
            types: self.types[..cut].to_vec(),
            values: self.values[..cut].to_vec(),
            starts: self.starts[..=at].to_vec(),
        };
        let second = Rows {
            types: self.types[cut..].to_vec(),
            values: self.values[cut..].to_vec(),
            starts: self.starts[at..].iter().map(|s| s - cut).collect(),
        };
        (first, second)
    }
}

/// Dropout masks (0 or 1/keep) drawn from the training generator; none at inference.
struct Dropout<'r> {
    keep: f64,
    rng: Option<&'r mut StdRng>,
}

impl Dropout<'_> {
    fn mask(&mut self, n: usize) -> Option<Vec<f32>> {
        let rng = self.rng.as_deref_mut()?;
        if self.keep >= 1.0 {
            return None;
        }
        // One 32-bit draw an element: keep when below keep · 2³².
        let cut = (self.keep * 4_294_967_296.0) as u64;
        let scale = (1.0 / self.keep) as f32;
        Some(
            (0..n)
                .map(|_| {
                    if u64::from(rng.next_u32()) < cut {
                        scale
                    } else {
                        0.0
                    }
                })
                .collect(),
        )
    }
}

fn apply(x: &mut [f32], mask: &Option<Vec<f32>>) {
    if let Some(m) = mask {
        for (v, k) in x.iter_mut().zip(m) {
            *v *= k;
        }
    }
}

/// What one layer's backward pass needs from its forward pass.
struct LayerCache {
    /// Output tokens: (token index, row) — every token, or the mask tokens only.
    outs: Vec<(usize, usize)>,
    /// The layer's input at the output tokens (all tokens: `None`, read the input itself).
    x_out: Option<Vec<f32>>,
    q: Vec<f32>,
    kv: Vec<f32>,
    /// Attention weights: output token `o`, head `h` at `p_start[o] + h · len(row)`.
    p: Vec<f32>,
    p_start: Vec<usize>,
    attended: Vec<f32>,
    m1: Option<Vec<f32>>,
    x1: Vec<f32>,
    n1: Normalised,
    f1: Vec<f32>,
    m2: Option<Vec<f32>>,
    m3: Option<Vec<f32>>,
    n2: Normalised,
}

/// Which tokens carry equal input rows: the first layer's input at inference is the
/// embedding of (type, value) alone, and a decision's evidence sets share most tokens.
struct Distinct {
    /// One token of each distinct input row.
    representatives: Vec<usize>,
    /// For every token, the index of its row among the representatives.
    of: Vec<usize>,
}

impl Distinct {
    fn of_tokens(rows: &Rows) -> Self {
        let mut seen = std::collections::HashMap::new();
        let mut representatives = Vec::new();
        let of = rows
            .types
            .iter()
            .zip(&rows.values)
            .enumerate()
            .map(|(tok, key)| {
                *seen.entry(key).or_insert_with(|| {
                    representatives.push(tok);
                    representatives.len() - 1
                })
            })
            .collect();
        Self {
            representatives,
            of,
        }
    }
}

/// One encoder layer over `x` (`tokens × d`); returns its output at `outs` and the cache.
/// `distinct`, when given, says which input rows are equal.
#[allow(clippy::too_many_arguments)]
fn layer_forward(
    w: &LayerWeights,
    d: usize,
    heads: usize,
    rows: &Rows,
    x: &[f32],
    outs: Vec<(usize, usize)>,
    distinct: Option<&Distinct>,
    drop: &mut Dropout,
    th: Threads,
) -> (Vec<f32>, LayerCache) {
    let t = rows.tokens();
    let n = outs.len();
    let dh = d / heads;
    let scale = 1.0 / (dh as f32).sqrt();
    let x_out: Option<Vec<f32>> = (n != t).then(|| {
        outs.iter()
            .flat_map(|&(tok, _)| x[tok * d..(tok + 1) * d].iter().copied())
            .collect()
    });
    let xo = x_out.as_deref().unwrap_or(x);
    // Rows 0..d of W_qkv make queries, rows d..3d keys and values.
    let (q, kv) = match distinct {
        None => (
            linear(xo, n, &w.qkv_w[..d * d], &w.qkv_b[..d], th),
            linear(x, t, &w.qkv_w[d * d..], &w.qkv_b[d..], th),
        ),
        Some(dist) => {
            // Equal input rows give equal projections: project each distinct row once.
            let xu: Vec<f32> = dist
                .representatives
                .iter()
                .flat_map(|&tok| x[tok * d..(tok + 1) * d].iter().copied())
                .collect();
            let u = dist.representatives.len();
            let qu = linear(&xu, u, &w.qkv_w[..d * d], &w.qkv_b[..d], th);
            let kvu = linear(&xu, u, &w.qkv_w[d * d..], &w.qkv_b[d..], th);
            let q = outs
                .iter()
                .flat_map(|&(tok, _)| {
                    let i = dist.of[tok];
                    qu[i * d..(i + 1) * d].iter().copied()
                })
                .collect();
            let kv = (0..t)
                .flat_map(|tok| {
                    let i = dist.of[tok];
                    kvu[i * 2 * d..(i + 1) * 2 * d].iter().copied()
                })
                .collect();
            (q, kv)
        }
    };
    let mut p_start = Vec::with_capacity(n);
    let mut total = 0;
    for &(_, r) in &outs {
        p_start.push(total);
        total += heads * (rows.starts[r + 1] - rows.starts[r]);
    }
    let mut p = vec![0.0; total];
    let mut attended = vec![0.0; n * d];
    for (o, &(_, r)) in outs.iter().enumerate() {
        let (s, e) = (rows.starts[r], rows.starts[r + 1]);
        let l = e - s;
        for h in 0..heads {
            let qh = &q[o * d + h * dh..o * d + (h + 1) * dh];
            let ph = &mut p[p_start[o] + h * l..p_start[o] + (h + 1) * l];
            for (j, pj) in ph.iter_mut().enumerate() {
                let k = &kv[(s + j) * 2 * d + h * dh..(s + j) * 2 * d + (h + 1) * dh];
                *pj = dot(qh, k) * scale;
            }
            softmax(ph);
            let ah = &mut attended[o * d + h * dh..o * d + (h + 1) * dh];
            for (j, &pj) in ph.iter().enumerate() {
                let v = &kv[(s + j) * 2 * d + d + h * dh..(s + j) * 2 * d + d + (h + 1) * dh];
                for (a, b) in ah.iter_mut().zip(v) {
                    *a += pj * b;
                }
            }
        }
    }
    let mut o = linear(&attended, n, w.out_w, w.out_b, th);
    let m1 = drop.mask(n * d);
    apply(&mut o, &m1);
    let mut x1: Vec<f32> = xo.iter().zip(&o).map(|(a, b)| a + b).collect();
    let n1 = layer_norm(&mut x1, d, w.norm1_w, w.norm1_b, LAYER_NORM_EPS);
    let ff = w.ff1_b.len();
    let mut f1 = linear(&x1, n, w.ff1_w, w.ff1_b, th);
    for v in f1.iter_mut() {
        *v = v.max(0.0);
    }
    let m2 = drop.mask(n * ff);
    let f1d: std::borrow::Cow<[f32]> = match &m2 {
        Some(m) => f1.iter().zip(m).map(|(a, k)| a * k).collect(),
        None => std::borrow::Cow::Borrowed(&f1),
    };
    let mut f2 = linear(&f1d, n, w.ff2_w, w.ff2_b, th);
    // Ends the borrow of f1, which the cache keeps.
    std::mem::drop(f1d);
    let m3 = drop.mask(n * d);
    apply(&mut f2, &m3);
    let mut x2: Vec<f32> = x1.iter().zip(&f2).map(|(a, b)| a + b).collect();
    let n2 = layer_norm(&mut x2, d, w.norm2_w, w.norm2_b, LAYER_NORM_EPS);
    let cache = LayerCache {
        outs,
        x_out,
        q,
        kv,
        p,
        p_start,
        attended,
        m1,
        x1,
        n1,
        f1,
        m2,
        m3,
        n2,
    };
    (x2, cache)
}

/// Gradients of one layer's parameters, shaped as the weights.
pub(crate) struct LayerGrads {
    pub qkv_w: Vec<f32>,
    pub qkv_b: Vec<f32>,
    pub out_w: Vec<f32>,
    pub out_b: Vec<f32>,
    pub norm1_w: Vec<f32>,
    pub norm1_b: Vec<f32>,
    pub ff1_w: Vec<f32>,
    pub ff1_b: Vec<f32>,
    pub ff2_w: Vec<f32>,
    pub ff2_b: Vec<f32>,
    pub norm2_w: Vec<f32>,
    pub norm2_b: Vec<f32>,
}

impl LayerGrads {
    fn zeros(w: &LayerWeights) -> Self {
        let z = |s: &[f32]| vec![0.0; s.len()];
        Self {
            qkv_w: z(w.qkv_w),
            qkv_b: z(w.qkv_b),
            out_w: z(w.out_w),
            out_b: z(w.out_b),
            norm1_w: z(w.norm1_w),
            norm1_b: z(w.norm1_b),
            ff1_w: z(w.ff1_w),
            ff1_b: z(w.ff1_b),
            ff2_w: z(w.ff2_w),
            ff2_b: z(w.ff2_b),
            norm2_w: z(w.norm2_w),
            norm2_b: z(w.norm2_b),
        }
    }

    /// In the order of [`Weights::from_slices`].
    pub fn into_vec(self) -> Vec<Vec<f32>> {
        vec![
            self.qkv_w,
            self.qkv_b,
            self.out_w,
            self.out_b,
            self.norm1_w,
            self.norm1_b,
            self.ff1_w,
            self.ff1_b,
            self.ff2_w,
            self.ff2_b,
            self.norm2_w,
            self.norm2_b,
        ]
    }
}

/// `dW += dyᵀ · x` for a linear layer (`W` is out × in).
fn weight_grad(dw: &mut [f32], dy: &[f32], x: &[f32], rows: usize, th: Threads) {
    let (outs, ins) = (dy.len() / rows.max(1), x.len() / rows.max(1));
    matmul(
        dw,
        Mat::new(dy, rows, outs).t(),
        Mat::new(x, rows, ins),
        true,
        th,
    );
}

/// `dx = dy · W` for a linear layer (`W` is out × in).
fn input_grad(dy: &[f32], w: &[f32], rows: usize, ins: usize, th: Threads) -> Vec<f32> {
    let outs = w.len() / ins;
    let mut dx = vec![0.0; rows * ins];
    matmul(
        &mut dx,
        Mat::new(dy, rows, outs),
        Mat::new(w, outs, ins),
        false,
        th,
    );
    dx
}

/// The backward pass of [`layer_forward`]: from the gradient at the output tokens, the
/// gradient at every input token, accumulating the parameter gradients into `g`.
#[allow(clippy::too_many_arguments)]
fn layer_backward(
    w: &LayerWeights,
    g: &mut LayerGrads,
    d: usize,
    heads: usize,
    rows: &Rows,
    x: &[f32],
    c: &LayerCache,
    dx2: &[f32],
    th: Threads,
) -> Vec<f32> {
    let t = rows.tokens();
    let n = c.outs.len();
    let dh = d / heads;
    let scale = 1.0 / (dh as f32).sqrt();
    let ff = w.ff1_b.len();
    let xo = c.x_out.as_deref().unwrap_or(x);

    let dy2 = layer_norm_backward(dx2, &c.n2, w.norm2_w, &mut g.norm2_w, &mut g.norm2_b);
    let mut df2 = dy2.clone();
    apply(&mut df2, &c.m3);
    let mut f1d = c.f1.clone();
    apply(&mut f1d, &c.m2);
    weight_grad(&mut g.ff2_w, &df2, &f1d, n, th);
    add_column_sums(&mut g.ff2_b, &df2, d);
    let mut df1 = input_grad(&df2, w.ff2_w, n, ff, th);
    apply(&mut df1, &c.m2);
    for (gv, f) in df1.iter_mut().zip(&c.f1) {
        if *f <= 0.0 {
            *gv = 0.0;
        }
    }
    weight_grad(&mut g.ff1_w, &df1, &c.x1, n, th);
    add_column_sums(&mut g.ff1_b, &df1, ff);
    let mut dx1 = input_grad(&df1, w.ff1_w, n, d, th);
    for (a, b) in dx1.iter_mut().zip(&dy2) {
        *a += b;
    }

    let dy1 = layer_norm_backward(&dx1, &c.n1, w.norm1_w, &mut g.norm1_w, &mut g.norm1_b);
    let mut d_out = dy1.clone();
    apply(&mut d_out, &c.m1);
    weight_grad(&mut g.out_w, &d_out, &c.attended, n, th);
    add_column_sums(&mut g.out_b, &d_out, d);
    let d_att = input_grad(&d_out, w.out_w, n, d, th);

    let mut dq = vec![0.0; n * d];
    let mut dkv = vec![0.0; t * 2 * d];
    let mut dp = Vec::new();
    for (o, &(_, r)) in c.outs.iter().enumerate() {
        let (s, e) = (rows.starts[r], rows.starts[r + 1]);
        let l = e - s;
        for h in 0..heads {
            let ph = &c.p[c.p_start[o] + h * l..c.p_start[o] + (h + 1) * l];
            let da = &d_att[o * d + h * dh..o * d + (h + 1) * dh];
            let qh = &c.q[o * d + h * dh..o * d + (h + 1) * dh];
            dp.clear();
            for (j, &pj) in ph.iter().enumerate() {
                let vo = (s + j) * 2 * d + d + h * dh;
                let v = &c.kv[vo..vo + dh];
                dp.push(dot(da, v));
                for (gv, a) in dkv[vo..vo + dh].iter_mut().zip(da) {
                    *gv += pj * a;
                }
            }
            let mean: f32 = ph.iter().zip(&dp).map(|(a, b)| a * b).sum();
            for (j, &pj) in ph.iter().enumerate() {
                let ds = pj * (dp[j] - mean) * scale;
                let ko = (s + j) * 2 * d + h * dh;
                for i in 0..dh {
                    dq[o * d + h * dh + i] += ds * c.kv[ko + i];
                    dkv[ko + i] += ds * qh[i];
                }
            }
        }
    }
    let (gq_w, gkv_w) = g.qkv_w.split_at_mut(d * d);
    let (gq_b, gkv_b) = g.qkv_b.split_at_mut(d);
    weight_grad(gq_w, &dq, xo, n, th);
    add_column_sums(gq_b, &dq, d);
    weight_grad(gkv_w, &dkv, x, t, th);
    add_column_sums(gkv_b, &dkv, 2 * d);
    let mut dx = input_grad(&dkv, &w.qkv_w[d * d..], t, d, th);
    let dxo = input_grad(&dq, &w.qkv_w[..d * d], n, d, th);
    for (o, &(tok, _)) in c.outs.iter().enumerate() {
        for i in 0..d {
            dx[tok * d + i] += dxo[o * d + i] + dy1[o * d + i];
        }
    }
    dx
}

/// The encoder's output at each row's mask token (`rows × d`), with the caches.
struct Encoded {
    m0: Option<Vec<f32>>,
    inputs: Vec<Vec<f32>>,
    caches: Vec<LayerCache>,
    mask_out: Vec<f32>,
}

fn encode(w: &Weights, rows: &Rows, drop: &mut Dropout, th: Threads) -> Encoded {
    let d = w.d;
    let t = rows.tokens();
    let mut x0 = Vec::with_capacity(t * d);
    for (&ty, &v) in rows.types.iter().zip(&rows.values) {
        let te = &w.type_emb[ty * d..(ty + 1) * d];
        let ve = &w.value_emb[v * d..(v + 1) * d];
        x0.extend(te.iter().zip(ve).map(|(a, b)| a + b));
    }
    let m0 = drop.mask(t * d);
    apply(&mut x0, &m0);
    // Without dropout the first layer's input rows are the token embeddings, repeated
    // wherever a token repeats.
    let distinct = m0.is_none().then(|| Distinct::of_tokens(rows));
    let every: Vec<(usize, usize)> = (0..rows.len())
        .flat_map(|r| (rows.starts[r]..rows.starts[r + 1]).map(move |tok| (tok, r)))
        .collect();
    let masks: Vec<(usize, usize)> = (0..rows.len()).map(|r| (rows.starts[r], r)).collect();
    let mut inputs = Vec::with_capacity(w.layers.len());
    let mut caches = Vec::with_capacity(w.layers.len());
    let mut x = x0;
    let last = w.layers.len().saturating_sub(1);
    for (i, lw) in w.layers.iter().enumerate() {
        let outs = if i == last {
            masks.clone()
        } else {
            every.clone()
        };
        let first = if i == 0 { distinct.as_ref() } else { None };
        let (y, cache) = layer_forward(lw, d, w.heads, rows, &x, outs, first, drop, th);
        inputs.push(std::mem::replace(&mut x, y));
        caches.push(cache);
    }
    if w.layers.is_empty() {
        x = masks
            .iter()
            .flat_map(|&(tok, _)| x[tok * d..(tok + 1) * d].to_vec())
            .collect();
    }
    Encoded {
        m0,
        inputs,
        caches,
        mask_out: x,
    }
}

/// σ((W h + b) · value_emb(v) + c_v) for the values `range` of the flat vocabulary, per row.
pub(crate) fn scores(
    w: &Weights,
    rows: &Rows,
    range: std::ops::Range<usize>,
    th: Threads,
) -> Vec<Vec<f32>> {
    // Rows are independent. With threads to spare, halves of the batch run side by side,
    // each on its own thread: at these sizes splitting one product costs more than it saves.
    if th.0 > 1 && rows.len() >= 8 {
        let (left, right) = rows.split(rows.len() / 2);
        let (a, b) = (Threads(th.0 / 2), Threads(th.0 - th.0 / 2));
        let (mut x, y) = rayon::join(
            || scores(w, &left, range.clone(), a),
            || scores(w, &right, range.clone(), b),
        );
        x.extend(y);
        return x;
    }
    let d = w.d;
    let b = rows.len();
    let enc = encode(
        w,
        rows,
        &mut Dropout {
            keep: 1.0,
            rng: None,
        },
        th,
    );
    let h = linear(&enc.mask_out, b, w.head_w, w.head_b, th);
    let values = &w.value_emb[range.start * d..range.end * d];
    let logits = linear(&h, b, values, &w.value_bias[range.clone()], th);
    logits
        .chunks_exact(range.len().max(1))
        .take(b)
        .map(|row| row.iter().map(|&z| 1.0 / (1.0 + (-z).exp())).collect())
        .collect()
}

/// Gradients of every parameter, in [`Weights::from_slices`] order.
pub(crate) struct Gradients {
    pub loss: f64,
    pub tensors: Vec<Vec<f32>>,
}

/// What a training batch is scored against: each row's true values (flat ids), the rows'
/// weights, and the label smoothing ε.
pub(crate) struct Targets<'a> {
    pub values: &'a [&'a [usize]],
    pub weights: &'a [f32],
    pub smoothing: f64,
}

/// The smoothed, weighted binary cross-entropy of `transformer::smoothed_bce` and its
/// gradient with respect to every parameter, dropout drawn from `rng`.
pub(crate) fn loss_and_gradients(
    w: &Weights,
    rows: &Rows,
    targets: &Targets,
    dropout: f64,
    rng: &mut StdRng,
    th: Threads,
) -> Gradients {
    let (eps, weights) = (targets.smoothing, targets.weights);
    let d = w.d;
    let b = rows.len();
    let v = w.value_bias.len();
    let mut drop = Dropout {
        keep: 1.0 - dropout,
        rng: Some(rng),
    };
    let enc = encode(w, rows, &mut drop, th);
    let h = linear(&enc.mask_out, b, w.head_w, w.head_b, th);
    let table = &w.value_emb[..v * d];
    let z = linear(&h, b, table, w.value_bias, th);

    // L = Σ_i (w_i / W) (1/V) Σ_j softplus(z_ij) − y_ij z_ij;  ∂L/∂z_ij = (w_i / WV)(σ(z_ij) − y_ij).
    let total: f32 = weights.iter().sum::<f32>().max(1e-12);
    let negative = (eps / v as f64) as f32;
    let positive = (1.0 - eps + eps / v as f64) as f32;
    let mut y = vec![negative; b * v];
    for (i, ts) in targets.values.iter().enumerate() {
        for &j in *ts {
            y[i * v + j] = positive;
        }
    }
    let mut loss = 0.0f64;
    let mut dz = vec![0.0f32; b * v];
    for i in 0..b {
        let scale = weights[i] / (total * v as f32);
        let mut row = 0.0f64;
        for j in 0..v {
            let (zi, yi) = (z[i * v + j], y[i * v + j]);
            let softplus = zi.max(0.0) + (-zi.abs()).exp().ln_1p();
            row += f64::from(softplus - yi * zi);
            dz[i * v + j] = scale * (1.0 / (1.0 + (-zi).exp()) - yi);
        }
        loss += row * f64::from(weights[i]) / (f64::from(total) * v as f64);
    }

    let mut g_value_bias = vec![0.0; v];
    add_column_sums(&mut g_value_bias, &dz, v);
    let mut g_value_emb = vec![0.0; w.value_emb.len()];
    weight_grad(&mut g_value_emb[..v * d], &dz, &h, b, th);
    let dh = input_grad(&dz, table, b, d, th);
    let mut g_head_w = vec![0.0; w.head_w.len()];
    let mut g_head_b = vec![0.0; w.head_b.len()];
    weight_grad(&mut g_head_w, &dh, &enc.mask_out, b, th);
    add_column_sums(&mut g_head_b, &dh, d);
    let mut dx = input_grad(&dh, w.head_w, b, d, th);

    let mut layer_grads: Vec<LayerGrads> = w.layers.iter().map(LayerGrads::zeros).collect();
    for (i, lw) in w.layers.iter().enumerate().rev() {
        dx = layer_backward(
            lw,
            &mut layer_grads[i],
            d,
            w.heads,
            rows,
            &enc.inputs[i],
            &enc.caches[i],
            &dx,
            th,
        );
    }
    if w.layers.is_empty() {
        let mut full = vec![0.0; rows.tokens() * d];
        for r in 0..b {
            let tok = rows.starts[r];
            full[tok * d..(tok + 1) * d].copy_from_slice(&dx[r * d..(r + 1) * d]);
        }
        dx = full;
    }
    apply(&mut dx, &enc.m0);
    let mut g_type_emb = vec![0.0; w.type_emb.len()];
    for (tok, (&ty, &val)) in rows.types.iter().zip(&rows.values).enumerate() {
        let g = &dx[tok * d..(tok + 1) * d];
        for (a, b) in g_type_emb[ty * d..(ty + 1) * d].iter_mut().zip(g) {
            *a += b;
        }
        for (a, b) in g_value_emb[val * d..(val + 1) * d].iter_mut().zip(g) {
            *a += b;
        }
    }
    let mut tensors = vec![g_type_emb, g_value_emb, g_head_w, g_head_b, g_value_bias];
    for lg in layer_grads {
        tensors.extend(lg.into_vec());
    }
    Gradients { loss, tensors }
}
