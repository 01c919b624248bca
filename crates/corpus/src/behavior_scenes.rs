//! BEHAVIOR-1K's designed scenes (`raw/behavior/bddl-3.6.0/bddl/generated_data/`):
//! `combined_room_object_list.json` lists, for each of 51 scenes built by people (houses,
//! offices, restaurants, ...), every room instance (`kitchen_0`, `private_office_2`) with
//! the object models placed in it (`swivel_chair-xyzabc: 2`); `category_mapping.csv` gives
//! each object category its WordNet synset.
//!
//! Unlike the task set-ups (`behavior.rs`), which place a handful of objects per task and
//! lean to kitchens, these are whole furnished rooms: what a house's office or bathroom
//! holds. One instance per (scene, room instance, class) present there: the class from the
//! category's synset (read like the task set-ups' names), the room from the room type
//! (mapping file). Presence, not the model count, sets the weight: a designer who puts 40
//! apples in one fruit bowl says no more about where apples are than one who puts one. Room
//! types outside the schema (corridor, storage room, grocery store, ...) are counted in the
//! coverage report and skipped.

use crate::mapping::Mapping;
use crate::names::words;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use clarifind_parse::Parser;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

pub const SOURCE: &str = "behavior_scenes";

/// The room list's file name under `generated_data/`.
pub const ROOMS_FILE: &str = "combined_room_object_list.json";
/// The category -> synset table beside it.
pub const CATEGORIES_FILE: &str = "category_mapping.csv";

#[derive(Debug, Deserialize)]
struct RoomList {
    /// scene -> room instance -> object model (`category-modelid`) -> count.
    scenes: BTreeMap<String, BTreeMap<String, BTreeMap<String, f64>>>,
}

#[derive(Debug, Deserialize)]
struct CategoryRow {
    category: String,
    synset: String,
}

/// `kitchen_0` -> `kitchen`; a name with no instance number is its own type.
fn room_type(instance: &str) -> &str {
    match instance.rsplit_once('_') {
        Some((t, n)) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => t,
        _ => instance,
    }
}

/// `swivel_chair-qwerty` -> `swivel_chair`.
fn category_of(model: &str) -> &str {
    model.rsplit_once('-').map(|(c, _)| c).unwrap_or(model)
}

/// Reads the room lists under `dir` (the `bddl` package folder or its `generated_data/`).
pub fn read(
    dir: &Path,
    mapping: &Mapping,
    parser: &Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let data = if dir.join("generated_data").is_dir() {
        dir.join("generated_data")
    } else {
        dir.to_path_buf()
    };
    let rooms_path = data.join(ROOMS_FILE);
    let text = std::fs::read_to_string(&rooms_path)
        .map_err(|e| format!("{}: {e}", rooms_path.display()))?;
    let list: RoomList = serde_json::from_str(&text)
        .map_err(|e| format!("{}:{}:{}: {e}", rooms_path.display(), e.line(), e.column()))?;
    let cat_path = data.join(CATEGORIES_FILE);
    let mut synset_of: HashMap<String, String> = HashMap::new();
    let mut rdr =
        csv::Reader::from_path(&cat_path).map_err(|e| format!("{}: {e}", cat_path.display()))?;
    for row in rdr.deserialize::<CategoryRow>() {
        let row = row.map_err(|e| format!("{}: {e}", cat_path.display()))?;
        synset_of.insert(row.category, row.synset);
    }
    let skip: Vec<&str> = mapping.keys("not_objects").collect();
    let bar = progress.bar(list.scenes.len() as u64, "behavior scenes");
    let mut out = Vec::new();
    let mut names: HashMap<String, Option<String>> = HashMap::new();
    for (scene, rooms) in &list.scenes {
        bar.inc(1);
        for (instance, objects) in rooms {
            let ty = room_type(instance);
            let Some(room) = mapping.get("rooms", ty) else {
                report.unmapped(SOURCE, "room", ty);
                continue;
            };
            let mut present: BTreeSet<String> = BTreeSet::new();
            for (model, count) in objects {
                // (NaN counts as absent too.)
                if count.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                    continue;
                }
                let category = category_of(model);
                // A category the table lacks is read by its own name.
                let name = words(synset_of.get(category).map_or(category, String::as_str));
                if skip.contains(&name.as_str()) {
                    continue;
                }
                let class = names
                    .entry(name.clone())
                    .or_insert_with(|| crate::class_of(&name, mapping, parser))
                    .clone();
                match class {
                    Some(c) => {
                        present.insert(c);
                    }
                    None => report.unmapped_object(SOURCE, &name, true),
                }
            }
            for class in present {
                out.push(RawRecord {
                    source: SOURCE,
                    source_id: format!("{scene}/{instance}/{class}"),
                    // By object, like the other class-level sources: a held-out class is
                    // held out of every scene.
                    group: class.clone(),
                    features: vec![("class".into(), class), ("room".into(), room.into())],
                    weight: 1.0,
                });
            }
        }
    }
    bar.finish();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_and_category_names() {
        assert_eq!(room_type("private_office_12"), "private_office");
        assert_eq!(room_type("kitchen"), "kitchen");
        assert_eq!(room_type("childs_room_0"), "childs_room");
        assert_eq!(category_of("swivel_chair-qwerty"), "swivel_chair");
        assert_eq!(category_of("toilet"), "toilet");
    }
}
