//! Model files: hyper-parameters, schema and training history as JSON, weights as
//! safetensors beside it (`transformer.json` + `transformer.safetensors`). Loading checks
//! that the two agree — every tensor present with the shape the configuration implies,
//! nothing extra — and fails with the reason when not.

use crate::nalp::{Nalp, NalpConfig};
use crate::train::{TrainConfig, TrainReport};
use crate::transformer::{Transformer, TransformerConfig};
use crate::tucker::{Tucker, TuckerConfig};
use crate::{Network, NeuralError, Result};
use clarifind_core::{KnowledgeModel, Schema};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub const FORMAT: &str = "clarifind-neural";
pub const VERSION: u32 = 1;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NetworkKind {
    Transformer,
    Nalp,
    Tucker,
}

impl NetworkKind {
    pub const ALL: [NetworkKind; 3] = [
        NetworkKind::Transformer,
        NetworkKind::Nalp,
        NetworkKind::Tucker,
    ];

    pub fn name(self) -> &'static str {
        match self {
            NetworkKind::Transformer => "transformer",
            NetworkKind::Nalp => "nalp",
            NetworkKind::Tucker => "tucker",
        }
    }

    /// The learning rate each network trains with unless told otherwise: LINK's 1e-4 for
    /// the Transformer; for NaLP and TuckER the rates at which their validation score
    /// rises within the epoch budget on this corpus (docs/models.md).
    pub fn default_learning_rate(self) -> f64 {
        match self {
            NetworkKind::Transformer => 1e-4,
            NetworkKind::Nalp => 1e-3,
            NetworkKind::Tucker => 5e-4,
        }
    }

    /// The network's default hyper-parameters, as the JSON its file stores.
    pub fn default_config(self) -> serde_json::Value {
        let v = match self {
            NetworkKind::Transformer => serde_json::to_value(TransformerConfig::default()),
            NetworkKind::Nalp => serde_json::to_value(NalpConfig::default()),
            NetworkKind::Tucker => serde_json::to_value(TuckerConfig::default()),
        };
        // Plain structs of numbers and booleans always serialise.
        v.unwrap_or(serde_json::Value::Null)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NeuralFile {
    pub format: String,
    pub version: u32,
    pub kind: NetworkKind,
    /// The schema the model was trained on, embedded so the file stands alone.
    pub schema: String,
    pub schema_signature: String,
    pub config: serde_json::Value,
    pub train: TrainConfig,
    pub threshold: f64,
    /// File name of the weights, relative to this file.
    pub weights: String,
    pub corpus: String,
    pub report: TrainReport,
}

/// A built network of any kind.
pub enum AnyNetwork {
    Transformer(Transformer),
    Nalp(Nalp),
    Tucker(Tucker),
}

impl AnyNetwork {
    pub fn build(
        kind: NetworkKind,
        schema: &Schema,
        config: &serde_json::Value,
        threshold: f64,
    ) -> Result<Self> {
        let bad = |e: serde_json::Error| NeuralError::Format {
            path: "config".into(),
            message: format!("{} configuration: {e}", kind.name()),
        };
        Ok(match kind {
            NetworkKind::Transformer => {
                let c: TransformerConfig = serde_json::from_value(config.clone()).map_err(bad)?;
                AnyNetwork::Transformer(Transformer::new(schema, c, threshold)?)
            }
            NetworkKind::Nalp => {
                let c: NalpConfig = serde_json::from_value(config.clone()).map_err(bad)?;
                AnyNetwork::Nalp(Nalp::new(schema, c, threshold)?)
            }
            NetworkKind::Tucker => {
                let c: TuckerConfig = serde_json::from_value(config.clone()).map_err(bad)?;
                AnyNetwork::Tucker(Tucker::new(schema, c, threshold)?)
            }
        })
    }

    pub fn parameters(&self) -> Vec<(String, candle_core::Var)> {
        match self {
            AnyNetwork::Transformer(n) => n.parameters(),
            AnyNetwork::Nalp(n) => n.parameters(),
            AnyNetwork::Tucker(n) => n.parameters(),
        }
    }

    pub fn as_model(&self) -> &dyn KnowledgeModel {
        match self {
            AnyNetwork::Transformer(n) => n,
            AnyNetwork::Nalp(n) => n,
            AnyNetwork::Tucker(n) => n,
        }
    }

    pub fn into_model(self) -> Arc<dyn KnowledgeModel> {
        match self {
            AnyNetwork::Transformer(n) => Arc::new(n),
            AnyNetwork::Nalp(n) => Arc::new(n),
            AnyNetwork::Tucker(n) => Arc::new(n),
        }
    }
}

/// The weights file that belongs to a model file.
pub fn weights_path(model_file: &Path) -> PathBuf {
    model_file.with_extension("safetensors")
}

/// Writes `model_file` (JSON) and the weights beside it.
pub fn save(
    model_file: &Path,
    meta: &NeuralFile,
    params: &[(String, candle_core::Var)],
) -> Result<()> {
    let wpath = weights_path(model_file);
    let tensors: HashMap<String, candle_core::Tensor> = params
        .iter()
        .map(|(k, v)| (k.clone(), v.as_tensor().clone()))
        .collect();
    candle_core::safetensors::save(&tensors, &wpath).map_err(|e| NeuralError::Weights {
        path: wpath.display().to_string(),
        message: e.to_string(),
    })?;
    let mut meta = meta.clone();
    meta.weights = wpath
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let text =
        serde_json::to_string_pretty(&meta).map_err(|e| NeuralError::Training(e.to_string()))?;
    std::fs::write(model_file, text).map_err(|source| NeuralError::Io {
        path: model_file.display().to_string(),
        source,
    })
}

/// Reads only the JSON part (to tell a neural model file from others).
pub fn read_meta(model_file: &Path) -> Result<NeuralFile> {
    let path = model_file.display().to_string();
    let text = std::fs::read_to_string(model_file).map_err(|source| NeuralError::Io {
        path: path.clone(),
        source,
    })?;
    let meta: NeuralFile = serde_json::from_str(&text).map_err(|e| NeuralError::Format {
        path: path.clone(),
        message: format!("not a clarifind neural model file: {e}"),
    })?;
    if meta.format != FORMAT {
        return Err(NeuralError::Format {
            path,
            message: format!("format is '{}', expected '{FORMAT}'", meta.format),
        });
    }
    if meta.version != VERSION {
        return Err(NeuralError::Format {
            path,
            message: format!(
                "version {} is not supported (this build reads {VERSION})",
                meta.version
            ),
        });
    }
    Ok(meta)
}

/// Loads a trained model: JSON, then the weights, checked tensor by tensor.
pub fn load(model_file: &Path) -> Result<Arc<dyn KnowledgeModel>> {
    let (net, _) = load_network(model_file)?;
    Ok(net.into_model())
}

pub fn load_network(model_file: &Path) -> Result<(AnyNetwork, NeuralFile)> {
    let meta = read_meta(model_file)?;
    let path = model_file.display().to_string();
    let schema = Schema::from_toml(&meta.schema).map_err(|e| NeuralError::Format {
        path: path.clone(),
        message: format!("embedded schema: {e}"),
    })?;
    if schema.signature() != meta.schema_signature {
        return Err(NeuralError::Format {
            path,
            message: "the embedded schema does not match its signature (edited by hand?)".into(),
        });
    }
    let net = AnyNetwork::build(meta.kind, &schema, &meta.config, meta.threshold)?;
    let wpath = model_file
        .parent()
        .unwrap_or(Path::new("."))
        .join(&meta.weights);
    let wname = wpath.display().to_string();
    let bytes = std::fs::read(&wpath).map_err(|source| NeuralError::Io {
        path: wname.clone(),
        source,
    })?;
    let tensors = candle_core::safetensors::load_buffer(&bytes, &candle_core::Device::Cpu)
        .map_err(|e| NeuralError::Weights {
            path: wname.clone(),
            message: format!("not a readable safetensors file (truncated or corrupt?): {e}"),
        })?;
    let params = net.parameters();
    for (name, var) in &params {
        let t = tensors.get(name).ok_or_else(|| NeuralError::Weights {
            path: wname.clone(),
            message: format!("tensor '{name}' is missing"),
        })?;
        if t.dims() != var.as_tensor().dims() {
            return Err(NeuralError::Weights {
                path: wname.clone(),
                message: format!(
                    "tensor '{name}' has shape {:?}, the configuration needs {:?}",
                    t.dims(),
                    var.as_tensor().dims()
                ),
            });
        }
        var.set(t)?;
    }
    if let Some(extra) = tensors
        .keys()
        .find(|k| !params.iter().any(|(n, _)| n == *k))
    {
        return Err(NeuralError::Weights {
            path: wname,
            message: format!("unexpected tensor '{extra}' (weights of another model?)"),
        });
    }
    Ok((net, meta))
}
