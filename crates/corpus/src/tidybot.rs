//! TidyBot scenarios (`raw/tidybot/scenarios.yml`): (room, object, receptacle)
//! placements written by people. Object strings ("black shirt") go through the
//! description parser for class, colour and material; receptacles through the mapping
//! file, then the schema lexicon.

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use clarifind_parse::Parser;
use serde::Deserialize;
use std::path::Path;

pub const SOURCE: &str = "tidybot";

#[derive(Debug, Deserialize)]
struct Scenario {
    room: String,
    #[serde(default)]
    seen_placements: Vec<(String, String)>,
    #[serde(default)]
    unseen_placements: Vec<(String, String)>,
}

fn receptacle(parser: &Parser, mapping: &Mapping, recep: &str) -> (Option<String>, Option<String>) {
    let key = recep.trim().to_lowercase();
    let mut loc = mapping.get("locations", &key).map(str::to_string);
    let mut reference = mapping.get("references", &key).map(str::to_string);
    if loc.is_none() && reference.is_none() {
        loc = parser.values_named(&key, "location").into_iter().next();
        reference = parser
            .values_named(&key, "reference object")
            .into_iter()
            .next();
    }
    (loc, reference)
}

/// The features of a placed object's name, as the parser reads it, less any typo's
/// correction: a curated list is spelled as meant, so a word one edit from a schema word
/// is another word ("box cutter" is no butter, "coaster" no toaster, "waffle maker" no
/// marker). A name left with no class is reported unmapped, for the open vocabulary to
/// read through WordNet (crates/corpus/src/vocabulary.rs).
///
/// A name whose first words say what kind of thing it is ("remote control car", "lego
/// car": a toy; [`crate::vocabulary::kind_marked`]) is that kind, and unmapped where the
/// schema lacks it (the paper's, whose remote the parser would read). `name` is `obj` as
/// plain words ([`crate::names::words`]).
fn object_features(
    parser: &Parser,
    vocabulary: &Mapping,
    obj: &str,
    name: &str,
    keep: &[&str],
) -> Vec<(String, String)> {
    let schema = parser.schema();
    let kind = crate::vocabulary::kind_marked(vocabulary, name);
    let mut f: Vec<(String, String)> = parser
        .parse_lenient(obj)
        .features
        .iter()
        .filter(|x| !x.corrected && keep.contains(&schema.type_name(x.feature.type_id)))
        .filter(|x| kind.is_none() || schema.type_name(x.feature.type_id) != "class")
        .map(|x| {
            (
                schema.type_name(x.feature.type_id).to_string(),
                schema.value_name(x.feature).to_string(),
            )
        })
        .collect();
    let known = |class: &str| {
        schema
            .type_id("class")
            .is_some_and(|t| schema.value_id(t, class).is_some())
    };
    if let Some(class) = kind.filter(|c| known(c)) {
        f.insert(0, ("class".into(), class.to_string()));
    }
    f
}

pub fn read(
    path: &Path,
    parser: &Parser,
    mapping: &Mapping,
    vocabulary: &Mapping,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let scenarios: Vec<Scenario> = serde_yaml::from_str(&text).map_err(|e| {
        let at = e
            .location()
            .map(|l| format!(":{}:{}", l.line(), l.column()))
            .unwrap_or_default();
        format!("{}{at}: {e}", path.display())
    })?;
    let keep = ["class", "colour", "material", "fullness", "cleanliness"];
    let bar = progress.bar(scenarios.len() as u64, "tidybot scenarios");
    let mut out = Vec::new();
    for (si, s) in scenarios.iter().enumerate() {
        bar.inc(1);
        let room = mapping.get("rooms", &s.room);
        if room.is_none() {
            report.unmapped(SOURCE, "room", &s.room);
        }
        for (pi, (obj, recep)) in s
            .seen_placements
            .iter()
            .chain(&s.unseen_placements)
            .enumerate()
        {
            let name = crate::names::words(obj);
            let mut f = object_features(parser, vocabulary, obj, &name, &keep);
            if !f.iter().any(|(t, _)| t == "class") {
                report.unmapped_object(SOURCE, &name, room.is_some());
                continue;
            }
            if let Some(r) = room {
                f.push(("room".into(), r.into()));
            }
            let (loc, reference) = receptacle(parser, mapping, recep);
            if loc.is_none() && reference.is_none() {
                report.unmapped(SOURCE, "receptacle", recep);
            }
            if let Some(l) = loc {
                f.push(("location".into(), l));
            }
            if let Some(r) = reference {
                f.push(("reference object".into(), r));
            }
            if f.len() < 2 {
                continue;
            }
            out.push(RawRecord {
                source: SOURCE,
                source_id: format!("scenario{si}/{pi}/{obj}"),
                group: format!("scenario{si}"),
                features: f,
                weight: 1.0,
            });
        }
    }
    bar.finish();
    Ok(out)
}
