//! Visual Genome in its official format (`objects.json`, `attributes.json`,
//! `relationships.json`), for users who have it: the paper's own source.
//!
//! Each object whose name is a schema class becomes an instance with
//! - its colour, material, fullness and cleanliness attributes (schema lexicon);
//! - a location from a "place" relationship ("fork ON counter") to a location name;
//! - reference objects from "near" relationships, and from place relationships to a
//!   reference-class object that is not a location ("laptop ON bed");
//! - a room only when the image names exactly one room, by a room word or a room cue
//!   of the mapping file (a bathtub means bathroom); otherwise no room.
//!
//! Instances with nothing besides the class are dropped. Splits are by image.

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use clarifind_parse::Parser;
use serde::Deserialize;
use std::collections::{BTreeSet, HashMap};
use std::path::Path;

pub const SOURCE: &str = "visual_genome";

#[derive(Debug, Deserialize)]
struct ObjRef {
    object_id: u64,
    #[serde(default)]
    names: Vec<String>,
    #[serde(default)]
    name: Option<String>,
}

impl ObjRef {
    fn all_names(&self) -> Vec<String> {
        let mut v = self.names.clone();
        if let Some(n) = &self.name {
            v.push(n.clone());
        }
        v
    }
}

#[derive(Debug, Deserialize)]
struct ImageObjects {
    image_id: u64,
    #[serde(default)]
    objects: Vec<ObjRef>,
}

#[derive(Debug, Deserialize)]
struct AttrObject {
    object_id: u64,
    #[serde(default)]
    attributes: Vec<String>,
}

#[derive(Debug, Deserialize)]
struct ImageAttributes {
    image_id: u64,
    #[serde(default)]
    attributes: Vec<AttrObject>,
}

#[derive(Debug, Deserialize)]
struct Relationship {
    predicate: String,
    subject: ObjRef,
    object: ObjRef,
}

#[derive(Debug, Deserialize)]
struct ImageRelationships {
    image_id: u64,
    #[serde(default)]
    relationships: Vec<Relationship>,
}

fn load<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_reader(std::io::BufReader::new(file))
        .map_err(|e| format!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))
}

struct Lex<'a> {
    parser: &'a Parser,
    mapping: &'a Mapping,
}

impl Lex<'_> {
    /// Schema values of `type_name` that a name can mean.
    fn values(&self, name: &str, type_name: &str) -> Vec<String> {
        let key = name.trim().to_lowercase();
        let table = match type_name {
            "class" => "classes",
            "location" => "locations",
            "reference object" => "references",
            "room" => "rooms",
            _ => "",
        };
        if let Some(v) = self.mapping.get(table, &key) {
            return vec![v.to_string()];
        }
        self.parser.values_named(&key, type_name)
    }
}

pub fn read(
    dir: &Path,
    parser: &Parser,
    mapping: &Mapping,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let objects: Vec<ImageObjects> = load(&dir.join("objects.json"))?;
    let attributes: Vec<ImageAttributes> = match load(&dir.join("attributes.json")) {
        Ok(a) => a,
        Err(e) => {
            report.skip(format!("{e} (attributes not used)"));
            Vec::new()
        }
    };
    let relationships: Vec<ImageRelationships> = match load(&dir.join("relationships.json")) {
        Ok(r) => r,
        Err(e) => {
            report.skip(format!("{e} (relationships not used)"));
            Vec::new()
        }
    };
    let attrs: HashMap<(u64, u64), &Vec<String>> = attributes
        .iter()
        .flat_map(|im| {
            im.attributes
                .iter()
                .map(move |a| ((im.image_id, a.object_id), &a.attributes))
        })
        .collect();
    let rels: HashMap<u64, &Vec<Relationship>> = relationships
        .iter()
        .map(|r| (r.image_id, &r.relationships))
        .collect();
    let lex = Lex { parser, mapping };
    let bar = progress.bar(objects.len() as u64, "visual genome images");
    let mut out = Vec::new();
    for image in &objects {
        bar.inc(1);
        let mut rooms: BTreeSet<String> = BTreeSet::new();
        for o in &image.objects {
            for n in o.all_names() {
                rooms.extend(lex.values(&n, "room"));
                if let Some(r) = mapping.get("room_cues", &n.trim().to_lowercase()) {
                    rooms.insert(r.to_string());
                }
            }
        }
        let room = if rooms.len() == 1 {
            rooms.into_iter().next()
        } else {
            None
        };
        let image_rels: &[Relationship] = rels
            .get(&image.image_id)
            .map(|r| r.as_slice())
            .unwrap_or(&[]);
        for o in &image.objects {
            let names = o.all_names();
            let Some(class) = names
                .iter()
                .find_map(|n| lex.values(n, "class").into_iter().next())
            else {
                continue;
            };
            let mut f: Vec<(String, String)> = vec![("class".into(), class)];
            let mut add = |t: &str, v: String| {
                if !f.iter().any(|(a, b)| a == t && *b == v) {
                    f.push((t.to_string(), v));
                }
            };
            for a in attrs
                .get(&(image.image_id, o.object_id))
                .map(|v| v.as_slice())
                .unwrap_or(&[])
            {
                for t in ["colour", "material", "fullness", "cleanliness"] {
                    for v in lex.values(a, t) {
                        add(t, v);
                    }
                }
            }
            let mut location = None;
            for r in image_rels
                .iter()
                .filter(|r| r.subject.object_id == o.object_id)
            {
                let predicate = r.predicate.trim().to_lowercase();
                let kind = mapping.get("predicates", &predicate);
                if kind.is_none() {
                    report.unmapped(SOURCE, "predicate", &predicate);
                    continue;
                }
                for n in r.object.all_names() {
                    let locs = lex.values(&n, "location");
                    let refs = lex.values(&n, "reference object");
                    if kind == Some("place") && !locs.is_empty() {
                        location = location.or_else(|| locs.into_iter().next());
                    } else if let Some(rf) = refs.into_iter().next() {
                        add("reference object", rf);
                    }
                }
            }
            if let Some(l) = location {
                add("location", l);
            }
            if let Some(r) = &room {
                add("room", r.clone());
            }
            if f.len() < 2 {
                continue;
            }
            out.push(RawRecord {
                source: SOURCE,
                source_id: format!("{}/{}", image.image_id, o.object_id),
                group: image.image_id.to_string(),
                features: f,
                weight: 1.0,
            });
        }
    }
    bar.finish();
    Ok(out)
}
