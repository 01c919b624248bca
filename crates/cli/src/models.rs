//! Finding and loading knowledge models named on the command line.

use anyhow::{bail, Context, Result};
use clarifind_cooccur::CooccurModel;
use clarifind_core::KnowledgeModel;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The model `clarifind ask` uses when none is named.
pub const DEFAULT_MODEL: &str = "models/ensemble.json";

/// Where the default model is looked for: the working directory, then the checkout this
/// binary was built from (so `cargo run` works from any folder of the clone).
pub fn default_model_candidates() -> Vec<PathBuf> {
    let mut v = Vec::new();
    if let Ok(p) = std::env::var("CLARIFIND_MODEL") {
        v.push(PathBuf::from(p));
    }
    v.push(PathBuf::from(DEFAULT_MODEL));
    v.push(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(DEFAULT_MODEL),
    );
    v
}

/// Loads `spec`: `cooccur:PATH`, or a bare PATH whose file says what it is.
pub fn load(spec: Option<&str>) -> Result<Arc<dyn KnowledgeModel>> {
    let spec = match spec {
        Some(s) => s.to_string(),
        None => {
            let tried = default_model_candidates();
            match tried.iter().find(|p| p.exists()) {
                Some(p) => p.display().to_string(),
                None => bail!(
                    "no model given and the default model was not found (looked in: {}); \
                     pass --model PATH or build one with `clarifind train --model cooccur`",
                    tried
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
        }
    };
    if let Some(rest) = spec.strip_prefix("llm:") {
        return load_llm(rest);
    }
    let (kind, path) = match spec.split_once(':') {
        Some((k, p)) if ["cooccur", "transformer", "nalp", "tucker"].contains(&k) => {
            (Some(k), p.to_string())
        }
        _ => (None, spec.clone()),
    };
    let path = PathBuf::from(path);
    if !path.exists() {
        bail!("model file {} does not exist", path.display());
    }
    if kind.is_none() {
        if let Some(m) = load_ensemble(&path, &spec)? {
            return Ok(m);
        }
    }
    let neural = match kind {
        Some("cooccur") => false,
        Some(_) => true,
        // A bare path: the file says what it is.
        None => std::fs::read_to_string(&path)
            .map(|t| t.contains("\"clarifind-neural\""))
            .unwrap_or(false),
    };
    if neural {
        let m =
            clarifind_neural::load(&path).with_context(|| format!("cannot load model '{spec}'"))?;
        return Ok(m);
    }
    match kind {
        Some("cooccur") | None => {
            let m =
                CooccurModel::load(&path).with_context(|| format!("cannot load model '{spec}'"))?;
            Ok(Arc::new(m))
        }
        Some(other) => bail!("unknown model kind '{other}'"),
    }
}

/// An ensemble file: its members are loaded (paths relative to the file) and combined.
/// `None` when the file is no ensemble.
fn load_ensemble(path: &Path, spec: &str) -> Result<Option<Arc<dyn KnowledgeModel>>> {
    use clarifind_ensemble::{Ensemble, EnsembleFile, FORMAT};
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read model file {}", path.display()))?;
    if !text.contains(&format!("\"{FORMAT}\"")) {
        return Ok(None);
    }
    let f = EnsembleFile::parse(&text, &path.display().to_string())?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut members = Vec::new();
    for m in &f.members {
        let p = dir.join(&m.model);
        let member_spec = if p.exists() {
            p.display().to_string()
        } else {
            m.model.clone()
        };
        let model = load(Some(&member_spec))
            .with_context(|| format!("cannot load member '{}' of ensemble '{spec}'", m.model))?;
        members.push((model, m.weight));
    }
    Ok(Some(Arc::new(Ensemble::new(f.name, members, f.threshold)?)))
}

/// `llm:http`: an OpenAI-compatible server named by the environment (see docs/llm.md).
fn load_llm(engine: &str) -> Result<Arc<dyn KnowledgeModel>> {
    use clarifind_llm::{http::HttpConfig, http::HttpEngine, LlmConfig, LlmModel};
    let permutations = match std::env::var("CLARIFIND_LLM_PERMUTATIONS") {
        Ok(v) => v
            .parse()
            .with_context(|| format!("CLARIFIND_LLM_PERMUTATIONS must be a number, not '{v}'"))?,
        Err(_) => 1,
    };
    let config = LlmConfig {
        permutations,
        ..LlmConfig::default()
    };
    let schema = clarifind_core::Schema::default_schema();
    match engine {
        "http" => {
            let http = HttpConfig::from_env()?;
            let name = format!("llm:{}", http.model);
            let engine = HttpEngine::new(http)?;
            Ok(Arc::new(LlmModel::new(schema, Box::new(engine), config, name)))
        }
        "smollm2" => load_llm("gguf:models/llm/SmolLM2-135M-Instruct.Q4_1.gguf"),
        other => match other.strip_prefix("gguf:") {
            Some(path) => {
                let path = std::path::Path::new(path);
                let engine = clarifind_llm::embedded::GgufEngine::load(path)?;
                let stem = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_default();
                let name = format!("llm:{stem}");
                Ok(Arc::new(LlmModel::new(schema, Box::new(engine), config, name)))
            }
            None => bail!(
                "unknown LLM engine '{other}': use llm:http (an OpenAI-compatible server), llm:gguf:PATH or llm:smollm2 (see docs/llm.md)"
            ),
        },
    }
}
