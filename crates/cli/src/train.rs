//! `clarifind train`: build a knowledge model from a corpus.

use anyhow::{bail, Context, Result};
use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
use clarifind_core::corpus::{read_instances, Split};
use clarifind_core::Schema;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelKind {
    Cooccur,
    /// LINK's masked role-value Transformer.
    Transformer,
    Nalp,
    Tucker,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CombineArg {
    Mean,
    Product,
}

#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    #[arg(long, value_enum)]
    pub model: ModelKind,
    /// A corpus folder (with instances.jsonl) or a JSONL file.
    #[arg(long)]
    pub corpus: PathBuf,
    #[arg(long)]
    pub out: PathBuf,
    /// Schema file; default: the shipped data/schema.toml.
    #[arg(long)]
    pub schema: Option<PathBuf>,
    /// Co-Occur: how the per-feature frequencies are combined.
    #[arg(long, value_enum, default_value_t = CombineArg::Mean)]
    pub combine: CombineArg,
    /// Co-Occur: additive smoothing.
    #[arg(long, default_value_t = 1.0)]
    pub smoothing: f64,
    /// Confidence threshold stored with the model. Neural models: default is chosen on the
    /// validation split (midpoint of the mean room confidence of correct and incorrect
    /// predictions, the paper's confidence analysis).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Neural models: most epochs (early stopping usually ends sooner).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Neural models: learning rate (default: the model's published setting).
    #[arg(long)]
    pub learning_rate: Option<f64>,
    /// Neural models: batch size.
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// Neural models: epochs without a better validation score before stopping.
    #[arg(long)]
    pub patience: Option<usize>,
    /// Neural models: seed of initialisation, shuffling, dropout and negatives.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Neural models: hyper-parameters as JSON, merged over the defaults
    /// (e.g. '{"d_model": 64}').
    #[arg(long)]
    pub config: Option<String>,
    /// Neural models: checkpoint path; training resumes from it when it exists.
    /// Default: beside --out (`<out>.ckpt.json` / `.ckpt.safetensors`).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Neural models: ignore and overwrite an existing checkpoint.
    #[arg(long)]
    pub fresh: bool,
}

/// The instances file of a corpus folder, or the file itself.
pub fn corpus_file(path: &Path) -> Result<PathBuf> {
    if path.is_dir() {
        let f = path.join("instances.jsonl");
        if !f.exists() {
            bail!("corpus folder {} has no instances.jsonl", path.display());
        }
        Ok(f)
    } else if path.exists() {
        Ok(path.to_path_buf())
    } else {
        bail!("corpus {} does not exist", path.display())
    }
}

pub fn run(args: TrainArgs) -> Result<()> {
    let schema = match &args.schema {
        Some(p) => Schema::load(p)?,
        None => Schema::default_schema(),
    };
    let file = corpus_file(&args.corpus)?;
    let all = read_instances(&file, &schema)?;
    // Instances without a split (a hand-made corpus) all count as training data.
    let train: Vec<_> = all
        .iter()
        .filter(|i| i.split.is_none_or(|s| s == Split::Train))
        .cloned()
        .collect();
    if train.is_empty() {
        bail!("corpus {} has no training instances", file.display());
    }
    match args.model {
        ModelKind::Cooccur => {
            let config = CooccurConfig {
                combine: match args.combine {
                    CombineArg::Mean => Combine::Mean,
                    CombineArg::Product => Combine::Product,
                },
                smoothing: args.smoothing,
                threshold: args.threshold.unwrap_or(0.65),
            };
            let model = CooccurModel::build(schema, &train, config)?.with_provenance(json!({
                "corpus": file.display().to_string(),
                "training_instances": train.len(),
                "training_weight": train.iter().map(|i| i.weight).sum::<f64>(),
            }));
            if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            model.save(&args.out)?;
            println!(
                "co-occurrence model from {} training instances written to {}",
                train.len(),
                args.out.display()
            );
        }
        ModelKind::Transformer | ModelKind::Nalp | ModelKind::Tucker => {
            crate::train_neural::run(&args, schema, &file, all)?
        }
    }
    Ok(())
}
