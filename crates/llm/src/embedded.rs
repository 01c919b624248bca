//! A GGUF model run in-process (SmolLM2, Llama, Mistral): no server needed. The network
//! is [`crate::decoder`], its weights dequantized to f32 at load.
//!
//! The prompts of one information-gain decision differ only in their last turns (the
//! hypothetical question and answer). Their longest common token prefix runs through the
//! model once; its keys and values are then reused by every prompt, and the prompts' own
//! suffixes (about 20 tokens each) run together as one packed batch. That is the
//! difference between seconds and minutes per decision on a CPU.
//!
//! The tokenizer is rebuilt from the GGUF metadata (`tokenizer.ggml.tokens` and `.merges`)
//! as byte-level BPE *without* a prefix space: llama.cpp tokenises this way, and a prefix
//! space would give other token ids than the model was trained on.

use crate::decoder::Decoder;
use crate::prompt::Prompt;
use crate::{LetterEngine, LetterScores, LlmError};
use candle_core::quantized::gguf_file;
use candle_core::Device;
use std::path::{Path, PathBuf};
use tokenizers::models::bpe::BPE;
use tokenizers::pre_tokenizers::byte_level::ByteLevel;
use tokenizers::{AddedToken, Tokenizer};

pub struct GgufEngine {
    path: PathBuf,
    decoder: Decoder,
    tokenizer: Tokenizer,
    /// Reuse the common prefix's keys and values (turn off only to compare).
    pub reuse_prefix: bool,
}

fn err(path: &Path, e: impl std::fmt::Display) -> LlmError {
    LlmError::Config(format!("{}: {e}", path.display()))
}

/// Byte-level BPE from the GGUF vocabulary and merges, special tokens added whole.
fn tokenizer_from_gguf(ct: &gguf_file::Content, path: &Path) -> Result<Tokenizer, LlmError> {
    let get = |k: &str| {
        ct.metadata
            .get(k)
            .ok_or_else(|| err(path, format!("no {k} in the GGUF metadata")))
    };
    let tokens = get("tokenizer.ggml.tokens")?
        .to_vec()
        .map_err(|e| err(path, e))?;
    let merges = get("tokenizer.ggml.merges")?
        .to_vec()
        .map_err(|e| err(path, e))?;
    let types = ct
        .metadata
        .get("tokenizer.ggml.token_type")
        .and_then(|v| v.to_vec().ok());
    let mut vocab = tokenizers::models::bpe::Vocab::default();
    let mut special = Vec::new();
    for (i, t) in tokens.iter().enumerate() {
        let s = t.to_string().map_err(|e| err(path, e))?.clone();
        // Token type 3 is "control" (<|im_start|>, <|endoftext|>, ...).
        let control = types
            .and_then(|ty| ty.get(i))
            .and_then(|v| v.to_i32().ok())
            .is_some_and(|x| x == 3);
        if control {
            special.push(AddedToken::from(s.clone(), true));
        }
        vocab.insert(s, i as u32);
    }
    let mut pairs = Vec::with_capacity(merges.len());
    for m in merges {
        let m = m.to_string().map_err(|e| err(path, e))?;
        let (a, b) = m
            .split_once(' ')
            .ok_or_else(|| err(path, format!("merge '{m}' is not two tokens")))?;
        pairs.push((a.to_string(), b.to_string()));
    }
    let bpe = BPE::builder()
        .vocab_and_merges(vocab, pairs)
        .build()
        .map_err(|e| err(path, format!("tokenizer: {e}")))?;
    let mut tk = Tokenizer::new(bpe);
    tk.with_pre_tokenizer(Some(ByteLevel::new(false, true, true)));
    tk.with_decoder(Some(ByteLevel::new(false, true, true)));
    tk.add_special_tokens(&special);
    Ok(tk)
}

impl GgufEngine {
    pub fn load(path: &Path) -> Result<Self, LlmError> {
        let mut file = std::fs::File::open(path).map_err(|e| {
            err(
                path,
                format!("{e} (fetch SmolLM2 with scripts/fetch-smollm2.sh)"),
            )
        })?;
        let ct = gguf_file::Content::read(&mut file)
            .map_err(|e| err(path, format!("not a GGUF file: {e}")))?;
        let tokenizer = tokenizer_from_gguf(&ct, path)?;
        let device = Device::Cpu;
        let decoder = Decoder::from_gguf(&ct, &mut file, &device).map_err(|e| err(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            decoder,
            tokenizer,
            reuse_prefix: true,
        })
    }

    /// The chat template of SmolLM2 (ChatML), ending where the assistant's turn begins.
    pub fn render(prompt: &Prompt) -> String {
        let mut out = String::new();
        for m in &prompt.messages {
            out.push_str(&format!(
                "<|im_start|>{}\n{}<|im_end|>\n",
                m.role.as_str(),
                m.content
            ));
        }
        out.push_str("<|im_start|>assistant\n");
        out
    }

    pub fn encode(&self, text: &str) -> Result<Vec<u32>, LlmError> {
        self.tokenizer
            .encode(text, false)
            .map(|e| e.get_ids().to_vec())
            .map_err(|e| err(&self.path, format!("tokenizer: {e}")))
    }

    /// Token ids that spell a letter: "A" and " A" (byte-level "ĠA").
    fn letter_ids(&self, letters: &[String]) -> Vec<Vec<u32>> {
        letters
            .iter()
            .map(|l| {
                [l.clone(), format!("Ġ{l}")]
                    .iter()
                    .filter_map(|t| self.tokenizer.token_to_id(t))
                    .collect()
            })
            .collect()
    }
}

fn common_prefix(seqs: &[Vec<u32>]) -> usize {
    let Some(first) = seqs.first() else { return 0 };
    let mut n = first.len();
    for s in &seqs[1..] {
        n = n.min(first.iter().zip(s).take_while(|(a, b)| a == b).count());
    }
    n
}

impl LetterEngine for GgufEngine {
    fn describe(&self) -> String {
        format!("GGUF {}", self.path.display())
    }

    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError> {
        let seqs: Vec<Vec<u32>> = prompts
            .iter()
            .map(|p| self.encode(&Self::render(p)))
            .collect::<Result<_, _>>()?;
        let ids = self.letter_ids(letters);
        if let Some(i) = ids.iter().position(|v| v.is_empty()) {
            return Err(err(
                &self.path,
                format!("the vocabulary has no token for option {}", letters[i]),
            ));
        }
        let shortest = seqs.iter().map(Vec::len).min().unwrap_or(0);
        // Keep at least one token of every prompt out of the prefix: its logits are needed.
        let prefix = if self.reuse_prefix {
            common_prefix(&seqs).min(shortest.saturating_sub(1))
        } else {
            0
        };
        let run = || -> candle_core::Result<Vec<LetterScores>> {
            let shared = if prefix > 0 {
                Some(self.decoder.prefix(&seqs[0][..prefix])?)
            } else {
                None
            };
            let own: Vec<&[u32]> = seqs.iter().map(|s| &s[prefix..]).collect();
            let probs = self.decoder.next_token_probs(shared.as_ref(), &own)?;
            Ok(probs
                .iter()
                .map(|p| LetterScores {
                    probs: ids
                        .iter()
                        .map(|v| {
                            Some(
                                v.iter()
                                    .map(|&i| p.get(i as usize).map_or(0.0, |&x| f64::from(x)))
                                    .sum(),
                            )
                        })
                        .collect(),
                    // Every token's probability is known here: nothing is bounded.
                    bound: 0.0,
                    listed: p.len(),
                })
                .collect())
        };
        run().map_err(|e| err(&self.path, e))
    }
}
