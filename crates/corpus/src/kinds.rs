//! Kinds of things from ConceptNet's IsA edges (`raw/conceptnet/`, the 5.6 household
//! excerpt), and what things are used for from its UsedFor edges ([`purposes_of_edges`]): "toothbrush IsA
//! toiletry", "soap IsA toiletry", ... make "toiletry" a kind whose members are those
//! classes. The parser reads a description that names such a kind and no class ("the
//! toiletries") as any of its members (`data/lexicon/conceptnet-kinds.tsv`,
//! [`clarifind_parse::ANY_OF_KIND`]).
//!
//! A kind is kept when it has from [`MIN_KIND_CLASSES`] to [`MAX_KIND_CLASSES`] member
//! classes: one member names no kind (it is a synonym, or a single say-so), and above the
//! maximum the kind (ConceptNet's "object", "tool", "container") says no one kind of
//! thing to look for, as WordNet's artifact does not (the parser's `KIND_MAX`). A kind
//! the schema lexicon already reads as a class is left out: the parser reads it as that
//! class first.

use crate::conceptnet::{parse_cn5_line, Edge};
use crate::mapping::Mapping;
use clarifind_parse::text::canon;
use clarifind_parse::Parser;
use std::collections::BTreeMap;
use std::path::Path;

pub const MIN_KIND_CLASSES: usize = 2;
pub const MAX_KIND_CLASSES: usize = 25;

/// One member of a kind: the kind's name (its words folded as the parser folds them),
/// a class, and the ConceptNet votes summed over the edges that say so.
#[derive(Debug, Clone, PartialEq)]
pub struct KindMember {
    pub kind: String,
    pub class: String,
    pub votes: f64,
}

/// The kind's name as the parser looks it up: each word folded (plurals to singulars),
/// an article before it dropped (ConceptNet 4's "a way").
pub fn kind_key(name: &str) -> String {
    let mut words: Vec<&str> = name.split_whitespace().collect();
    if words.len() > 1 && matches!(words[0], "a" | "an" | "the") {
        words.remove(0);
    }
    words.into_iter().map(canon).collect::<Vec<_>>().join(" ")
}

/// Folds IsA edges into kinds. `mapping` is ConceptNet's mapping file (its `[classes]`
/// and `[not_objects]` tables), `parser` the schema-lexicon parser the corpus readers use.
pub fn kinds_of_edges<'a>(
    edges: impl IntoIterator<Item = &'a Edge>,
    mapping: &Mapping,
    parser: &Parser,
) -> Vec<KindMember> {
    let mut kinds: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    for e in edges {
        if e.relation != "IsA" || e.votes <= 0.0 || e.start == e.end {
            continue;
        }
        // ConceptNet's "mouse" is the rodent: an edge of a concept in another sense says
        // nothing of the schema's class of that name.
        if [&e.start, &e.end]
            .iter()
            .any(|n| mapping.get("not_objects", n).is_some())
        {
            continue;
        }
        let Some(class) = crate::class_of(&e.start, mapping, parser) else {
            continue;
        };
        let kind = kind_key(&e.end);
        if kind.is_empty() || !parser.values_named(&e.end, "class").is_empty() {
            continue;
        }
        *kinds.entry(kind).or_default().entry(class).or_default() += e.votes;
    }
    within_bounds(kinds)
}

/// The members of each kind with [`MIN_KIND_CLASSES`] to [`MAX_KIND_CLASSES`] classes, in
/// order of kind, then class.
fn within_bounds(kinds: BTreeMap<String, BTreeMap<String, f64>>) -> Vec<KindMember> {
    kinds
        .into_iter()
        .filter(|(_, members)| (MIN_KIND_CLASSES..=MAX_KIND_CLASSES).contains(&members.len()))
        .flat_map(|(kind, members)| {
            members.into_iter().map(move |(class, votes)| KindMember {
                kind: kind.clone(),
                class,
                votes,
            })
        })
        .collect()
}

/// The ConceptNet file kinds are read from: the 5.6 household excerpt.
pub const KINDS_FILE: &str = "conceptnet5-household-edges.tsv";

/// Reads the IsA edges of the ConceptNet 5.6 household excerpt in `dir`. ConceptNet 4 is
/// not read for kinds: its concepts are lemmatised, so "portrait IsA painting" reads as
/// "portrait IsA paint" and the paint would be a portrait, and its one-vote edges carry
/// typos ("milk IsA diary"). The excerpt's IsA edges are mostly WordNet's own "is a type
/// of", about household objects.
pub fn read_isa_edges(dir: &Path) -> Result<Vec<Edge>, String> {
    let cn5 = dir.join(KINDS_FILE);
    let text = std::fs::read_to_string(&cn5).map_err(|e| format!("{}: {e}", cn5.display()))?;
    Ok(text
        .lines()
        .filter_map(parse_cn5_line)
        .filter(|e| e.relation == "IsA")
        .collect())
}

/// Folds UsedFor edges into purposes: "pen UsedFor write", "pencil UsedFor write", ... make
/// "write" a purpose whose things are those classes, for the parser's reading of a thing
/// named only by what it is for ("the writing supplies"). Only one-word purposes are kept
/// (the parser looks up one modifier), each with [`MIN_KIND_CLASSES`] to
/// [`MAX_KIND_CLASSES`] classes, as for kinds.
pub fn purposes_of_edges<'a>(
    edges: impl IntoIterator<Item = &'a Edge>,
    mapping: &Mapping,
    parser: &Parser,
) -> Vec<KindMember> {
    let mut purposes: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    for e in edges {
        if e.relation != "UsedFor" || e.votes <= 0.0 || e.start == e.end {
            continue;
        }
        if mapping.get("not_objects", &e.start).is_some() {
            continue;
        }
        let purpose = kind_key(&e.end);
        if purpose.is_empty() || purpose.contains(' ') {
            continue;
        }
        let Some(class) = crate::class_of(&e.start, mapping, parser) else {
            continue;
        };
        *purposes
            .entry(purpose)
            .or_default()
            .entry(class)
            .or_default() += e.votes;
    }
    within_bounds(purposes)
}

/// Reads the UsedFor edges of both ConceptNet files in `dir` (at least one must exist).
/// ConceptNet 4's lemmatised concepts suit purposes, which are mostly verbs: "writing" and
/// "write" are one purpose there ("pen UsedFor write").
pub fn read_usedfor_edges(dir: &Path) -> Result<Vec<Edge>, String> {
    let cn4 = dir.join("conceptnet4-en.graph.gz");
    let cn5 = dir.join(KINDS_FILE);
    if !cn4.exists() && !cn5.exists() {
        return Err(format!(
            "{}: neither conceptnet4-en.graph.gz nor {KINDS_FILE}",
            dir.display()
        ));
    }
    let mut edges = Vec::new();
    if cn5.exists() {
        let text = std::fs::read_to_string(&cn5).map_err(|e| format!("{}: {e}", cn5.display()))?;
        edges.extend(
            text.lines()
                .filter_map(parse_cn5_line)
                .filter(|e| e.relation == "UsedFor"),
        );
    }
    if cn4.exists() {
        use std::io::BufRead;
        let bytes = crate::conceptnet::read_gz(&cn4)?;
        edges.extend(
            bytes
                .lines()
                .map_while(Result::ok)
                .filter(|l| l.contains("'UsedFor'"))
                .filter_map(|l| crate::conceptnet::parse_cn4_line(&l)),
        );
    }
    Ok(edges)
}

/// The purposes file: `purpose \t class \t votes`, a header saying where it came from.
pub fn purposes_to_tsv(members: &[KindMember], source: &str) -> String {
    members_to_tsv(
        members,
        "# What things ConceptNet says are used for (\"pen UsedFor write\"): the parser reads a\n\
         # thing named only by what it is for (\"the writing supplies\") as any of its classes.",
        "one-word purposes",
        source,
        "purpose",
    )
}

/// The kinds file: `kind \t class \t votes`, a header saying where it came from.
pub fn kinds_to_tsv(members: &[KindMember], source: &str) -> String {
    members_to_tsv(
        members,
        "# Kinds of things ConceptNet names members of (\"soap IsA toiletry\"): the parser reads a\n\
         # description that names one of these and no class as any of its classes.",
        "kinds",
        source,
        "kind",
    )
}

/// `what \t class \t votes` lines under a header: what the file is, its counts, its source.
fn members_to_tsv(
    members: &[KindMember],
    about: &str,
    counted: &str,
    source: &str,
    column: &str,
) -> String {
    let groups: std::collections::BTreeSet<&str> =
        members.iter().map(|m| m.kind.as_str()).collect();
    let mut out = format!(
        "{about}\n\
         # {} {counted} of {MIN_KIND_CLASSES} to {MAX_KIND_CLASSES} classes, {} lines.\n\
         # Generated by `clarifind lexicon conceptnet` from {source}; do not edit by hand.\n\
         # {column}\tclass\tvotes\n",
        groups.len(),
        members.len()
    );
    for m in members {
        out.push_str(&format!("{}\t{}\t{}\n", m.kind, m.class, m.votes));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarifind_core::Schema;

    fn edge(start: &str, relation: &str, end: &str, votes: f64) -> Edge {
        Edge {
            household: true,
            start: start.into(),
            relation: relation.into(),
            end: end.into(),
            votes,
        }
    }

    #[test]
    fn isa_edges_make_kinds_of_two_or_more_classes() {
        let schema = Schema::default_schema();
        let parser = Parser::with_sources(&schema, clarifind_parse::LexiconSources::SCHEMA);
        let mapping = Mapping::load(None, "conceptnet", &schema).expect("shipped mapping");
        let edges = [
            edge("toothbrush", "IsA", "the toiletries", 2.0),
            edge("soap", "IsA", "toiletry", 1.0),
            edge("soap", "IsA", "toiletry", 1.0),
            edge("shampoo", "AtLocation", "toiletry", 1.0),
            edge("blorft", "IsA", "toiletry", 1.0),
            // One class: no kind.
            edge("fork", "IsA", "zorbware", 1.0),
            // The kind is a class of the schema already.
            edge("fork", "IsA", "cutlery", 1.0),
            edge("knife", "IsA", "cutlery", 1.0),
            edge("spoon", "IsA", "cutlery", 0.0),
        ];
        let kinds = kinds_of_edges(&edges, &mapping, &parser);
        let got: Vec<(&str, &str, f64)> = kinds
            .iter()
            .map(|m| (m.kind.as_str(), m.class.as_str(), m.votes))
            .collect();
        assert_eq!(
            got,
            vec![("toiletry", "soap", 2.0), ("toiletry", "toothbrush", 2.0)]
        );
        // UsedFor edges make one-word purposes the same way.
        let used = [
            edge("pen", "UsedFor", "write", 1.0),
            edge("pencil", "UsedFor", "write", 2.0),
            edge("pencil", "UsedFor", "write letter", 1.0),
            edge("pen", "IsA", "write", 1.0),
        ];
        let purposes = purposes_of_edges(&used, &mapping, &parser);
        let got: Vec<(&str, &str, f64)> = purposes
            .iter()
            .map(|m| (m.kind.as_str(), m.class.as_str(), m.votes))
            .collect();
        assert_eq!(got, vec![("write", "pen", 1.0), ("write", "pencil", 2.0)]);
        assert!(purposes_to_tsv(&purposes, "test").contains("# 1 one-word purposes of 2 to 25"));
        let tsv = kinds_to_tsv(&kinds, "test");
        assert!(tsv.contains("# 1 kinds of 2 to 25 classes, 2 lines."));
        assert!(tsv.ends_with("toiletry\ttoothbrush\t2\n"));
    }
}
