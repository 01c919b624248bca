//! `--model` on the command line: the registry (`clarifind_models`) does the work; and
//! the parser's optional word vectors.

use anyhow::{Context, Result};
use clarifind_core::KnowledgeModel;
use clarifind_models::ModelSpec;
use std::sync::Arc;

/// Loads `spec`, or the shipped default model when none is given.
pub fn load(spec: Option<&str>) -> Result<Arc<dyn KnowledgeModel>> {
    let spec = match spec {
        Some(s) => s.parse::<ModelSpec>()?,
        None => ModelSpec::default_model()?,
    };
    clarifind_models::load(&spec).with_context(|| format!("cannot load model '{spec}'"))
}

/// The GloVe vectors of `scripts/fetch-glove.sh`, when fetched; an unreadable copy is an
/// error, not a silent fall-back.
pub fn word_vectors() -> Result<Option<clarifind_parse::vectors::WordVectors>> {
    let Some(dir) = clarifind_parse::vectors::default_dir() else {
        return Ok(None);
    };
    clarifind_parse::vectors::WordVectors::load(&dir)
        .map(Some)
        .with_context(|| {
            format!(
                "word vectors in {} are unreadable: fetch them again with scripts/fetch-glove.sh",
                dir.display()
            )
        })
}
