//! `clarifind eval corpus`: HIT@k and confidence analysis on a corpus split.

use anyhow::{Context, Result};
use clarifind_core::corpus::{read_instances, Split};
use clarifind_eval::{evaluate_corpus, CorpusEval, Majority};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, clap::Subcommand)]
pub enum EvalCommand {
    /// HIT@1/@3 for room and location on a corpus split, and the confidence analysis.
    Corpus(CorpusArgs),
    /// The paper's user-experiment tables on the Expression Dataset: every model and
    /// condition, with a simulated user answering from the Object Features Data.
    Expressions(crate::eval_expressions::ExpressionArgs),
    /// Per-type precision and recall of the description parser against hand labels.
    Parser(crate::eval_expressions::ParserArgs),
    /// Everyday objects from the class alone: understood, and put in a plausible room?
    Everyday(EverydayArgs),
    /// Compound names held out: their rooms and locations from the head noun alone, and
    /// with the modifier read as a reference object (as the parser reads "dish soap").
    Compounds(CompoundsArgs),
    /// Dialogues on a corpus split: each held-out object asked for by its class alone, a
    /// simulated user answering from the instance; room and location HIT@k with no
    /// question, after random and after informative questions.
    Dialogues(DialoguesArgs),
}

#[derive(Debug, clap::Args)]
pub struct DialoguesArgs {
    /// Models to evaluate (repeatable); default: the shipped model.
    #[arg(long)]
    pub model: Vec<String>,
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    #[arg(long, value_enum, default_value_t = SplitArg::Validation)]
    pub split: SplitArg,
    #[command(flatten)]
    pub questions: crate::ask::QuestionArgs,
    /// Also write the table as Markdown here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write a bar chart (SVG) of the dialogues with an answer here: HIT@k of each
    /// model's three runs.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct CompoundsArgs {
    /// Models to evaluate (repeatable; the compounds are listed for the first); default:
    /// the shipped model.
    #[arg(long)]
    pub model: Vec<String>,
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    #[arg(long, value_enum, default_value_t = SplitArg::Validation)]
    pub split: SplitArg,
    /// Also write the tables as Markdown here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct EverydayArgs {
    /// Models to probe (repeatable; the misses are listed for the first); default: the
    /// shipped model.
    #[arg(long)]
    pub model: Vec<String>,
    /// The probe list: object, plausible rooms (|-separated), category; tab-separated.
    #[arg(long, default_value = "data/probes/everyday.tsv")]
    pub probes: PathBuf,
    /// Also write the tables as Markdown here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SplitArg {
    Train,
    Validation,
    Test,
}

#[derive(Debug, clap::Args)]
pub struct CorpusArgs {
    /// Models to evaluate (repeatable); default: the shipped model.
    #[arg(long)]
    pub model: Vec<String>,
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    #[arg(long, value_enum, default_value_t = SplitArg::Test)]
    pub split: SplitArg,
    /// Also write the table as Markdown here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Generalisation: train Co-Occur without this source (repeatable; `all` for every
    /// source in turn) and predict room and location from the class alone on its test
    /// instances, beside the same model trained with it. The counting rule is that of
    /// `--model` (a Co-Occur file), else of models/cooccur.json.
    #[arg(long)]
    pub leave_out: Vec<String>,
}

pub fn run(cmd: EvalCommand) -> Result<()> {
    match cmd {
        EvalCommand::Corpus(a) => run_corpus(a),
        EvalCommand::Expressions(a) => crate::eval_expressions::run(a),
        EvalCommand::Parser(a) => crate::eval_expressions::run_parser(a),
        EvalCommand::Everyday(a) => run_everyday(a),
        EvalCommand::Compounds(a) => run_compounds(a),
        EvalCommand::Dialogues(a) => run_dialogues(a),
    }
}

/// `clarifind eval dialogues`: `clarifind_eval::dialogues` on each model, one table.
fn run_dialogues(a: DialoguesArgs) -> Result<()> {
    use clarifind_eval::dialogues::{evaluate_dialogues, DialogueOptions};
    use indicatif::{ProgressBar, ProgressStyle};
    if let Some(t) = a.questions.threshold {
        anyhow::ensure!(
            (0.0..=1.0).contains(&t),
            "--threshold must lie in [0, 1], got {t}"
        );
    }
    let split = split_of(a.split);
    let specs = model_specs(&a.model);
    let file = crate::train::corpus_file(&a.corpus)?;
    let options = DialogueOptions {
        threshold: a.questions.threshold,
        max_questions: a.questions.max_questions,
        answer_prior: a.questions.answer_prior.into(),
    };
    let mut results = Vec::new();
    for spec in &specs {
        let model = crate::models::load(*spec)?;
        let instances = model_instances(&file, model.as_ref())?;
        let played =
            clarifind_eval::dialogues::dialogue_instances(&instances, split, model.schema());
        let bar = ProgressBar::new(played.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} instances {elapsed} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(model.name());
        let mut r = evaluate_dialogues(&model, &instances, split, &options, &mut || bar.inc(1))?;
        bar.finish_and_clear();
        if let Some(s) = spec {
            r.model = format!("{} ({s})", r.model);
        }
        results.push(r);
    }
    let md = dialogues_markdown(&results, &a, split);
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, &md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        let groups: Vec<(String, [f64; 4])> = results
            .iter()
            .flat_map(|r| {
                let runs = &r.answerable;
                [
                    ("class alone", &runs.class_alone),
                    ("random", &runs.random),
                    ("Inf_Clar", &runs.informative),
                ]
                .map(|(run, s)| {
                    (
                        format!("{} / {run}", r.model),
                        [s.room.hit1, s.room.hit3, s.location.hit1, s.location.hit3],
                    )
                })
            })
            .collect();
        let caption = format!(
            "Dialogues on the {} split, with an answer: HIT@k by model and run",
            split.name()
        );
        crate::plot::hit_bars(p, &caption, &groups)
            .with_context(|| format!("cannot write the plot {}", p.display()))?;
    }
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(&results)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

/// The tables of `clarifind eval dialogues`: every run of every model on all dialogues and
/// on those with an answer, then the answerable ones by source.
fn dialogues_markdown(
    results: &[clarifind_eval::dialogues::DialogueEval],
    a: &DialoguesArgs,
    split: Split,
) -> String {
    let mut md = String::new();
    let mut flags: String = a.model.iter().map(|m| format!(" --model {m}")).collect();
    if let Some(t) = a.questions.threshold {
        flags.push_str(&format!(" --threshold {t}"));
    }
    if a.questions.max_questions != 2 {
        flags.push_str(&format!(" --max-questions {}", a.questions.max_questions));
    }
    if a.questions.answer_prior == crate::ask::PriorArg::Model {
        flags.push_str(" --answer-prior model");
    }
    let _ = writeln!(
        md,
        "Corpus `{c}`, split `{s}` (`clarifind eval dialogues --corpus {c} --split {s}{flags}`): every scored instance with a room and a class, asked for by its class alone; the simulated user answers from the instance's features (\"don't know\" for a type it does not state, which uses up no question); at most {q} questions; HIT@k weighted by instance weight.\n",
        c = a.corpus.display(),
        s = split.name(),
        q = a.questions.max_questions,
    );
    let _ = writeln!(
        md,
        "| model | dialogues | run | R_H@1 | R_H@3 | L_H@1 | L_H@3 | questions |\n|---|---|---|---:|---:|---:|---:|---:|"
    );
    for r in results {
        for (set, runs) in [("all", &r.all), ("with an answer", &r.answerable)] {
            for (run, s) in [
                ("class alone".to_string(), &runs.class_alone),
                (format!("random (θ={:.2})", r.threshold), &runs.random),
                (
                    format!("Inf_Clar (θ={:.2})", r.threshold),
                    &runs.informative,
                ),
            ] {
                let _ = writeln!(
                    md,
                    "| {} | {set} ({}) | {run} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} |",
                    r.model,
                    runs.dialogues,
                    s.room.hit1,
                    s.room.hit3,
                    s.location.hit1,
                    s.location.hit3,
                    s.mean_questions
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "\n\"with an answer\": the dialogues whose instance states some type a question can ask about (any but the class, the room and the location)."
    );
    // A source whose instances state no location has no location HIT@1.
    let change = |a: &clarifind_core::metrics::HitScores,
                  b: &clarifind_core::metrics::HitScores| {
        if a.n == 0 {
            "–".to_string()
        } else {
            format!("{:.3} → {:.3}", a.hit1, b.hit1)
        }
    };
    let _ = writeln!(
        md,
        "\nThe dialogues with an answer by source (class alone → Inf_Clar):\n\n| model | source | dialogues | R_H@1 | L_H@1 | questions |\n|---|---|---:|---|---|---:|"
    );
    for r in results {
        for (source, runs) in &r.answerable_by_source {
            let _ = writeln!(
                md,
                "| {} | {source} | {} | {} | {} | {:.2} |",
                r.model,
                runs.dialogues,
                change(&runs.class_alone.room, &runs.informative.room),
                change(&runs.class_alone.location, &runs.informative.location),
                runs.informative.mean_questions
            );
        }
    }
    md
}

/// The corpus read with `model`'s schema. A corpus of another vocabulary (the open corpus
/// and a model of the paper's 49 classes) is refused with the model's name and what to
/// do, not only the first line it cannot read.
fn model_instances(
    file: &std::path::Path,
    model: &dyn clarifind_core::KnowledgeModel,
) -> Result<Vec<clarifind_core::corpus::Instance>> {
    read_instances(file, model.schema()).map_err(|e| match e {
        clarifind_core::corpus::CorpusError::Unknown { .. } => {
            anyhow::Error::new(e).context(format!(
                "model '{}' (schema '{}') cannot read the corpus {}: evaluate it on a corpus of its schema, or retrain it on this one",
                model.name(),
                model.schema().name(),
                file.display()
            ))
        }
        e => e.into(),
    })
}

/// Each `--model` given, or the shipped model (`None`) when there is none.
fn model_specs(models: &[String]) -> Vec<Option<&str>> {
    if models.is_empty() {
        vec![None]
    } else {
        models.iter().map(|m| Some(m.as_str())).collect()
    }
}

fn split_of(a: SplitArg) -> Split {
    match a {
        SplitArg::Train => Split::Train,
        SplitArg::Validation => Split::Validation,
        SplitArg::Test => Split::Test,
    }
}

/// `clarifind eval compounds`: `clarifind_eval::compounds` on each model.
fn run_compounds(a: CompoundsArgs) -> Result<()> {
    use clarifind_eval::compounds::evaluate_compounds;
    let split = split_of(a.split);
    let specs = model_specs(&a.model);
    let file = crate::train::corpus_file(&a.corpus)?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "{}: each class named \"X Y\" whose words are classes and whose X the parser reads as a compound's modifier (an artifact), predicted from its head noun Y alone, with its modifier X as reference object, and from X alone as the class (where the thing it serves is); the parser's reading is the last for a head of a kind made for another thing (an accessory: a holder, a stand, a case; `data/lexicon/wordnet-accessories.tsv`), else the second. The mean over compounds of each one's weighted HIT@k; the last two rows of a model are the compounds with an accessory head alone.\n",
        split_command("compounds", &a.corpus, split, &a.model)
    );
    let _ = writeln!(
        md,
        "| model | reading | compounds | R_H@1 | R_H@3 | compounds with a location | L_H@1 | L_H@3 |\n|---|---|---:|---:|---:|---:|---:|---:|"
    );
    let mut list = String::new();
    let mut results = Vec::new();
    for (i, spec) in specs.into_iter().enumerate() {
        let model = crate::models::load(spec)?;
        let instances = model_instances(&file, model.as_ref())?;
        let parser = clarifind_parse::Parser::new(model.schema());
        let r = evaluate_compounds(model.as_ref(), &parser, &instances, split)?;
        for (reading, s) in [
            ("head noun alone", &r.head_alone),
            ("head noun + modifier as reference object", &r.with_modifier),
            ("modifier alone as the class", &r.modifier_as_class),
            ("the parser's reading", &r.parsers_reading),
            (
                "accessory heads: head noun + modifier as reference object",
                &r.accessory_with_modifier,
            ),
            (
                "accessory heads: modifier alone as the class",
                &r.accessory_modifier_as_class,
            ),
        ] {
            let _ = writeln!(
                md,
                "| {} | {reading} | {} | {:.2} | {:.2} | {} | {:.2} | {:.2} |",
                r.model,
                s.room.n,
                s.room.hit1,
                s.room.hit3,
                s.location.n,
                s.location.hit1,
                s.location.hit3
            );
        }
        if i == 0 {
            let _ = writeln!(
                list,
                "\n{}: each compound (room HIT@1, head noun alone → with the modifier; the modifier alone as the class; whether the head is an accessory)\n\n| compound | instances | R_H@1 | modifier as class | accessory head |\n|---|---:|---|---:|---|",
                r.model
            );
            for c in r.compounds.iter().filter(|c| c.head_alone.room.n > 0) {
                let _ = writeln!(
                    list,
                    "| {} | {} | {:.2} → {:.2} | {:.2} | {} |",
                    c.compound.name,
                    c.head_alone.room.n,
                    c.head_alone.room.hit1,
                    c.with_modifier.room.hit1,
                    c.modifier_as_class.room.hit1,
                    if c.compound.accessory { "yes" } else { "no" }
                );
            }
        }
        results.push(r);
    }
    md.push_str(&list);
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, &md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(&results)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

/// `clarifind eval everyday`: `clarifind_eval::everyday` on each model, as two tables (by
/// category; every miss with what the model said).
fn run_everyday(a: EverydayArgs) -> Result<()> {
    use clarifind_eval::everyday::{count_by_category, read_probes, run_probes};
    let text = std::fs::read_to_string(&a.probes)
        .with_context(|| format!("cannot read the probe list {}", a.probes.display()))?;
    let specs = model_specs(&a.model);
    let vectors = crate::models::word_vectors()?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Probe list `{}` (`clarifind eval everyday`): \"the <object>\" with the class alone as evidence (and the reference object a compound's modifier names, \"dish soap\", or the probe names, \"mug next to the car\"; a thing made for another, \"toothbrush charger\", by the class it serves; furniture the schema has only as a location, \"the nightstand\", by that location); a room counts when the list calls it plausible. Word vectors {}.\n",
        a.probes.display(),
        if vectors.is_some() { "loaded" } else { "not fetched (scripts/fetch-glove.sh)" }
    );
    let _ = writeln!(
        md,
        "| model | category | probes | understood | plausible room first | in the top 3 |\n|---|---|---:|---:|---:|---:|"
    );
    let mut misses = String::new();
    let models = specs
        .iter()
        .map(|spec| crate::models::load(*spec))
        .collect::<Result<Vec<_>>>()?;
    // Rows are labelled by the model's name; two files of one name (the shipped product
    // beside a retrained one) by their paths too.
    let names: Vec<String> = models.iter().map(|m| m.name()).collect();
    for (i, (model, spec)) in models.iter().zip(&specs).enumerate() {
        let name = match spec {
            Some(s) if names.iter().filter(|n| **n == names[i]).count() > 1 => {
                format!("{} ({s})", names[i])
            }
            _ => names[i].clone(),
        };
        let schema = model.schema().clone();
        let rooms: Vec<&str> = schema
            .feature_type(schema.room())
            .values
            .iter()
            .map(|v| v.name.as_str())
            .collect();
        let probes = read_probes(&text, &rooms).with_context(|| a.probes.display().to_string())?;
        let mut parser = clarifind_parse::Parser::new(&schema);
        if let Some(v) = &vectors {
            parser = parser.with_vectors(v.clone());
        }
        let results = run_probes(model.as_ref(), &parser, &probes)?;
        for (category, c) in count_by_category(&results) {
            let share = |k: usize| format!("{k} ({:.2})", k as f64 / c.probes.max(1) as f64);
            let _ = writeln!(
                md,
                "| {name} | {category} | {} | {} | {} | {} |",
                c.probes,
                share(c.understood),
                share(c.top1),
                share(c.top3)
            );
        }
        // The misses of the first model only: the table is for reading, not for counting.
        if i > 0 {
            continue;
        }
        let _ = writeln!(misses, "\n{name}: probes whose first room is not plausible\n\n| object | read as | plausible | ranked first | rank of a plausible room |\n|---|---|---|---|---:|");
        for r in results.iter().filter(|r| r.plausible_rank() != Some(1)) {
            let mut read = match &r.read_as {
                None => "not understood".to_string(),
                Some((c, None)) => c.clone(),
                Some((c, Some(how))) => format!("{c} ({how})"),
            };
            if !r.next_to.is_empty() {
                read.push_str(&format!(", next to {}", r.next_to.join(", ")));
            }
            if r.read_as.is_some() && !r.not_understood.is_empty() {
                read.push_str(&format!(
                    "; not understood: {}",
                    r.not_understood.join(", ")
                ));
            }
            let top = r
                .ranked
                .first()
                .map(|(room, p)| format!("{room} {p:.2}"))
                .unwrap_or_else(|| "–".into());
            let rank = r
                .plausible_rank()
                .map(|k| k.to_string())
                .unwrap_or_else(|| "–".into());
            let _ = writeln!(
                misses,
                "| {} | {read} | {} | {top} | {rank} |",
                r.probe.object,
                r.probe.rooms.join(", ")
            );
        }
    }
    md.push_str(&misses);
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, &md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

fn run_corpus(a: CorpusArgs) -> Result<()> {
    if !a.leave_out.is_empty() {
        return run_leave_out(&a);
    }
    let split = split_of(a.split);
    let specs = model_specs(&a.model);
    let mut results: Vec<CorpusEval> = Vec::new();
    let file = crate::train::corpus_file(&a.corpus)?;
    let mut majority_done = false;
    for spec in &specs {
        let model = crate::models::load(*spec)?;
        let instances = model_instances(&file, model.as_ref())?;
        if !majority_done {
            let maj = Majority::new(model.schema().clone(), &instances);
            results.push(evaluate_corpus(&maj, &instances, split)?);
            majority_done = true;
        }
        let mut r = evaluate_corpus(model.as_ref(), &instances, split)?;
        if let Some(s) = spec {
            r.model = format!("{} ({s})", r.model);
        }
        results.push(r);
    }
    let md = markdown(&results, split, &a);
    emit(&md, &results, &a)
}

/// "Corpus `c`, split `s` (`clarifind eval <what> --corpus c --split s --model ...`)": what a
/// split's table was scored on, and the command that scores it again.
fn split_command(what: &str, corpus: &std::path::Path, split: Split, models: &[String]) -> String {
    let models: String = models.iter().map(|m| format!(" --model {m}")).collect();
    format!(
        "Corpus `{c}`, split `{s}` (`clarifind eval {what} --corpus {c} --split {s}{models}`)",
        c = corpus.display(),
        s = split.name(),
    )
}

fn markdown(results: &[CorpusEval], split: Split, a: &CorpusArgs) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "{}.\n",
        split_command("corpus", &a.corpus, split, &a.model)
    );
    let _ = writeln!(
        md,
        "| model | R_H@1 | R_H@3 | L_H@1 | L_H@3 | room n | location n |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|");
    for r in results {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} |",
            r.model,
            r.room.hit1,
            r.room.hit3,
            r.location.hit1,
            r.location.hit3,
            r.room.instances,
            r.location.instances
        );
    }
    let _ = writeln!(
        md,
        "\nConfidence C = max p (mean ± std) of correct and incorrect HIT@1 predictions:\n"
    );
    let _ = writeln!(md, "| model | room correct | room incorrect | location correct | location incorrect | midpoint θ room | midpoint θ location |");
    let _ = writeln!(md, "|---|---|---|---|---|---:|---:|");
    for r in results.iter().filter(|r| r.model != "majority") {
        let f = |m: &clarifind_eval::MeanStd| format!("{:.2} ± {:.2} (n={})", m.mean, m.std, m.n);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.2} | {:.2} |",
            r.model,
            f(&r.room.confidence_correct),
            f(&r.room.confidence_incorrect),
            f(&r.location.confidence_correct),
            f(&r.location.confidence_incorrect),
            r.room.midpoint_threshold(),
            r.location.midpoint_threshold()
        );
    }
    md
}

/// The Co-Occur file whose counting rule `eval corpus --leave-out` trains with.
const SHIPPED_COOCCUR: &str = "models/cooccur.json";

/// `eval corpus --leave-out`: see [`CorpusArgs::leave_out`].
fn run_leave_out(a: &CorpusArgs) -> Result<()> {
    use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
    use clarifind_eval::{evaluate_class_only, from_source, LeaveOut};
    let schema = clarifind_core::Schema::default_schema();
    let file = crate::train::corpus_file(&a.corpus)?;
    let instances = read_instances(&file, &schema)?;
    let mut sources: Vec<String> = instances
        .iter()
        .map(|i| i.source.clone())
        .filter(|s| !clarifind_core::corpus::DERIVED_SOURCES.contains(&s.as_str()))
        .collect();
    sources.sort();
    sources.dedup();
    let chosen: Vec<String> = if a.leave_out.iter().any(|s| s == "all") {
        sources.clone()
    } else {
        for s in &a.leave_out {
            if !sources.contains(s) {
                anyhow::bail!(
                    "--leave-out {s}: the corpus has no such source (sources: {})",
                    sources.join(", ")
                );
            }
        }
        a.leave_out.clone()
    };
    // The shipped Co-Occur file's counting rule (combine, smoothing, shrinkage), so that
    // the table measures the rule the robot runs; `--model` names another Co-Occur file.
    let rule_file = a
        .model
        .first()
        .map(|m| PathBuf::from(m.strip_prefix("cooccur:").unwrap_or(m)));
    let (config, rule) = match rule_file {
        None if !std::path::Path::new(SHIPPED_COOCCUR).exists() => (
            CooccurConfig {
                combine: Combine::Product,
                smoothing: 1.0,
                threshold: 0.65,
                shrinkage: Default::default(),
            },
            format!("the product with Laplace smoothing, α 1 ({SHIPPED_COOCCUR} not found)"),
        ),
        file => {
            let path = file.unwrap_or_else(|| PathBuf::from(SHIPPED_COOCCUR));
            let m = CooccurModel::load(&path).with_context(|| {
                format!(
                    "--leave-out counts with a Co-Occur model's rule: cannot read {}",
                    path.display()
                )
            })?;
            (
                m.config().clone(),
                format!("the counting rule of {}", path.display()),
            )
        }
    };
    let train = |keep: &dyn Fn(&clarifind_core::corpus::Instance) -> bool| {
        let t: Vec<_> = instances
            .iter()
            .filter(|i| i.split.is_none_or(|s| s == Split::Train) && keep(i))
            .cloned()
            .collect();
        CooccurModel::build(schema.clone(), &t, config.clone())
    };
    let with = train(&|_| true)?;
    let mut results = Vec::new();
    for source in &chosen {
        let held: Vec<&clarifind_core::corpus::Instance> = instances
            .iter()
            .filter(|i| i.source == *source && i.split == Some(Split::Test))
            .collect();
        let without = train(&|i| !from_source(i, source))?;
        results.push(LeaveOut {
            source: source.clone(),
            without: evaluate_class_only(&without, &held)?,
            with: evaluate_class_only(&with, &held)?,
        });
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Corpus `{}`: Co-Occur ({rule}: {}, α {}{}) trained without one source (and the instances derived from it), predicting room and location from the class alone on that source's test split, beside the same model trained on every source (`clarifind eval corpus --corpus {} --leave-out all`).\n",
        a.corpus.display(),
        format!("{:?}", config.combine).to_lowercase(),
        config.smoothing,
        config
            .shrinkage
            .iter()
            .map(|(t, m)| format!(", m-estimate {t}={m}"))
            .collect::<String>(),
        a.corpus.display()
    );
    let _ = writeln!(md, "| source left out | room n | R_H@1 without | R_H@1 with | R_H@3 without | R_H@3 with | location n | L_H@1 without | L_H@1 with | L_H@3 without | L_H@3 with |");
    let _ = writeln!(
        md,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in &results {
        let (o, w) = (&r.without, &r.with);
        let cell = |n: usize, x: f64| {
            if n == 0 {
                "–".to_string()
            } else {
                format!("{x:.2}")
            }
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.source,
            o.room.instances,
            cell(o.room.instances, o.room.hit1),
            cell(w.room.instances, w.room.hit1),
            cell(o.room.instances, o.room.hit3),
            cell(w.room.instances, w.room.hit3),
            o.location.instances,
            cell(o.location.instances, o.location.hit1),
            cell(w.location.instances, w.location.hit1),
            cell(o.location.instances, o.location.hit3),
            cell(w.location.instances, w.location.hit3),
        );
    }
    emit(&md, &results, a)
}

/// Prints the Markdown and writes it (`--out`) and the results as JSON (`--json`).
fn emit<T: serde::Serialize>(md: &str, results: &T, a: &CorpusArgs) -> Result<()> {
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(results)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}
