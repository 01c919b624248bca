//! `clarifind train`: build a knowledge model from a corpus.

use anyhow::{Context, Result};
use clarifind_cooccur::Combine;
use clarifind_core::Schema;
use clarifind_models::train::{FitOn as LibFitOn, Observer};
use clarifind_models::{ModelKind, ModelSpec, TrainOutcome, TrainRequest};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// `--model` of `clarifind train`: any kind the registry knows.
fn kind_parser() -> impl clap::builder::TypedValueParser<Value = ModelKind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ModelKind::names()).try_map(|s| s.parse::<ModelKind>())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FitOn {
    Train,
    All,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CombineArg {
    Mean,
    Product,
}

#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// What to train: cooccur, transformer, nalp, tucker, or ensemble (of --member models).
    #[arg(long, value_parser = kind_parser())]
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
    /// Co-Occur product, `TYPE=M` (repeatable; e.g. `room=3`): for queries of TYPE,
    /// estimate P(feature | value) among the value's instances that state the feature's
    /// type, shrunk toward the feature's overall frequency with M pseudo-instances (the
    /// m-estimate). A type not named keeps plain Laplace smoothing.
    #[arg(long, value_parser = parse_shrinkage)]
    pub shrinkage: Vec<(String, f64)>,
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
    /// Neural models: validate and keep an exponential moving average of the weights with
    /// this decay per step (Polyak averaging; 0.9995 averages over about the last 2,000
    /// steps) rather than the last step's weights, which wander with the minibatches.
    #[arg(long, value_name = "DECAY")]
    pub average_decay: Option<f64>,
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
    /// Which splits a model learns from. `train` (the default) for a model that is
    /// scored on validation and test; `all` for the model a robot runs, once θ (and for
    /// a neural model the epoch count) has been chosen on a train-only run: the corpus
    /// splits by object, so a train-only model has never heard of the objects held out
    /// for validation and test. Neural models then need --epochs and --threshold, train
    /// exactly that long and keep the last epoch.
    #[arg(long, value_enum, default_value_t = FitOn::Train)]
    pub fit_on: FitOn,
    /// Ensemble: a member model (repeat; anything --model accepts). One member alone
    /// gets only its temperature fitted.
    #[arg(long)]
    pub member: Vec<String>,
}

/// The instances file of a corpus folder, or the file itself.
pub fn corpus_file(path: &std::path::Path) -> Result<PathBuf> {
    Ok(clarifind_models::train::corpus_file(path)?)
}

/// Neural training progress: one bar per epoch, one line per finished epoch.
struct Bars {
    bar: Option<ProgressBar>,
}

impl Observer for Bars {
    fn epoch_start(&mut self, epoch: usize, batches: usize) {
        let bar = ProgressBar::new(batches as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "epoch {prefix:>3} {bar:30} {pos}/{len} batches {elapsed} loss {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_prefix(epoch.to_string());
        self.bar = Some(bar);
    }
    fn batch_done(&mut self, loss: f64) {
        if let Some(b) = &self.bar {
            b.inc(1);
            b.set_message(format!("{loss:.4}"));
        }
    }
    fn epoch_done(&mut self, r: &clarifind_neural::train::EpochRecord) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        eprintln!(
            "epoch {:>3}  loss {:.4}  validation R_H@1 {:.3} R_H@3 {:.3} L_H@1 {:.3} L_H@3 {:.3}",
            r.epoch, r.loss, r.room_hit1, r.room_hit3, r.location_hit1, r.location_hit3
        );
    }
}

pub fn run(args: TrainArgs) -> Result<()> {
    let schema = match &args.schema {
        Some(p) => Schema::load(p)?,
        None => Schema::default_schema(),
    };
    let members = args
        .member
        .iter()
        .map(|m| {
            m.parse::<ModelSpec>()
                .with_context(|| format!("--member {m}"))
        })
        .collect::<Result<Vec<_>>>()?;
    let request = TrainRequest {
        kind: args.model,
        corpus: args.corpus.clone(),
        out: args.out.clone(),
        schema,
        threshold: args.threshold,
        combine: match args.combine {
            CombineArg::Mean => Combine::Mean,
            CombineArg::Product => Combine::Product,
        },
        smoothing: args.smoothing,
        shrinkage: args.shrinkage.iter().cloned().collect(),
        fit_on: match args.fit_on {
            FitOn::Train => LibFitOn::Train,
            FitOn::All => LibFitOn::All,
        },
        epochs: args.epochs,
        learning_rate: args.learning_rate,
        batch_size: args.batch_size,
        patience: args.patience,
        average_decay: args.average_decay,
        seed: args.seed,
        config: args.config.clone(),
        checkpoint: args.checkpoint.clone(),
        fresh: args.fresh,
        members,
    };
    if let Some(net) = args.model.network() {
        eprintln!(
            "training {} on {} (learning rate {})",
            net.name(),
            args.corpus.display(),
            args.learning_rate
                .unwrap_or_else(|| net.default_learning_rate())
        );
    }
    let outcome = clarifind_models::train(&request, &mut Bars { bar: None })?;
    let out = args.out.display();
    match outcome {
        TrainOutcome::Cooccur { instances } => {
            println!("co-occurrence model from {instances} instances written to {out}");
        }
        TrainOutcome::Neural {
            kind,
            report,
            threshold,
            confidence_correct,
            confidence_incorrect,
        } => {
            println!(
                "\n| epoch | loss | R_H@1 | R_H@3 | L_H@1 | L_H@3 |\n|---:|---:|---:|---:|---:|---:|"
            );
            for r in &report.history {
                println!(
                    "| {}{} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} |",
                    r.epoch,
                    if r.epoch == report.best_epoch {
                        " (best)"
                    } else {
                        ""
                    },
                    r.loss,
                    r.room_hit1,
                    r.room_hit3,
                    r.location_hit1,
                    r.location_hit3
                );
            }
            // A final fit keeps its last epoch and is given θ; validation was training data.
            let kept = if args.fit_on == FitOn::All {
                format!("last epoch {} kept (--fit-on all)", report.best_epoch)
            } else {
                format!(
                    "best epoch {}{}",
                    report.best_epoch,
                    if report.stopped_early {
                        ", stopped early"
                    } else {
                        ""
                    }
                )
            };
            println!(
                "\n{} written to {out} (weights beside it); {kept}; validation confidence room correct {confidence_correct:.2} / incorrect {confidence_incorrect:.2} -> theta {threshold:.2}",
                kind.name(),
            );
        }
        TrainOutcome::Ensemble {
            members,
            weights,
            member_hit1,
            hit1,
            nll,
            threshold,
        } => {
            println!("\n| member | weight | validation HIT@1 alone |\n|---|---:|---:|");
            for ((m, w), h) in members.iter().zip(&weights).zip(&member_hit1) {
                println!("| {m} | {w:.3} | {h:.4} |");
            }
            println!(
                "\nensemble validation HIT@1 {hit1:.4}, NLL {nll:.4}, threshold {threshold:.2}; written to {out}"
            );
        }
    }
    Ok(())
}

/// `TYPE=M` for `--shrinkage`.
fn parse_shrinkage(text: &str) -> std::result::Result<(String, f64), String> {
    let (query, m) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not TYPE=M (e.g. room=3)"))?;
    let m: f64 = m
        .trim()
        .parse()
        .map_err(|_| format!("'{}' in '{text}' is not a number", m.trim()))?;
    if !(m.is_finite() && m > 0.0) {
        return Err(format!("the shrinkage in '{text}' must be positive"));
    }
    Ok((query.trim().to_string(), m))
}
