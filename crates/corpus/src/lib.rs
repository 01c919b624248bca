//! The training corpus, built from the real sources at hand (see `../shared/data/SOURCES.md`)
//! in the role-value format of `clarifind_core::corpus`.
//!
//! Each source has a reader (one module) and a vocabulary mapping kept as a data file
//! (`data/mappings/<source>.toml`). A source that is missing or malformed is reported
//! and skipped; the rest of the build carries on.

pub mod ai2thor;
pub mod behavior;
pub mod behavior_scenes;
pub mod coco;
pub mod conceptnet;
pub mod housekeep;
pub mod kinds;
pub mod mapping;
pub mod names;
pub mod neighbours;
pub mod report;
pub mod stats;
pub mod taxonomy;
pub mod tidybot;
pub mod vicomte;
pub mod visual_genome;
pub mod vocabulary;
pub mod weights;

use clarifind_core::corpus::{InstanceRecord, Split};
use clarifind_core::Schema;
use clarifind_parse::Parser;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use mapping::{Mapping, MappingError};
use report::BuildReport;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

pub use stats::CorpusStats;

/// The schema class a source's object name means: the mapping file first, then the
/// schema lexicon (names and synonyms, plurals folded; `_` splits words), so common
/// names need no hand-written entry.
pub fn class_of(name: &str, mapping: &Mapping, parser: &Parser) -> Option<String> {
    if let Some(v) = mapping.get("classes", name) {
        return Some(v.to_string());
    }
    parser
        .values_named(&names::words(name), "class")
        .into_iter()
        .next()
}

/// The schema value of `type_name` that a source name means: the mapping file's `table`
/// first, then the schema lexicon.
pub fn value_of(
    name: &str,
    table: &str,
    type_name: &str,
    mapping: &Mapping,
    parser: &Parser,
) -> Option<String> {
    mapping
        .get(table, name)
        .map(str::to_string)
        .or_else(|| parser.values_named(name, type_name).into_iter().next())
}

/// A source reader: the file or folder to read, the report to add to.
type Reader<'a> = dyn FnMut(&Path, &mut BuildReport) -> Result<Vec<RawRecord>, String> + 'a;

/// One instance before splitting, with the key that keeps related instances together
/// (a scene, an object, an image) so no split leaks it.
#[derive(Debug, Clone, PartialEq)]
pub struct RawRecord {
    pub source: &'static str,
    pub source_id: String,
    pub group: String,
    pub features: Vec<(String, String)>,
    pub weight: f64,
}

/// Progress bars, visible or hidden (tests, `--quiet`).
pub struct Progress {
    multi: Option<MultiProgress>,
}

impl Progress {
    pub fn visible() -> Self {
        Self {
            multi: Some(MultiProgress::new()),
        }
    }
    pub fn hidden() -> Self {
        Self { multi: None }
    }
    pub fn bar(&self, len: u64, label: &str) -> ProgressBar {
        match &self.multi {
            Some(m) => {
                let b = m.add(ProgressBar::new(len));
                b.set_style(
                    ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({elapsed})")
                        .unwrap_or_else(|_| ProgressStyle::default_bar())
                        .progress_chars("=> "),
                );
                b.set_message(label.to_string());
                b
            }
            None => ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden()),
        }
    }
    pub fn spinner(&self, label: &str) -> ProgressBar {
        match &self.multi {
            Some(m) => {
                let b = m.add(ProgressBar::new_spinner());
                b.set_style(
                    ProgressStyle::with_template("{msg:>24} {spinner} {pos} ({elapsed})")
                        .unwrap_or_else(|_| ProgressStyle::default_spinner()),
                );
                b.set_message(label.to_string());
                b
            }
            None => ProgressBar::hidden(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("raw data folder {0} does not exist (see ../shared/data/SOURCES.md for where the sources come from)")]
    MissingRaw(String),
    #[error("no source was found under {0}; expected ai2thor/, housekeep/, vicomte/, tidybot/, behavior/, conceptnet/, coco/ or visual_genome/")]
    NoSources(String),
    #[error(transparent)]
    Mapping(#[from] Box<MappingError>),
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

#[derive(Debug, Clone)]
pub struct BuildOptions {
    pub raw: PathBuf,
    pub seed: u64,
    /// Folder with `<source>.toml` mappings; `None` uses the shipped ones.
    pub mappings: Option<PathBuf>,
    /// Fractions of groups for train and validation; the rest is test.
    pub train: f64,
    pub validation: f64,
}

impl BuildOptions {
    pub fn new(raw: impl Into<PathBuf>) -> Self {
        Self {
            raw: raw.into(),
            seed: 0,
            mappings: None,
            train: 0.70,
            validation: 0.15,
        }
    }
}

#[derive(Debug)]
pub struct Build {
    pub records: Vec<InstanceRecord>,
    pub report: BuildReport,
}

/// Reads every source found under `opts.raw`, maps it onto `schema`, and splits it.
pub fn build(
    schema: &Schema,
    opts: &BuildOptions,
    progress: &Progress,
) -> Result<Build, BuildError> {
    let raw = &opts.raw;
    if !raw.is_dir() {
        return Err(BuildError::MissingRaw(raw.display().to_string()));
    }
    let parser = Parser::with_sources(schema, clarifind_parse::LexiconSources::SCHEMA);
    let mut report = BuildReport {
        seed: opts.seed,
        ..Default::default()
    };
    let map = |s: &str| Mapping::load(opts.mappings.as_deref(), s, schema).map_err(Box::new);
    let mut raw_records: Vec<RawRecord> = Vec::new();
    let mut found = 0;
    // Each source's records are scaled by its `source_weight` (the mapping file's
    // [weights]), chosen on validation (docs/corpus.md says how).
    let mut run = |name: &str, path: PathBuf, report: &mut BuildReport, f: &mut Reader| {
        if !path.exists() {
            report
                .missing
                .push(format!("{name}: {} not found", path.display()));
            return;
        }
        found += 1;
        match f(&path, report) {
            Ok(mut r) => raw_records.append(&mut r),
            Err(e) => report.skip(format!("{name} skipped: {e}")),
        }
    };
    let scale = |m: &Mapping| m.number("source_weight", 1.0);
    let m = map(ai2thor::SOURCE)?;
    run(
        ai2thor::SOURCE,
        raw.join("ai2thor/ai2thor-object-metadata.json"),
        &mut report,
        &mut |p, r| scaled(ai2thor::read(p, &m, &parser, r, progress), scale(&m)),
    );
    let m = map(housekeep::SOURCE)?;
    run(
        housekeep::SOURCE,
        raw.join("housekeep/housekeep-votes.csv"),
        &mut report,
        &mut |p, r| scaled(housekeep::read(p, &m, &parser, r, progress), scale(&m)),
    );
    let m = map(vicomte::SOURCE)?;
    run(
        "vicomte colour",
        raw.join("vicomte/color-dist.jsonl"),
        &mut report,
        &mut |p, r| {
            scaled(
                vicomte::read(p, "colour", &m, &parser, r, progress),
                scale(&m),
            )
        },
    );
    run(
        "vicomte material",
        raw.join("vicomte/material-dist.jsonl"),
        &mut report,
        &mut |p, r| {
            scaled(
                vicomte::read(p, "material", &m, &parser, r, progress),
                scale(&m),
            )
        },
    );
    let m = map(tidybot::SOURCE)?;
    let vocabulary = map("vocabulary")?;
    run(
        tidybot::SOURCE,
        raw.join("tidybot/scenarios.yml"),
        &mut report,
        &mut |p, r| {
            scaled(
                tidybot::read(p, &parser, &m, &vocabulary, r, progress),
                scale(&m),
            )
        },
    );
    let m = map(behavior::SOURCE)?;
    run(
        behavior::SOURCE,
        raw.join("behavior/bddl-3.6.0/bddl"),
        &mut report,
        &mut |p, r| scaled(behavior::read(p, &m, &parser, r, progress), scale(&m)),
    );
    let m = map(behavior_scenes::SOURCE)?;
    run(
        behavior_scenes::SOURCE,
        raw.join("behavior/bddl-3.6.0/bddl/generated_data")
            .join(behavior_scenes::ROOMS_FILE),
        &mut report,
        &mut |p, r| {
            let dir = p.parent().unwrap_or(p);
            scaled(
                behavior_scenes::read(dir, &m, &parser, r, progress),
                scale(&m),
            )
        },
    );
    let m = map(conceptnet::SOURCE)?;
    run(
        conceptnet::SOURCE,
        raw.join("conceptnet"),
        &mut report,
        &mut |p, r| scaled(conceptnet::read(p, &m, &parser, r, progress), scale(&m)),
    );
    let m = map(coco::SOURCE)?;
    run(
        coco::SOURCE,
        raw.join("coco/coco-cooccurrence.json"),
        &mut report,
        &mut |p, r| scaled(coco::read(p, &m, &parser, r, progress), scale(&m)),
    );
    let m = map(visual_genome::SOURCE)?;
    run(
        visual_genome::SOURCE,
        raw.join("visual_genome"),
        &mut report,
        &mut |p, r| scaled(visual_genome::read(p, &parser, &m, r, progress), scale(&m)),
    );
    if found == 0 {
        return Err(BuildError::NoSources(raw.display().to_string()));
    }
    let mut records = split(raw_records, opts);
    let near = map(NEAR_SOURCE)?;
    records.extend(near_rooms(&records, near.number("near_weight", 0.5)));
    let hop = map(HOP_SOURCE)?;
    records.extend(hop_rooms(
        &records,
        hop.number("hop_weight", 0.5),
        hop.number("lift", 0.0) > 0.0,
    ));
    let kin = map(KIN_SOURCE)?;
    let taxonomy = taxonomy::Taxonomy::load(opts.mappings.as_deref()).map_err(Box::new)?;
    let mut derived = kin_rooms(
        &records,
        &taxonomy,
        kin.number("kin_weight", 0.0),
        kin.number("min_kin", 3.0) as usize,
        kin.number("max_kin", 40.0) as usize,
    );
    let neighbour = map(NEIGHBOUR_SOURCE)?;
    let neighbours = neighbours::Neighbours::load(opts.mappings.as_deref()).map_err(Box::new)?;
    derived.extend(neighbour_rooms(
        &records,
        &neighbours,
        neighbour.number("neighbour_weight", 0.0),
        neighbour.number("neighbours", 10.0) as usize,
    ));
    // The taxonomy and the neighbours list the open schema's classes; a build on a
    // narrower schema (the paper's) keeps the kin and neighbours of the classes it has.
    let class_type = schema.type_id("class");
    records.extend(
        derived
            .into_iter()
            .filter(|r| class_type.is_some_and(|t| schema.value_id(t, &r.features[0].1).is_some())),
    );
    for r in &records {
        *report.instances.entry(r.source.clone()).or_default() += 1;
    }
    Ok(Build { records, report })
}

pub use clarifind_core::corpus::{HOP_SOURCE, KIN_SOURCE, NEAR_SOURCE, NEIGHBOUR_SOURCE};

/// A class is where the classes nearest to it in the word vectors are: a chisel, where
/// hammers, wrenches and saws are. For every class X of `neighbours`
/// (`data/mappings/neighbours.tsv`), its `count` nearest classes that some observed
/// instance puts in a room; their room distributions, each normalised and weighted by its
/// cosine to X, are averaged into H, and derived instances (class X, room R) carry H(R) ×
/// `weight` (`neighbour_weight` in `data/mappings/neighbour.toml`, chosen on validation).
///
/// It complements [`kin_rooms`]: WordNet's kinds are sharp where they fit and wrong where
/// the first sense is not the household one (a chisel is an edge tool, beside the kitchen
/// knives), and a class under a kind too broad or too narrow has no kin; the vectors
/// know what is talked about together, which for household things is mostly what is kept
/// together. As with the kin, the neighbours' rooms are counted on every split of the
/// observed instances and never X's own; the derived instances are training instances
/// with the id `vectors/<class>/<room>`. Shares under 5 % are dropped.
pub fn neighbour_rooms(
    records: &[InstanceRecord],
    neighbours: &neighbours::Neighbours,
    weight: f64,
    count: usize,
) -> Vec<InstanceRecord> {
    if weight <= 0.0 || count == 0 {
        return Vec::new();
    }
    let of_class = observed_class_rooms(records);
    let mut out = Vec::new();
    for class in neighbours.classes() {
        let near: Vec<(&Rooms, f64, f64)> = neighbours
            .of(class)
            .iter()
            .filter_map(|(n, cosine)| {
                let rooms = of_class.get(n)?;
                let total: f64 = rooms.values().sum();
                (total > 0.0 && *cosine > 0.0).then_some((rooms, total, *cosine))
            })
            .take(count)
            .collect();
        let similarity: f64 = near.iter().map(|(_, _, c)| c).sum();
        if similarity <= 0.0 {
            continue;
        }
        let mut mixed = Rooms::new();
        for (rooms, total, cosine) in &near {
            for (room, w) in rooms.iter() {
                *mixed.entry(room.clone()).or_default() += cosine * w / total / similarity;
            }
        }
        out.extend(prior_instances(
            class,
            mixed,
            weight,
            NEIGHBOUR_SOURCE,
            &format!("vectors/{class}"),
        ));
    }
    out
}

/// A class is where the other classes of its kind are: lotion, where the other
/// toiletries are. For every class X of `taxonomy`, its nearest kind (one to three WordNet
/// hypernym steps up; the kinds at one distance taken together) under which at least
/// `min_kin` and at most `max_kin` other classes have observed rooms; the room
/// distributions of those kin, each normalised, are averaged into H, and derived instances
/// (class X, room R) carry H(R) × `kin_weight` (`data/mappings/kin.toml`, chosen on
/// validation): one instance's worth, a prior that X's own evidence outweighs when it has
/// any. It is what a class no source places, or places once, can be known by.
///
/// The kin's rooms are counted on every split of the observed (not derived) instances,
/// never X's own, as with [`hop_rooms`]; the derived instances are training instances:
/// they hold nothing of X's, so a held-out X may be known by them as an unseen object is.
/// Shares under 5 % are dropped. A kind with more than `max_kin` kin stops the search:
/// above it the kinds only get broader.
pub fn kin_rooms(
    records: &[InstanceRecord],
    taxonomy: &taxonomy::Taxonomy,
    kin_weight: f64,
    min_kin: usize,
    max_kin: usize,
) -> Vec<InstanceRecord> {
    if kin_weight <= 0.0 {
        return Vec::new();
    }
    let of_class = observed_class_rooms(records);
    // Kind -> the classes below it, with observed rooms.
    let mut below: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for class in taxonomy.classes() {
        if !of_class
            .get(class)
            .is_some_and(|r| r.values().sum::<f64>() > 0.0)
        {
            continue;
        }
        for kinds in taxonomy.kinds(class) {
            for k in kinds {
                below.entry(k.as_str()).or_default().insert(class);
            }
        }
    }
    let mut out = Vec::new();
    for class in taxonomy.classes() {
        let mut found: Option<(String, BTreeSet<&str>)> = None;
        for kinds in taxonomy.kinds(class) {
            let kin: BTreeSet<&str> = kinds
                .iter()
                .filter_map(|k| below.get(k.as_str()))
                .flatten()
                .copied()
                .filter(|c| *c != class)
                .collect();
            if kin.len() > max_kin {
                break;
            }
            if kin.len() >= min_kin {
                found = Some((kinds.join("+"), kin));
                break;
            }
        }
        let Some((kind, kin)) = found else { continue };
        let mut mixed = Rooms::new();
        for c in &kin {
            let rooms = &of_class[*c];
            let total: f64 = rooms.values().sum();
            for (room, w) in rooms {
                *mixed.entry(room.clone()).or_default() += w / total / kin.len() as f64;
            }
        }
        out.extend(prior_instances(
            class,
            mixed,
            kin_weight,
            KIN_SOURCE,
            &format!("wordnet/{kind}/{class}"),
        ));
    }
    out
}

/// Room -> weight.
type Rooms = BTreeMap<String, f64>;

/// A derived room share under this is dropped: it would spread a little weight over every
/// room.
const MIN_SHARE: f64 = 0.05;

/// Class -> the weight of the observed (not derived) instances that put it in each room.
fn observed_class_rooms(records: &[InstanceRecord]) -> BTreeMap<String, Rooms> {
    let mut of_class: BTreeMap<String, Rooms> = BTreeMap::new();
    for r in records
        .iter()
        .filter(|r| !clarifind_core::corpus::DERIVED_SOURCES.contains(&r.source.as_str()))
    {
        let get = |t: &str| r.features.iter().find(|(k, _)| k == t).map(|(_, v)| v);
        if let (Some(class), Some(room)) = (get("class"), get("room")) {
            *of_class
                .entry(class.clone())
                .or_default()
                .entry(room.clone())
                .or_default() += r.weight;
        }
    }
    of_class
}

/// A room mixture `mixed` (shares summing to 1) of `class` as derived training
/// instances worth `weight` instances in all, with ids `<prefix>/<room>`; shares under
/// [`MIN_SHARE`] are dropped. The kin's and the neighbours' priors.
fn prior_instances(
    class: &str,
    mixed: Rooms,
    weight: f64,
    source: &str,
    prefix: &str,
) -> Vec<InstanceRecord> {
    mixed
        .into_iter()
        .filter(|(_, share)| *share >= MIN_SHARE)
        .map(|(room, share)| {
            let id = format!("{prefix}/{room}");
            class_in_room(class, &room, weight * share, source, id, Some(Split::Train))
        })
        .collect()
}

/// A derived (class, room) instance.
fn class_in_room(
    class: &str,
    room: &str,
    weight: f64,
    source: &str,
    source_id: String,
    split: Option<Split>,
) -> InstanceRecord {
    InstanceRecord {
        features: vec![("class".into(), class.into()), ("room".into(), room.into())],
        weight,
        source: source.into(),
        source_id,
        split,
    }
}

/// Things next to an X are where X is: every instance placing class X in room R also
/// gives (reference object X, room R), weighted by `near_weight` (`data/mappings/near.toml`,
/// chosen on validation). Without it, "next to the car" says nothing about the garage,
/// because the sources place cars, not things beside cars. Each derived instance keeps
/// its original's split, so no test knowledge reaches training.
pub fn near_rooms(records: &[InstanceRecord], near_weight: f64) -> Vec<InstanceRecord> {
    if near_weight <= 0.0 {
        return Vec::new();
    }
    records
        .iter()
        .filter_map(|r| {
            let get = |t: &str| r.features.iter().find(|(k, _)| k == t).map(|(_, v)| v);
            let (class, room) = (get("class")?, get("room")?);
            Some(InstanceRecord {
                features: vec![
                    ("reference object".into(), class.clone()),
                    ("room".into(), room.clone()),
                ],
                weight: r.weight * near_weight,
                source: NEAR_SOURCE.into(),
                source_id: format!("{}/{}", r.source, r.source_id),
                split: r.split,
            })
        })
        .collect()
}

/// Where a thing is kept says which room it is in: instances that put class X at a
/// reference object Y or a location L but name no room ("stapler AtLocation desk",
/// a fork seen beside a dining table) also say X is in the rooms that Y or L is found in.
/// Per class, source and split, the rooms of every such instance's Y (L) are mixed,
/// weighted by the instance's weight, into one distribution H, and derived instances
/// X in room R carry H(R) × the mean weight of those instances × `hop_weight`
/// (`data/mappings/hop.toml`, chosen on validation): all of a source's furniture for X
/// counts as about one instance of evidence, since ConceptNet's seven edges for a stapler
/// (desk, desktop, cabinet, ... in two editions) are not seven sightings of its room.
/// Most of what ConceptNet and COCO know is of this kind, and without it a class known
/// only by its furniture has no room at all.
///
/// A derived instance is its original with the room added and the location (which the
/// room was read from) left out: it keeps the class, the attributes and the reference
/// object, so "cup AtLocation car" gives (cup, next to a car, garage) and models learn
/// what being next to a car says from every such pairing. Originals that say the same of
/// X are merged, one derived instance per room; each instance's part of the mass is its
/// share of the weight, so X's own rooms are as they would be from (class, room) alone.
///
/// Y's and L's rooms are counted on every split of the observed (not derived) instances,
/// but never on X's own: what a held-out desk says about offices may tell where a
/// stapler is, while no instance of the stapler's own can tell its derived rooms (a
/// location's rooms leave out the instances of the class being derived). Each derived
/// instance keeps its originals' split. Shares under 5 % are dropped ([`MIN_SHARE`]). An
/// instance with both a reference object and a location splits its weight between the
/// two.
///
/// With `lift` (`lift = 1` in `hop.toml`, as shipped), Y's rooms count by how
/// characteristic they are of it: each room's share among Y's rooms divided by its share of
/// the whole corpus, renormalised. The sources are kitchen-heavy, so by raw shares a sink
/// or a cup points to the kitchen and everything kept by a sink (a toothbrush) follows.
pub fn hop_rooms(records: &[InstanceRecord], hop_weight: f64, lift: bool) -> Vec<InstanceRecord> {
    if hop_weight <= 0.0 {
        return Vec::new();
    }
    let observed =
        |r: &&InstanceRecord| !clarifind_core::corpus::DERIVED_SOURCES.contains(&r.source.as_str());
    let get = |r: &InstanceRecord, t: &str| {
        r.features
            .iter()
            .find(|(k, _)| k == t)
            .map(|(_, v)| v.clone())
    };
    // Class -> rooms; location -> rooms; (location, class) -> that class's part of them.
    let of_class = observed_class_rooms(records);
    let mut of_location: BTreeMap<String, Rooms> = BTreeMap::new();
    let mut own: BTreeMap<(String, String), Rooms> = BTreeMap::new();
    for r in records.iter().filter(observed) {
        let Some(room) = get(r, "room") else { continue };
        let class = get(r, "class");
        if let Some(l) = get(r, "location") {
            *of_location
                .entry(l.clone())
                .or_default()
                .entry(room.clone())
                .or_default() += r.weight;
            if let Some(c) = class {
                *own.entry((l, c)).or_default().entry(room).or_default() += r.weight;
            }
        }
    }
    // The corpus's room shares, for `lift` (the division by the total cancels in the
    // renormalisation below).
    let mut prior = Rooms::new();
    if lift {
        for r in records.iter().filter(observed) {
            if let Some(room) = get(r, "room") {
                *prior.entry(room).or_default() += r.weight;
            }
        }
    }
    let lifted = |d: Rooms| -> Rooms {
        if !lift {
            return d;
        }
        d.into_iter()
            .map(|(room, w)| {
                let p = prior.get(&room).copied().unwrap_or(0.0);
                (room, if p > 0.0 { w / p } else { 0.0 })
            })
            .collect()
    };
    // (class, source, split) -> what each instance says of the object, with the rooms
    // its reference object and location point to (shares summing to 1) and its weight.
    type Key = (String, String, Option<Split>);
    type Features = Vec<(String, String)>;
    type Said = (Features, Rooms, f64);
    let mut mixed: BTreeMap<Key, Vec<Said>> = BTreeMap::new();
    for r in records.iter().filter(observed) {
        if get(r, "room").is_some() {
            continue;
        }
        let Some(class) = get(r, "class") else {
            continue;
        };
        let mut via: Vec<Rooms> = Vec::new();
        // A reference object is a class in its own right: its rooms are a class's rooms.
        if let Some(y) = get(r, "reference object").filter(|y| *y != class) {
            if let Some(d) = of_class.get(&y) {
                via.push(d.clone());
            }
        }
        if let Some(l) = get(r, "location") {
            if let Some(d) = of_location.get(&l) {
                let mut d = d.clone();
                if let Some(mine) = own.get(&(l, class.clone())) {
                    for (room, w) in mine {
                        if let Some(x) = d.get_mut(room) {
                            *x = (*x - w).max(0.0);
                        }
                    }
                }
                via.push(d);
            }
        }
        let mut via: Vec<Rooms> = via.into_iter().map(lifted).collect();
        via.retain(|d| d.values().sum::<f64>() > 1e-12);
        if via.is_empty() {
            continue;
        }
        let n = via.len() as f64;
        let mut rooms = Rooms::new();
        for d in via {
            let total: f64 = d.values().sum();
            for (room, w) in d {
                *rooms.entry(room).or_default() += w / total / n;
            }
        }
        // The location is what the object is found on, which the room was read from;
        // the rest (the class, its attributes, what it is next to) stays with the room.
        let said: Features = r
            .features
            .iter()
            .filter(|(k, _)| k != "location")
            .cloned()
            .collect();
        mixed
            .entry((class, r.source.clone(), r.split))
            .or_default()
            .push((said, rooms, r.weight));
    }
    let mut out = Vec::new();
    for ((class, source, split), said) in mixed {
        // The class's rooms from all of them, each instance by its weight.
        let mut rooms = Rooms::new();
        let mut total = 0.0;
        for (_, shares, weight) in &said {
            for (room, share) in shares {
                *rooms.entry(room.clone()).or_default() += weight * share;
            }
            total += weight;
        }
        if total <= 0.0 {
            continue;
        }
        let mass = hop_weight * total / said.len() as f64;
        let kept: BTreeSet<&String> = rooms
            .iter()
            .filter(|(_, w)| *w / total >= MIN_SHARE)
            .map(|(room, _)| room)
            .collect();
        // Instances that say the same of the object are one derived instance per room.
        let mut merged: BTreeMap<(Features, &String), f64> = BTreeMap::new();
        for (features, shares, weight) in &said {
            for (room, share) in shares {
                if let Some(room) = kept.get(room) {
                    *merged.entry((features.clone(), room)).or_default() +=
                        mass * weight * share / total;
                }
            }
        }
        for ((features, room), weight) in merged {
            let mut id = format!(
                "{source}/{class}/{}/{room}",
                split.map_or("unsplit", Split::name)
            );
            for (k, v) in features.iter().filter(|(k, _)| k != "class") {
                id.push_str(&format!("/{k}={v}"));
            }
            let mut features = features;
            features.push(("room".into(), room.clone()));
            out.push(InstanceRecord {
                features,
                weight,
                source: HOP_SOURCE.into(),
                source_id: id,
                split,
            });
        }
    }
    out
}

/// Multiplies every record's weight by the source's weight.
fn scaled(records: Result<Vec<RawRecord>, String>, by: f64) -> Result<Vec<RawRecord>, String> {
    records.map(|mut v| {
        for r in &mut v {
            r.weight *= by;
        }
        v
    })
}

/// Assigns splits by group, per source: the groups are ranked by a seeded hash of their
/// name and the ranking cut 70/15/15, so a scene, object or image never straddles two
/// splits. A group keeps its split when others come or go: a grown class vocabulary moves
/// only the groups next to a cut, where a seeded shuffle of the sorted list would deal
/// every group anew, and two builds' validation scores would judge different objects.
pub fn split(mut records: Vec<RawRecord>, opts: &BuildOptions) -> Vec<InstanceRecord> {
    let mut groups: BTreeMap<&'static str, BTreeSet<String>> = BTreeMap::new();
    for r in &records {
        groups.entry(r.source).or_default().insert(r.group.clone());
    }
    let mut assignment: BTreeMap<(&'static str, String), Split> = BTreeMap::new();
    for (source, set) in groups {
        let mut list: Vec<(u64, String)> = set
            .into_iter()
            .map(|g| (group_rank(opts.seed, source, &g), g))
            .collect();
        list.sort();
        let n = list.len();
        let n_train = ((n as f64) * opts.train).round() as usize;
        let n_val = ((n as f64) * opts.validation).round() as usize;
        for (i, (_, g)) in list.into_iter().enumerate() {
            let s = if i < n_train {
                Split::Train
            } else if i < n_train + n_val {
                Split::Validation
            } else {
                Split::Test
            };
            assignment.insert((source, g), s);
        }
    }
    records.sort_by(|a, b| (a.source, &a.source_id).cmp(&(b.source, &b.source_id)));
    records
        .into_iter()
        .map(|r| {
            let split = assignment.get(&(r.source, r.group.clone())).copied();
            InstanceRecord {
                features: r.features,
                weight: r.weight,
                source: r.source.to_string(),
                source_id: r.source_id,
                split,
            }
        })
        .collect()
}

/// A group's place in its source's split order: FNV-1a (fixed by its specification, so
/// the same on every platform and release) of the seed, the source and the group name,
/// then SplitMix64's finalizer. FNV-1a alone leaves its high bits to the first bytes:
/// ranked by it, "living_rooms/0" .. "living_rooms/99" sat side by side, and one cut
/// held out every living room and trained none.
fn group_rank(seed: u64, source: &str, group: &str) -> u64 {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(&seed.to_le_bytes());
    h.write(source.as_bytes());
    h.write_u8(0xff);
    h.write(group.as_bytes());
    let mut z = h.finish();
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Writes `instances.jsonl` and `report.json` into `out`.
pub fn write(build: &Build, out: &Path) -> Result<(), BuildError> {
    let err = |path: &Path, source| BuildError::Write {
        path: path.display().to_string(),
        source,
    };
    std::fs::create_dir_all(out).map_err(|e| err(out, e))?;
    let inst = out.join("instances.jsonl");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&inst).map_err(|e| err(&inst, e))?);
    clarifind_core::corpus::write_records(&mut f, &build.records).map_err(|e| err(&inst, e))?;
    let rep = out.join("report.json");
    let text = serde_json::to_string_pretty(&build.report)
        .map_err(|e| err(&rep, std::io::Error::other(e)))?;
    std::fs::write(&rep, text).map_err(|e| err(&rep, e))?;
    Ok(())
}
