//! `clarifind train --model transformer|nalp|tucker`.

use crate::train::{ModelKind, TrainArgs};
use anyhow::{bail, Context, Result};
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::Schema;
use clarifind_eval::evaluate_corpus;
use clarifind_neural::file::{save, AnyNetwork, NeuralFile, FORMAT, VERSION};
use clarifind_neural::nalp::NalpConfig;
use clarifind_neural::train::{EpochRecord, Observer};
use clarifind_neural::transformer::TransformerConfig;
use clarifind_neural::tucker::TuckerConfig;
use clarifind_neural::{train, ModelKind as Kind, Network, TrainConfig};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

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
    fn epoch_done(&mut self, r: &EpochRecord) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        eprintln!(
            "epoch {:>3}  loss {:.4}  validation R_H@1 {:.3} R_H@3 {:.3} L_H@1 {:.3} L_H@3 {:.3}",
            r.epoch, r.loss, r.room_hit1, r.room_hit3, r.location_hit1, r.location_hit3
        );
    }
}

fn merged<T: serde::Serialize + serde::de::DeserializeOwned>(
    default: T,
    patch: Option<&str>,
) -> Result<serde_json::Value> {
    let mut v = serde_json::to_value(default)?;
    if let Some(p) = patch {
        let patch: serde_json::Value =
            serde_json::from_str(p).context("--config is not valid JSON")?;
        let (Some(obj), Some(over)) = (v.as_object_mut(), patch.as_object()) else {
            bail!("--config must be a JSON object");
        };
        for (k, x) in over {
            if !obj.contains_key(k) {
                bail!(
                    "--config: unknown setting '{k}' (known: {})",
                    obj.keys().cloned().collect::<Vec<_>>().join(", ")
                );
            }
            obj.insert(k.clone(), x.clone());
        }
    }
    // Round-trip through the type so that a wrongly typed value is caught here.
    let _: T =
        serde_json::from_value(v.clone()).context("--config has a value of the wrong type")?;
    Ok(v)
}

fn run_network<N: Network>(
    net: &mut N,
    kind: Kind,
    config: serde_json::Value,
    instances: &[Instance],
    cfg: &TrainConfig,
    args: &TrainArgs,
) -> Result<clarifind_neural::TrainReport> {
    let ck = args
        .checkpoint
        .clone()
        .unwrap_or_else(|| args.out.with_extension("ckpt"));
    if args.fresh {
        for ext in ["ckpt.json", "ckpt.safetensors"] {
            let _ = std::fs::remove_file(ck.with_extension(ext));
        }
    }
    let report = train(
        net,
        kind.name(),
        config,
        instances,
        cfg,
        Some(&ck),
        &mut Bars { bar: None },
    )?;
    Ok(report)
}

pub fn run(
    args: &TrainArgs,
    schema: Schema,
    corpus: &Path,
    instances: Vec<Instance>,
) -> Result<()> {
    if !instances.iter().any(|i| i.split == Some(Split::Validation)) {
        bail!(
            "corpus {} has no validation split; neural models need one for early stopping and theta",
            corpus.display()
        );
    }
    let (kind, default_lr, config) = match args.model {
        ModelKind::Transformer => (
            Kind::Transformer,
            1e-4,
            merged(TransformerConfig::default(), args.config.as_deref())?,
        ),
        ModelKind::Nalp => (
            Kind::Nalp,
            1e-3,
            merged(NalpConfig::default(), args.config.as_deref())?,
        ),
        ModelKind::Tucker => (
            Kind::Tucker,
            5e-4,
            merged(TuckerConfig::default(), args.config.as_deref())?,
        ),
        ModelKind::Cooccur | ModelKind::Ensemble => bail!("{:?} is not a neural model", args.model),
    };
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let d = TrainConfig::default();
    let cfg = TrainConfig {
        learning_rate: args.learning_rate.unwrap_or(default_lr),
        batch_size: args.batch_size.unwrap_or(d.batch_size),
        max_epochs: args.epochs.unwrap_or(d.max_epochs),
        patience: args.patience.unwrap_or(d.patience),
        clip: d.clip,
        seed: args.seed,
    };
    let mut net = AnyNetwork::build(kind, &schema, &config, 0.5)?;
    clarifind_neural::init::initialise(
        &net.parameters(),
        cfg.seed,
        &clarifind_neural::init::default_rule,
    )?;
    eprintln!(
        "training {} on {} ({} training instances), {:?}",
        kind.name(),
        corpus.display(),
        instances
            .iter()
            .filter(|i| i.split == Some(Split::Train))
            .count(),
        cfg
    );
    let report = match &mut net {
        AnyNetwork::Transformer(n) => run_network(n, kind, config.clone(), &instances, &cfg, args)?,
        AnyNetwork::Nalp(n) => run_network(n, kind, config.clone(), &instances, &cfg, args)?,
        AnyNetwork::Tucker(n) => run_network(n, kind, config.clone(), &instances, &cfg, args)?,
    };
    let val = evaluate_corpus(net.as_model(), &instances, Split::Validation)?;
    let theta = args
        .threshold
        .unwrap_or_else(|| (val.room.midpoint_threshold() * 100.0).round() / 100.0);
    let meta = NeuralFile {
        format: FORMAT.into(),
        version: VERSION,
        kind,
        schema: schema.to_toml(),
        schema_signature: schema.signature(),
        config: config.clone(),
        train: cfg.clone(),
        threshold: theta,
        weights: String::new(),
        corpus: corpus.display().to_string(),
        report: report.clone(),
    };
    save(&args.out, &meta, &net.parameters())?;
    println!("\n| epoch | loss | R_H@1 | R_H@3 | L_H@1 | L_H@3 |\n|---:|---:|---:|---:|---:|---:|");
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
    println!(
        "\n{} written to {} (weights beside it); best epoch {}{}; validation confidence room correct {:.2} / incorrect {:.2} -> theta {:.2}",
        kind.name(),
        args.out.display(),
        report.best_epoch,
        if report.stopped_early { ", stopped early" } else { "" },
        val.room.confidence_correct.mean,
        val.room.confidence_incorrect.mean,
        theta
    );
    Ok(())
}
