//! `clarifind`: find the object a person asked for, asking when unsure.

mod ask;
mod corpus_cmd;
mod eval_cmd;
mod eval_expressions;
mod lexicon_cmd;
mod models;
mod plot;
mod serve;
mod train;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "clarifind",
    version,
    about = "Find an object from an ambiguous description, asking the most informative question when unsure"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Predict the room and location of a described object, asking questions when unsure.
    Ask(ask::AskArgs),
    /// Train (or, for cooccur, count) a knowledge model from a corpus.
    Train(train::TrainArgs),
    /// Build the training corpus from real sources, or report its coverage.
    #[command(subcommand)]
    Corpus(corpus_cmd::CorpusCommand),
    /// Evaluate knowledge models.
    #[command(subcommand)]
    Eval(eval_cmd::EvalCommand),
    /// Regenerate derived lexicons (WordNet).
    #[command(subcommand)]
    Lexicon(lexicon_cmd::LexiconCommand),
    /// Serve dialogues over HTTP/JSON for a robot's task manager (docs: /openapi.json).
    Serve(serve::ServeArgs),
}

fn main() {
    let cli = Cli::parse();
    let result: Result<()> = match cli.command {
        Command::Ask(a) => ask::run(a),
        Command::Train(a) => train::run(a),
        Command::Corpus(c) => corpus_cmd::run(c),
        Command::Eval(c) => eval_cmd::run(c),
        Command::Lexicon(c) => lexicon_cmd::run(c),
        Command::Serve(a) => serve::run(a),
    };
    if let Err(e) = result {
        // Library errors already quote their source in their message; print a cause only
        // when it says something new.
        let mut shown = e.to_string();
        eprintln!("error: {shown}");
        for cause in e.chain().skip(1) {
            let c = cause.to_string();
            if !shown.contains(&c) {
                eprintln!("  caused by: {c}");
                shown.push_str(&c);
            }
        }
        std::process::exit(1);
    }
}
