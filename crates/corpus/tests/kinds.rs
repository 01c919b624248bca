//! The ConceptNet kinds and purposes the parser ships with, rebuilt from the real files when
//! `../shared/data/raw` is present.

use clarifind_core::Schema;
use clarifind_corpus::kinds::{
    kinds_of_edges, kinds_to_tsv, purposes_of_edges, purposes_to_tsv, read_isa_edges,
    read_usedfor_edges,
};
use clarifind_corpus::mapping::Mapping;
use clarifind_parse::{LexiconSources, Parser};
use std::path::PathBuf;

#[test]
fn shipped_conceptnet_kinds_are_what_the_excerpt_gives() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/raw/conceptnet");
    if !dir.exists() {
        eprintln!("skipping: {} not present", dir.display());
        return;
    }
    let schema = Schema::default_schema();
    let parser = Parser::with_sources(&schema, LexiconSources::SCHEMA);
    let mapping = Mapping::load(None, "conceptnet", &schema).unwrap();
    let edges = read_isa_edges(&dir).unwrap();
    assert_eq!(edges.len(), 23218);
    let members = kinds_of_edges(&edges, &mapping, &parser);
    let kinds: std::collections::BTreeSet<&str> = members.iter().map(|m| m.kind.as_str()).collect();
    assert_eq!((kinds.len(), members.len()), (337, 1257));
    let of = |kind: &str| -> Vec<&str> {
        members
            .iter()
            .filter(|m| m.kind == kind)
            .map(|m| m.class.as_str())
            .collect()
    };
    assert_eq!(
        of("toiletry"),
        ["deodorant", "shampoo", "soap", "toilet paper", "toothbrush"]
    );
    // Kinds the schema names as classes are read as those classes, never as kinds.
    assert!(of("furniture").is_empty());
    assert_eq!(
        kinds_to_tsv(&members, "raw/conceptnet/conceptnet5-household-edges.tsv"),
        clarifind_parse::lexicon::SHIPPED_CONCEPTNET_KINDS,
        "data/lexicon/conceptnet-kinds.tsv is stale: run `clarifind lexicon conceptnet`"
    );
    // What things are used for, from the UsedFor edges of both files.
    let used_for = read_usedfor_edges(&dir).unwrap();
    assert_eq!(used_for.len(), 56681);
    let things = purposes_of_edges(&used_for, &mapping, &parser);
    let purposes: std::collections::BTreeSet<&str> =
        things.iter().map(|m| m.kind.as_str()).collect();
    assert_eq!((purposes.len(), things.len()), (455, 1787));
    assert!(things
        .iter()
        .any(|m| m.kind == "write" && m.class == "pencil"));
    assert_eq!(
        purposes_to_tsv(
            &things,
            "raw/conceptnet (conceptnet4-en.graph.gz, conceptnet5-household-edges.tsv)"
        ),
        clarifind_parse::lexicon::SHIPPED_CONCEPTNET_PURPOSES,
        "data/lexicon/conceptnet-purposes.tsv is stale: run `clarifind lexicon conceptnet`"
    );
}
