//! `clarifind eval expressions`: the paper's user-experiment tables on the Expression Dataset.

use anyhow::{bail, Context, Result};
use clarifind_core::corpus::read_instances;
use clarifind_core::{KnowledgeModel, Schema};
use clarifind_eval::expressions::{
    evaluate_expressions, Condition, ConditionResult, ExpressionDataset, ExpressionOptions,
    FeatureMapping,
};
use clarifind_eval::Majority;
use clarifind_parse::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where the development half lives in this workspace layout.
pub const DEFAULT_DATA: &str = "../shared/data/expression-dataset-dev";

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ConditionArg {
    Base,
    Iterative,
    Random,
    Informative,
    InformativeNonIterative,
    /// The model chooses its questions (LLMs: the paper's "Clar").
    ModelChosen,
}

impl From<ConditionArg> for Condition {
    fn from(c: ConditionArg) -> Self {
        match c {
            ConditionArg::Base => Condition::Base,
            ConditionArg::Iterative => Condition::Iterative,
            ConditionArg::Random => Condition::Random,
            ConditionArg::Informative => Condition::Informative,
            ConditionArg::InformativeNonIterative => Condition::InformativeNonIterative,
            ConditionArg::ModelChosen => Condition::ModelChosen,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct ExpressionArgs {
    /// The Expression Dataset folder in the upstream layout.
    #[arg(long, default_value = DEFAULT_DATA)]
    pub data: PathBuf,
    /// Models to evaluate (repeatable); default: every model file in `models/`.
    #[arg(long)]
    pub model: Vec<String>,
    /// Conditions to run (repeatable); default: all.
    #[arg(long, value_enum)]
    pub condition: Vec<ConditionArg>,
    /// Corpus for the majority-class baseline row.
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    #[command(flatten)]
    pub questions: crate::ask::QuestionArgs,
    /// Use rooms and locations stated in a description as evidence (the paper drops them).
    #[arg(long)]
    pub use_stated_places: bool,
    /// Seed of the random condition.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the Markdown tables here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write every result, per expression included, as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a bar chart (SVG) here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Every model file under `models/` (cwd first, then the checkout).
pub fn shipped_models() -> Vec<PathBuf> {
    let dirs = [
        PathBuf::from("models"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models"),
    ];
    for d in dirs {
        if let Ok(rd) = std::fs::read_dir(&d) {
            let mut v: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect();
            v.sort();
            if !v.is_empty() {
                return v;
            }
        }
    }
    Vec::new()
}

pub fn run(a: ExpressionArgs) -> Result<()> {
    let schema = Schema::default_schema();
    let dataset = ExpressionDataset::load(&a.data, &schema, &FeatureMapping::shipped())
        .with_context(|| "cannot read the Expression Dataset (pass --data DIR)".to_string())?;
    // The descriptions are read as `ask` reads them, with the word vectors when they are
    // fetched (a word no list knows, "the ipad", is then the tablet).
    let mut parser = Parser::new(&schema);
    if let Some(v) = crate::models::word_vectors()? {
        parser = parser.with_vectors(v);
    }
    let parser = Arc::new(parser);
    for n in dataset.notes() {
        eprintln!("warning: {n}");
    }
    eprintln!(
        "{} objects, {} expressions kept by the upstream filter ({} dropped)",
        dataset.objects.len(),
        dataset.kept(),
        dataset
            .objects
            .iter()
            .map(|o| o.dropped.len())
            .sum::<usize>()
    );
    let specs: Vec<String> = if a.model.is_empty() {
        let v: Vec<String> = shipped_models()
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        if v.is_empty() {
            bail!("no --model given and no model files found in models/");
        }
        v
    } else {
        a.model.clone()
    };
    let conditions: Vec<Condition> = if a.condition.is_empty() {
        Condition::ALL.to_vec()
    } else {
        a.condition.iter().map(|&c| c.into()).collect()
    };
    let options = ExpressionOptions {
        threshold: a.questions.threshold,
        max_questions: a.questions.max_questions,
        answer_prior: a.questions.answer_prior.into(),
        use_stated_places: a.use_stated_places,
        seed: a.seed,
    };
    let mut models: Vec<(String, Arc<dyn KnowledgeModel>)> = Vec::new();
    match crate::train::corpus_file(&a.corpus).and_then(|f| Ok(read_instances(&f, &schema)?)) {
        Ok(instances) => models.push((
            "corpus majority".into(),
            Arc::new(Majority::new(schema.clone(), &instances)),
        )),
        Err(e) => eprintln!("no majority baseline row: {e:#}"),
    }
    let mut labelled = Vec::new();
    for s in &specs {
        let m = crate::models::load(Some(s))?;
        // A model file is labelled by its file name; an LLM by its model
        // ("llm:SmolLM2-..."), not by the engine spec.
        let label = match s.parse::<clarifind_models::ModelSpec>()? {
            clarifind_models::ModelSpec::File(p) | clarifind_models::ModelSpec::Kind(_, p) => p
                .file_stem()
                .map(|x| x.to_string_lossy().to_string())
                .unwrap_or_else(|| s.clone()),
            _ => m.name(),
        };
        labelled.push((label, m, s.clone()));
    }
    // Rows are matched by label (a model's informative row to its base row), so two files
    // with one name (models/cooccur.json beside a retrained target/cooccur.json) are told
    // apart by the path given.
    let stems: Vec<String> = labelled.iter().map(|(l, _, _)| l.clone()).collect();
    for (label, m, spec) in labelled {
        let unique = stems.iter().filter(|l| **l == label).count() == 1;
        models.push((if unique { label } else { spec }, m));
    }
    // What each model is run under follows from what it can do: a model that ignores the
    // evidence (the majority baseline) has only the base condition, and only a model that
    // chooses its own questions (an LLM) has model-chosen.
    let conditions_of = |model: &Arc<dyn KnowledgeModel>| -> Vec<Condition> {
        if !model.reads_evidence() {
            return vec![Condition::Base];
        }
        let mut c: Vec<Condition> = conditions
            .iter()
            .copied()
            .filter(|&c| c != Condition::ModelChosen || model.chooses_questions())
            .collect();
        if model.chooses_questions() && a.condition.is_empty() {
            c.push(Condition::ModelChosen);
        }
        c
    };
    let runs: usize = models.iter().map(|(_, m)| conditions_of(m).len()).sum();
    let bar = ProgressBar::new((runs * dataset.kept()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} dialogues {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut results: Vec<(String, ConditionResult)> = Vec::new();
    let mut other_schemas: HashMap<String, (ExpressionDataset, Arc<Parser>)> = HashMap::new();
    for (label, model) in &models {
        let conds = conditions_of(model);
        if conditions.contains(&Condition::ModelChosen) && !model.chooses_questions() {
            eprintln!(
                "{label}: skipping condition model-chosen (it does not choose its own questions)"
            );
        }
        // A model trained on another schema (the paper's closed vocabulary) reads the
        // dataset and the descriptions with its own schema: ids are per schema. Each such
        // schema's reading is made (and its notes printed) once, for all its models.
        let signature = model.schema().signature();
        let (ds, pa) = if signature == schema.signature() {
            (&dataset, &parser)
        } else {
            if !other_schemas.contains_key(&signature) {
                let sc = model.schema().clone();
                let ds = ExpressionDataset::load(&a.data, &sc, &FeatureMapping::shipped())
                    .with_context(|| format!("cannot read the Expression Dataset for {label}"))?;
                for n in ds.notes() {
                    eprintln!("warning (schema {}): {n}", sc.name());
                }
                // The paper's 49 classes are read without vectors, as they have no WordNet
                // kin: among so few a word's nearest class is a stranger (the NaLP and
                // TuckER+ rows would move by up to 0.01 with them).
                other_schemas.insert(signature.clone(), (ds, Arc::new(Parser::new(&sc))));
            }
            let (ds, pa) = &other_schemas[&signature];
            (ds, pa)
        };
        for &c in &conds {
            bar.set_message(format!("{label} / {}", c.name()));
            let r = evaluate_expressions(model, ds, c, &options, pa, &mut || bar.inc(1))
                .with_context(|| format!("evaluating {label} ({})", c.name()))?;
            if r.unscored.room + r.unscored.location > 0 {
                bar.suspend(|| {
                    eprintln!(
                        "{label} / {}: {} expressions without a true room and {} without a true location are not scored",
                        c.name(),
                        r.unscored.room,
                        r.unscored.location
                    )
                });
            }
            results.push((label.clone(), r));
        }
    }
    bar.finish_and_clear();
    let md = markdown(&results, &dataset, &a, parser.has_vectors());
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, &md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.json {
        let v: Vec<serde_json::Value> = results
            .iter()
            .map(|(label, r)| serde_json::json!({"label": label, "result": r}))
            .collect();
        std::fs::write(p, serde_json::to_string_pretty(&v)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        crate::plot::condition_bars(p, &results)
            .with_context(|| format!("cannot draw {}", p.display()))?;
        eprintln!("bar chart written to {}", p.display());
    }
    Ok(())
}

fn row(md: &mut String, name: &str, r: &ConditionResult) {
    let _ = writeln!(
        md,
        "| {name} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
        r.room.hit1, r.room.hit3, r.location.hit1, r.location.hit3, r.mean_questions
    );
}

fn markdown(
    results: &[(String, ConditionResult)],
    dataset: &ExpressionDataset,
    a: &ExpressionArgs,
    vectors: bool,
) -> String {
    let mut md = String::new();
    let n_room = results.first().map(|r| r.1.room.n).unwrap_or(0);
    let n_loc = results.first().map(|r| r.1.location.n).unwrap_or(0);
    let _ = writeln!(
        md,
        "Expression Dataset `{}`: {} objects, {} expressions (room scored on {n_room}, location on {n_loc}); {}; at most {} questions; word vectors {}.\n",
        a.data.display(),
        dataset.objects.len(),
        dataset.kept(),
        if a.use_stated_places {
            "stated rooms/locations used as evidence"
        } else {
            "paper protocol: stated rooms/locations not used"
        },
        a.questions.max_questions,
        if vectors {
            "loaded (open vocabulary)"
        } else {
            "not fetched (scripts/fetch-glove.sh)"
        }
    );
    let notes = dataset.notes();
    if !notes.is_empty() {
        let _ = writeln!(
            md,
            "Feature values the mapping lacks ({}; see `data/mappings/expression_dataset.toml`):\n",
            notes.len()
        );
        for n in &notes {
            let _ = writeln!(md, "- {n}");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "Base and `Inf_Clar` rows (the paper's Table \"MTurkResults_embedding\"):\n"
    );
    let _ = writeln!(md, "| model | R_H@1 | R_H@3 | L_H@1 | L_H@3 | questions |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|");
    for (label, r) in results {
        match r.condition {
            Condition::Base => row(&mut md, label, r),
            Condition::Informative => row(
                &mut md,
                &format!("{label} Inf_Clar (θ={:.2})", r.threshold),
                r,
            ),
            Condition::ModelChosen => row(&mut md, &format!("{label} Clar"), r),
            _ => {}
        }
    }
    let _ = writeln!(md, "\nAblation (the paper's Table \"MTurkResults\"):\n");
    let _ = writeln!(
        md,
        "| model | iterative | clarification | R_H@1 | R_H@3 | L_H@1 | L_H@3 | questions |"
    );
    let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|");
    for (label, r) in results.iter().filter(|(l, _)| l != "corpus majority") {
        let c = r.condition;
        let _ = writeln!(
            md,
            "| {label} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            if c.iterative() { "yes" } else { "no" },
            c.clarification(),
            r.room.hit1,
            r.room.hit3,
            r.location.hit1,
            r.location.hit3,
            r.mean_questions
        );
    }
    let _ = writeln!(md, "\nPer object (base → informative):\n");
    let _ = writeln!(
        md,
        "| model | object | class | n | R_H@1 | R_H@3 | L_H@1 | L_H@3 | questions |"
    );
    let _ = writeln!(md, "|---|---:|---|---:|---|---|---|---|---:|");
    for (label, base) in results
        .iter()
        .filter(|(_, r)| r.condition == Condition::Base)
    {
        let Some((_, inf)) = results
            .iter()
            .find(|(l, r)| l == label && r.condition == Condition::Informative)
        else {
            continue;
        };
        for (b, i) in base.per_object.iter().zip(&inf.per_object) {
            let pair = |x: f64, y: f64| format!("{x:.2} → {y:.2}");
            let loc = |h: &clarifind_eval::expressions::HitScores, v: f64| {
                if h.n == 0 {
                    "–".to_string()
                } else {
                    format!("{v:.2}")
                }
            };
            let _ = writeln!(
                md,
                "| {label} | {} | {} | {} | {} | {} | {} → {} | {} → {} | {:.2} |",
                b.object,
                b.class_name,
                b.expressions,
                pair(b.room.hit1, i.room.hit1),
                pair(b.room.hit3, i.room.hit3),
                loc(&b.location, b.location.hit1),
                loc(&i.location, i.location.hit1),
                loc(&b.location, b.location.hit3),
                loc(&i.location, i.location.hit3),
                i.mean_questions
            );
        }
    }
    md
}

#[derive(Debug, clap::Args)]
pub struct ParserArgs {
    /// The Expression Dataset folder in the upstream layout.
    #[arg(long, default_value = DEFAULT_DATA)]
    pub data: PathBuf,
    /// Hand labels (object, line, text hash, features).
    #[arg(long)]
    pub labels: Option<PathBuf>,
    /// Word lists of the parser's lexicon: all (schema synonyms and WordNet), schema
    /// (no WordNet), names-wordnet (value names and WordNet, no hand-written synonym).
    #[arg(long, value_enum, default_value_t = LexiconArg::All)]
    pub lexicon: LexiconArg,
    /// Schema to parse with: the paper's (the labels' own vocabulary, default) or the open
    /// household schema, whose extra words (pot, pillow, lid) the labels do not list.
    #[arg(long, value_enum, default_value_t = SchemaArg::Paper)]
    pub schema: SchemaArg,
    /// Also list every expression where parser and labels disagree.
    #[arg(long)]
    pub show_disagreements: bool,
    /// Write the scores as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write the Markdown table here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SchemaArg {
    Paper,
    Open,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LexiconArg {
    All,
    Schema,
    NamesWordnet,
}

impl LexiconArg {
    pub fn name(self) -> &'static str {
        match self {
            LexiconArg::All => "all",
            LexiconArg::Schema => "schema",
            LexiconArg::NamesWordnet => "names-wordnet",
        }
    }

    pub fn sources(self) -> clarifind_parse::LexiconSources {
        use clarifind_parse::LexiconSources as L;
        match self {
            LexiconArg::All => L::ALL,
            LexiconArg::Schema => L::SCHEMA,
            LexiconArg::NamesWordnet => L::NAMES_AND_WORDNET,
        }
    }
}

pub const DEFAULT_LABELS: &str = "tests/fixtures/expression-labels.tsv";

/// `clarifind eval parser`: per-type precision and recall of the description parser.
pub fn run_parser(a: ParserArgs) -> Result<()> {
    use clarifind_eval::parser_eval::{read_labels, score_parser};
    let schema = match a.schema {
        SchemaArg::Paper => Schema::paper(),
        SchemaArg::Open => Schema::default_schema(),
    };
    let labels_path = match &a.labels {
        Some(p) => p.clone(),
        None => [
            PathBuf::from(DEFAULT_LABELS),
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(DEFAULT_LABELS),
        ]
        .into_iter()
        .find(|p| p.exists())
        .unwrap_or_else(|| PathBuf::from(DEFAULT_LABELS)),
    };
    let text = std::fs::read_to_string(&labels_path)
        .with_context(|| format!("cannot read labels {}", labels_path.display()))?;
    let labels = read_labels(&text, &schema)?;
    let dataset = ExpressionDataset::load(&a.data, &schema, &FeatureMapping::shipped())
        .with_context(|| "cannot read the Expression Dataset (pass --data DIR)".to_string())?;
    let parser = Parser::with_sources(&schema, a.lexicon.sources());
    let scores = score_parser(&parser, &dataset, &labels)?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Parser (schema `{}`, lexicon `{}`) against {} hand-labelled expressions (`clarifind eval parser --schema {} --lexicon {}`): {} parsed exactly.\n",
        schema.name(),
        a.lexicon.name(),
        scores.expressions,
        match a.schema {
            SchemaArg::Paper => "paper",
            SchemaArg::Open => "open",
        },
        a.lexicon.name(),
        scores.exact
    );
    let _ = writeln!(
        md,
        "| type | labelled | found | correct | precision | recall |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|");
    for s in scores
        .per_type
        .iter()
        .chain(std::iter::once(&scores.overall))
    {
        let labelled = s.true_positives + s.false_negatives;
        let found = s.true_positives + s.false_positives;
        if labelled == 0 && found == 0 {
            continue;
        }
        let _ = writeln!(
            md,
            "| {} | {labelled} | {found} | {} | {:.3} | {:.3} |",
            s.type_name, s.true_positives, s.precision, s.recall
        );
    }
    if a.show_disagreements {
        let _ = writeln!(md, "\n| object | line | text | missed | extra |");
        let _ = writeln!(md, "|---:|---:|---|---|---|");
        for d in &scores.disagreements {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                d.object,
                d.line,
                d.text,
                d.missed.join(", "),
                d.extra.join(", ")
            );
        }
    }
    print!("{md}");
    if let Some(p) = &a.out {
        std::fs::write(p, &md).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(&scores)?)
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}
