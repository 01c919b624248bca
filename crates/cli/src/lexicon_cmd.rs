//! `clarifind lexicon wordnet`: regenerate the WordNet-derived lexicon, the kin back-off and
//! the words never guessed as objects.

use anyhow::{Context, Result};
use clarifind_core::Schema;
use clarifind_parse::lexicon::PAPER_SCHEMA_NAME;
use clarifind_parse::wordnet::{
    accessories_to_tsv, adjectival_to_text, artifacts_to_text, derive_accessories,
    derive_adjectival, derive_artifacts, derive_describing, derive_kin_and_kinds, derive_lexicon,
    derive_not_objects, derive_things, describing_to_text, kin_to_tsv, kinds_to_tsv,
    not_objects_to_text, things_to_text, to_tsv, SenseOverrides, WordNet,
};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, clap::Subcommand)]
pub enum LexiconCommand {
    /// Map WordNet nouns onto schema values (synonyms and hyponyms) and write the TSV the
    /// parser ships with.
    Wordnet(WordNetArgs),
    /// Read ConceptNet's IsA edges into kinds of things ("soap IsA toiletry") and write the
    /// kinds file the parser ships with (a description naming a kind is any of its classes).
    Conceptnet(ConceptNetArgs),
}

#[derive(Debug, clap::Args)]
pub struct ConceptNetArgs {
    /// Folder with conceptnet5-household-edges.tsv (ConceptNet 4's concepts are lemmatised,
    /// "painting" to "paint", so its IsA edges are not read for kinds).
    #[arg(long, default_value = "../shared/data/raw/conceptnet")]
    pub conceptnet_dir: PathBuf,
    #[arg(long, default_value = "data/lexicon/conceptnet-kinds.tsv")]
    pub out: PathBuf,
    /// Where the purposes go (what things are used for, from the UsedFor edges of both
    /// files: "the writing supplies").
    #[arg(long, default_value = "data/lexicon/conceptnet-purposes.tsv")]
    pub purposes_out: PathBuf,
    /// Schema whose classes the kinds' members are (default: the shipped open schema; the
    /// file as written, so that a vocabulary just rebuilt is read before the binary is).
    #[arg(long)]
    pub schema: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct WordNetArgs {
    /// Folder with WordNet 3.0's index.noun, data.noun and index.adj (Debian: wordnet-base).
    #[arg(long, default_value = "/usr/share/wordnet")]
    pub wordnet_dir: PathBuf,
    /// The derived lexicon. The words never guessed as objects (animals and body parts
    /// first) are written beside it, as wordnet-not-objects.txt, and the artifact words
    /// (compound modifiers read as reference objects) as wordnet-artifacts.txt; for the open
    /// schema also the accessory classes (things made for another thing, looked for where
    /// it is) as wordnet-accessories.tsv.
    #[arg(long, default_value = "data/lexicon/wordnet.tsv")]
    pub out: PathBuf,
    /// Where the kin back-off goes (words read as a class of the same WordNet kind; not
    /// written for the paper's schema). Default: beside --out, its name with "-kin"
    /// ("wordnet-kin.tsv").
    #[arg(long)]
    pub kin_out: Option<PathBuf>,
    /// Where the kind back-off goes (words that name a WordNet kind too broad for kin; not
    /// written for the paper's schema). Default: beside --out, its name with "-kinds".
    #[arg(long)]
    pub kinds_out: Option<PathBuf>,
    /// Schema to derive for (default: the shipped open schema; the paper's closed one,
    /// data/schema-paper.toml, has its own lexicon, data/lexicon/wordnet-paper.tsv).
    #[arg(long)]
    pub schema: Option<PathBuf>,
}

pub fn run(cmd: LexiconCommand) -> Result<()> {
    match cmd {
        LexiconCommand::Wordnet(a) => wordnet(a),
        LexiconCommand::Conceptnet(a) => conceptnet(a),
    }
}

fn conceptnet(a: ConceptNetArgs) -> Result<()> {
    use clarifind_corpus::kinds::{
        kinds_of_edges, kinds_to_tsv, purposes_of_edges, purposes_to_tsv, read_isa_edges,
        read_usedfor_edges,
    };
    if !a.conceptnet_dir.is_dir() {
        anyhow::bail!(
            "no ConceptNet folder at {} (give --conceptnet-dir; ../shared/data/raw/conceptnet holds the files described in ../shared/data/SOURCES.md)",
            a.conceptnet_dir.display()
        );
    }
    let schema = match &a.schema {
        Some(p) => Schema::load(p)?,
        None => Schema::default_schema(),
    };
    let parser =
        clarifind_parse::Parser::with_sources(&schema, clarifind_parse::LexiconSources::SCHEMA);
    let mapping = clarifind_corpus::mapping::Mapping::load(None, "conceptnet", &schema)?;
    let edges = read_isa_edges(&a.conceptnet_dir).map_err(anyhow::Error::msg)?;
    let members = kinds_of_edges(&edges, &mapping, &parser);
    let kinds: std::collections::BTreeSet<&str> = members.iter().map(|m| m.kind.as_str()).collect();
    std::fs::write(
        &a.out,
        kinds_to_tsv(&members, "raw/conceptnet/conceptnet5-household-edges.tsv"),
    )
    .with_context(|| format!("cannot write {}", a.out.display()))?;
    let used_for = read_usedfor_edges(&a.conceptnet_dir).map_err(anyhow::Error::msg)?;
    let things = purposes_of_edges(&used_for, &mapping, &parser);
    let purposes: std::collections::BTreeSet<&str> =
        things.iter().map(|m| m.kind.as_str()).collect();
    std::fs::write(
        &a.purposes_out,
        purposes_to_tsv(
            &things,
            "raw/conceptnet (conceptnet4-en.graph.gz, conceptnet5-household-edges.tsv)",
        ),
    )
    .with_context(|| format!("cannot write {}", a.purposes_out.display()))?;
    println!("| edges | read | kinds or purposes | lines | written to |\n|---|---:|---:|---:|---|");
    println!(
        "| IsA | {} | {} | {} | {} |",
        edges.len(),
        kinds.len(),
        members.len(),
        a.out.display()
    );
    println!(
        "| UsedFor | {} | {} | {} | {} |",
        used_for.len(),
        purposes.len(),
        things.len(),
        a.purposes_out.display()
    );
    Ok(())
}

fn wordnet(a: WordNetArgs) -> Result<()> {
    let schema = match &a.schema {
        Some(p) => Schema::load(p)?,
        None => Schema::default_schema(),
    };
    let wn = WordNet::load(&a.wordnet_dir)?;
    eprintln!(
        "WordNet: {} noun synsets, {} lemmas",
        wn.synsets.len(),
        wn.senses.len()
    );
    let senses = SenseOverrides::parse(SenseOverrides::SHIPPED)?;
    let entries = derive_lexicon(&wn, &schema, &senses)?;
    let text = to_tsv(&entries, &a.wordnet_dir.display().to_string());
    std::fs::write(&a.out, text).with_context(|| format!("cannot write {}", a.out.display()))?;
    let mut per: BTreeMap<&str, usize> = BTreeMap::new();
    for e in &entries {
        *per.entry(e.type_name.as_str()).or_default() += 1;
    }
    println!("| type | derived words |\n|---|---:|");
    for (t, n) in per {
        println!("| {t} | {n} |");
    }
    println!("\n{} entries written to {}", entries.len(), a.out.display());
    // Schema-independent: the same file whichever schema is derived for.
    // The word lists beside the lexicon: each written, and counted on stdout.
    let source = a.wordnet_dir.display().to_string();
    let write_list = |name: &str, count: usize, text: String, what: &str| -> Result<()> {
        let out = a.out.with_file_name(name);
        std::fs::write(&out, text).with_context(|| format!("cannot write {}", out.display()))?;
        println!("{count} {what} written to {}", out.display());
        Ok(())
    };
    let not_objects = derive_not_objects(&wn);
    write_list(
        "wordnet-not-objects.txt",
        not_objects.len(),
        not_objects_to_text(&not_objects, &source),
        "words never guessed as objects",
    )?;
    let describing = derive_describing(&wn);
    write_list(
        "wordnet-describing.txt",
        describing.len(),
        describing_to_text(&describing, &source),
        "of them adjectives that name no thing (no compound's modifier)",
    )?;
    let artifacts = derive_artifacts(&wn);
    write_list(
        "wordnet-artifacts.txt",
        artifacts.len(),
        artifacts_to_text(&artifacts, &source),
        "artifact words (compound modifiers read as reference objects)",
    )?;
    let adjectival = derive_adjectival(&wn, &artifacts);
    write_list(
        "wordnet-adjectival.txt",
        adjectival.len(),
        adjectival_to_text(&adjectival, &source),
        "of them mostly adjectives (never read as a compound's modifier)",
    )?;
    let things = derive_things(&wn);
    write_list(
        "wordnet-things.txt",
        things.len(),
        things_to_text(&things, &source),
        "words with a thing sense (never read as typos)",
    )?;
    // The paper's schema has no kin back-off (clarifind_parse::lexicon::shipped_kin).
    if schema.name() != PAPER_SCHEMA_NAME {
        let readings = derive_kin_and_kinds(&wn, &schema, &senses, &entries)?;
        let kin = &readings.kin;
        let kin_out = a.kin_out.clone().unwrap_or_else(|| kin_path(&a.out));
        std::fs::write(
            &kin_out,
            kin_to_tsv(kin, &a.wordnet_dir.display().to_string()),
        )
        .with_context(|| format!("cannot write {}", kin_out.display()))?;
        let words: std::collections::BTreeSet<&str> =
            kin.iter().map(|e| e.phrase.as_str()).collect();
        println!(
            "{} kin readings of {} words written to {}",
            kin.len(),
            words.len(),
            kin_out.display()
        );
        let accessories = derive_accessories(&wn, &schema, &senses)?;
        write_list(
            "wordnet-accessories.tsv",
            accessories.len(),
            accessories_to_tsv(&accessories, &source),
            "accessory classes (kept where what they serve is)",
        )?;
        let kinds_out = a
            .kinds_out
            .clone()
            .unwrap_or_else(|| sibling_path(&a.out, "kinds"));
        std::fs::write(
            &kinds_out,
            kinds_to_tsv(&readings.kinds, &a.wordnet_dir.display().to_string()),
        )
        .with_context(|| format!("cannot write {}", kinds_out.display()))?;
        let words: std::collections::BTreeSet<&str> =
            readings.kinds.iter().map(|e| e.phrase.as_str()).collect();
        println!(
            "{} kind readings of {} words written to {}",
            readings.kinds.len(),
            words.len(),
            kinds_out.display()
        );
    }
    Ok(())
}

/// "data/lexicon/wordnet.tsv" -> "data/lexicon/wordnet-kin.tsv".
fn kin_path(lexicon: &std::path::Path) -> PathBuf {
    sibling_path(lexicon, "kin")
}

/// "data/lexicon/wordnet.tsv", "kinds" -> "data/lexicon/wordnet-kinds.tsv".
fn sibling_path(lexicon: &std::path::Path, suffix: &str) -> PathBuf {
    let stem = lexicon
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "wordnet".into());
    lexicon.with_file_name(format!("{stem}-{suffix}.tsv"))
}
