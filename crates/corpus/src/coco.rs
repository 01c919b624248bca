//! COCO image-level co-occurrence (`raw/coco/coco-cooccurrence.json`): which of the 80 COCO
//! classes appear in the same photo. For every class i and every other class j that is a
//! reference object (or, through the mapping, a location such as "dining table"),
//! P(j | i) = images_with_both[i][j] / images_with_class[i] becomes one class-level
//! (class i, reference object j) instance with weight P(j | i) × `per_class`, when
//! P(j | i) ≥ `min_probability`. No rooms: photos are not labelled with one.

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use clarifind_parse::Parser;
use serde::Deserialize;
use std::path::Path;

pub const SOURCE: &str = "coco";

#[derive(Debug, Deserialize)]
struct File {
    classes: Vec<String>,
    images_with_class: Vec<f64>,
    images_with_both: Vec<Vec<f64>>,
}

pub fn read(
    path: &Path,
    mapping: &Mapping,
    parser: &Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let f: File = serde_json::from_str(&text)
        .map_err(|e| format!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?;
    let n = f.classes.len();
    if f.images_with_class.len() != n
        || f.images_with_both.len() != n
        || f.images_with_both.iter().any(|r| r.len() != n)
    {
        return Err(format!(
            "{}: {n} classes but counts of another shape",
            path.display()
        ));
    }
    let per_class = mapping.number("per_class", 1.0);
    let min_p = mapping.number("min_probability", 0.05);
    let near: Vec<Option<(&str, String)>> = f
        .classes
        .iter()
        .map(|c| {
            if let Some(l) = mapping.get("locations", c) {
                return Some(("location", l.to_string()));
            }
            mapping
                .get("references", c)
                .map(str::to_string)
                .or_else(|| {
                    parser
                        .values_named(c, "reference object")
                        .into_iter()
                        .next()
                })
                .map(|r| ("reference object", r))
        })
        .collect();
    let bar = progress.bar(n as u64, "coco classes");
    let mut out = Vec::new();
    for i in 0..n {
        bar.inc(1);
        let name = &f.classes[i];
        let Some(class) = crate::class_of(name, mapping, parser) else {
            report.unmapped(SOURCE, "class", name);
            continue;
        };
        let total = f.images_with_class[i];
        if total <= 0.0 {
            continue;
        }
        for j in (0..n).filter(|&j| j != i) {
            let Some((ty, value)) = &near[j] else {
                continue;
            };
            let p = f.images_with_both[i][j] / total;
            // (NaN compares false: a class seen in no image gives no pair either.)
            if p.is_nan() || p < min_p || (*ty == "reference object" && *value == class) {
                continue;
            }
            out.push(RawRecord {
                source: SOURCE,
                source_id: format!("{name}/{}", f.classes[j]),
                group: class.clone(),
                features: vec![
                    ("class".into(), class.clone()),
                    ((*ty).into(), value.clone()),
                ],
                weight: p * per_class,
            });
        }
    }
    bar.finish();
    Ok(out)
}
