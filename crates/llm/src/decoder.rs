//! The Llama decoder the embedded engine runs, shaped for the one job it has: next-token
//! probabilities at the end of many short prompts that share a long prefix (the hypothetical
//! answers of one information-gain decision).
//!
//! candle-transformers' `quantized_llama` runs one sequence at a time. Each call then
//! repacks every weight matrix for a product of ~20 rows, and with Q4 weights quantizes the
//! activations too: 32 prompts cost 32 passes over 135 M weights. Here the prefix is run
//! once, its keys and values kept, and then every prompt's own tokens are packed into one
//! matrix, so each weight takes part in one product of ~600 rows per decision; attention
//! stays within each prompt (its own tokens causally, plus the whole prefix). The weights
//! are dequantized to f32 once at load (SmolLM2-135M: about 650 MB), so the products run
//! on gemm's f32 kernels.
//!
//! The network is Llama's: for each layer, with RMS norms and rotary positions (pairs
//! (2i, 2i + 1), the GGUF/llama.cpp convention for the `llama` architecture),
//! h = x + W_o Attn(RoPE(W_q RMS(x)), RoPE(W_k RMS(x)), W_v RMS(x)),
//! x' = h + W_down (SiLU(W_gate RMS(h)) ⊙ W_up RMS(h)).

use candle_core::quantized::gguf_file;
use candle_core::{Device, Result, Tensor};
use candle_transformers::utils::repeat_kv;

/// Longest position the rotary tables cover.
const MAX_POSITIONS: usize = 4096;

struct Layer {
    attention_norm: Tensor,
    wq: Tensor,
    wk: Tensor,
    wv: Tensor,
    wo: Tensor,
    ffn_norm: Tensor,
    gate: Tensor,
    up: Tensor,
    down: Tensor,
}

pub struct Decoder {
    embeddings: Tensor,
    layers: Vec<Layer>,
    norm: Tensor,
    output: Tensor,
    heads: usize,
    kv_heads: usize,
    head_dim: usize,
    eps: f32,
    cos: Tensor,
    sin: Tensor,
    device: Device,
}

/// The keys and values of a shared prefix, per layer: `(1, kv heads, length, head dim)`.
pub struct Prefix {
    len: usize,
    kv: Vec<(Tensor, Tensor)>,
}

/// `x · Wᵀ` for a weight stored as GGUF stores it (`out × in`).
fn linear(x: &Tensor, w: &Tensor) -> Result<Tensor> {
    x.matmul(&w.t()?)
}

impl Decoder {
    /// Reads and dequantizes a Llama-architecture GGUF model.
    pub fn from_gguf<R: std::io::Seek + std::io::Read>(
        ct: &gguf_file::Content,
        reader: &mut R,
        device: &Device,
    ) -> Result<Self> {
        let md = |k: &str| {
            ct.metadata
                .get(k)
                .ok_or_else(|| candle_core::Error::Msg(format!("GGUF metadata lacks {k}")))
        };
        let arch = md("general.architecture")?.to_string()?.clone();
        // Architectures with Llama's layout and interleaved rotary pairs, no biases.
        if !matches!(arch.as_str(), "llama" | "mistral") {
            candle_core::bail!("architecture {arch} is not supported (llama, mistral)");
        }
        let heads = md(&format!("{arch}.attention.head_count"))?.to_u32()? as usize;
        let kv_heads = md(&format!("{arch}.attention.head_count_kv"))?.to_u32()? as usize;
        let blocks = md(&format!("{arch}.block_count"))?.to_u32()? as usize;
        let hidden = md(&format!("{arch}.embedding_length"))?.to_u32()? as usize;
        let eps = md(&format!("{arch}.attention.layer_norm_rms_epsilon"))?.to_f32()?;
        let base = md(&format!("{arch}.rope.freq_base"))
            .and_then(|v| v.to_f32())
            .unwrap_or(10_000.0);
        if heads == 0
            || kv_heads == 0
            || !hidden.is_multiple_of(heads)
            || !heads.is_multiple_of(kv_heads)
        {
            candle_core::bail!(
                "inconsistent heads: {heads} heads, {kv_heads} kv heads, {hidden} wide"
            );
        }
        let head_dim = hidden / heads;
        let mut tensor =
            |name: &str| -> Result<Tensor> { ct.tensor(reader, name, device)?.dequantize(device) };
        let embeddings = tensor("token_embd.weight")?;
        let norm = tensor("output_norm.weight")?;
        // Tied embeddings (SmolLM2) have no separate output matrix.
        let output = if ct.tensor_infos.contains_key("output.weight") {
            tensor("output.weight")?
        } else {
            embeddings.clone()
        };
        let mut layers = Vec::with_capacity(blocks);
        for i in 0..blocks {
            let mut t = |n: &str| tensor(&format!("blk.{i}.{n}.weight"));
            layers.push(Layer {
                attention_norm: t("attn_norm")?,
                wq: t("attn_q")?,
                wk: t("attn_k")?,
                wv: t("attn_v")?,
                wo: t("attn_output")?,
                ffn_norm: t("ffn_norm")?,
                gate: t("ffn_gate")?,
                up: t("ffn_up")?,
                down: t("ffn_down")?,
            });
        }
        let theta: Vec<f32> = (0..head_dim)
            .step_by(2)
            .map(|i| 1.0 / base.powf(i as f32 / head_dim as f32))
            .collect();
        let theta = Tensor::new(theta.as_slice(), device)?;
        let angles = Tensor::arange(0, MAX_POSITIONS as u32, device)?
            .to_dtype(candle_core::DType::F32)?
            .reshape((MAX_POSITIONS, 1))?
            .matmul(&theta.reshape((1, head_dim / 2))?)?;
        Ok(Self {
            embeddings,
            layers,
            norm,
            output,
            heads,
            kv_heads,
            head_dim,
            eps,
            cos: angles.cos()?,
            sin: angles.sin()?,
            device: device.clone(),
        })
    }

    /// Runs a prefix once and keeps its keys and values.
    pub fn prefix(&self, tokens: &[u32]) -> Result<Prefix> {
        let (_, kv) = self.run(None, &[tokens], true)?;
        Ok(Prefix {
            len: tokens.len(),
            kv: kv.unwrap_or_default(),
        })
    }

    /// The next-token distribution after `prefix` followed by each continuation, all
    /// continuations in one pass. Each must have at least one token.
    pub fn next_token_probs(
        &self,
        prefix: Option<&Prefix>,
        continuations: &[&[u32]],
    ) -> Result<Vec<Vec<f32>>> {
        if continuations.is_empty() {
            return Ok(Vec::new());
        }
        let (last, _) = self.run(prefix, continuations, false)?;
        let x = candle_nn::ops::rms_norm(&last, &self.norm, self.eps)?;
        let logits = linear(&x, &self.output)?;
        candle_nn::ops::softmax_last_dim(&logits)?.to_vec2::<f32>()
    }

    /// The hidden state at each sequence's last token, `(sequences, hidden)`, and (when
    /// asked, for a single sequence) every layer's keys and values.
    #[allow(clippy::type_complexity)]
    fn run(
        &self,
        prefix: Option<&Prefix>,
        seqs: &[&[u32]],
        keep_kv: bool,
    ) -> Result<(Tensor, Option<Vec<(Tensor, Tensor)>>)> {
        let offset = prefix.map_or(0, |p| p.len);
        let mut starts = Vec::with_capacity(seqs.len() + 1);
        let mut ids = Vec::new();
        let mut positions = Vec::new();
        for s in seqs {
            if s.is_empty() {
                candle_core::bail!("an empty continuation has no next token");
            }
            if offset + s.len() > MAX_POSITIONS {
                candle_core::bail!(
                    "prompt of {} tokens exceeds {MAX_POSITIONS}",
                    offset + s.len()
                );
            }
            starts.push(ids.len());
            ids.extend_from_slice(s);
            positions.extend((0..s.len()).map(|j| (offset + j) as u32));
        }
        starts.push(ids.len());
        let t = ids.len();
        let (hd, nh, nkv) = (self.head_dim, self.heads, self.kv_heads);
        let positions = Tensor::new(positions.as_slice(), &self.device)?;
        let cos = self.cos.index_select(&positions, 0)?;
        let sin = self.sin.index_select(&positions, 0)?;
        let ids = Tensor::new(ids.as_slice(), &self.device)?;
        let mut x = self.embeddings.index_select(&ids, 0)?;
        let mut kept = keep_kv.then(Vec::new);
        // (1, heads, t, hd) with rotary positions applied.
        let heads_of = |y: Tensor, n: usize, rotate: bool| -> Result<Tensor> {
            let y = y.reshape((1, t, n, hd))?.transpose(1, 2)?.contiguous()?;
            if rotate {
                candle_nn::rotary_emb::rope_i(&y, &cos, &sin)
            } else {
                Ok(y)
            }
        };
        for (li, layer) in self.layers.iter().enumerate() {
            let h = candle_nn::ops::rms_norm(&x, &layer.attention_norm, self.eps)?;
            let q = heads_of(linear(&h, &layer.wq)?, nh, true)?;
            let k = heads_of(linear(&h, &layer.wk)?, nkv, true)?;
            let v = heads_of(linear(&h, &layer.wv)?, nkv, false)?;
            let mut outs = Vec::with_capacity(seqs.len());
            for w in starts.windows(2) {
                let (a, l) = (w[0], w[1] - w[0]);
                let qi = q.narrow(2, a, l)?;
                let (mut ki, mut vi) = (k.narrow(2, a, l)?, v.narrow(2, a, l)?);
                if let Some(p) = prefix {
                    let (pk, pv) = &p.kv[li];
                    ki = Tensor::cat(&[pk, &ki], 2)?;
                    vi = Tensor::cat(&[pv, &vi], 2)?;
                }
                let ki = repeat_kv(ki.contiguous()?, nh / nkv)?;
                let vi = repeat_kv(vi.contiguous()?, nh / nkv)?;
                let mut att = (qi.matmul(&ki.t()?)? / (hd as f64).sqrt())?;
                if l > 1 {
                    let mask = candle_transformers::utils::build_additive_causal_mask(
                        l,
                        offset,
                        None,
                        &self.device,
                        candle_core::DType::F32,
                    )?;
                    att = att.broadcast_add(&mask)?;
                }
                let att = candle_nn::ops::softmax_last_dim(&att)?;
                let y = att.matmul(&vi)?.transpose(1, 2)?.reshape((l, nh * hd))?;
                outs.push(y);
            }
            if let Some(kept) = kept.as_mut() {
                kept.push((k, v));
            }
            let y = Tensor::cat(&outs, 0)?;
            let x1 = (&x + linear(&y, &layer.wo)?)?;
            let h = candle_nn::ops::rms_norm(&x1, &layer.ffn_norm, self.eps)?;
            let gate = candle_nn::ops::silu(&linear(&h, &layer.gate)?)?;
            let mlp = linear(&(gate * linear(&h, &layer.up)?)?, &layer.down)?;
            x = (x1 + mlp)?;
        }
        let last: Vec<u32> = starts[1..].iter().map(|&e| (e - 1) as u32).collect();
        let last = Tensor::new(last.as_slice(), &self.device)?;
        Ok((x.index_select(&last, 0)?, kept))
    }
}
