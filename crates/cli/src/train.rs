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
    /// A weighted product of trained models (--member), weights chosen on validation.
    Ensemble,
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
    /// Ensemble: a member model (repeat; anything --model accepts). One member alone
    /// gets only its temperature fitted.
    #[arg(long)]
    pub member: Vec<String>,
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
        ModelKind::Ensemble => train_ensemble(&args, &schema, &file, &all)?,
    }
    Ok(())
}

/// Fits an ensemble's weights and temperature on the validation split, then θ as for the
/// other models (midpoint of the mean room confidence of correct and incorrect
/// predictions), and writes the ensemble file.
fn train_ensemble(
    args: &TrainArgs,
    schema: &Schema,
    file: &Path,
    all: &[clarifind_core::corpus::Instance],
) -> Result<()> {
    use clarifind_ensemble::{fit, Ensemble, EnsembleFile, MemberSpec, Row};
    if args.member.is_empty() {
        bail!("--model ensemble needs at least one --member MODEL");
    }
    let members: Vec<_> = args
        .member
        .iter()
        .map(|m| crate::models::load(Some(m)))
        .collect::<Result<_>>()?;
    for (spec, m) in args.member.iter().zip(&members) {
        if m.schema().signature() != schema.signature() {
            bail!(
                "member {spec} has schema '{}', the corpus is read with '{}': retrain it on this corpus",
                m.schema().name(),
                schema.name()
            );
        }
    }
    let rows: Vec<Row> = clarifind_eval::split_rows(all, Split::Validation, schema)
        .into_iter()
        .map(|(target, (evidence, truths, weight))| Row {
            target,
            evidence,
            truths,
            weight,
        })
        .collect();
    if rows.is_empty() {
        bail!(
            "corpus {} has no validation instances to fit the ensemble on",
            file.display()
        );
    }
    eprintln!(
        "fitting {} members on {} validation questions",
        members.len(),
        rows.len()
    );
    let f = fit(&members, &rows)?;
    let name = args
        .out
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "ensemble".into());
    let pairs: Vec<_> = members
        .iter()
        .cloned()
        .zip(f.weights.iter().copied())
        .collect();
    let provisional = Ensemble::new(name.clone(), pairs.clone(), 0.65)?;
    let threshold = match args.threshold {
        Some(t) => t,
        None => {
            let e = clarifind_eval::evaluate_corpus(&provisional, all, Split::Validation)?;
            (e.room.midpoint_threshold() * 100.0).round() / 100.0
        }
    };
    // Member paths are written relative to the ensemble file when they are files.
    let base = args.out.parent().unwrap_or(Path::new(""));
    let specs: Vec<MemberSpec> = args
        .member
        .iter()
        .zip(&f.weights)
        .map(|(m, &w)| MemberSpec {
            model: relative_to(Path::new(m), base).unwrap_or_else(|| m.clone()),
            weight: w,
        })
        .collect();
    let out = EnsembleFile {
        format: clarifind_ensemble::FORMAT.into(),
        version: clarifind_ensemble::VERSION,
        name,
        members: specs,
        threshold,
        provenance: json!({
            "corpus": file.display().to_string(),
            "fitted_on": "validation",
            "validation_hit1": f.hit1,
            "validation_nll": f.nll,
            "member_hit1": f.member_hit1,
            "members": args.member,
        }),
    };
    std::fs::write(&args.out, serde_json::to_string_pretty(&out)?)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("\n| member | weight | validation HIT@1 alone |\n|---|---:|---:|");
    for ((m, w), h) in args.member.iter().zip(&f.weights).zip(&f.member_hit1) {
        println!("| {m} | {w:.3} | {h:.4} |");
    }
    println!(
        "\nensemble validation HIT@1 {:.4}, NLL {:.4}, threshold {threshold:.2}; written to {}",
        f.hit1,
        f.nll,
        args.out.display()
    );
    Ok(())
}

/// `path` relative to `base` when `path` is a file below it or beside it.
fn relative_to(path: &Path, base: &Path) -> Option<String> {
    if !path.exists() {
        return None;
    }
    let abs = std::fs::canonicalize(path).ok()?;
    let base = std::fs::canonicalize(if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    })
    .ok()?;
    abs.strip_prefix(&base)
        .ok()
        .map(|p| p.display().to_string())
        .or_else(|| {
            let up = base.parent()?;
            abs.strip_prefix(up)
                .ok()
                .map(|p| format!("../{}", p.display()))
        })
}
