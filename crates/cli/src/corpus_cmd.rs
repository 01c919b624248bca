//! `clarifind corpus build | stats`.

use anyhow::{bail, Context, Result};
use clarifind_core::Schema;
use clarifind_corpus::report::BuildReport;
use clarifind_corpus::{build, write, BuildOptions, CorpusStats, Progress};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Subcommand)]
pub enum CorpusCommand {
    /// Build the training corpus from the raw sources.
    Build(BuildArgs),
    /// Write the Markdown coverage report of a corpus build.
    Stats(StatsArgs),
}

#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// Raw sources folder (default: ../shared/data/raw when it exists).
    #[arg(long)]
    pub raw: Option<PathBuf>,
    #[arg(long, default_value = "corpus")]
    pub out: PathBuf,
    /// Seed of the split shuffle.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folder of `<source>.toml` vocabulary mappings (default: the shipped data/mappings).
    #[arg(long)]
    pub mappings: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct StatsArgs {
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    /// Markdown file to write (default: print).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `../shared/data/<sub>` relative to the working directory or to this checkout.
pub fn shared_data(sub: &str) -> Option<PathBuf> {
    [
        PathBuf::from("../shared/data").join(sub),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data")
            .join(sub),
    ]
    .into_iter()
    .find(|p| p.exists())
}

pub fn run(cmd: CorpusCommand) -> Result<()> {
    match cmd {
        CorpusCommand::Build(a) => run_build(a),
        CorpusCommand::Stats(a) => run_stats(a),
    }
}

fn run_build(a: BuildArgs) -> Result<()> {
    let raw = match a.raw {
        Some(r) => r,
        None => match shared_data("raw") {
            Some(r) => r,
            None => bail!("no --raw folder given and ../shared/data/raw does not exist"),
        },
    };
    let schema = Schema::default_schema();
    let mut opts = BuildOptions::new(&raw);
    opts.seed = a.seed;
    opts.mappings = a.mappings;
    let progress = if a.quiet {
        Progress::hidden()
    } else {
        Progress::visible()
    };
    let b = build(&schema, &opts, &progress)?;
    write(&b, &a.out)?;
    let stats = CorpusStats::from_records(&b.records);
    println!(
        "\n{:<16} {:>8} {:>8} {:>8} {:>8}",
        "source", "train", "valid", "test", "total"
    );
    for (src, splits) in &stats.per_source {
        let g = |s: &str| splits.get(s).map(|x| x.0).unwrap_or(0);
        println!(
            "{:<16} {:>8} {:>8} {:>8} {:>8}",
            src,
            g("train"),
            g("validation"),
            g("test"),
            splits.values().map(|x| x.0).sum::<usize>()
        );
    }
    println!("{:<16} {:>35}", "all", stats.instances);
    let unc = stats.uncovered(&schema);
    if !unc.is_empty() {
        println!("\nschema values with no instance:");
        for (t, vs) in unc {
            println!("  {t}: {}", vs.join(", "));
        }
    }
    for m in &b.report.missing {
        println!("missing: {m}");
    }
    for s in &b.report.skipped {
        println!("skipped: {s}");
    }
    println!(
        "\nwrote {}/instances.jsonl and report.json",
        a.out.display()
    );
    Ok(())
}

fn run_stats(a: StatsArgs) -> Result<()> {
    let schema = Schema::default_schema();
    let file = crate::train::corpus_file(&a.corpus)?;
    let records = CorpusStats::read(&file)?;
    let report: Option<BuildReport> = {
        let p = file.with_file_name("report.json");
        if p.exists() {
            let text = std::fs::read_to_string(&p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            Some(
                serde_json::from_str(&text)
                    .with_context(|| format!("{} is not a build report", p.display()))?,
            )
        } else {
            None
        }
    };
    let stats = CorpusStats::from_records(&records);
    let cmd = format!("clarifind corpus stats --corpus {}", a.corpus.display());
    let md = stats.markdown(&schema, report.as_ref(), &cmd);
    match a.out {
        Some(p) => {
            std::fs::write(&p, md).with_context(|| format!("cannot write {}", p.display()))?;
            println!("wrote {}", p.display());
        }
        None => print!("{md}"),
    }
    Ok(())
}
