//! `clarifind lexicon wordnet`: regenerate the WordNet-derived lexicon.

use anyhow::{Context, Result};
use clarifind_core::Schema;
use clarifind_parse::wordnet::{derive_lexicon, to_tsv, SenseOverrides, WordNet};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, clap::Subcommand)]
pub enum LexiconCommand {
    /// Map WordNet nouns onto schema values (synonyms and hyponyms) and write the TSV the
    /// parser ships with.
    Wordnet(WordNetArgs),
}

#[derive(Debug, clap::Args)]
pub struct WordNetArgs {
    /// Folder with WordNet 3.0's index.noun and data.noun (Debian: wordnet-base).
    #[arg(long, default_value = "/usr/share/wordnet")]
    pub wordnet_dir: PathBuf,
    #[arg(long, default_value = "data/lexicon/wordnet.tsv")]
    pub out: PathBuf,
    /// Schema to derive for (default: the shipped open schema; the paper's closed one,
    /// data/schema-paper.toml, has its own lexicon, data/lexicon/wordnet-paper.tsv).
    #[arg(long)]
    pub schema: Option<PathBuf>,
}

pub fn run(cmd: LexiconCommand) -> Result<()> {
    let LexiconCommand::Wordnet(a) = cmd;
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
    Ok(())
}
