//! ConceptNet assertions about where things are (`raw/conceptnet/`): ConceptNet 4
//! (`conceptnet4-en.graph.gz`, lemmatised concepts, one `start \t end \t {dict}` edge a
//! line) and the ConceptNet 5.6 household excerpt (`conceptnet5-household-edges.tsv`).
//!
//! `A AtLocation B` becomes one class-level instance (class A, room B), (class A,
//! location B) or (class A, reference object B), whichever B is (mapping file, then the
//! schema lexicon); `A LocatedNear B` becomes (class A, reference object B) and the reverse.
//! An assertion says where a kind of thing typically is, not where one object was seen, so
//! its weight is ln(1 + votes) × `per_edge` (votes: ConceptNet 4's score, ConceptNet 5's
//! weight), grouped by class so no class straddles two splits.

use crate::mapping::Mapping;
use crate::names::words;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use clarifind_parse::Parser;
use std::io::{BufRead, Read};
use std::path::Path;

pub const SOURCE: &str = "conceptnet";
/// Where the concepts outside the household excerpt's objects are reported as unmapped
/// objects: the vocabulary reads them more strictly than the excerpt's objects.
pub const CONCEPTS: &str = "conceptnet concepts";

/// One assertion, in plain words.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// For the household excerpt: whether the edge starts at the excerpt's own object
    /// (the first column), the only starts that may become classes.
    pub household: bool,
    pub start: String,
    pub relation: String,
    pub end: String,
    pub votes: f64,
}

/// `start \t end \t {'freq': 5, 'score': 3, 'rel': u'AtLocation'}` (a Python dict literal).
pub fn parse_cn4_line(line: &str) -> Option<Edge> {
    let mut parts = line.split('\t');
    let (start, end, meta) = (parts.next()?, parts.next()?, parts.next()?);
    let field = |key: &str| -> Option<&str> {
        let at = meta.find(&format!("'{key}':"))? + key.len() + 3;
        let rest = meta[at..].trim_start();
        let end = rest.find([',', '}']).unwrap_or(rest.len());
        Some(rest[..end].trim())
    };
    let relation = field("rel")?
        .trim_start_matches('u')
        .trim_matches(|c| c == '\'' || c == '"');
    let votes: f64 = field("score")?.parse().ok()?;
    Some(Edge {
        household: false,
        start: words(start),
        relation: relation.to_string(),
        end: words(end),
        votes,
    })
}

/// Columns: object, relation, start URI, end URI, start language, end language, weight, text.
pub fn parse_cn5_line(line: &str) -> Option<Edge> {
    let f: Vec<&str> = line.split('\t').collect();
    if f.len() < 7 || f[4] != "en" || f[5] != "en" {
        return None;
    }
    let start = words(f[2]);
    Some(Edge {
        household: words(f[0]) == start,
        start,
        relation: f[1].to_string(),
        end: words(f[3]),
        votes: f[6].parse().ok()?,
    })
}

/// What an edge's end names: a room, a location or a reference object. A concept listed
/// under `[places_read_as]` is read as the name it gives first ("desktop": the top of a
/// desk where a stapler is, not the desktop computer of the other sources; "glasses" the
/// drinking glasses wine is in); on a schema without that name it names nothing.
fn place_of(parser: &Parser, mapping: &Mapping, name: &str) -> Option<(&'static str, String)> {
    let name = mapping.get("places_read_as", name).unwrap_or(name);
    for (table, ty) in [
        ("rooms", "room"),
        ("locations", "location"),
        ("references", "reference object"),
    ] {
        if let Some(v) = mapping.get(table, name) {
            return Some((ty, v.to_string()));
        }
    }
    for ty in ["room", "location", "reference object"] {
        if let Some(v) = parser.values_named(name, ty).into_iter().next() {
            return Some((ty, v));
        }
    }
    None
}

struct Reader<'a> {
    parser: &'a Parser,
    mapping: &'a Mapping,
    per_edge: f64,
    out: Vec<RawRecord>,
    unknown_ends: usize,
    /// The household excerpt's objects (its first column): the names that may become
    /// classes, from either file's edges.
    household: std::collections::HashSet<String>,
}

impl Reader<'_> {
    fn add(&mut self, file: &str, edge: &Edge, report: &mut BuildReport) {
        if edge.votes <= 0.0 || edge.start == edge.end {
            return;
        }
        let pairs: Vec<(&str, &str, bool)> = match edge.relation.as_str() {
            "AtLocation" => vec![(&edge.start, &edge.end, false)],
            "LocatedNear" => vec![
                (&edge.start, &edge.end, true),
                (&edge.end, &edge.start, true),
            ],
            _ => return,
        };
        for (a, b, near) in pairs {
            // A concept the mapping file lists under `[not_objects]` is, in ConceptNet's
            // edges, another thing than the schema's class of that name (its "mouse" is
            // the rodent): neither end of such an edge is read.
            if let Some(name) = [a, b]
                .into_iter()
                .find(|n| self.mapping.get("not_objects", n).is_some())
            {
                report.unmapped(SOURCE, "concept in another sense", name);
                continue;
            }
            let place = if near {
                let b = self.mapping.get("places_read_as", b).unwrap_or(b);
                self.parser
                    .values_named(b, "reference object")
                    .into_iter()
                    .next()
                    .map(|v| ("reference object", v))
            } else {
                place_of(self.parser, self.mapping, b)
            };
            let class = crate::class_of(a, self.mapping, self.parser);
            let Some(class) = class else {
                // ConceptNet 4 names every concept, most of them no object (a "computer
                // hacker" is "AtLocation build"): a concept may become a class of the
                // open vocabulary when it is one of the household excerpt's objects, or
                // when an edge puts it in a room or at a location of the schema ("rake
                // AtLocation garage"; the vocabulary then keeps only WordNet objects).
                // ConceptNet 4's edges may place the excerpt's objects too ("comb
                // AtLocation bathroom" is there, not in the excerpt).
                let household =
                    (edge.household && a == edge.start.as_str()) || self.household.contains(a);
                let at_place = !near && matches!(place, Some((ty, _)) if ty != "reference object");
                if household {
                    report.unmapped_object(SOURCE, a, place.is_some());
                } else if at_place {
                    report.unmapped_object(CONCEPTS, a, true);
                }
                continue;
            };
            let Some((ty, value)) = place else {
                self.unknown_ends += 1;
                continue;
            };
            let rel = if near { "LocatedNear" } else { "AtLocation" };
            self.out.push(RawRecord {
                source: SOURCE,
                source_id: format!("{file}/{a}/{rel}/{b}"),
                group: class.clone(),
                features: vec![("class".into(), class), (ty.into(), value)],
                weight: (1.0 + edge.votes).ln() * self.per_edge,
            });
        }
    }
}

/// The whole of a gzipped file (ConceptNet 4's graph), unpacked.
pub(crate) fn read_gz(path: &Path) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut gz = flate2::read::GzDecoder::new(std::io::BufReader::new(file));
    let mut bytes = Vec::new();
    gz.read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes)
}

/// Reads both files of `dir` that exist (at least one must).
pub fn read(
    dir: &Path,
    mapping: &Mapping,
    parser: &Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let cn4 = dir.join("conceptnet4-en.graph.gz");
    let cn5 = dir.join("conceptnet5-household-edges.tsv");
    if !cn4.exists() && !cn5.exists() {
        return Err(format!(
            "{}: neither conceptnet4-en.graph.gz nor conceptnet5-household-edges.tsv",
            dir.display()
        ));
    }
    let mut r = Reader {
        parser,
        mapping,
        per_edge: mapping.number("per_edge", 1.0),
        out: Vec::new(),
        unknown_ends: 0,
        household: Default::default(),
    };
    if cn5.exists() {
        let text = std::fs::read_to_string(&cn5).map_err(|e| format!("{}: {e}", cn5.display()))?;
        let edges: Vec<(&str, Option<Edge>)> =
            text.lines().map(|l| (l, parse_cn5_line(l))).collect();
        // Every object of the excerpt is known before any edge is read: an edge may name
        // one whose own lines come later.
        r.household = edges
            .iter()
            .filter_map(|(_, e)| e.as_ref().filter(|e| e.household))
            .map(|e| e.start.clone())
            .collect();
        let bar = progress.bar(edges.len() as u64, "conceptnet 5 edges");
        for (i, (line, edge)) in edges.iter().enumerate() {
            bar.inc(1);
            match edge {
                Some(e) => r.add("cn5", e, report),
                None if line.split('\t').count() < 7 => {
                    report.skip(format!("{}:{}: not an edge line", cn5.display(), i + 1))
                }
                None => {}
            }
        }
        bar.finish();
    }
    if cn4.exists() {
        let bytes = read_gz(&cn4)?;
        let bar = progress.spinner("conceptnet 4 edges");
        let mut bad = 0usize;
        for line in bytes.lines() {
            bar.inc(1);
            let Ok(line) = line else {
                bad += 1;
                continue;
            };
            // Only the two relations used here; the rest need no parsing.
            if !(line.contains("AtLocation") || line.contains("LocatedNear")) {
                continue;
            }
            match parse_cn4_line(&line) {
                Some(e) => r.add("cn4", &e, report),
                None => bad += 1,
            }
        }
        bar.finish();
        if bad > 0 {
            report.skip(format!("{}: {bad} lines not read as edges", cn4.display()));
        }
    }
    if r.unknown_ends > 0 {
        report.skip(format!(
            "conceptnet: {} AtLocation/LocatedNear edges of known classes point to no room, location or reference object",
            r.unknown_ends
        ));
    }
    Ok(r.out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_line_formats() {
        let e = parse_cn4_line("box kleenex\tdesk\t{'freq': 5, 'score': 3, 'rel': u'AtLocation'}")
            .unwrap();
        assert_eq!(
            e,
            Edge {
                household: false,
                start: "box kleenex".into(),
                relation: "AtLocation".into(),
                end: "desk".into(),
                votes: 3.0
            }
        );
        assert!(parse_cn4_line("no tabs here").is_none());
        let e = parse_cn5_line(
            "air_conditioner\tAtLocation\t/c/en/air_conditioner\t/c/en/house\ten\ten\t2.0\t[[x]]",
        )
        .unwrap();
        assert_eq!(
            (e.start.as_str(), e.end.as_str(), e.votes),
            ("air conditioner", "house", 2.0)
        );
        assert!(parse_cn5_line("a\tAtLocation\t/c/fr/x\t/c/en/y\tfr\ten\t1.0\t").is_none());
    }
}
