//! ViComTe colour and material counts per class, mined from Visual Genome
//! (`raw/vicomte/color-dist.jsonl`, `material-dist.jsonl`).
//!
//! The counts are class-level: how often annotators named a colour or material for a
//! class, not separate objects, and they carry no room or location. Attaching a sampled
//! colour to another source's instances would invent per-instance colours that nobody
//! observed, so they become class-level instances instead: one (class, colour) instance
//! per colour with weight count / class total * `per_class`, likewise for materials.
//! Several source materials may merge into one schema material (iron, tin -> metal).

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

pub const SOURCE: &str = "vicomte";

/// The column order of the upstream files (see `SOURCES.md`).
pub const COLOURS: [&str; 12] = [
    "black", "blue", "brown", "gray", "green", "orange", "pink", "purple", "red", "silver",
    "white", "yellow",
];
pub const MATERIALS: [&str; 18] = [
    "bronze", "ceramic", "cloth", "concrete", "cotton", "denim", "glass", "gold", "iron", "jade",
    "leather", "metal", "paper", "plastic", "rubber", "stone", "tin", "wood",
];

pub fn read(
    path: &Path,
    attribute: &str,
    mapping: &Mapping,
    parser: &clarifind_parse::Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let (columns, table, type_name): (&[&str], &str, &str) = match attribute {
        "colour" => (&COLOURS, "colours", "colour"),
        _ => (&MATERIALS, "materials", "material"),
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let data: HashMap<String, Vec<f64>> = serde_json::from_str(&text)
        .map_err(|e| format!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?;
    let per_class = mapping.number("per_class", 1.0);
    let min_count = mapping.number("min_count", 5.0);
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    let bar = progress.bar(names.len() as u64, &format!("vicomte {type_name}"));
    // Several source classes may map to one schema class (mug, cup): sum their counts.
    let mut by_class: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for name in names {
        bar.inc(1);
        let counts = &data[name];
        if counts.len() != columns.len() {
            report.skip(format!(
                "{}: class '{name}' has {} counts, expected {}",
                path.display(),
                counts.len(),
                columns.len()
            ));
            continue;
        }
        let Some(class) = crate::class_of(name, mapping, parser) else {
            report.unmapped(SOURCE, "class", name);
            continue;
        };
        let acc = by_class
            .entry(class)
            .or_insert_with(|| vec![0.0; columns.len()]);
        for (a, c) in acc.iter_mut().zip(counts) {
            *a += c.max(0.0);
        }
    }
    bar.finish();
    for c in columns {
        if mapping.get(table, c).is_none() {
            report.unmapped(SOURCE, type_name, c);
        }
    }
    let mut out = Vec::new();
    for (class, counts) in by_class {
        let mut merged: BTreeMap<&str, f64> = BTreeMap::new();
        for (c, &n) in columns.iter().zip(&counts) {
            if let Some(v) = mapping.get(table, c) {
                *merged.entry(v).or_default() += n;
            }
        }
        let total: f64 = merged.values().sum();
        if total < min_count {
            continue;
        }
        for (v, n) in merged {
            if n <= 0.0 {
                continue;
            }
            out.push(RawRecord {
                source: SOURCE,
                source_id: format!("{type_name}/{class}/{v}"),
                group: class.clone(),
                features: vec![
                    ("class".into(), class.clone()),
                    (type_name.into(), v.into()),
                ],
                weight: n / total * per_class,
            });
        }
    }
    Ok(out)
}
