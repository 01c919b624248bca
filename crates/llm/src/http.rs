//! OpenAI-compatible servers: next-token log-probabilities of the option letters.
//!
//! Two request shapes: chat completions (`/chat/completions`, `logprobs: true`,
//! `top_logprobs: k`: OpenAI, vLLM, llama.cpp's `llama-server`, Ollama) and the legacy
//! completions (`/completions`, `logprobs: k`: vLLM, OpenAI's older models,
//! `llama-server`). Two response shapes, recognised whichever endpoint sent them:
//! `choices[0].logprobs.content[0].top_logprobs = [{token, logprob}]` (chat; also what
//! `llama-server` answers on `/v1/completions`) and
//! `choices[0].logprobs.top_logprobs[0] = {token: logprob}` (legacy).

use crate::prompt::Prompt;
use crate::{LetterScores, LlmError};
use serde_json::{json, Value};
use std::time::Duration;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Api {
    Chat,
    Completions,
}

#[derive(Debug, Clone)]
pub struct HttpConfig {
    /// E.g. `https://api.openai.com/v1` or `http://127.0.0.1:8080/v1`.
    pub base_url: String,
    pub model: String,
    pub api_key: Option<String>,
    pub api: Api,
    /// How many alternatives the server lists per position (OpenAI allows up to 20).
    pub top_logprobs: usize,
    pub timeout: Duration,
    /// Attempts for one request (connection errors, 429 and 5xx are retried).
    pub attempts: usize,
    pub backoff: Duration,
}

impl HttpConfig {
    /// From `CLARIFIND_LLM_BASE_URL`, `CLARIFIND_LLM_MODEL`, `CLARIFIND_LLM_API_KEY` (or
    /// `OPENAI_API_KEY`) and `CLARIFIND_LLM_API` (`chat` or `completions`).
    pub fn from_env() -> Result<Self, LlmError> {
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
        let base_url = var("CLARIFIND_LLM_BASE_URL").ok_or_else(|| {
            LlmError::Config(
                "set CLARIFIND_LLM_BASE_URL (e.g. http://127.0.0.1:8080/v1 for llama-server, https://api.openai.com/v1)".into(),
            )
        })?;
        let api = match var("CLARIFIND_LLM_API").as_deref() {
            None | Some("chat") => Api::Chat,
            Some("completions") => Api::Completions,
            Some(other) => {
                return Err(LlmError::Config(format!(
                    "CLARIFIND_LLM_API must be 'chat' or 'completions', not '{other}'"
                )))
            }
        };
        Ok(Self {
            base_url,
            model: var("CLARIFIND_LLM_MODEL").unwrap_or_else(|| "default".into()),
            api_key: var("CLARIFIND_LLM_API_KEY").or_else(|| var("OPENAI_API_KEY")),
            api,
            top_logprobs: 20,
            timeout: Duration::from_secs(60),
            attempts: 4,
            backoff: Duration::from_millis(500),
        })
    }
}

pub struct HttpEngine {
    config: HttpConfig,
    client: reqwest::blocking::Client,
}

impl HttpEngine {
    pub fn new(config: HttpConfig) -> Result<Self, LlmError> {
        let client = reqwest::blocking::Client::builder()
            .timeout(config.timeout)
            .build()
            .map_err(|e| LlmError::Config(format!("cannot build the HTTP client: {e}")))?;
        Ok(Self { config, client })
    }

    pub fn config(&self) -> &HttpConfig {
        &self.config
    }

    /// The request body for one prompt.
    pub fn body(&self, prompt: &Prompt) -> Value {
        request_body(&self.config, prompt)
    }

    fn url(&self) -> String {
        let base = self.config.base_url.trim_end_matches('/');
        match self.config.api {
            Api::Chat => format!("{base}/chat/completions"),
            Api::Completions => format!("{base}/completions"),
        }
    }

    fn post(&self, body: &Value) -> Result<Value, LlmError> {
        let url = self.url();
        let mut last = String::new();
        for attempt in 0..self.config.attempts.max(1) {
            if attempt > 0 {
                std::thread::sleep(self.config.backoff * 2u32.saturating_pow(attempt as u32 - 1));
            }
            let mut req = self.client.post(&url).json(body);
            if let Some(k) = &self.config.api_key {
                req = req.bearer_auth(k);
            }
            match req.send() {
                Ok(resp) => {
                    let status = resp.status();
                    let text = resp.text().unwrap_or_default();
                    if status.is_success() {
                        return serde_json::from_str(&text).map_err(|e| LlmError::Response {
                            url: url.clone(),
                            message: format!("not JSON ({e}): {}", excerpt(&text)),
                        });
                    }
                    last = format!("HTTP {status}: {}", excerpt(&text));
                    if !(status.as_u16() == 429 || status.is_server_error()) {
                        break;
                    }
                    tracing::warn!(%url, attempt, "{last}; retrying");
                }
                Err(e) => {
                    last = e.to_string();
                    tracing::warn!(%url, attempt, "request failed: {last}; retrying");
                }
            }
        }
        Err(LlmError::Request { url, message: last })
    }

    pub fn letter_scores(
        &self,
        prompt: &Prompt,
        letters: &[String],
    ) -> Result<LetterScores, LlmError> {
        let v = self.post(&self.body(prompt))?;
        parse_top_logprobs(&v)
            .map(|top| letter_scores(&top, letters))
            .map_err(|message| LlmError::Response {
                url: self.url(),
                message,
            })
    }
}

fn excerpt(s: &str) -> String {
    let t: String = s.chars().take(300).collect();
    if t.len() < s.len() {
        format!("{t}...")
    } else {
        t
    }
}

pub fn request_body(config: &HttpConfig, prompt: &Prompt) -> Value {
    match config.api {
        Api::Chat => json!({
            "model": config.model,
            "messages": prompt
                .messages
                .iter()
                .map(|m| json!({"role": m.role.as_str(), "content": m.content}))
                .collect::<Vec<_>>(),
            "max_tokens": 1,
            "temperature": 0,
            "logprobs": true,
            "top_logprobs": config.top_logprobs,
        }),
        Api::Completions => json!({
            "model": config.model,
            "prompt": prompt.text(),
            "max_tokens": 1,
            "temperature": 0,
            "logprobs": config.top_logprobs,
        }),
    }
}

/// The (token, logprob) alternatives of the first generated token, from either shape.
pub fn parse_top_logprobs(v: &Value) -> Result<Vec<(String, f64)>, String> {
    let choice = v
        .pointer("/choices/0")
        .ok_or_else(|| format!("no choices in the response: {}", excerpt(&v.to_string())))?;
    let lp = choice.get("logprobs").filter(|x| !x.is_null()).ok_or_else(|| {
        "the server returned no logprobs (does it support them? OpenAI needs logprobs=true, vLLM and llama-server need a recent version)".to_string()
    })?;
    // Chat shape: content[0].top_logprobs = [{token, logprob}].
    if let Some(list) = lp
        .pointer("/content/0/top_logprobs")
        .and_then(Value::as_array)
    {
        let out: Vec<(String, f64)> = list
            .iter()
            .filter_map(|x| {
                Some((
                    x.get("token")?.as_str()?.to_string(),
                    x.get("logprob")?.as_f64()?,
                ))
            })
            .collect();
        if !out.is_empty() {
            return Ok(out);
        }
    }
    // Legacy shape: top_logprobs[0] = {token: logprob}.
    if let Some(map) = lp.pointer("/top_logprobs/0").and_then(Value::as_object) {
        let out: Vec<(String, f64)> = map
            .iter()
            .filter_map(|(k, x)| Some((k.clone(), x.as_f64()?)))
            .collect();
        if !out.is_empty() {
            return Ok(out);
        }
    }
    Err(format!(
        "logprobs present but no top alternatives for the first token (ask for top_logprobs > 0): {}",
        excerpt(&lp.to_string())
    ))
}

/// Probabilities of the option letters among the listed alternatives. Tokens are matched
/// after trimming spaces and punctuation (" B", "B." and "B" are all option B) and their
/// probabilities added. A letter that is not listed has a probability of at most the
/// smallest listed one: that bound is kept, not a zero.
pub fn letter_scores(top: &[(String, f64)], letters: &[String]) -> LetterScores {
    let mut probs: Vec<Option<f64>> = vec![None; letters.len()];
    for (tok, lp) in top {
        let t = tok
            .trim()
            .trim_matches(|c: char| c.is_ascii_punctuation())
            .to_string();
        if let Some(i) = letters.iter().position(|l| *l == t) {
            let p = lp.exp();
            probs[i] = Some(probs[i].unwrap_or(0.0) + p);
        }
    }
    let floor = top
        .iter()
        .map(|(_, lp)| lp.exp())
        .fold(f64::INFINITY, f64::min);
    LetterScores {
        probs,
        bound: if floor.is_finite() { floor } else { 0.0 },
        listed: top.len(),
    }
}
