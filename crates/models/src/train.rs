//! Training any [`ModelKind`] from a corpus: `train(request)` counts Co-Occur, runs the
//! shared neural training loop, or fits an ensemble, writes the model file and says what
//! it did. Progress goes to an [`Observer`]; printing is the caller's.

use crate::{load, LoadError, ModelKind, ModelSpec};
use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
use clarifind_core::corpus::{read_instances, Instance, Split};
use clarifind_core::{KnowledgeError, KnowledgeModel, Schema};
use clarifind_eval::evaluate_corpus;
use clarifind_neural::file::{save, AnyNetwork, NeuralFile, FORMAT, VERSION};
pub use clarifind_neural::train::Observer;
use clarifind_neural::{Network, TrainConfig, TrainReport};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which corpus splits Co-Occur counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FitOn {
    /// The training split: a model to be scored on validation and test.
    #[default]
    Train,
    /// Every split: the model a robot runs, once θ has been chosen (the corpus splits by
    /// object, so a train-only model has never heard of the held-out objects).
    All,
}

/// What to train, from what, into which file.
#[derive(Debug, Clone)]
pub struct TrainRequest {
    pub kind: ModelKind,
    /// A corpus folder (with instances.jsonl) or a JSONL file.
    pub corpus: PathBuf,
    pub out: PathBuf,
    pub schema: Schema,
    /// Stored with the model; `None`: chosen on the validation split (the midpoint of the
    /// mean room confidence of correct and incorrect predictions). Co-Occur: 0.65.
    pub threshold: Option<f64>,
    /// Co-Occur: how the per-feature frequencies are combined, the smoothing count, and
    /// which splits are counted.
    pub combine: Combine,
    pub smoothing: f64,
    /// Co-Occur product: the m-estimate's pseudo-instances per query type name (a type
    /// not named: plain Laplace).
    pub shrinkage: std::collections::BTreeMap<String, f64>,
    pub fit_on: FitOn,
    /// Neural: overrides of the training defaults (the network's own learning rate).
    pub epochs: Option<usize>,
    pub learning_rate: Option<f64>,
    pub batch_size: Option<usize>,
    pub patience: Option<usize>,
    /// Neural: Polyak averaging of the weights with this decay per step (none: off).
    pub average_decay: Option<f64>,
    pub seed: u64,
    /// Neural: hyper-parameters as a JSON object merged over the network's defaults.
    pub config: Option<String>,
    /// Neural: checkpoint path (default beside `out`), and whether to ignore one there.
    pub checkpoint: Option<PathBuf>,
    pub fresh: bool,
    /// Ensemble: the members.
    pub members: Vec<ModelSpec>,
}

impl TrainRequest {
    /// A request with every optional setting at its default.
    pub fn new(kind: ModelKind, corpus: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        Self {
            kind,
            corpus: corpus.into(),
            out: out.into(),
            schema: Schema::default_schema(),
            threshold: None,
            combine: Combine::Mean,
            smoothing: 1.0,
            shrinkage: Default::default(),
            fit_on: FitOn::Train,
            epochs: None,
            learning_rate: None,
            batch_size: None,
            patience: None,
            average_decay: None,
            seed: 0,
            config: None,
            checkpoint: None,
            fresh: false,
            members: Vec::new(),
        }
    }
}

/// What training did, for the caller to report.
#[derive(Debug, Clone)]
pub enum TrainOutcome {
    Cooccur {
        instances: usize,
    },
    Neural {
        kind: clarifind_neural::NetworkKind,
        report: TrainReport,
        threshold: f64,
        /// Mean validation room confidence of correct / incorrect predictions.
        confidence_correct: f64,
        confidence_incorrect: f64,
    },
    Ensemble {
        members: Vec<String>,
        weights: Vec<f64>,
        member_hit1: Vec<f64>,
        hit1: f64,
        nll: f64,
        threshold: f64,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("corpus {0} does not exist")]
    NoCorpus(String),
    #[error("corpus folder {0} has no instances.jsonl")]
    NoInstancesFile(String),
    #[error("corpus {0} has no training instances")]
    NoTraining(String),
    #[error("corpus {0} has no validation split; {1} needs one")]
    NoValidation(String, &'static str),
    #[error("{0}")]
    Invalid(String),
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Corpus(#[from] clarifind_core::corpus::CorpusError),
    #[error(transparent)]
    Knowledge(#[from] KnowledgeError),
    #[error(transparent)]
    Cooccur(#[from] clarifind_cooccur::CooccurError),
    #[error(transparent)]
    Neural(#[from] clarifind_neural::NeuralError),
    #[error(transparent)]
    Ensemble(#[from] clarifind_ensemble::EnsembleError),
    #[error(transparent)]
    Load(#[from] LoadError),
}

/// The instances file of a corpus folder, or the file itself.
pub fn corpus_file(path: &Path) -> Result<PathBuf, TrainError> {
    if path.is_dir() {
        let f = path.join("instances.jsonl");
        if !f.exists() {
            return Err(TrainError::NoInstancesFile(path.display().to_string()));
        }
        Ok(f)
    } else if path.exists() {
        Ok(path.to_path_buf())
    } else {
        Err(TrainError::NoCorpus(path.display().to_string()))
    }
}

fn create_parent(out: &Path) -> Result<(), TrainError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| TrainError::Io {
            path: dir.display().to_string(),
            source,
        })?;
    }
    Ok(())
}

/// The midpoint rule for θ, rounded to two decimals.
fn midpoint(model: &dyn KnowledgeModel, all: &[Instance]) -> Result<f64, TrainError> {
    let e = evaluate_corpus(model, all, Split::Validation)?;
    Ok((e.room.midpoint_threshold() * 100.0).round() / 100.0)
}

/// Trains the model `request` describes and writes it to `request.out`.
pub fn train(
    request: &TrainRequest,
    observer: &mut dyn Observer,
) -> Result<TrainOutcome, TrainError> {
    let file = corpus_file(&request.corpus)?;
    let all = read_instances(&file, &request.schema)?;
    // Instances without a split (a hand-made corpus) all count as training data.
    if !all
        .iter()
        .any(|i| i.split.is_none_or(|s| s == Split::Train))
    {
        return Err(TrainError::NoTraining(file.display().to_string()));
    }
    create_parent(&request.out)?;
    match request.kind {
        ModelKind::Cooccur => train_cooccur(request, &file, &all),
        ModelKind::Ensemble => train_ensemble(request, &file, &all),
        ModelKind::Network(_) => train_neural(request, &file, all, observer),
    }
}

fn train_cooccur(
    request: &TrainRequest,
    file: &Path,
    all: &[Instance],
) -> Result<TrainOutcome, TrainError> {
    let counted: Vec<Instance> = match request.fit_on {
        FitOn::Train => all
            .iter()
            .filter(|i| i.split.is_none_or(|s| s == Split::Train))
            .cloned()
            .collect(),
        FitOn::All => all.to_vec(),
    };
    let config = CooccurConfig {
        combine: request.combine,
        smoothing: request.smoothing,
        threshold: request.threshold.unwrap_or(0.65),
        shrinkage: request.shrinkage.clone(),
    };
    let model =
        CooccurModel::build(request.schema.clone(), &counted, config)?.with_provenance(json!({
            "corpus": file.display().to_string(),
            "splits": match request.fit_on {
                FitOn::Train => "train",
                FitOn::All => "all",
            },
            "training_instances": counted.len(),
            "training_weight": counted.iter().map(|i| i.weight).sum::<f64>(),
        }));
    model.save(&request.out)?;
    Ok(TrainOutcome::Cooccur {
        instances: counted.len(),
    })
}

/// `patch` (a JSON object) merged over `default`, every key known and every value of the
/// right type.
fn merged(
    kind: clarifind_neural::NetworkKind,
    patch: Option<&str>,
) -> Result<serde_json::Value, TrainError> {
    let mut v = kind.default_config();
    if let Some(p) = patch {
        let patch: serde_json::Value = serde_json::from_str(p)
            .map_err(|e| TrainError::Invalid(format!("--config is not valid JSON: {e}")))?;
        let (Some(obj), Some(over)) = (v.as_object_mut(), patch.as_object()) else {
            return Err(TrainError::Invalid("--config must be a JSON object".into()));
        };
        for (k, x) in over {
            if !obj.contains_key(k) {
                return Err(TrainError::Invalid(format!(
                    "--config: unknown setting '{k}' (known: {})",
                    obj.keys().cloned().collect::<Vec<_>>().join(", ")
                )));
            }
            obj.insert(k.clone(), x.clone());
        }
    }
    Ok(v)
}

fn train_neural(
    request: &TrainRequest,
    file: &Path,
    instances: Vec<Instance>,
    observer: &mut dyn Observer,
) -> Result<TrainOutcome, TrainError> {
    let kind = request
        .kind
        .network()
        .ok_or_else(|| TrainError::Invalid(format!("{} is not a neural model", request.kind)))?;
    // The final fit trains on the validation split too, so nothing there can choose the
    // epoch count or θ: both come from the train-only run.
    if request.fit_on == FitOn::All && (request.epochs.is_none() || request.threshold.is_none()) {
        return Err(TrainError::Invalid(
            "--fit-on all trains a neural model on every split, so the validation split cannot \
             stop it or choose θ: give --epochs (the best epoch of the train-only run) and \
             --threshold (its θ)"
                .into(),
        ));
    }
    if !instances.iter().any(|i| i.split == Some(Split::Validation)) {
        return Err(TrainError::NoValidation(
            file.display().to_string(),
            "a neural model (early stopping and θ)",
        ));
    }
    let config = merged(kind, request.config.as_deref())?;
    let d = TrainConfig::default();
    let cfg = TrainConfig {
        learning_rate: request
            .learning_rate
            .unwrap_or_else(|| kind.default_learning_rate()),
        batch_size: request.batch_size.unwrap_or(d.batch_size),
        max_epochs: request.epochs.unwrap_or(d.max_epochs),
        patience: request.patience.unwrap_or(d.patience),
        clip: d.clip,
        seed: request.seed,
        all_splits: request.fit_on == FitOn::All,
        average_decay: request.average_decay,
    };
    // A wrongly typed setting is caught here, when the network is built from it.
    let mut net = AnyNetwork::build(kind, &request.schema, &config, 0.5)?;
    clarifind_neural::init::initialise(
        &net.parameters(),
        cfg.seed,
        &clarifind_neural::init::default_rule,
    )?;
    let ck = request
        .checkpoint
        .clone()
        .unwrap_or_else(|| request.out.with_extension("ckpt"));
    if request.fresh {
        for ext in ["ckpt.json", "ckpt.safetensors"] {
            let _ = std::fs::remove_file(ck.with_extension(ext));
        }
    }
    let mut validation =
        |m: &dyn KnowledgeModel| Ok(evaluate_corpus(m, &instances, Split::Validation)?.scores());
    #[allow(clippy::too_many_arguments)]
    fn run<N: Network>(
        net: &mut N,
        kind: clarifind_neural::NetworkKind,
        config: &serde_json::Value,
        instances: &[Instance],
        cfg: &TrainConfig,
        ck: &Path,
        validation: &mut dyn clarifind_neural::Validation,
        observer: &mut dyn Observer,
    ) -> Result<TrainReport, TrainError> {
        Ok(clarifind_neural::train(
            net,
            kind.name(),
            config.clone(),
            instances,
            cfg,
            Some(ck),
            validation,
            observer,
        )?)
    }
    let report = match &mut net {
        AnyNetwork::Transformer(n) => run(
            n,
            kind,
            &config,
            &instances,
            &cfg,
            &ck,
            &mut validation,
            observer,
        )?,
        AnyNetwork::Nalp(n) => run(
            n,
            kind,
            &config,
            &instances,
            &cfg,
            &ck,
            &mut validation,
            observer,
        )?,
        AnyNetwork::Tucker(n) => run(
            n,
            kind,
            &config,
            &instances,
            &cfg,
            &ck,
            &mut validation,
            observer,
        )?,
    };
    let val = evaluate_corpus(net.as_model(), &instances, Split::Validation)?;
    let threshold = request
        .threshold
        .unwrap_or_else(|| (val.room.midpoint_threshold() * 100.0).round() / 100.0);
    let meta = NeuralFile {
        format: FORMAT.into(),
        version: VERSION,
        kind,
        schema: request.schema.to_toml(),
        schema_signature: request.schema.signature(),
        config,
        train: cfg,
        threshold,
        weights: String::new(),
        corpus: file.display().to_string(),
        report: report.clone(),
    };
    save(&request.out, &meta, &net.parameters())?;
    Ok(TrainOutcome::Neural {
        kind,
        report,
        threshold,
        confidence_correct: val.room.confidence_correct.mean,
        confidence_incorrect: val.room.confidence_incorrect.mean,
    })
}

fn train_ensemble(
    request: &TrainRequest,
    file: &Path,
    all: &[Instance],
) -> Result<TrainOutcome, TrainError> {
    use clarifind_ensemble::{fit, Ensemble, EnsembleFile, MemberSpec, Row};
    if request.members.is_empty() {
        return Err(TrainError::Invalid(
            "--model ensemble needs at least one --member MODEL".into(),
        ));
    }
    let members: Vec<Arc<dyn KnowledgeModel>> =
        request.members.iter().map(load).collect::<Result<_, _>>()?;
    let schema = &request.schema;
    for (spec, m) in request.members.iter().zip(&members) {
        if m.schema().signature() != schema.signature() {
            return Err(TrainError::Invalid(format!(
                "member {spec} has schema '{}', the corpus is read with '{}': retrain it on this corpus",
                m.schema().name(),
                schema.name()
            )));
        }
    }
    let mut rows: Vec<Row> = clarifind_eval::split_rows(all, Split::Validation, schema)
        .into_iter()
        .map(|(target, (evidence, truths, weight))| Row {
            target,
            evidence,
            truths,
            weight,
        })
        .collect();
    // People mostly name a class and little else ("the toothbrush"), so every row whose
    // evidence holds more than the class (and, for the location, the room it is asked
    // after) counts a second time from that alone: the weights must suit both.
    if let Some(class) = schema.type_id("class") {
        let others: Vec<_> = schema
            .type_ids()
            .filter(|&t| t != class && t != schema.room())
            .collect();
        let sparse: Vec<Row> = rows
            .iter()
            .filter(|r| r.evidence.has_type(class))
            .filter_map(|r| {
                let evidence = r.evidence.without_types(&others);
                (evidence.features().count() < r.evidence.features().count()).then(|| Row {
                    target: r.target,
                    evidence,
                    truths: r.truths.clone(),
                    weight: r.weight,
                })
            })
            .collect();
        rows.extend(sparse);
    }
    if rows.is_empty() {
        return Err(TrainError::NoValidation(
            file.display().to_string(),
            "an ensemble (its weights are fitted on it)",
        ));
    }
    let f = fit(&members, &rows)?;
    let name = request
        .out
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "ensemble".into());
    let pairs: Vec<_> = members
        .iter()
        .cloned()
        .zip(f.weights.iter().copied())
        .collect();
    let provisional = Ensemble::new(name.clone(), pairs, 0.65)?;
    let threshold = match request.threshold {
        Some(t) => t,
        None => midpoint(&provisional, all)?,
    };
    // Member paths are written relative to the ensemble file when they are files.
    let base = request.out.parent().unwrap_or(Path::new(""));
    let names: Vec<String> = request.members.iter().map(|m| m.to_string()).collect();
    let specs: Vec<MemberSpec> = request
        .members
        .iter()
        .zip(&f.weights)
        .map(|(m, &w)| MemberSpec {
            model: match m {
                ModelSpec::File(p) => relative_to(p, base).unwrap_or_else(|| m.to_string()),
                other => other.to_string(),
            },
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
            "members": names,
        }),
    };
    let text = serde_json::to_string_pretty(&out)
        .map_err(|e| TrainError::Invalid(format!("cannot write the ensemble file: {e}")))?;
    std::fs::write(&request.out, text).map_err(|source| TrainError::Io {
        path: request.out.display().to_string(),
        source,
    })?;
    Ok(TrainOutcome::Ensemble {
        members: names,
        weights: f.weights,
        member_hit1: f.member_hit1,
        hit1: f.hit1,
        nll: f.nll,
        threshold,
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelSpec;
    use clarifind_core::Evidence;

    /// A toothbrush seen only in the validation split: the final fit knows it, the
    /// train-only model does not.
    #[test]
    fn the_final_fit_counts_the_held_out_objects() {
        let dir = tempfile::tempdir().unwrap();
        let corpus = dir.path().join("instances.jsonl");
        let line = |class: &str, room: &str, split: &str| {
            format!(
                r#"{{"features":[["class","{class}"],["room","{room}"]],"weight":1.0,"source":"t","source_id":"{class}","split":"{split}"}}"#
            )
        };
        let text = [
            line("fork", "kitchen", "train"),
            line("book", "office", "train"),
            line("toothbrush", "bathroom", "validation"),
        ]
        .join("\n");
        std::fs::write(&corpus, text).unwrap();
        let room_of_toothbrush = |fit_on: FitOn| {
            let out = dir.path().join("m.json");
            let mut r = TrainRequest::new(ModelKind::Cooccur, &corpus, &out);
            r.combine = Combine::Product;
            r.fit_on = fit_on;
            train(&r, &mut ()).unwrap();
            let m = crate::load(&ModelSpec::File(out)).unwrap();
            let s = m.schema().clone();
            let e = Evidence::from_features([s.feature("class", "toothbrush").unwrap()]);
            let d = m.distribution(&e, s.room()).unwrap();
            s.value_name(clarifind_core::Feature::new(s.room(), d.argmax()))
                .to_string()
        };
        assert_ne!(room_of_toothbrush(FitOn::Train), "bathroom");
        assert_eq!(room_of_toothbrush(FitOn::All), "bathroom");
    }

    #[test]
    fn neural_final_fits_need_epochs_and_theta_and_bad_configs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let corpus = dir.path().join("c.jsonl");
        std::fs::write(
            &corpus,
            r#"{"features":[["class","fork"],["room","kitchen"]],"weight":1.0,"source":"t","source_id":"a","split":"train"}"#,
        )
        .unwrap();
        let net = ModelKind::Network(clarifind_neural::NetworkKind::Tucker);
        let mut r = TrainRequest::new(net, &corpus, dir.path().join("t.json"));
        r.fit_on = FitOn::All;
        assert!(
            matches!(train(&r, &mut ()), Err(TrainError::Invalid(m)) if m.contains("--epochs"))
        );
        r.epochs = Some(1);
        assert!(
            matches!(train(&r, &mut ()), Err(TrainError::Invalid(m)) if m.contains("--threshold"))
        );
        r.fit_on = FitOn::Train;
        assert!(matches!(
            train(&r, &mut ()),
            Err(TrainError::NoValidation(..))
        ));
        assert!(matches!(
            merged(clarifind_neural::NetworkKind::Tucker, Some(r#"{"nope": 1}"#)),
            Err(TrainError::Invalid(m)) if m.contains("unknown setting 'nope'")
        ));
    }

    /// The Transformer's final fit learns an object seen only in the validation split;
    /// its train-only run does not, and the final fit keeps the θ it is given.
    #[test]
    fn the_neural_final_fit_learns_the_held_out_objects() {
        let dir = tempfile::tempdir().unwrap();
        let corpus = dir.path().join("instances.jsonl");
        let line = |class: &str, room: &str, split: &str, i: usize| {
            format!(
                r#"{{"features":[["class","{class}"],["room","{room}"]],"weight":1.0,"source":"t","source_id":"{class}{i}","split":"{split}"}}"#
            )
        };
        let mut lines = Vec::new();
        for i in 0..8 {
            lines.push(line("fork", "kitchen", "train", i));
            lines.push(line("book", "office", "train", i));
            lines.push(line("toothbrush", "bathroom", "validation", i));
        }
        std::fs::write(&corpus, lines.join("\n")).unwrap();
        let bathroom_first = |fit_on: FitOn| {
            let out = dir.path().join(format!("t-{fit_on:?}.json"));
            let mut r = TrainRequest::new(
                ModelKind::Network(clarifind_neural::NetworkKind::Transformer),
                &corpus,
                &out,
            );
            r.config = Some(r#"{"d_model": 32, "heads": 4, "layers": 1, "feed_forward": 64, "dropout": 0.0, "sparse_views": 0}"#.into());
            // The paper's 111 values: with the open 1,890 the mean BCE over values trains a
            // toy corpus too slowly for a unit test.
            r.schema = clarifind_core::Schema::paper();
            r.learning_rate = Some(1e-2);
            r.batch_size = Some(8);
            r.epochs = Some(30);
            r.threshold = Some(0.42);
            r.fit_on = fit_on;
            train(&r, &mut ()).unwrap();
            let m = crate::load(&ModelSpec::File(out)).unwrap();
            assert_eq!(m.default_threshold(), 0.42);
            let s = m.schema().clone();
            let e = Evidence::from_features([s.feature("class", "toothbrush").unwrap()]);
            let bathroom = s.feature("room", "bathroom").unwrap().value;
            let d = m.distribution(&e, s.room()).unwrap();
            (d.argmax() == bathroom, d.prob(bathroom))
        };
        let (heldout, all) = (bathroom_first(FitOn::Train), bathroom_first(FitOn::All));
        assert!(all.0, "the final fit gives the toothbrush's room {}", all.1);
        assert!(!heldout.0, "the train-only model gives it {}", heldout.1);
        assert!(all.1 > 2.0 * heldout.1, "{} against {}", all.1, heldout.1);
    }
}
