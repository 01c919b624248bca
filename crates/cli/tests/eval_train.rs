//! `clarifind eval expressions`, `eval parser`, `lexicon` and neural `train`, driven as a
//! user would, on fixtures (no third-party data needed).

mod common;

use common::{dataset, root};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clarifind"))
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs `clarifind eval expressions ARGS --data DATA` from the repository root, as a user
/// would; fails the test unless it succeeds; its stdout and stderr.
fn eval_expressions(data: &Path, args: &[&str]) -> (String, String) {
    let o = bin()
        .current_dir(root())
        .args(["eval", "expressions"])
        .args(args)
        .arg("--data")
        .arg(data)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    (out, err)
}

#[test]
fn eval_expressions_writes_tables_json_and_plot() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let (md, json, svg) = (
        tmp.path().join("r.md"),
        tmp.path().join("r.json"),
        tmp.path().join("r.svg"),
    );
    let path = |p: &Path| p.display().to_string();
    let (out, err) = eval_expressions(
        &data,
        &[
            "--model",
            "models/cooccur.json",
            "--out",
            &path(&md),
            "--json",
            &path(&json),
            "--plot",
            &path(&svg),
        ],
    );
    assert!(err.contains("5 expressions kept"), "{err}");
    for needle in [
        "Inf_Clar",
        "corpus majority",
        "| cooccur | yes | random |",
        "| cooccur | 3 | cup |",
    ] {
        assert!(out.contains(needle), "missing {needle:?} in\n{out}");
    }
    assert_eq!(std::fs::read_to_string(&md).unwrap(), out);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // Majority (base only) + five conditions of the one model.
    assert_eq!(v.as_array().unwrap().len(), 6);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

/// Two model files of one name (a shipped model beside a retrained one) are told apart by
/// their paths: each informative row is paired with its own model's base row.
#[test]
fn eval_expressions_tells_two_models_of_one_name_apart() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let other = tmp.path().join("cooccur.json");
    std::fs::copy(root().join("models/cooccur-mean.json"), &other).unwrap();
    let other_path = other.display().to_string();
    let (out, _) = eval_expressions(
        &data,
        &[
            "--model",
            "models/cooccur.json",
            "--model",
            &other_path,
            "--condition",
            "base",
            "--condition",
            "informative",
        ],
    );
    let row = |label: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("| {label} | 3 | cup |")))
            .unwrap_or_else(|| panic!("no per-object row for {label} in\n{out}"))
            .to_string()
    };
    let (shipped, copied) = (row("models/cooccur.json"), row(&other_path));
    assert_ne!(
        shipped.split_once(" | 3 |").map(|x| x.1),
        copied.split_once(" | 3 |").map(|x| x.1),
        "the product and the mean rule score alike?\n{out}"
    );
    assert!(!out.contains("| cooccur | "), "{out}");
}

/// A feature value the mapping lacks is noted once per schema the dataset is read with,
/// not once per model: the two paper-schema models (NaLP, TuckER+) share one reading.
#[test]
fn eval_expressions_notes_an_unmapped_value_once_per_schema() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    std::fs::copy(
        root().join("tests/fixtures/expressions/features-unmapped.pkl"),
        data.join("object_features_data.obj"),
    )
    .unwrap();
    let (_, err) = eval_expressions(
        &data,
        &[
            "--condition",
            "base",
            "--model",
            "models/nalp.json",
            "--model",
            "models/tucker.json",
        ],
    );
    let warnings: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("warning") && l.contains("unobtainium"))
        .collect();
    // One for the open schema the dataset is first read with, one for the paper's.
    assert_eq!(warnings.len(), 2, "{err}");
    assert!(warnings[1].contains("schema paper"), "{err}");
}

#[test]
fn eval_expressions_without_data_says_where_it_looked() {
    let o = bin()
        .current_dir(root())
        .args(["eval", "expressions", "--data", "/no/such/dataset"])
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("/no/such/dataset") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn fnv(s: &str) -> u32 {
    s.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

#[test]
fn eval_parser_scores_labels_and_rejects_stale_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let labels = tmp.path().join("labels.tsv");
    std::fs::write(
        &labels,
        format!(
            "# object\tline\thash\tlabels\n3\t1\t{:08x}\tclass=cup; colour=white\n3\t2\t{:08x}\tclass=cup; colour=blue; colour=white\n5\t1\t{:08x}\tclass=book; material=paper\n",
            fnv("a white mug"),
            fnv("the blue and white cup"),
            fnv("the paper book")
        ),
    )
    .unwrap();
    let o = bin()
        .args(["eval", "parser", "--data"])
        .arg(&data)
        .arg("--labels")
        .arg(&labels)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("3 parsed exactly"), "{out}");
    assert!(out.contains("| all | 7 | 7 | 7 | 1.000 | 1.000 |"), "{out}");
    // A label whose text changed is refused, not scored against the wrong expression.
    std::fs::write(&labels, "3\t1\tdeadbeef\tclass=cup\n").unwrap();
    let o = bin()
        .args(["eval", "parser", "--data"])
        .arg(&data)
        .arg("--labels")
        .arg(&labels)
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("changed"), "{err}");
}

#[test]
fn lexicon_without_wordnet_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let o = bin()
        .args([
            "lexicon",
            "wordnet",
            "--wordnet-dir",
            "/no/wordnet",
            "--out",
        ])
        .arg(tmp.path().join("w.tsv"))
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("wordnet-base"), "{err}");
}

/// The hand-made corpus with a validation copy, so early stopping has something to watch.
fn split_corpus(dir: &Path) -> PathBuf {
    let src = std::fs::read_to_string(root().join("fixtures/tiny-corpus.jsonl")).unwrap();
    let mut out = String::new();
    for (split, lines) in [("train", &src), ("validation", &src)] {
        for l in lines.lines() {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["split"] = serde_json::json!(split);
            out.push_str(&v.to_string());
            out.push('\n');
        }
    }
    let p = dir.join("corpus.jsonl");
    std::fs::write(&p, out).unwrap();
    p
}

/// `clarifind train` of a Transformer small enough for a test: `corpus` in, `model` out,
/// batch 16; the caller adds epochs and the rest.
fn train_tiny_transformer(corpus: &Path, model: &Path) -> Command {
    let mut c = bin();
    c.args(["train", "--model", "transformer", "--corpus"])
        .arg(corpus)
        .arg("--out")
        .arg(model)
        .args([
            "--batch-size",
            "16",
            "--config",
            r#"{"d_model": 16, "heads": 2, "layers": 1, "feed_forward": 32}"#,
        ]);
    c
}

#[test]
fn train_transformer_then_ask_with_it_and_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = split_corpus(tmp.path());
    let model = tmp.path().join("m/transformer.json");
    let train = |epochs: &str| {
        train_tiny_transformer(&corpus, &model)
            .args(["--epochs", epochs, "--learning-rate", "0.01"])
            .output()
            .unwrap()
    };
    let o = train("2");
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("| 1") && out.contains("theta"), "{out}");
    assert!(err.contains("epoch   2"), "{err}");
    // Resuming from the checkpoint trains only the new epoch.
    let o = train("3");
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        err.contains("epoch   3") && !err.contains("epoch   1 "),
        "{err}"
    );
    let o = bin()
        .args([
            "ask",
            "the dirty fork",
            "--answers",
            "material=metal",
            "--model",
        ])
        .arg(&model)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("Model: transformer"), "{out}");
    // A corrupt weights file is a clear error naming the file.
    std::fs::write(model.with_extension("safetensors"), b"not safetensors").unwrap();
    let o = bin()
        .args(["ask", "fork", "--model"])
        .arg(&model)
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("transformer.safetensors") && err.contains("corrupt"),
        "{err}"
    );
    // An unknown hyper-parameter is refused before any training.
    let o = bin()
        .args(["train", "--model", "nalp", "--corpus"])
        .arg(&corpus)
        .arg("--out")
        .arg(tmp.path().join("n.json"))
        .args(["--config", r#"{"d_modle": 3}"#])
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("unknown setting 'd_modle'"), "{err}");
}

/// The tiny hand-labelled corpus cut three ways (every third instance in validation,
/// every third in test) and into two sources, "even" and "odd".
fn three_way_corpus(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("fixtures/tiny-corpus.jsonl")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
        let split = ["train", "validation", "test"][i % 3];
        v["split"] = serde_json::json!(split);
        v["source"] = serde_json::json!(if i % 2 == 0 { "even" } else { "odd" });
        out.push_str(&serde_json::to_string(&v).unwrap());
        out.push('\n');
    }
    let f = dir.join("corpus.jsonl");
    std::fs::write(&f, out).unwrap();
    f
}

#[test]
fn an_ensemble_is_trained_loaded_and_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = three_way_corpus(tmp.path());
    let member = |combine: &str| {
        let out = tmp.path().join(format!("cooccur-{combine}.json"));
        let o = bin()
            .args([
                "train",
                "--model",
                "cooccur",
                "--combine",
                combine,
                "--corpus",
            ])
            .arg(&corpus)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{:?}", text(&o));
        out
    };
    let (a, b) = (member("product"), member("mean"));
    let ens = tmp.path().join("ensemble.json");
    let o = bin()
        .args(["train", "--model", "ensemble", "--corpus"])
        .arg(&corpus)
        .arg("--member")
        .arg(&a)
        .arg("--member")
        .arg(&b)
        .arg("--out")
        .arg(&ens)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("| member | weight |"), "{out}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ens).unwrap()).unwrap();
    assert_eq!(file["format"], "clarifind-ensemble");
    // Members are written relative to the ensemble file, so the folder can move.
    assert_eq!(file["members"][0]["model"], "cooccur-product.json");
    let o = bin()
        .args([
            "ask",
            "the silver fork",
            "--answers",
            "",
            "--json",
            "--model",
        ])
        .arg(&ens)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["model"], "ensemble");
    // An ensemble needs members, and members of the corpus's schema.
    let o = bin()
        .args(["train", "--model", "ensemble", "--corpus"])
        .arg(&corpus)
        .arg("--out")
        .arg(tmp.path().join("none.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("needs at least one --member"),
        "{:?}",
        text(&o)
    );
    // A member counted on the paper's closed schema cannot join an open-schema ensemble.
    let paper = tmp.path().join("paper.json");
    let o = bin()
        .current_dir(root())
        .args([
            "train",
            "--model",
            "cooccur",
            "--schema",
            "data/schema-paper.toml",
            "--corpus",
        ])
        .arg(&corpus)
        .arg("--out")
        .arg(&paper)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    let o = bin()
        .args(["train", "--model", "ensemble", "--member"])
        .arg(&paper)
        .arg("--corpus")
        .arg(&corpus)
        .arg("--out")
        .arg(tmp.path().join("bad.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("retrain it on this corpus"),
        "{:?}",
        text(&o)
    );
    // A corrupt ensemble file is a clear error.
    std::fs::write(&ens, r#"{"format": "clarifind-ensemble", "version": 1}"#).unwrap();
    let o = bin()
        .args(["ask", "the fork", "--model"])
        .arg(&ens)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(text(&o).1.contains("ensemble file"), "{:?}", text(&o));
}

#[test]
fn leave_out_scores_each_source_without_it() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = three_way_corpus(tmp.path());
    let o = bin()
        .args(["eval", "corpus", "--leave-out", "all", "--corpus"])
        .arg(&corpus)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("| even |") && out.contains("| odd |"), "{out}");
    // Without a shipped Co-Occur file in reach it says it counts with plain Laplace; with
    // one, with that file's rule; a file of another kind is refused by name.
    assert!(out.contains("Laplace smoothing, α 1"), "{out}");
    let shipped = root().join("models/cooccur.json");
    let o = bin()
        .args(["eval", "corpus", "--leave-out", "even", "--corpus"])
        .arg(&corpus)
        .arg("--model")
        .arg(&shipped)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("product, α 1, m-estimate room=3"), "{out}");
    let o = bin()
        .args(["eval", "corpus", "--leave-out", "even", "--corpus"])
        .arg(&corpus)
        .arg("--model")
        .arg(root().join("models/ensemble.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("counts with a Co-Occur model's rule"),
        "{:?}",
        text(&o)
    );
    let o = bin()
        .args(["eval", "corpus", "--leave-out", "nosuch", "--corpus"])
        .arg(&corpus)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("no such source (sources: even, odd)"),
        "{:?}",
        text(&o)
    );
}

#[test]
fn eval_dialogues_plays_the_split_and_refuses_a_bad_threshold() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = three_way_corpus(tmp.path());
    let model = tmp.path().join("cooccur.json");
    let o = bin()
        .args([
            "train",
            "--model",
            "cooccur",
            "--combine",
            "product",
            "--corpus",
        ])
        .arg(&corpus)
        .arg("--out")
        .arg(&model)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    let (md, json, svg) = (
        tmp.path().join("d.md"),
        tmp.path().join("d.json"),
        tmp.path().join("d.svg"),
    );
    let o = bin()
        .args(["eval", "dialogues", "--corpus"])
        .arg(&corpus)
        .arg("--model")
        .arg(&model)
        .arg("--out")
        .arg(&md)
        .arg("--json")
        .arg(&json)
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("split `validation`"), "{out}");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.contains("Dialogues on the validation split"));
    for row in ["| class alone |", "| random (θ=", "| Inf_Clar (θ="] {
        assert_eq!(out.matches(row).count(), 2, "{row}: {out}");
    }
    assert_eq!(std::fs::read_to_string(&md).unwrap(), out);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let all = &v[0]["all"];
    assert!(all["dialogues"].as_u64().unwrap() > 0, "{v}");
    // Every instance of this corpus states more than its class and room, so every dialogue
    // can be answered; below θ the informative run asks, the class-alone run never does.
    assert_eq!(v[0]["answerable"]["dialogues"], all["dialogues"], "{v}");
    let questions = |run: &str| all[run]["mean_questions"].as_f64().unwrap();
    assert_eq!(questions("class_alone"), 0.0, "{v}");
    assert!(questions("informative") > 0.0, "{v}");
    let o = bin()
        .args(["eval", "dialogues", "--threshold", "1.5", "--corpus"])
        .arg(&corpus)
        .arg("--model")
        .arg(&model)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        text(&o)
            .1
            .contains("--threshold must lie in [0, 1], got 1.5"),
        "{:?}",
        text(&o)
    );
    // A model of the paper's 49 classes cannot read the open corpus: it is named, with
    // what to do.
    let o = bin()
        .args(["eval", "dialogues", "--corpus"])
        .arg(root().join("corpus"))
        .arg("--model")
        .arg(root().join("models/nalp.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = text(&o).1;
    assert!(
        err.contains("model 'nalp' (schema 'paper-objectFeatures') cannot read the corpus")
            && err.contains("retrain it on this one"),
        "{err}"
    );
    let o = bin()
        .args(["eval", "dialogues", "--corpus"])
        .arg(tmp.path().join("nosuch"))
        .arg("--model")
        .arg(&model)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(text(&o).1.contains("nosuch"), "{:?}", text(&o));
}

#[test]
fn eval_everyday_counts_plausible_rooms_and_refuses_a_bad_list() {
    let tmp = tempfile::tempdir().unwrap();
    let probes = tmp.path().join("p.tsv");
    std::fs::write(
        &probes,
        "# object\trooms\tcategory\nfork\tkitchen|dining room\ttableware\ntoothbrush\tbathroom\ttoiletries\nqwzxv\tgarage\ttools\nnightstand\tbedroom\tfurniture\nspoon next to the car\tbathroom\tnext to\ncup next to the zzqxw\tbathroom\tnext to\n",
    )
    .unwrap();
    let everyday = |extra: &[&Path]| {
        bin()
            .current_dir(root())
            .args([
                "eval",
                "everyday",
                "--model",
                "models/cooccur.json",
                "--probes",
            ])
            .arg(&probes)
            .args(extra)
            .output()
            .unwrap()
    };
    let md = tmp.path().join("e.md");
    let o = everyday(&[Path::new("--out"), &md]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    // Five of six understood; the fork's first room is a plausible one, and the
    // nightstand, which the schema has only as a location (the bedside table), is ranked
    // by that location.
    assert!(
        out.contains("| cooccur-product | all | 6 | 5 (0.83) |"),
        "{out}"
    );
    assert!(
        out.contains("| cooccur-product | furniture | 1 | 1 (1.00) | 1 (1.00) | 1 (1.00) |"),
        "{out}"
    );
    assert!(
        out.contains("| cooccur-product | tableware | 1 | 1 (1.00) | 1 (1.00) | 1 (1.00) |"),
        "{out}"
    );
    assert!(
        out.contains("| qwzxv | not understood | garage | – | – |"),
        "{out}"
    );
    // A miss says what the thing was asked with, and what nothing read.
    assert!(
        out.contains("| spoon next to the car | spoon, next to car | bathroom | "),
        "{out}"
    );
    assert!(
        out.contains("| cup next to the zzqxw | cup; not understood: zzqxw | bathroom | "),
        "{out}"
    );
    assert_eq!(std::fs::read_to_string(&md).unwrap(), out);
    // Two files of one model name are told apart by their paths.
    let copy = tmp.path().join("cooccur.json");
    std::fs::copy(root().join("models/cooccur.json"), &copy).unwrap();
    let o = everyday(&[Path::new("--model"), &copy]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        out.contains("| cooccur-product (models/cooccur.json) | all | 6 |")
            && out.contains(&format!(
                "| cooccur-product ({}) | all | 6 |",
                copy.display()
            )),
        "{out}"
    );
    std::fs::write(&probes, "fork\tkitchn\ttableware\n").unwrap();
    let o = everyday(&[]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("line 1: 'kitchn' is not a room of the schema"),
        "{err}"
    );
}

#[test]
fn corpus_weights_judge_scores_each_source_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = three_way_corpus(tmp.path());
    let o = bin()
        .args(["corpus", "weights", "--judge", "--corpus"])
        .arg(&corpus)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        out.contains("| judged source | every feature | class alone |"),
        "{out}"
    );
    assert!(out.contains("| even |") && out.contains("| odd |") && out.contains("| mean |"));
    // Judging and writing are two different jobs.
    let o = bin()
        .args(["corpus", "weights", "--judge", "--write", "--corpus"])
        .arg(&corpus)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(text(&o).1.contains("cannot be used with"), "{:?}", text(&o));
}

/// `--also`: the same corpus under another split, judged beside the first; the search's
/// score is their mean, `--judge` prints each, and a build that is not there is named.
#[test]
fn corpus_weights_over_two_splits() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = three_way_corpus(tmp.path());
    let other_dir = tmp.path().join("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    let other = other_dir.join("corpus.jsonl");
    let body = std::fs::read_to_string(&corpus).unwrap();
    let resplit: String = body
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
            v["split"] = serde_json::json!(["validation", "test", "train"][i % 3]);
            format!("{}\n", serde_json::to_string(&v).unwrap())
        })
        .collect();
    std::fs::write(&other, resplit).unwrap();
    let weights = |extra: &[&str], also: &Path| {
        bin()
            .args(["corpus", "weights", "--corpus"])
            .arg(&corpus)
            .arg("--also")
            .arg(also)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = weights(&[], &other);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("mean over sources and over 2 builds"), "{out}");
    let o = weights(&["--judge"], &other);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert_eq!(out.matches("| judged source |").count(), 2, "{out}");
    assert!(out.contains(&other.display().to_string()), "{out}");
    let missing = tmp.path().join("no-such-build");
    let o = weights(&[], &missing);
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains(&missing.display().to_string()),
        "{:?}",
        text(&o)
    );
}

/// `--average-decay`: the model file records it, a checkpoint made with it is not
/// resumed without it, and a decay outside (0, 1) is a clear error.
#[test]
fn train_with_weight_averaging_records_it_and_refuses_a_bad_decay() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = split_corpus(tmp.path());
    let model = tmp.path().join("avg.json");
    let train = |extra: &[&str]| {
        train_tiny_transformer(&corpus, &model)
            .args(["--epochs", "1"])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = train(&["--average-decay", "0.9"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(meta["train"]["average_decay"], serde_json::json!(0.9));
    // The checkpoint beside it was made with averaging: training on without it is refused.
    let o = train(&[]);
    assert!(!o.status.success());
    assert!(text(&o).1.contains("other settings"), "{:?}", text(&o));
    let o = train(&["--average-decay", "1.5", "--fresh"]);
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("decay must lie between 0 and 1"),
        "{:?}",
        text(&o)
    );
}

#[test]
fn eval_compounds_reads_held_out_compounds_both_ways() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = tmp.path().join("corpus.jsonl");
    std::fs::write(
        &corpus,
        concat!(
            r#"{"features":[["class","towel holder"],["room","bathroom"]],"weight":1.0,"source":"t","source_id":"a","split":"validation"}"#,
            "\n",
            r#"{"features":[["class","apple pie"],["room","kitchen"]],"weight":1.0,"source":"t","source_id":"b","split":"validation"}"#,
            "\n",
            r#"{"features":[["class","towel holder"],["room","bathroom"]],"weight":1.0,"source":"t","source_id":"c","split":"test"}"#,
            "\n",
        ),
    )
    .unwrap();
    let json = tmp.path().join("c.json");
    let o = bin()
        .current_dir(root())
        .args([
            "eval",
            "compounds",
            "--model",
            "models/cooccur.json",
            "--corpus",
        ])
        .arg(&corpus)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    // One compound of the validation split: a food modifier names no place.
    assert!(
        out.contains("| cooccur-product | head noun alone | 1 |"),
        "{out}"
    );
    assert!(
        out.contains("| cooccur-product | head noun + modifier as reference object | 1 |"),
        "{out}"
    );
    assert!(
        out.contains("| cooccur-product | modifier alone as the class | 1 |"),
        "{out}"
    );
    // A holder is made for another thing: the parser reads the towel holder as the towel,
    // and the accessory rows are that one compound.
    assert!(
        out.contains("| cooccur-product | the parser's reading | 1 |"),
        "{out}"
    );
    assert!(
        out.contains("| cooccur-product | accessory heads: modifier alone as the class | 1 |"),
        "{out}"
    );
    assert!(out.contains("| towel holder | 1 |"), "{out}");
    assert!(out.contains("| yes |"), "{out}");
    assert!(!out.contains("apple pie"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v[0]["compounds"][0]["compound"]["name"], "towel holder");
    assert_eq!(v[0]["compounds"][0]["compound"]["accessory"], true);
    assert_eq!(
        v[0]["parsers_reading"]["room"],
        v[0]["compounds"][0]["modifier_as_class"]["room"]
    );
    let o = bin()
        .args(["eval", "compounds", "--corpus"])
        .arg(tmp.path().join("nosuch"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(text(&o).1.contains("nosuch"), "{:?}", text(&o));
}
