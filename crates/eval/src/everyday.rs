//! Everyday objects from their name alone (`clarifind eval everyday`): is "the stapler"
//! understood, and is the room the model ranks first one where a stapler plausibly is?
//!
//! The probe list (`data/probes/everyday.tsv`) names things a household robot is asked
//! for — toiletries, cookware, food, cleaning supplies, stationery, electronics, decor,
//! bedding, tools — with every room where finding one is plausible, written by hand from
//! general knowledge. It is a check of breadth, not a benchmark: the Expression Dataset
//! measures the method, this measures whether the knowledge covers a house.

use clarifind_core::{KnowledgeError, KnowledgeModel};
use clarifind_parse::Parser;
use std::collections::BTreeMap;

/// One probe: an object name, the rooms where it is plausible, its category.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub object: String,
    pub rooms: Vec<String>,
    pub category: String,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProbeError {
    #[error("probe list line {line}: {message}")]
    Line { line: usize, message: String },
    #[error("the probe list has no probe")]
    Empty,
}

/// Reads `object \t room|room \t category` lines; `#` starts a comment line. Every room
/// must be one of `rooms` (the schema's), so a typo in the list is an error, not a miss.
pub fn read_probes(text: &str, rooms: &[&str]) -> Result<Vec<Probe>, ProbeError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = line.trim_end();
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let err = |message: String| ProbeError::Line {
            line: line_no,
            message,
        };
        let fields: Vec<&str> = line.split('\t').collect();
        let [object, plausible, category] = fields[..] else {
            return Err(err(format!(
                "expected 3 tab-separated fields (object, rooms, category), found {}",
                fields.len()
            )));
        };
        let object = object.trim();
        if object.is_empty() {
            return Err(err("empty object name".into()));
        }
        let plausible: Vec<String> = plausible.split('|').map(|r| r.trim().to_string()).collect();
        if let Some(bad) = plausible.iter().find(|r| !rooms.contains(&r.as_str())) {
            return Err(err(format!(
                "'{bad}' is not a room of the schema ({})",
                rooms.join(", ")
            )));
        }
        out.push(Probe {
            object: object.to_string(),
            rooms: plausible,
            category: category.trim().to_string(),
        });
    }
    if out.is_empty() {
        return Err(ProbeError::Empty);
    }
    Ok(out)
}

/// What the model made of one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeResult {
    pub probe: Probe,
    /// The class "the <object>" was read as (or, for furniture the schema has only as a
    /// place, the location), and how when not by a word list ("typo", "word vectors",
    /// [`FURNITURE_AS_PLACE`]); `None` when nothing was understood.
    pub read_as: Option<(String, Option<&'static str>)>,
    /// Rooms ranked by the model from the class (or the location) alone, empty when
    /// not understood.
    pub ranked: Vec<(String, f64)>,
    /// The reference objects asked with it (a compound's modifier, or what the probe
    /// says it is next to).
    pub next_to: Vec<String>,
    /// Words of the probe that nothing read ("fireplace" in "basket next to the
    /// fireplace"), so a miss can be told from a misreading.
    pub not_understood: Vec<String>,
}

impl ProbeResult {
    /// The 1-based rank of the best plausible room, if any was ranked.
    pub fn plausible_rank(&self) -> Option<usize> {
        self.ranked
            .iter()
            .position(|(r, _)| self.probe.rooms.contains(r))
            .map(|i| i + 1)
    }
}

/// How a probe is read when the schema has the thing only as a location (furniture).
pub const FURNITURE_AS_PLACE: &str = "a location";

/// Asks `model` for the room of "the <object>" of every probe, with only the class the
/// parser reads as evidence, and the reference object it reads from a compound's modifier
/// (the "dish" of "dish soap": what the name says the thing is kept by) or from the probe
/// itself ("mug next to the car": what the thing is next to); a thing made for another
/// ("toothbrush charger") is asked by the class it serves, as the parser reads it
/// ([`clarifind_parse::ACCESSORY_OF`]); a colour or other word in the name is dropped: the
/// probe is about the kind of thing and what it is by.
pub fn run_probes(
    model: &dyn KnowledgeModel,
    parser: &Parser,
    probes: &[Probe],
) -> Result<Vec<ProbeResult>, KnowledgeError> {
    let schema = model.schema();
    let (Some(class), room) = (schema.type_id("class"), schema.room()) else {
        return Err(KnowledgeError::UnsupportedQuery {
            model: model.name(),
            query: "class".into(),
        });
    };
    let mut out = Vec::with_capacity(probes.len());
    for p in probes {
        let description = format!("the {}", p.object);
        let parsed = parser.parse_lenient(&description);
        // Furniture the schema has only as a place ("the nightstand", "the coffee
        // table") is the object itself: its room is ranked from that place, as `ask`
        // ranks it. Only a name read whole counts so: "the yoga mat" is no floor.
        // A kind of thing read ("the toiletries") comes before such a place.
        let found = parsed
            .features
            .iter()
            .find(|f| f.feature.type_id == class)
            .or_else(|| {
                parsed
                    .features
                    .iter()
                    .find(|f| f.feature.type_id == schema.location())
                    .filter(|_| parsed.unrecognized.is_empty() && parsed.kind.is_none())
            });
        let mut evidence = clarifind_core::Evidence::new().with_description(&description);
        let read_as = match (found, &parsed.kind) {
            (Some(found), _) => {
                let how = if found.corrected {
                    Some("typo")
                } else if found.feature.type_id != class {
                    Some(FURNITURE_AS_PLACE)
                } else {
                    found.backoff
                };
                evidence.push(found.feature, clarifind_core::Origin::Description);
                Some((
                    schema.value_name(found.feature).to_string(),
                    how,
                    Some(found.feature),
                ))
            }
            // A kind of thing ("the toiletries"): any of its classes.
            (None, Some(kind)) => {
                evidence.set_one_of(kind.values.iter().copied());
                let names: Vec<&str> = kind.values.iter().map(|&f| schema.value_name(f)).collect();
                Some((
                    format!("any of {}", names.join(", ")),
                    Some(kind.backoff),
                    None,
                ))
            }
            (None, None) => None,
        };
        let Some((read_as, how, found)) = read_as else {
            out.push(ProbeResult {
                probe: p.clone(),
                read_as: None,
                ranked: Vec::new(),
                next_to: Vec::new(),
                not_understood: parsed.unrecognized.clone(),
            });
            continue;
        };
        let reference = schema.type_id("reference object");
        let mut next_to = Vec::new();
        for f in parsed.features.iter().filter(|f| {
            f.backoff == Some(clarifind_parse::COMPOUND_MODIFIER)
                || (Some(f.feature.type_id) == reference && Some(f.feature) != found)
        }) {
            evidence.push(f.feature, clarifind_core::Origin::Description);
            next_to.push(schema.value_name(f.feature).to_string());
        }
        // A kind is read whatever model was given, wrapped or not.
        let d = clarifind_core::one_of::mixed_distributions(
            model,
            std::slice::from_ref(&evidence),
            room,
        )?
        .into_iter()
        .next()
        .ok_or_else(|| KnowledgeError::BatchMismatch {
            model: model.name(),
            asked: 1,
            got: 0,
        })?;
        let ranked = d
            .ranked()
            .into_iter()
            .map(|(v, p)| {
                (
                    schema
                        .value_name(clarifind_core::Feature::new(room, v))
                        .to_string(),
                    p,
                )
            })
            .collect();
        out.push(ProbeResult {
            probe: p.clone(),
            read_as: Some((read_as, how)),
            ranked,
            next_to,
            not_understood: parsed.unrecognized.clone(),
        });
    }
    Ok(out)
}

/// Per category (and `all`): probes, understood, plausible room first, in the top three.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbeCounts {
    pub probes: usize,
    pub understood: usize,
    pub top1: usize,
    pub top3: usize,
}

/// Counts by category in the list's order of first appearance, then `all`.
pub fn count_by_category(results: &[ProbeResult]) -> Vec<(String, ProbeCounts)> {
    let mut order: Vec<String> = Vec::new();
    let mut by: BTreeMap<String, ProbeCounts> = BTreeMap::new();
    let mut all = ProbeCounts::default();
    for r in results {
        if !by.contains_key(&r.probe.category) {
            order.push(r.probe.category.clone());
        }
        let c = by.entry(r.probe.category.clone()).or_default();
        for c in [c, &mut all] {
            c.probes += 1;
            c.understood += usize::from(r.read_as.is_some());
            let rank = r.plausible_rank();
            c.top1 += usize::from(rank == Some(1));
            c.top3 += usize::from(rank.is_some_and(|k| k <= 3));
        }
    }
    let mut out: Vec<(String, ProbeCounts)> = order
        .into_iter()
        .map(|k| {
            let v = by.remove(&k).unwrap_or_default();
            (k, v)
        })
        .collect();
    out.push(("all".into(), all));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROOMS: [&str; 3] = ["kitchen", "bathroom", "garage"];

    #[test]
    fn reads_the_list_and_refuses_bad_lines() {
        let p = read_probes(
            "# c\n\nfork\tkitchen\ttableware\nhammer\tgarage|kitchen\ttools\n",
            &ROOMS,
        )
        .unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[1].rooms, vec!["garage", "kitchen"]);
        assert_eq!(
            read_probes("fork\tkitchn\ttableware\n", &ROOMS),
            Err(ProbeError::Line {
                line: 1,
                message: "'kitchn' is not a room of the schema (kitchen, bathroom, garage)".into()
            })
        );
        assert!(matches!(
            read_probes("fork\tkitchen\n", &ROOMS),
            Err(ProbeError::Line { line: 1, .. })
        ));
        assert_eq!(read_probes("# only\n", &ROOMS), Err(ProbeError::Empty));
    }

    #[test]
    fn counts_ranks_by_category() {
        let probe = |o: &str, rooms: &[&str], c: &str| Probe {
            object: o.into(),
            rooms: rooms.iter().map(|r| r.to_string()).collect(),
            category: c.into(),
        };
        let ranked = |rs: &[&str]| rs.iter().map(|r| (r.to_string(), 0.1)).collect();
        let results = vec![
            ProbeResult {
                probe: probe("fork", &["kitchen"], "tableware"),
                read_as: Some(("fork".into(), None)),
                ranked: ranked(&["kitchen", "garage", "bathroom"]),
                next_to: Vec::new(),
                not_understood: Vec::new(),
            },
            ProbeResult {
                probe: probe("hammer", &["garage"], "tools"),
                read_as: Some(("hammer".into(), None)),
                ranked: ranked(&["kitchen", "bathroom", "garage"]),
                next_to: Vec::new(),
                not_understood: Vec::new(),
            },
            ProbeResult {
                probe: probe("gizmo", &["garage"], "tools"),
                read_as: None,
                ranked: Vec::new(),
                next_to: Vec::new(),
                not_understood: vec!["gizmo".into()],
            },
        ];
        assert_eq!(results[1].plausible_rank(), Some(3));
        assert_eq!(results[2].plausible_rank(), None);
        let c = count_by_category(&results);
        assert_eq!(c[0].0, "tableware");
        assert_eq!(
            c[1].1,
            ProbeCounts {
                probes: 2,
                understood: 1,
                top1: 0,
                top3: 1
            }
        );
        assert_eq!(
            c[2],
            (
                "all".to_string(),
                ProbeCounts {
                    probes: 3,
                    understood: 2,
                    top1: 1,
                    top3: 2
                }
            )
        );
    }

    /// A probe that names a kind of thing ("the toiletries") is asked of the model once
    /// per class of the kind, even a model no wrapper reads kinds for: soap and a
    /// toothbrush, each only in the bathroom here, put the kind there.
    #[test]
    fn a_kind_of_thing_is_asked_per_class_of_a_bare_model() {
        use crate::test_support::inst;
        use clarifind_core::corpus::Split;
        let s = clarifind_core::Schema::default_schema();
        let mut train = Vec::new();
        for class in ["soap", "toothbrush"] {
            for _ in 0..4 {
                train.push(inst(
                    &s,
                    &[("class", class), ("room", "bathroom")],
                    Split::Train,
                ));
            }
        }
        for _ in 0..12 {
            train.push(inst(
                &s,
                &[("class", "cup"), ("room", "kitchen")],
                Split::Train,
            ));
        }
        let m =
            clarifind_cooccur::CooccurModel::build(s.clone(), &train, Default::default()).unwrap();
        let parser = Parser::new(&s);
        let probe = Probe {
            object: "toiletries".into(),
            rooms: vec!["bathroom".into()],
            category: "c".into(),
        };
        let r = run_probes(&m, &parser, &[probe]).unwrap();
        assert_eq!(
            r[0].read_as,
            Some((
                "any of deodorant, shampoo, soap, toilet paper, toothbrush".into(),
                Some(clarifind_parse::ANY_OF_CONCEPTNET_KIND)
            ))
        );
        // Without the kind the corpus's majority, the kitchen, would lead.
        assert_eq!(r[0].ranked[0].0, "bathroom", "{r:?}");
    }

    /// A probe that names what the thing is next to is asked with it: "the cup next to the
    /// bed" is ranked from the cup and the bed, "the cup" from the cup alone.
    #[test]
    fn a_reference_object_the_probe_names_is_evidence() {
        use crate::test_support::inst;
        use clarifind_core::corpus::Split;
        let s = clarifind_core::Schema::default_schema();
        let mut train = Vec::new();
        for _ in 0..3 {
            train.push(inst(
                &s,
                &[("class", "cup"), ("room", "kitchen")],
                Split::Train,
            ));
        }
        for _ in 0..6 {
            train.push(inst(
                &s,
                &[("reference object", "bed"), ("room", "bedroom")],
                Split::Train,
            ));
        }
        let m =
            clarifind_cooccur::CooccurModel::build(s.clone(), &train, Default::default()).unwrap();
        let parser = Parser::new(&s);
        let probe = |o: &str| Probe {
            object: o.into(),
            rooms: vec!["bedroom".into()],
            category: "c".into(),
        };
        let r = run_probes(&m, &parser, &[probe("cup"), probe("cup next to the bed")]).unwrap();
        let p = |r: &ProbeResult, room: &str| {
            r.ranked
                .iter()
                .find(|(x, _)| x == room)
                .map_or(0.0, |(_, p)| *p)
        };
        assert_eq!(r[1].read_as, Some(("cup".into(), None)));
        assert_eq!(r[1].next_to, vec!["bed".to_string()]);
        assert!(r[0].next_to.is_empty() && r[1].not_understood.is_empty());
        assert_eq!(r[0].ranked[0].0, "kitchen");
        assert!(p(&r[1], "bedroom") > 2.0 * p(&r[0], "bedroom"), "{r:?}");
    }
}
