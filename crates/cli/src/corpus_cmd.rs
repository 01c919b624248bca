//! `clarifind corpus build | stats`.

use anyhow::{bail, Context, Result};
use clarifind_core::Schema;
use clarifind_corpus::mapping::Mapping;
use clarifind_corpus::report::BuildReport;
use clarifind_corpus::{build, write, BuildOptions, CorpusStats, Progress};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Subcommand)]
pub enum CorpusCommand {
    /// Build the training corpus from the raw sources.
    Build(BuildArgs),
    /// Write the Markdown coverage report of a corpus build.
    Stats(StatsArgs),
    /// Grow the paper's 49 classes into the open household vocabulary (data/schema.toml).
    Vocabulary(VocabularyArgs),
    /// Choose how much each source weighs against the others, on the validation split.
    Weights(WeightsArgs),
    /// Write each class's nearest classes in the word vectors
    /// (data/mappings/neighbours.tsv), for the corpus build's neighbour instances.
    Neighbours(NeighboursArgs),
}

#[derive(Debug, clap::Args)]
pub struct NeighboursArgs {
    /// The schema whose classes are listed.
    #[arg(long, default_value = "data/schema.toml")]
    pub schema: PathBuf,
    /// Folder of the GloVe vectors (`vectors.npy`, `words.txt`; default: where
    /// scripts/fetch-glove.sh puts them).
    #[arg(long)]
    pub vectors: Option<PathBuf>,
    #[arg(long, default_value = "data/mappings/neighbours.tsv")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct WeightsArgs {
    #[arg(long, default_value = "corpus")]
    pub corpus: PathBuf,
    /// Folder of the mapping files whose `source_weight` (`near_weight` for the derived
    /// source) is updated with --write.
    #[arg(long, default_value = "data/mappings")]
    pub mappings: PathBuf,
    /// Write the chosen weights into the mapping files (then rebuild the corpus).
    #[arg(long)]
    pub write: bool,
    /// Search nothing: judge the build at its own weights, source by source (how two
    /// builds whose readers of one source differ compare: on the other sources).
    #[arg(long, conflicts_with = "write")]
    pub judge: bool,
    /// The same corpus built under another split seed (`clarifind corpus build --seed 1
    /// --out target/corpus-seed1`), repeatable: the judge is averaged over --corpus and
    /// these, so that the choice follows the sources, not one split's held-out objects.
    #[arg(long = "also", value_name = "CORPUS")]
    pub also: Vec<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct VocabularyArgs {
    /// Raw sources folder (default: ../shared/data/raw when it exists).
    #[arg(long)]
    pub raw: Option<PathBuf>,
    /// The closed schema to extend.
    #[arg(long, default_value = "data/schema-paper.toml")]
    pub base: PathBuf,
    /// WordNet 3.0 dictionary folder (Debian's wordnet-base).
    #[arg(long, default_value = "/usr/share/wordnet")]
    pub wordnet: PathBuf,
    #[arg(long, default_value = "data/schema.toml")]
    pub out: PathBuf,
    /// Where the kinds (WordNet hypernyms) of every class of the new schema are written,
    /// for the corpus build's derived kin instances.
    #[arg(long, default_value = "data/mappings/taxonomy.tsv")]
    pub taxonomy: PathBuf,
    /// Also write the list of added classes, with their sources, as Markdown.
    #[arg(long)]
    pub report: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// Raw sources folder (default: ../shared/data/raw when it exists).
    #[arg(long)]
    pub raw: Option<PathBuf>,
    #[arg(long, default_value = "corpus")]
    pub out: PathBuf,
    /// Seed of the split (each source's groups are ranked by a hash of it and their name).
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
        CorpusCommand::Vocabulary(a) => run_vocabulary(a),
        CorpusCommand::Weights(a) => run_weights(a),
        CorpusCommand::Neighbours(a) => run_neighbours(a),
    }
}

fn run_neighbours(a: NeighboursArgs) -> Result<()> {
    use clarifind_corpus::neighbours::Neighbours;
    let schema = Schema::load(&a.schema)?;
    let dir = match a.vectors.or_else(clarifind_parse::vectors::default_dir) {
        Some(d) => d,
        None => {
            bail!("no word vectors: fetch them with scripts/fetch-glove.sh, or give --vectors DIR")
        }
    };
    let vectors = clarifind_parse::vectors::WordVectors::load(&dir)
        .with_context(|| format!("cannot read the word vectors in {}", dir.display()))?;
    let neighbours = Neighbours::derive(&vectors, &schema);
    std::fs::write(&a.out, neighbours.to_tsv())
        .with_context(|| format!("cannot write {}", a.out.display()))?;
    let classes = schema
        .type_id("class")
        .map_or(0, |t| schema.feature_type(t).values.len());
    println!(
        "{} of {classes} classes have neighbours (the others' names have no vector); written to {}",
        neighbours.classes().count(),
        a.out.display()
    );
    Ok(())
}

fn raw_or_shared(raw: Option<PathBuf>) -> Result<PathBuf> {
    match raw {
        Some(r) => Ok(r),
        None => match shared_data("raw") {
            Some(r) => Ok(r),
            None => bail!("no --raw folder given and ../shared/data/raw does not exist"),
        },
    }
}

fn run_vocabulary(a: VocabularyArgs) -> Result<()> {
    use clarifind_corpus::vocabulary::{open_schema, propose};
    let raw = raw_or_shared(a.raw)?;
    let base = Schema::load(&a.base)?;
    let wn = clarifind_parse::wordnet::WordNet::load(&a.wordnet).context(
        "WordNet is needed to read object names (apt-get install wordnet-base, or --wordnet DIR)",
    )?;
    let progress = if a.quiet {
        Progress::hidden()
    } else {
        Progress::visible()
    };
    let (vocab, _) = propose(&base, &BuildOptions::new(&raw), &wn, &progress)?;
    let schema = open_schema(&base, &vocab)?;
    let schema = clarifind_corpus::taxonomy::list_classes_of_kinds(&wn, &schema)?;
    let header = format!(
        "# clarifind schema: the paper's Table \"objectFeatures\" ({}) with the open household\n\
         # class vocabulary. Generated by `clarifind corpus vocabulary --base {} --out {}`\n\
         # from the sources in ../shared/data/raw and WordNet 3.0; do not edit by hand (edit the\n\
         # base schema or the mappings in data/mappings/, then regenerate). docs/schema.md says how.\n\n",
        a.base.display(),
        a.base.display(),
        a.out.display()
    );
    std::fs::write(&a.out, format!("{header}{}", schema.to_toml()))
        .with_context(|| format!("cannot write {}", a.out.display()))?;
    // The kinds of every class, for the corpus build's kin instances (WordNet is at hand
    // here, and need not be at build time).
    let taxonomy = clarifind_corpus::taxonomy::Taxonomy::derive(&wn, &schema);
    std::fs::write(&a.taxonomy, taxonomy.to_tsv())
        .with_context(|| format!("cannot write {}", a.taxonomy.display()))?;
    let per_source = |src: &str| {
        vocab
            .classes
            .iter()
            .filter(|c| c.placed.contains_key(src))
            .count()
    };
    let mut sources: Vec<&str> = vocab
        .classes
        .iter()
        .flat_map(|c| c.placed.keys().map(String::as_str))
        .collect();
    sources.sort();
    sources.dedup();
    println!("\n{:<28} {:>8}", "classes", "count");
    println!(
        "{:<28} {:>8}",
        "in the base schema",
        base.num_values(
            base.type_id("class")
                .context("base schema has no class type")?
        )
    );
    for s in &sources {
        println!(
            "{:<28} {:>8}",
            format!("added, named by {s}"),
            per_source(s)
        );
    }
    println!("{:<28} {:>8}", "added in all", vocab.classes.len());
    println!(
        "{:<28} {:>8}",
        "source names -> known class",
        vocab
            .synonyms_of_known
            .values()
            .map(|s| s.len())
            .sum::<usize>()
    );
    for t in schema.types().iter().filter(|t| !t.of_classes.is_empty()) {
        println!(
            "{:<28} {:>8}",
            format!("{} said of", t.name),
            t.of_classes.len()
        );
    }
    for (why, names) in &vocab.dropped {
        println!("{:<28} {:>8}", format!("dropped: {why}"), names.len());
    }
    if let Some(p) = &a.report {
        let mut md =
            String::from("| class | synonyms | placed records per source |\n|---|---|---|\n");
        for c in &vocab.classes {
            let placed: Vec<String> = c.placed.iter().map(|(s, n)| format!("{s} {n}")).collect();
            md.push_str(&format!(
                "| {} | {} | {} |\n",
                c.name,
                c.synonyms.join(", "),
                placed.join(", ")
            ));
        }
        for (why, names) in &vocab.dropped {
            md.push_str(&format!(
                "\n**Dropped ({why}), {}:** {}\n",
                names.len(),
                names.iter().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
        std::fs::write(p, md).with_context(|| format!("cannot write {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    println!("wrote {}", a.out.display());
    Ok(())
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

/// `clarifind corpus weights`: the search is `clarifind_corpus::weights`; this prints it
/// and, with --write, updates the mapping files.
fn run_weights(a: WeightsArgs) -> Result<()> {
    use clarifind_core::corpus::read_instances;
    use clarifind_corpus::weights::{choose_source_weights, weight_key, WEIGHT_GRID};
    let schema = Schema::default_schema();
    let file = crate::train::corpus_file(&a.corpus)?;
    let instances = read_instances(&file, &schema)?;
    let mut others = Vec::new();
    for c in &a.also {
        others.push(read_instances(&crate::train::corpus_file(c)?, &schema)?);
    }
    let builds: Vec<&[clarifind_core::corpus::Instance]> = std::iter::once(instances.as_slice())
        .chain(others.iter().map(|v| v.as_slice()))
        .collect();
    if a.judge {
        for (path, b) in std::iter::once(&a.corpus).chain(&a.also).zip(&builds) {
            if builds.len() > 1 {
                println!("\n{}:\n", path.display());
            }
            judge(b, &schema)?;
        }
        return Ok(());
    }
    let mut sources: Vec<String> = instances.iter().map(|i| i.source.clone()).collect();
    sources.sort();
    sources.dedup();
    let bar = indicatif::ProgressBar::new((2 * sources.len() * WEIGHT_GRID.len()) as u64);
    let choice = choose_source_weights(&builds, &schema, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let (m, start, end) = (choice.multipliers, choice.start, choice.end);
    println!("| source | weight key | current | multiplier | chosen |\n|---|---|---:|---:|---:|");
    let mut writes = Vec::new();
    for s in &sources {
        let key = weight_key(s);
        let path = a.mappings.join(format!("{s}.toml"));
        let current = Mapping::load(Some(&a.mappings), s, &schema)
            .map(|mp| mp.number(key, 1.0))
            .unwrap_or(1.0);
        let x = m.get(s).copied().unwrap_or(1.0);
        let chosen = (current * x * 100.0).round() / 100.0;
        println!("| {s} | {key} | {current} | {x:.3} | {chosen} |");
        writes.push((path, key, chosen));
    }
    println!(
        "\nvalidation (room/location HIT@1, mean over sources{}): full evidence {:.4} -> {:.4}, class alone {:.4} -> {:.4}",
        if builds.len() > 1 { format!(" and over {} builds", builds.len()) } else { String::new() },
        start.0, end.0, start.1, end.1
    );
    if a.write {
        for (path, key, value) in writes {
            set_weight(&path, key, value)?;
        }
        println!(
            "weights written to {}; rebuild the corpus (scripts/regenerate.sh)",
            a.mappings.display()
        );
    }
    Ok(())
}

/// `corpus weights --judge`: the judge's score of each source, at the build's weights.
fn judge(instances: &[clarifind_core::corpus::Instance], schema: &Schema) -> Result<()> {
    let scores =
        clarifind_corpus::weights::cross_source_scores(instances, schema, &Default::default())?;
    println!("| judged source | every feature | class alone |\n|---|---:|---:|");
    for (source, (full, class_alone)) in &scores {
        println!("| {source} | {full:.4} | {class_alone:.4} |");
    }
    let n = scores.len().max(1) as f64;
    let (f, c) = scores
        .values()
        .fold((0.0, 0.0), |(f, c), (x, y)| (f + x, c + y));
    println!("| mean | {:.4} | {:.4} |", f / n, c / n);
    Ok(())
}

/// Sets `key = value` in the `[weights]` table of a mapping file, keeping the rest.
fn set_weight(path: &Path, key: &str, value: f64) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let line = format!("{key} = {value}");
    let mut found = false;
    let mut out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with(&format!("{key} =")) {
                found = true;
                line.clone()
            } else {
                l.to_string()
            }
        })
        .collect();
    if !found {
        if !text.lines().any(|l| l.trim() == "[weights]") {
            out.push(String::new());
            out.push("[weights]".into());
        }
        // [weights] is the last table of every shipped mapping.
        out.push(line);
    }
    std::fs::write(path, out.join("\n") + "\n")
        .with_context(|| format!("cannot write {}", path.display()))
}
