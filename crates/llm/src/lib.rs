//! LLM knowledge models (the paper's section on LLMs): the prompt lists the candidate
//! values as options A, B, C, ...; the probability of each option is the next-token
//! probability of its letter, renormalised over the options. Clarification answers, the
//! predicted room and the hypothetical answers of information gain enter the prompt as
//! question/answer turns ([`prompt`]). θ defaults to 0.99: LLMs are over-confident.
//!
//! Engines are interchangeable behind [`LetterEngine`]; [`http`] speaks to any
//! OpenAI-compatible server (OpenAI, vLLM, llama.cpp's `llama-server`, Ollama).

pub mod decoder;
pub mod embedded;
pub mod http;
pub mod prompt;

use clarifind_core::{Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId};
use prompt::{build, build_choice, letter, Prompt};
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Debug, thiserror::Error)]
pub enum LlmError {
    #[error("LLM configuration: {0}")]
    Config(String),
    #[error("request to {url} failed: {message}")]
    Request { url: String, message: String },
    #[error("unusable response from {url}: {message}")]
    Response { url: String, message: String },
}

/// The option letters' probabilities at the next token.
#[derive(Debug, Clone, PartialEq)]
pub struct LetterScores {
    /// Per letter; `None` when the engine did not list it.
    pub probs: Vec<Option<f64>>,
    /// Every unlisted letter has at most this probability (the smallest listed one).
    pub bound: f64,
    /// How many alternatives the engine listed.
    pub listed: usize,
}

pub trait LetterEngine: Send + Sync {
    fn describe(&self) -> String;
    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError>;
}

impl LetterEngine for http::HttpEngine {
    fn describe(&self) -> String {
        format!("{} at {}", self.config().model, self.config().base_url)
    }
    fn letter_scores(
        &self,
        prompts: &[Prompt],
        letters: &[String],
    ) -> Result<Vec<LetterScores>, LlmError> {
        prompts
            .iter()
            .map(|p| http::HttpEngine::letter_scores(self, p, letters))
            .collect()
    }
}

#[derive(Debug, Clone)]
pub struct LlmConfig {
    /// Average over this many orders of the options (rotations), against letter bias.
    pub permutations: usize,
    pub threshold: f64,
}

impl Default for LlmConfig {
    fn default() -> Self {
        Self {
            permutations: 1,
            threshold: 0.99,
        }
    }
}

pub struct LlmModel {
    schema: Schema,
    engine: Box<dyn LetterEngine>,
    config: LlmConfig,
    name: String,
    /// Letters that were missing from the engine's alternatives, over the model's life.
    bounded: AtomicUsize,
}

impl LlmModel {
    pub fn new(
        schema: Schema,
        engine: Box<dyn LetterEngine>,
        config: LlmConfig,
        name: String,
    ) -> Self {
        Self {
            schema,
            engine,
            config,
            name,
            bounded: AtomicUsize::new(0),
        }
    }

    /// How many option letters were missing from the alternatives so far; each was given
    /// half of its upper bound (the smallest listed probability).
    pub fn bounded_letters(&self) -> usize {
        self.bounded.load(Ordering::Relaxed)
    }

    /// The option orders: rotations spread over the options.
    pub fn orders(&self, n: usize) -> Vec<Vec<usize>> {
        let k = self.config.permutations.clamp(1, n.max(1));
        (0..k)
            .map(|r| (0..n).map(|i| (i + r * n / k) % n).collect())
            .collect()
    }

    fn backend(&self, e: LlmError) -> KnowledgeError {
        KnowledgeError::Backend {
            model: self.name.clone(),
            message: e.to_string(),
        }
    }

    fn letter_prob(&self, s: &LetterScores, i: usize) -> f64 {
        match s.probs.get(i).copied().flatten() {
            Some(p) => p,
            None => {
                // Somewhere in [0, bound]: take the middle rather than pretending zero.
                self.bounded.fetch_add(1, Ordering::Relaxed);
                tracing::debug!(letter = %letter(i), bound = s.bound, "option letter not among the listed alternatives");
                s.bound / 2.0
            }
        }
    }
}

/// The distinct prompts of a batch, in first-seen order, and for each row the index of
/// its prompt. Rows with the same prompt are scored once: the model reads the description
/// as written, so evidence added as if the description had said it is not in the prompt,
/// and a kind of thing asked about once per class
/// (`clarifind_core::one_of::mixed_distributions`) would otherwise ask the engine the same
/// question once per class ("the writing supplies": 24 times).
fn distinct_prompts(rows: impl Iterator<Item = Prompt>) -> (Vec<Prompt>, Vec<usize>) {
    let mut prompts: Vec<Prompt> = Vec::new();
    let mut row_prompt = Vec::new();
    for p in rows {
        let i = match prompts.iter().position(|q| *q == p) {
            Some(i) => i,
            None => {
                prompts.push(p);
                prompts.len() - 1
            }
        };
        row_prompt.push(i);
    }
    (prompts, row_prompt)
}

impl KnowledgeModel for LlmModel {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn default_threshold(&self) -> f64 {
        self.config.threshold
    }

    fn max_query_values(&self) -> Option<usize> {
        Some(prompt::MAX_OPTIONS)
    }

    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        let n = self.schema.num_values(query);
        if n > prompt::MAX_OPTIONS {
            // Two-letter options would take two tokens: the next-token probability could
            // not score them.
            return Err(self.backend(LlmError::Config(format!(
                "an LLM scores at most {} options by their letters; {} has {n} values",
                prompt::MAX_OPTIONS,
                self.schema.type_name(query)
            ))));
        }
        let letters: Vec<String> = (0..n).map(letter).collect();
        let orders = self.orders(n);
        // One batch per option order: the prompts of a batch then differ only in their last
        // turns, which is what the embedded engine's prefix reuse and llama-server's prompt
        // cache need.
        let mut per_order: Vec<Vec<LetterScores>> = Vec::with_capacity(orders.len());
        for o in &orders {
            let (prompts, row_prompt) =
                distinct_prompts(evidence.iter().map(|e| build(&self.schema, e, query, o)));
            let s = self
                .engine
                .letter_scores(&prompts, &letters)
                .map_err(|e| self.backend(e))?;
            if s.len() != prompts.len() {
                return Err(KnowledgeError::BatchMismatch {
                    model: self.name.clone(),
                    asked: prompts.len(),
                    got: s.len(),
                });
            }
            per_order.push(row_prompt.into_iter().map(|i| s[i].clone()).collect());
        }
        (0..evidence.len())
            .map(|i| {
                let mut p = vec![0.0; n];
                for (scores, order) in per_order.iter().zip(&orders) {
                    let s = &scores[i];
                    let letter_p: Vec<f64> = (0..n).map(|j| self.letter_prob(s, j)).collect();
                    let total: f64 = letter_p.iter().sum::<f64>().max(1e-300);
                    for (pos, &v) in order.iter().enumerate() {
                        p[v] += letter_p[pos] / total / orders.len() as f64;
                    }
                }
                Distribution::from_scores(p).map_err(|source| KnowledgeError::Distribution {
                    model: self.name.clone(),
                    source,
                })
            })
            .collect()
    }

    fn chooses_questions(&self) -> bool {
        true
    }

    fn own_question(
        &self,
        evidence: &Evidence,
        query: TypeId,
        candidates: &[TypeId],
    ) -> Result<Option<TypeId>, KnowledgeError> {
        if candidates.is_empty() {
            return Ok(None);
        }
        if candidates.len() >= prompt::MAX_OPTIONS {
            return Err(self.backend(LlmError::Config(format!(
                "an LLM chooses among at most {} questions",
                prompt::MAX_OPTIONS - 1
            ))));
        }
        let prompt = build_choice(&self.schema, evidence, query, candidates);
        let letters: Vec<String> = (0..=candidates.len()).map(letter).collect();
        let s = self
            .engine
            .letter_scores(std::slice::from_ref(&prompt), &letters)
            .map_err(|e| self.backend(e))?;
        let s = s
            .first()
            .ok_or_else(|| self.backend(LlmError::Config("no scores".into())))?;
        let letter_p: Vec<f64> = (0..letters.len()).map(|i| self.letter_prob(s, i)).collect();
        // The first of equally likely options wins, so the choice is deterministic.
        let best = letter_p
            .iter()
            .enumerate()
            .fold(0, |b, (i, &p)| if p > letter_p[b] { i } else { b });
        Ok(candidates.get(best).copied())
    }
}
