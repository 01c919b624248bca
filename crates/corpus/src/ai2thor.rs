//! AI2-THOR scene metadata (`raw/ai2thor/ai2thor-object-metadata.json`).
//!
//! One instance per object of a schema class in the 120 room-labelled scenes:
//! - room: the scene group (kitchens, living_rooms, bedrooms, bathrooms);
//! - location: the first parent receptacle whose type maps to a location; furniture with
//!   no parent receptacle whose bounding box starts within [`FLOOR_TOLERANCE`] of the
//!   scene's lowest bounding box is on the floor;
//! - reference objects: objects of reference classes whose axis-aligned bounding box lies
//!   within [`REFERENCE_RADIUS`] of the object's position (distance to the box, so a large
//!   bed counts when the object lies on its edge), the [`MAX_REFERENCES`] nearest distinct
//!   values; parent receptacles of a reference class are at distance 0;
//! - material: every mapped salient material;
//! - fullness / cleanliness: only for objects that can hold liquid / get dirty, as recorded.
//!
//! RoboTHOR apartments carry no room labels; guessing rooms from their contents would put
//! our own assumptions into the data, so they are not used.

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;

pub const SOURCE: &str = "ai2thor";
pub const REFERENCE_RADIUS: f64 = 0.5;
pub const MAX_REFERENCES: usize = 3;
pub const FLOOR_TOLERANCE: f64 = 0.05;

#[derive(Debug, Deserialize, Clone, Copy)]
struct Vec3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Debug, Deserialize)]
struct Aabb {
    center: Vec3,
    size: Vec3,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Object {
    object_type: String,
    object_id: String,
    #[serde(default)]
    parent_receptacles: Option<Vec<String>>,
    #[serde(default)]
    salient_materials: Option<Vec<String>>,
    position: Vec3,
    #[serde(default)]
    axis_aligned_bounding_box: Option<Aabb>,
    #[serde(default)]
    dirtyable: bool,
    #[serde(default)]
    is_dirty: bool,
    #[serde(default)]
    can_fill_with_liquid: bool,
    #[serde(default)]
    is_filled_with_liquid: bool,
}

fn type_of(object_id: &str) -> &str {
    object_id.split('|').next().unwrap_or(object_id)
}

fn distance_to_box(p: Vec3, b: &Aabb) -> f64 {
    let d = |c: f64, s: f64, x: f64| ((x - c).abs() - s / 2.0).max(0.0);
    let dx = d(b.center.x, b.size.x, p.x);
    let dy = d(b.center.y, b.size.y, p.y);
    let dz = d(b.center.z, b.size.z, p.z);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

pub fn read(
    path: &Path,
    mapping: &Mapping,
    parser: &clarifind_parse::Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let groups: HashMap<String, Vec<Vec<Object>>> =
        serde_json::from_reader(std::io::BufReader::new(file))
            .map_err(|e| format!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?;
    let mut names: Vec<&String> = groups.keys().collect();
    names.sort();
    let total: usize = groups
        .iter()
        .filter(|(g, _)| mapping.get("rooms", g).is_some())
        .map(|(_, s)| s.iter().map(Vec::len).sum::<usize>())
        .sum();
    let bar = progress.bar(total as u64, "ai2thor objects");
    let mut out = Vec::new();
    for group in names {
        let scenes = &groups[group];
        let Some(room) = mapping.get("rooms", group) else {
            report.unmapped(SOURCE, "scene group (no room label)", group);
            continue;
        };
        for (si, scene) in scenes.iter().enumerate() {
            let floor = scene
                .iter()
                .filter(|o| o.object_type != "Floor")
                .filter_map(|o| o.axis_aligned_bounding_box.as_ref())
                .map(|b| b.center.y - b.size.y / 2.0)
                .fold(f64::INFINITY, f64::min);
            let types: HashMap<&str, &str> = scene
                .iter()
                .map(|o| (o.object_id.as_str(), o.object_type.as_str()))
                .collect();
            for obj in scene {
                bar.inc(1);
                let Some(class) = crate::class_of(&obj.object_type, mapping, parser) else {
                    report.unmapped_object(SOURCE, &crate::names::words(&obj.object_type), true);
                    continue;
                };
                let mut f = vec![("class", class.to_string()), ("room", room.to_string())];
                let parents = obj.parent_receptacles.clone().unwrap_or_default();
                let mut location = None;
                for p in &parents {
                    let t = types.get(p.as_str()).copied().unwrap_or_else(|| type_of(p));
                    if let Some(l) = mapping.get("locations", t) {
                        location = Some(l.to_string());
                        break;
                    }
                }
                if location.is_none() {
                    if parents.is_empty() {
                        let on_floor = obj.axis_aligned_bounding_box.as_ref().is_some_and(|b| {
                            b.center.y - b.size.y / 2.0 <= floor + FLOOR_TOLERANCE
                        });
                        if on_floor {
                            location = mapping.get("locations", "Floor").map(str::to_string);
                        }
                    } else {
                        for p in &parents {
                            let t = types.get(p.as_str()).copied().unwrap_or_else(|| type_of(p));
                            if mapping.get("references", t).is_none() {
                                report.unmapped(SOURCE, "receptacle", t);
                            }
                        }
                    }
                }
                if let Some(l) = location {
                    f.push(("location", l));
                }
                for m in obj.salient_materials.iter().flatten() {
                    match mapping.get("materials", m) {
                        Some(v) => {
                            if !f.iter().any(|(t, x)| *t == "material" && x == v) {
                                f.push(("material", v.to_string()));
                            }
                        }
                        None => report.unmapped(SOURCE, "material", m),
                    }
                }
                // Nearby reference objects, nearest first.
                let mut near: Vec<(f64, &str)> = scene
                    .iter()
                    // Not the object itself, nor its parts (a Sink's SinkBasin).
                    .filter(|o| !o.object_id.starts_with(obj.object_id.as_str()))
                    .filter_map(|o| {
                        let r = mapping.get("references", &o.object_type)?;
                        let d = if parents.contains(&o.object_id) {
                            0.0
                        } else {
                            distance_to_box(obj.position, o.axis_aligned_bounding_box.as_ref()?)
                        };
                        (d <= REFERENCE_RADIUS).then_some((d, r))
                    })
                    .collect();
                near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(b.1)));
                let mut refs: Vec<&str> = Vec::new();
                for (_, r) in near {
                    if !refs.contains(&r) && refs.len() < MAX_REFERENCES {
                        refs.push(r);
                    }
                }
                for r in refs {
                    f.push(("reference object", r.to_string()));
                }
                if obj.can_fill_with_liquid {
                    let v = if obj.is_filled_with_liquid {
                        "full"
                    } else {
                        "empty"
                    };
                    f.push(("fullness", v.into()));
                }
                if obj.dirtyable {
                    let v = if obj.is_dirty { "dirty" } else { "clean" };
                    f.push(("cleanliness", v.into()));
                }
                out.push(RawRecord {
                    source: SOURCE,
                    source_id: format!("{group}/{si}/{}", obj.object_id),
                    group: format!("{group}/{si}"),
                    features: f.into_iter().map(|(t, v)| (t.to_string(), v)).collect(),
                    weight: 1.0,
                });
            }
        }
    }
    bar.finish();
    Ok(out)
}
