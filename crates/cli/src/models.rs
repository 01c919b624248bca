//! `--model` on the command line: the registry (`clarifind_models`) does the work.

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
