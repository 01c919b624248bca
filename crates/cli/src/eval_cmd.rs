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
}

pub fn run(cmd: EvalCommand) -> Result<()> {
    match cmd {
        EvalCommand::Corpus(a) => run_corpus(a),
        EvalCommand::Expressions(a) => crate::eval_expressions::run(a),
        EvalCommand::Parser(a) => crate::eval_expressions::run_parser(a),
    }
}

fn run_corpus(a: CorpusArgs) -> Result<()> {
    let split = match a.split {
        SplitArg::Train => Split::Train,
        SplitArg::Validation => Split::Validation,
        SplitArg::Test => Split::Test,
    };
    let specs: Vec<Option<String>> = if a.model.is_empty() {
        vec![None]
    } else {
        a.model.iter().cloned().map(Some).collect()
    };
    let mut results: Vec<CorpusEval> = Vec::new();
    let file = crate::train::corpus_file(&a.corpus)?;
    let mut majority_done = false;
    for spec in &specs {
        let model = crate::models::load(spec.as_deref())?;
        let instances = read_instances(&file, model.schema())?;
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

fn markdown(results: &[CorpusEval], split: Split, a: &CorpusArgs) -> String {
    let mut md = String::new();
    let models: Vec<String> = a.model.iter().map(|m| format!(" --model {m}")).collect();
    let _ = writeln!(
        md,
        "Corpus `{}`, split `{}` (`clarifind eval corpus --corpus {} --split {}{}`).\n",
        a.corpus.display(),
        split.name(),
        a.corpus.display(),
        split.name(),
        models.join("")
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
