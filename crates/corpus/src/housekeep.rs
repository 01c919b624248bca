//! Housekeep human judgements (`raw/housekeep/housekeep-votes.csv`).
//!
//! One instance per (object, room, receptacle) row with any `correct` or `misplaced`
//! votes, weighted by v / annotators with v = w_c * correct + w_m * misplaced (weights in
//! the mapping file), divided by the number of receptacles the source lists for that room
//! (for source rooms that map to one schema room, the living and the television room, all
//! of their receptacles together).
//! Without that division every object inherits the source's layout as room knowledge: the
//! annotators judged 16 kitchen and 14 living-room receptacles but 2 in the garage, so a
//! hammer accepted almost everywhere came out a living-room object. Divided, an object's
//! mass in a room is the mean plausibility of its receptacles there.
//!
//! With `receptacle_baseline` b > 0 in the mapping file, a vote counts only by how far it
//! stands above b times the receptacle's mean vote over every object of the source (the
//! positive part of a pointwise association, as co-occurrence counts become PPMI): the
//! annotators judged each pair alone and accepted most things nearly everywhere (a hat in
//! a kitchen's top cabinet for 7 of 10; garage receptacles average 6.8 votes, kitchen ones
//! 4.1). Each object's instances are then scaled to the mass its raw votes give it, so the
//! baseline moves where an object is and not how much of the source it is. Read raw, the
//! garage comes first for most objects, and a class's first room is the other sources'
//! first for 8% of the classes they share (33% at b = 1; `scripts/source-agreement.py`);
//! the models trained on the sharper reading did no better end to end, so the shipped
//! mapping reads the raw votes (b = 0; docs/corpus-sources.md).
//!
//! With `room_baseline` > 0 (the shipped reading), an object's mass in a room is divided
//! by how much that room accepts of anything: the mean, over every object the source judged
//! there, of that object's mean vote at the room's receptacles. The garage's two
//! receptacles accept nearly everything, and divided only by their number they still made
//! the garage the first room of most objects; divided by the room's acceptance, an object
//! comes first where it is accepted more than other objects are. Each object's instances
//! are again scaled to the mass its raw votes give it.
//!
//! Receptacles map to a location, and those that are themselves reference objects (bed,
//! sofa, sink, ...) also give a reference object. Rooms outside the schema (closet,
//! lobby, ...) leave the room out but keep the location. Rows that give no feature
//! besides the class are dropped, and counted as such.

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use std::path::Path;

pub const SOURCE: &str = "housekeep";

pub fn read(
    path: &Path,
    mapping: &Mapping,
    parser: &clarifind_parse::Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let headers = reader
        .headers()
        .map_err(|e| format!("{}:1: {e}", path.display()))?
        .clone();
    let col = |name: &str| -> Result<usize, String> {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}:1: missing column '{name}'", path.display()))
    };
    let (c_obj, c_room, c_recep, c_ok, c_mis) = (
        col("object")?,
        col("room")?,
        col("receptacle")?,
        col("correct")?,
        col("misplaced")?,
    );
    let w_c = mapping.number("correct", 1.0);
    let w_m = mapping.number("misplaced", 0.5);
    let annotators = mapping.number("annotators", 10.0).max(1.0);
    let baseline_share = mapping.number("receptacle_baseline", 0.0);
    let room_baseline = mapping.number("room_baseline", 0.0) > 0.0;
    let bar = progress.spinner("housekeep rows");
    // First pass: every readable row, and each (room, receptacle)'s mean vote over all
    // of the source's objects (mapped to a class or not: the mean is the receptacle's).
    let mut rows = Vec::new();
    let mut votes_at: std::collections::HashMap<(String, String), (f64, f64)> =
        std::collections::HashMap::new();
    for (i, row) in reader.records().enumerate() {
        bar.inc(1);
        let line = i + 2;
        let row = match row {
            Ok(r) => r,
            Err(e) => {
                report.skip(format!("{}:{line}: {e}", path.display()));
                continue;
            }
        };
        let field = |c: usize| row.get(c).unwrap_or("").trim();
        let votes = |c: usize| field(c).parse::<u32>();
        let (ok, mis) = match (votes(c_ok), votes(c_mis)) {
            (Ok(a), Ok(b)) => (a, b),
            _ => {
                report.skip(format!(
                    "{}:{line}: vote counts '{}', '{}' are not whole numbers",
                    path.display(),
                    field(c_ok),
                    field(c_mis)
                ));
                continue;
            }
        };
        let vote = w_c * ok as f64 + w_m * mis as f64;
        let (obj, room, recep) = (field(c_obj), field(c_room), field(c_recep));
        let at = votes_at
            .entry((room.to_string(), recep.to_string()))
            .or_default();
        at.0 += vote;
        at.1 += 1.0;
        rows.push((obj.to_string(), room.to_string(), recep.to_string(), vote));
    }
    let mut receptacles: std::collections::HashMap<(String, String), f64> =
        std::collections::HashMap::new();
    // Ordered, so that each room's mean is summed in the same order on every build.
    let mut votes_in: std::collections::BTreeMap<(String, String), f64> =
        std::collections::BTreeMap::new();
    let mut rooms_of: Vec<(String, String)> = Vec::new();
    let mut only_class = 0usize;
    let mut raw_mass: Vec<(String, String, f64)> = Vec::new();
    let mut out = Vec::new();
    for (obj, room, recep, vote) in &rows {
        let (obj, room, recep) = (obj.as_str(), room.as_str(), recep.as_str());
        // Counted per schema room: the living room's receptacles and the television
        // room's are one room's, so an object's mass there is their mean plausibility,
        // not the sum of two rooms' means.
        let schema_room = match mapping.get("rooms", room) {
            Some(r) => format!("schema:{r}"),
            None => format!("source:{room}"),
        };
        *receptacles
            .entry((obj.to_string(), schema_room.clone()))
            .or_default() += 1.0;
        *votes_in
            .entry((obj.to_string(), schema_room.clone()))
            .or_default() += vote / annotators;
        let mean = votes_at
            .get(&(room.to_string(), recep.to_string()))
            .map_or(0.0, |(sum, n)| sum / n);
        if *vote <= 0.0 {
            continue;
        }
        let weight = (vote - baseline_share * mean) / annotators;
        let mut f = Vec::new();
        match mapping.get("rooms", room) {
            Some(r) => f.push(("room".to_string(), r.to_string())),
            None => report.unmapped(SOURCE, "room", room),
        }
        let location = mapping
            .get("locations", &format!("{room}|{recep}"))
            .or_else(|| mapping.get("locations", recep));
        let reference = mapping
            .get("references", recep)
            .map(str::to_string)
            .or_else(|| {
                parser
                    .values_named(&crate::names::words(recep), "reference object")
                    .into_iter()
                    .next()
            });
        if let Some(l) = location {
            f.push(("location".into(), l.into()));
        }
        if location.is_none() && reference.is_none() {
            report.unmapped(SOURCE, "receptacle", recep);
        }
        let placed = !f.is_empty();
        if let Some(r) = reference {
            f.push(("reference object".into(), r));
        }
        let Some(class) = crate::class_of(obj, mapping, parser) else {
            report.unmapped_object(SOURCE, &crate::names::words(obj), placed);
            continue;
        };
        f.insert(0, ("class".to_string(), class));
        if f.len() < 2 {
            only_class += 1;
            continue;
        }
        // What the object's raw votes weigh here, shared as its weight will be.
        raw_mass.push((obj.to_string(), schema_room.clone(), vote / annotators));
        if weight <= 0.0 {
            continue;
        }
        rooms_of.push((obj.to_string(), schema_room));
        out.push(RawRecord {
            source: SOURCE,
            source_id: format!("{obj}/{room}/{recep}"),
            group: obj.to_string(),
            features: f,
            weight,
        });
    }
    bar.finish();
    let shared = |key: &(String, String)| receptacles.get(key).copied().unwrap_or(1.0).max(1.0);
    for (r, key) in out.iter_mut().zip(&rooms_of) {
        r.weight /= shared(key);
    }
    // With `room_baseline`, a room's mass is divided by how much that room accepts of
    // anything: the mean over the source's objects of their mean vote there.
    if room_baseline {
        let mut per_room: std::collections::BTreeMap<&str, (f64, f64)> =
            std::collections::BTreeMap::new();
        for (key, sum) in &votes_in {
            let e = per_room.entry(key.1.as_str()).or_default();
            e.0 += sum / shared(key);
            e.1 += 1.0;
        }
        for (r, key) in out.iter_mut().zip(&rooms_of) {
            let (sum, n) = per_room.get(key.1.as_str()).copied().unwrap_or((1.0, 1.0));
            if sum > 0.0 {
                r.weight /= sum / n;
            }
        }
    }
    // Above the receptacle's mean the votes say where an object is, not how much of the
    // source it is: each object keeps the mass its raw votes give it, so the source's share
    // of the corpus, and the classes' shares within it, stay what the source weight sets.
    if baseline_share > 0.0 || room_baseline {
        let mut raw_total: std::collections::HashMap<&str, f64> = std::collections::HashMap::new();
        for (obj, room, w) in &raw_mass {
            *raw_total.entry(obj.as_str()).or_default() += w / shared(&(obj.clone(), room.clone()));
        }
        let mut kept: std::collections::HashMap<String, f64> = std::collections::HashMap::new();
        for r in &out {
            *kept.entry(r.group.clone()).or_default() += r.weight;
        }
        for r in out.iter_mut() {
            let k = kept.get(&r.group).copied().unwrap_or(0.0);
            if k > 0.0 {
                r.weight *= raw_total.get(r.group.as_str()).copied().unwrap_or(0.0) / k;
            }
        }
    }
    if only_class > 0 {
        report.skip(format!(
            "{}: {only_class} voted rows mapped to a class only (room and receptacle outside the schema)",
            path.display()
        ));
    }
    Ok(out)
}
