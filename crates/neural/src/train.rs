//! The training loop shared by every network: seeded shuffling, Adam with clipping,
//! optional Polyak averaging of the weights ([`crate::average`]), per-epoch validation
//! HIT@1/@3 (scored by the caller's [`Validation`], so that this crate needs the engine
//! only), early stopping, and checkpoints that resume exactly where training stopped.

use crate::adam::Adam;
use crate::average::WeightAverage;
use crate::{Network, NeuralError, Result};
use candle_core::Tensor;
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::metrics::StageScores;
use clarifind_core::{KnowledgeError, KnowledgeModel};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    pub learning_rate: f64,
    pub batch_size: usize,
    pub max_epochs: usize,
    /// Stop after this many epochs without a better validation score.
    pub patience: usize,
    /// Largest global gradient norm.
    pub clip: f64,
    pub seed: u64,
    /// The final fit: train on every split for exactly `max_epochs` epochs and keep the
    /// last epoch's weights (no early stopping: the validation split is training data
    /// then). Files written before this option read as false.
    #[serde(default)]
    pub all_splits: bool,
    /// Polyak averaging: validate, keep and save an exponential moving average of the
    /// weights with this decay per step ([`crate::average`]; 0.9995 averages over about
    /// the last 2,000 steps) instead of the last step's weights. `None`: the weights
    /// themselves. Files written before this option read as none.
    #[serde(default)]
    pub average_decay: Option<f64>,
}

impl Default for TrainConfig {
    /// LINK's published settings.
    fn default() -> Self {
        Self {
            learning_rate: 1e-4,
            batch_size: 128,
            max_epochs: 100,
            patience: 5,
            clip: 1.0,
            seed: 0,
            all_splits: false,
            average_decay: None,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    pub epoch: usize,
    pub loss: f64,
    pub room_hit1: f64,
    pub room_hit3: f64,
    pub location_hit1: f64,
    pub location_hit3: f64,
    /// Mean of room and location HIT@1: what early stopping watches.
    pub score: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TrainReport {
    pub history: Vec<EpochRecord>,
    pub best_epoch: usize,
    pub best_score: f64,
    pub stopped_early: bool,
    pub examples: usize,
}

/// Progress callbacks for the command line.
pub trait Observer {
    fn epoch_start(&mut self, _epoch: usize, _batches: usize) {}
    fn batch_done(&mut self, _loss: f64) {}
    fn epoch_done(&mut self, _record: &EpochRecord) {}
}

impl Observer for () {}

/// Scores the network after each epoch. The command line scores the corpus validation
/// split with `clarifind_eval`; any closure over a model will do.
pub trait Validation {
    fn validate(
        &mut self,
        model: &dyn KnowledgeModel,
    ) -> std::result::Result<StageScores, KnowledgeError>;
}

impl<F> Validation for F
where
    F: FnMut(&dyn KnowledgeModel) -> std::result::Result<StageScores, KnowledgeError>,
{
    fn validate(
        &mut self,
        model: &dyn KnowledgeModel,
    ) -> std::result::Result<StageScores, KnowledgeError> {
        self(model)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct CheckpointMeta {
    kind: String,
    model_config: serde_json::Value,
    train: TrainConfig,
    /// Epochs completed.
    epoch: usize,
    adam_steps: usize,
    bad_epochs: usize,
    report: TrainReport,
}

fn paths(checkpoint: &Path) -> (PathBuf, PathBuf) {
    (
        checkpoint.with_extension("ckpt.json"),
        checkpoint.with_extension("ckpt.safetensors"),
    )
}

fn snapshot<N: Network>(net: &N) -> Result<HashMap<String, Tensor>> {
    net.parameters()
        .into_iter()
        .map(|(k, v)| Ok((k, v.as_tensor().detach().copy()?)))
        .collect()
}

fn restore<N: Network>(net: &N, prefix: &str, tensors: &HashMap<String, Tensor>) -> Result<()> {
    for (name, var) in net.parameters() {
        let key = format!("{prefix}{name}");
        let t = tensors
            .get(&key)
            .ok_or_else(|| NeuralError::Training(format!("checkpoint lacks {key}")))?;
        var.set(t)?;
    }
    Ok(())
}

/// Trains `net` on the corpus instances of the training split, scoring it with
/// `validation` after each epoch, and leaves the best epoch's weights in `net` (with
/// [`TrainConfig::all_splits`]: every split, a fixed number of epochs, the last weights;
/// with [`TrainConfig::average_decay`], the averaged weights are scored and kept).
/// With `checkpoint`, state is written after every epoch and picked up again when the
/// files exist (same kind and configuration required).
// Each argument is an independent input of a run; a struct would only rename them.
#[allow(clippy::too_many_arguments)]
pub fn train<N: Network>(
    net: &mut N,
    kind: &str,
    model_config: serde_json::Value,
    instances: &[Instance],
    cfg: &TrainConfig,
    checkpoint: Option<&Path>,
    validation: &mut dyn Validation,
    observer: &mut dyn Observer,
) -> Result<TrainReport> {
    if cfg.batch_size == 0 {
        return Err(NeuralError::Training("batch size must be positive".into()));
    }
    let train_set: Vec<&Instance> = instances
        .iter()
        .filter(|i| cfg.all_splits || i.split == Some(Split::Train))
        .collect();
    if train_set.is_empty() {
        return Err(NeuralError::Training(
            "the corpus has no instance in the training split".into(),
        ));
    }
    let examples = net.examples(&train_set);
    let mut adam = Adam::new(net.parameters(), cfg.learning_rate, cfg.clip)?;
    let mut average = cfg
        .average_decay
        .map(|decay| WeightAverage::new(net.parameters(), decay))
        .transpose()?;
    let mut report = TrainReport {
        examples: examples.len(),
        best_score: f64::NEG_INFINITY,
        ..Default::default()
    };
    let mut start = 0;
    let mut bad_epochs = 0;
    let mut best = snapshot(net)?;
    if let Some(ck) = checkpoint {
        let (meta_path, weights_path) = paths(ck);
        if meta_path.exists() {
            let text = std::fs::read_to_string(&meta_path).map_err(|source| NeuralError::Io {
                path: meta_path.display().to_string(),
                source,
            })?;
            let meta: CheckpointMeta =
                serde_json::from_str(&text).map_err(|e| NeuralError::Format {
                    path: meta_path.display().to_string(),
                    message: e.to_string(),
                })?;
            // Only the epoch budget may change between runs (to train on for longer).
            let same = TrainConfig {
                max_epochs: cfg.max_epochs,
                ..meta.train.clone()
            } == *cfg;
            if meta.kind != kind || meta.model_config != model_config || !same {
                return Err(NeuralError::Training(format!(
                    "checkpoint {} was made with other settings (kind {}, {:?}); delete it or train with the same settings",
                    meta_path.display(),
                    meta.kind,
                    meta.train
                )));
            }
            let tensors = candle_core::safetensors::load(&weights_path, &candle_core::Device::Cpu)
                .map_err(|e| NeuralError::Weights {
                    path: weights_path.display().to_string(),
                    message: e.to_string(),
                })?;
            restore(net, "param.", &tensors)?;
            adam.restore(&tensors, meta.adam_steps)?;
            // The average is updated after every Adam step, so it has taken as many.
            if let Some(avg) = &mut average {
                avg.restore(&tensors, meta.adam_steps)?;
            }
            best = tensors
                .iter()
                .filter_map(|(k, v)| k.strip_prefix("best.").map(|n| (n.to_string(), v.clone())))
                .collect();
            start = meta.epoch;
            bad_epochs = meta.bad_epochs;
            report = meta.report;
        }
    }
    let mut order: Vec<usize> = (0..examples.len()).collect();
    for epoch in start..cfg.max_epochs {
        if !cfg.all_splits && bad_epochs >= cfg.patience && epoch > 0 {
            report.stopped_early = true;
            break;
        }
        // One generator per epoch, derived from the seed, so a resumed run draws the same.
        let mut rng =
            StdRng::seed_from_u64(cfg.seed ^ (epoch as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        order.sort_unstable();
        order.shuffle(&mut rng);
        let batches = examples.len().div_ceil(cfg.batch_size);
        observer.epoch_start(epoch + 1, batches);
        let mut total = 0.0;
        for chunk in order.chunks(cfg.batch_size) {
            let batch: Vec<N::Example> = chunk.iter().map(|&i| examples[i].clone()).collect();
            let (value, grads) = net.loss_and_gradients(&batch, &mut rng)?;
            if !value.is_finite() {
                return Err(NeuralError::Training(format!(
                    "loss became {value} in epoch {}; lower the learning rate",
                    epoch + 1
                )));
            }
            adam.step(&grads)?;
            if let Some(avg) = &mut average {
                avg.update()?;
            }
            total += value;
            observer.batch_done(value);
        }
        // With averaging, the averaged weights are scored (and kept when best); the
        // weights Adam moves go on from where they were.
        let moving = match &average {
            Some(avg) => {
                let moving = snapshot(net)?;
                restore(net, "", &avg.averaged()?)?;
                Some(moving)
            }
            None => None,
        };
        let eval = validation.validate(&*net)?;
        let record = EpochRecord {
            epoch: epoch + 1,
            loss: total / batches.max(1) as f64,
            room_hit1: eval.room.hit1,
            room_hit3: eval.room.hit3,
            location_hit1: eval.location.hit1,
            location_hit3: eval.location.hit3,
            score: (eval.room.hit1 + eval.location.hit1) / 2.0,
        };
        if cfg.all_splits || record.score > report.best_score {
            report.best_score = record.score;
            report.best_epoch = record.epoch;
            best = snapshot(net)?;
            bad_epochs = 0;
        } else {
            bad_epochs += 1;
        }
        if let Some(moving) = &moving {
            restore(net, "", moving)?;
        }
        observer.epoch_done(&record);
        report.history.push(record);
        if let Some(ck) = checkpoint {
            save_checkpoint(
                net,
                &adam,
                average.as_ref(),
                &best,
                ck,
                kind,
                &model_config,
                cfg,
                epoch + 1,
                bad_epochs,
                &report,
            )?;
        }
    }
    restore(net, "", &best)?;
    Ok(report)
}

#[allow(clippy::too_many_arguments)]
fn save_checkpoint<N: Network>(
    net: &N,
    adam: &Adam,
    average: Option<&WeightAverage>,
    best: &HashMap<String, Tensor>,
    ck: &Path,
    kind: &str,
    model_config: &serde_json::Value,
    cfg: &TrainConfig,
    epoch: usize,
    bad_epochs: usize,
    report: &TrainReport,
) -> Result<()> {
    let (meta_path, weights_path) = paths(ck);
    let mut tensors: HashMap<String, Tensor> = adam.state();
    if let Some(avg) = average {
        tensors.extend(avg.state());
    }
    for (k, v) in net.parameters() {
        tensors.insert(format!("param.{k}"), v.as_tensor().clone());
    }
    for (k, v) in best {
        tensors.insert(format!("best.{k}"), v.clone());
    }
    candle_core::safetensors::save(&tensors, &weights_path).map_err(|e| NeuralError::Weights {
        path: weights_path.display().to_string(),
        message: e.to_string(),
    })?;
    let meta = CheckpointMeta {
        kind: kind.to_string(),
        model_config: model_config.clone(),
        train: cfg.clone(),
        epoch,
        adam_steps: adam.t,
        bad_epochs,
        report: report.clone(),
    };
    let text =
        serde_json::to_string_pretty(&meta).map_err(|e| NeuralError::Training(e.to_string()))?;
    std::fs::write(&meta_path, text).map_err(|source| NeuralError::Io {
        path: meta_path.display().to_string(),
        source,
    })
}
