//! The model registry: every kind of knowledge model, how a model is named on a command
//! line or in a request ([`ModelSpec`]), loaded ([`load`]) and trained ([`train()`]).
//!
//! What a model *is* is decided here and only here: a model file is recognised by its
//! `format` field, an LLM by its spec, and what a model can do is asked of the model
//! ([`clarifind_core::KnowledgeModel::chooses_questions`]), never read from its name.
//!
//! Adding a network: its file in `crates/neural` and its `NetworkKind` entry there; every
//! network is a [`ModelKind::Network`] (see `docs/architecture.md`).

pub mod train;

pub use train::{train, TrainError, TrainOutcome, TrainRequest};

use clarifind_cooccur::CooccurModel;
use clarifind_core::{KnowledgeModel, Schema};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;

/// The model `clarifind ask` uses when none is named.
pub const DEFAULT_MODEL: &str = "models/ensemble.json";

/// Every kind of model that is trained from a corpus and stored in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModelKind {
    /// Co-occurrence counts (the paper's Co-Occur, and the naive-Bayes product).
    Cooccur,
    /// A network of `crates/neural` (the Transformer, NaLP, TuckER+): every
    /// [`NetworkKind`](clarifind_neural::NetworkKind) is a model kind, so a new network
    /// needs nothing here.
    Network(clarifind_neural::NetworkKind),
    /// A weighted product of trained models, weights chosen on validation.
    Ensemble,
}

impl ModelKind {
    /// Every kind: Co-Occur, each network, the ensemble.
    pub fn all() -> Vec<ModelKind> {
        let mut v = vec![ModelKind::Cooccur];
        v.extend(clarifind_neural::NetworkKind::ALL.map(ModelKind::Network));
        v.push(ModelKind::Ensemble);
        v
    }

    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Cooccur => "cooccur",
            ModelKind::Network(n) => n.name(),
            ModelKind::Ensemble => "ensemble",
        }
    }

    /// The names, for help texts and error messages.
    pub fn names() -> Vec<&'static str> {
        Self::all().into_iter().map(|k| k.name()).collect()
    }

    /// The network behind a neural kind.
    pub fn network(self) -> Option<clarifind_neural::NetworkKind> {
        match self {
            ModelKind::Network(n) => Some(n),
            ModelKind::Cooccur | ModelKind::Ensemble => None,
        }
    }

    /// The kind a model file says it is (its `format` field, and `kind` for networks).
    pub fn of_file(path: &Path) -> Result<ModelKind, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.display().to_string(),
            source,
        })?;
        #[derive(serde::Deserialize)]
        struct Header {
            format: Option<String>,
            kind: Option<String>,
        }
        let header: Header = serde_json::from_str(&text).map_err(|e| LoadError::NotAModel {
            path: path.display().to_string(),
            reason: format!("not JSON: {e}"),
        })?;
        let format = header.format.unwrap_or_default();
        match format.as_str() {
            clarifind_cooccur::FORMAT => Ok(ModelKind::Cooccur),
            clarifind_ensemble::FORMAT => Ok(ModelKind::Ensemble),
            clarifind_neural::file::FORMAT => {
                let kind = header.kind.unwrap_or_default();
                clarifind_neural::NetworkKind::ALL
                    .into_iter()
                    .find(|n| n.name() == kind)
                    .map(ModelKind::Network)
                    .ok_or_else(|| LoadError::NotAModel {
                        path: path.display().to_string(),
                        reason: format!("unknown network kind '{kind}'"),
                    })
            }
            other => Err(LoadError::NotAModel {
                path: path.display().to_string(),
                reason: if other.is_empty() {
                    "no \"format\" field".into()
                } else {
                    format!("unknown format '{other}'")
                },
            }),
        }
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelKind {
    type Err = LoadError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ModelKind::all()
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| LoadError::UnknownKind(s.to_string(), ModelKind::names().join(", ")))
    }
}

/// How a model is named: a file, a file with its kind said (`cooccur:PATH`), or an LLM.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSpec {
    /// A model file; its `format` says which backend reads it.
    File(PathBuf),
    /// `KIND:PATH`: a file read as that kind.
    Kind(ModelKind, PathBuf),
    /// `llm:http`: an OpenAI-compatible server named by the environment (docs/llm.md).
    LlmHttp,
    /// `llm:gguf:PATH`: a GGUF model run in-process.
    LlmGguf(PathBuf),
    /// `llm:smollm2`: the SmolLM2-135M that `scripts/fetch-smollm2.sh` fetches.
    LlmSmolLm2,
}

/// Where `llm:smollm2` is read from.
pub const SMOLLM2: &str = "models/llm/SmolLM2-135M-Instruct.Q4_1.gguf";

impl FromStr for ModelSpec {
    type Err = LoadError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        if s.is_empty() {
            return Err(LoadError::EmptySpec);
        }
        if let Some(engine) = s.strip_prefix("llm:") {
            return match engine {
                "http" => Ok(ModelSpec::LlmHttp),
                "smollm2" => Ok(ModelSpec::LlmSmolLm2),
                other => match other.strip_prefix("gguf:") {
                    Some(p) if !p.is_empty() => Ok(ModelSpec::LlmGguf(PathBuf::from(p))),
                    _ => Err(LoadError::UnknownLlm(other.to_string())),
                },
            };
        }
        if let Some((k, p)) = s.split_once(':') {
            if let Ok(kind) = k.parse::<ModelKind>() {
                return Ok(ModelSpec::Kind(kind, PathBuf::from(p)));
            }
        }
        Ok(ModelSpec::File(PathBuf::from(s)))
    }
}

impl fmt::Display for ModelSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelSpec::File(p) => write!(f, "{}", p.display()),
            ModelSpec::Kind(k, p) => write!(f, "{k}:{}", p.display()),
            ModelSpec::LlmHttp => f.write_str("llm:http"),
            ModelSpec::LlmGguf(p) => write!(f, "llm:gguf:{}", p.display()),
            ModelSpec::LlmSmolLm2 => f.write_str("llm:smollm2"),
        }
    }
}

impl ModelSpec {
    /// The shipped default model: `$CLARIFIND_MODEL`, else `models/ensemble.json` in the
    /// working directory, else in the checkout this crate was built from (so `cargo run`
    /// works from any folder of the clone).
    pub fn default_model() -> Result<ModelSpec, LoadError> {
        let tried = default_model_candidates();
        match tried.iter().find(|p| p.exists()) {
            Some(p) => Ok(ModelSpec::File(p.clone())),
            None => Err(LoadError::NoDefault(
                tried
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            )),
        }
    }

    /// The kind of file this spec names, when it names one.
    pub fn kind(&self) -> Result<Option<ModelKind>, LoadError> {
        match self {
            ModelSpec::File(p) => ModelKind::of_file(p).map(Some),
            ModelSpec::Kind(k, _) => Ok(Some(*k)),
            _ => Ok(None),
        }
    }
}

/// Where the default model is looked for, in order.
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

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("the model spec is empty")]
    EmptySpec,
    #[error("unknown model kind '{0}' (kinds: {1})")]
    UnknownKind(String, String),
    #[error(
        "unknown LLM engine '{0}': use llm:http (an OpenAI-compatible server), llm:gguf:PATH or llm:smollm2 (see docs/llm.md)"
    )]
    UnknownLlm(String),
    #[error(
        "no model given and the default model was not found (looked in: {0}); pass --model PATH or build one with `clarifind train --model cooccur`"
    )]
    NoDefault(String),
    #[error("model file {0} does not exist")]
    Missing(String),
    #[error("cannot read model file {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} is not a clarifind model: {reason}")]
    NotAModel { path: String, reason: String },
    #[error("{path} is a {found} file, not {expected}")]
    WrongKind {
        path: String,
        found: ModelKind,
        expected: ModelKind,
    },
    #[error("cannot load model '{spec}': {message}")]
    Backend { spec: String, message: String },
    #[error("cannot load member '{member}' of ensemble '{spec}': {source}")]
    Member {
        spec: String,
        member: String,
        #[source]
        source: Box<LoadError>,
    },
    #[error("CLARIFIND_LLM_PERMUTATIONS must be a number, not '{0}'")]
    Permutations(String),
}

/// Loads the model `spec` names.
pub fn load(spec: &ModelSpec) -> Result<Arc<dyn KnowledgeModel>, LoadError> {
    let backend = |e: &dyn fmt::Display| LoadError::Backend {
        spec: spec.to_string(),
        message: e.to_string(),
    };
    let (declared, path) = match spec {
        ModelSpec::LlmHttp | ModelSpec::LlmGguf(_) | ModelSpec::LlmSmolLm2 => {
            return load_llm(spec);
        }
        ModelSpec::File(p) => (None, p),
        ModelSpec::Kind(k, p) => (Some(*k), p),
    };
    if !path.exists() {
        return Err(LoadError::Missing(path.display().to_string()));
    }
    let found = ModelKind::of_file(path)?;
    if let Some(expected) = declared.filter(|&k| k != found) {
        return Err(LoadError::WrongKind {
            path: path.display().to_string(),
            found,
            expected,
        });
    }
    match found {
        ModelKind::Cooccur => Ok(Arc::new(CooccurModel::load(path).map_err(|e| backend(&e))?)),
        ModelKind::Network(_) => clarifind_neural::load(path).map_err(|e| backend(&e)),
        ModelKind::Ensemble => load_ensemble(path, spec),
    }
}

/// Parses and loads in one step (`--model` on a command line).
pub fn load_str(spec: &str) -> Result<Arc<dyn KnowledgeModel>, LoadError> {
    load(&spec.parse()?)
}

/// An ensemble file: its members are loaded (paths relative to the file) and combined.
fn load_ensemble(path: &Path, spec: &ModelSpec) -> Result<Arc<dyn KnowledgeModel>, LoadError> {
    use clarifind_ensemble::{Ensemble, EnsembleFile};
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let backend = |e: &dyn fmt::Display| LoadError::Backend {
        spec: spec.to_string(),
        message: e.to_string(),
    };
    let f = EnsembleFile::parse(&text, &path.display().to_string()).map_err(|e| backend(&e))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut members = Vec::new();
    for m in &f.members {
        let beside = dir.join(&m.model);
        let member = if beside.exists() {
            ModelSpec::File(beside)
        } else {
            m.model.parse()?
        };
        let model = load(&member).map_err(|source| LoadError::Member {
            spec: spec.to_string(),
            member: m.model.clone(),
            source: Box::new(source),
        })?;
        members.push((model, m.weight));
    }
    Ok(Arc::new(
        Ensemble::new(f.name, members, f.threshold).map_err(|e| backend(&e))?,
    ))
}

fn load_llm(spec: &ModelSpec) -> Result<Arc<dyn KnowledgeModel>, LoadError> {
    use clarifind_llm::{http::HttpConfig, http::HttpEngine, LlmConfig, LlmModel};
    let backend = |e: &dyn fmt::Display| LoadError::Backend {
        spec: spec.to_string(),
        message: e.to_string(),
    };
    let permutations = match std::env::var("CLARIFIND_LLM_PERMUTATIONS") {
        Ok(v) => v.parse().map_err(|_| LoadError::Permutations(v.clone()))?,
        Err(_) => 1,
    };
    let config = LlmConfig {
        permutations,
        ..LlmConfig::default()
    };
    let schema = Schema::default_schema();
    let gguf = |path: &Path| -> Result<Arc<dyn KnowledgeModel>, LoadError> {
        let engine = clarifind_llm::embedded::GgufEngine::load(path).map_err(|e| backend(&e))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(Arc::new(LlmModel::new(
            schema.clone(),
            Box::new(engine),
            config.clone(),
            format!("llm:{stem}"),
        )))
    };
    match spec {
        ModelSpec::LlmHttp => {
            let http = HttpConfig::from_env().map_err(|e| backend(&e))?;
            let name = format!("llm:{}", http.model);
            let engine = HttpEngine::new(http).map_err(|e| backend(&e))?;
            Ok(Arc::new(LlmModel::new(
                schema,
                Box::new(engine),
                config,
                name,
            )))
        }
        ModelSpec::LlmSmolLm2 => gguf(Path::new(SMOLLM2)),
        ModelSpec::LlmGguf(p) => gguf(p),
        ModelSpec::File(_) | ModelSpec::Kind(..) => Err(LoadError::UnknownLlm(spec.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_print_back() {
        for s in [
            "models/cooccur.json",
            "cooccur:models/cooccur.json",
            "transformer:x.json",
            "llm:http",
            "llm:smollm2",
            "llm:gguf:/tmp/m.gguf",
        ] {
            let spec: ModelSpec = s.parse().unwrap();
            assert_eq!(spec.to_string(), s);
        }
        assert_eq!(
            "cooccur:a.json".parse::<ModelSpec>().unwrap(),
            ModelSpec::Kind(ModelKind::Cooccur, "a.json".into())
        );
        // A colon that names no kind is part of a path.
        assert_eq!(
            "C:models/x.json".parse::<ModelSpec>().unwrap(),
            ModelSpec::File("C:models/x.json".into())
        );
        assert!(matches!(
            "llm:gpt9".parse::<ModelSpec>(),
            Err(LoadError::UnknownLlm(_))
        ));
        assert!(matches!(
            "  ".parse::<ModelSpec>(),
            Err(LoadError::EmptySpec)
        ));
    }

    #[test]
    fn kinds_round_trip_by_name() {
        for k in ModelKind::all() {
            assert_eq!(k.name().parse::<ModelKind>().unwrap(), k);
        }
        assert!(matches!(
            "bert".parse::<ModelKind>(),
            Err(LoadError::UnknownKind(..))
        ));
    }

    #[test]
    fn a_file_is_known_by_its_format_not_its_text() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.json");
        // Mentions another format in a string, declares none: not a model.
        std::fs::write(&p, r#"{"note": "\"clarifind-neural\""}"#).unwrap();
        assert!(matches!(
            ModelKind::of_file(&p),
            Err(LoadError::NotAModel { .. })
        ));
        std::fs::write(&p, r#"{"format": "clarifind-neural", "kind": "tucker"}"#).unwrap();
        assert_eq!(
            ModelKind::of_file(&p).unwrap(),
            ModelKind::Network(clarifind_neural::NetworkKind::Tucker)
        );
        std::fs::write(&p, "not json").unwrap();
        assert!(matches!(
            ModelKind::of_file(&p),
            Err(LoadError::NotAModel { .. })
        ));
    }

    #[test]
    fn a_declared_kind_must_match_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.json");
        std::fs::write(&p, r#"{"format": "clarifind-ensemble"}"#).unwrap();
        let spec = ModelSpec::Kind(ModelKind::Cooccur, p);
        assert!(matches!(load(&spec), Err(LoadError::WrongKind { .. })));
        assert!(matches!(
            load(&ModelSpec::File(dir.path().join("missing.json"))),
            Err(LoadError::Missing(_))
        ));
    }
}
