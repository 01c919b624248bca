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

pub fn read(
    path: &Path,
    parser: &Parser,
    mapping: &Mapping,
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
    let schema = parser.schema();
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
            let parsed = parser.parse_lenient(obj);
            let mut f: Vec<(String, String)> = parsed
                .features
                .iter()
                .filter(|x| keep.contains(&schema.type_name(x.feature.type_id)))
                .map(|x| {
                    (
                        schema.type_name(x.feature.type_id).to_string(),
                        schema.value_name(x.feature).to_string(),
                    )
                })
                .collect();
            if !f.iter().any(|(t, _)| t == "class") {
                report.unmapped_object(SOURCE, &crate::names::words(obj), room.is_some());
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
