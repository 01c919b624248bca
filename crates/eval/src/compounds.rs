//! Does a compound's modifier say where the object is? The parser reads a compound the
//! schema lacks ("shower gel", "dish soap") as its head noun, the class, with the modifier
//! as a reference object (`clarifind_parse::COMPOUND_MODIFIER`). This measures that reading
//! on the compounds the schema *has*: every class named "X Y" whose X and Y are classes
//! too (a "towel holder", a "soap bar") is held out by name, and its instances of a split
//! are predicted from its head noun alone (class Y), from the head noun with its
//! modifier as reference object (class Y, reference object X), the parser's reading, and,
//! from the modifier alone as the class (class X: the thing is where what it serves is, as
//! a laptop charger is where the laptop is), beside each other. The parser reads a compound
//! the second way when its head is of a kind made for another thing (a holder, a stand, a
//! case: `clarifind_parse::ACCESSORY_OF`), else the first; the rows for those compounds
//! alone say whether that choice holds on the corpus.
//!
//! Each compound counts once (the mean over compounds of its weighted HIT@k), so a common
//! compound does not speak for the rest. The compound's own instances never state class Y
//! or reference object X, so its name is unknown to both readings, as it would be to a
//! schema without it.

use crate::scored;
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::metrics::{HitCounter, HitScores, StageScores};
use clarifind_core::{Evidence, Feature, KnowledgeError, KnowledgeModel, Schema, TypeId};
use serde::Serialize;

/// A class whose name is a modifier class and a head class ("towel holder").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compound {
    pub name: String,
    #[serde(skip)]
    pub class: Feature,
    #[serde(skip)]
    pub head: Feature,
    #[serde(skip)]
    pub modifier: Feature,
    /// The modifier as a class ("towel" of "towel holder").
    #[serde(skip)]
    pub modifier_class: Feature,
    /// Whether the head is of a kind made for another thing
    /// ([`clarifind_parse::Parser::is_accessory`]): the parser reads such a compound by its
    /// modifier as the class.
    pub accessory: bool,
}

/// The three readings of one compound, over its scored instances.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompoundResult {
    pub compound: Compound,
    pub head_alone: StageScores,
    pub with_modifier: StageScores,
    pub modifier_as_class: StageScores,
}

impl CompoundResult {
    /// The reading the parser gives the compound's name: the modifier as the class for
    /// an accessory head, else the head with the modifier as reference object.
    pub fn parsers_reading(&self) -> &StageScores {
        if self.compound.accessory {
            &self.modifier_as_class
        } else {
            &self.with_modifier
        }
    }
}

/// Every compound, and the mean over compounds of each reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompoundEval {
    pub model: String,
    pub split: String,
    pub compounds: Vec<CompoundResult>,
    pub head_alone: StageScores,
    pub with_modifier: StageScores,
    pub modifier_as_class: StageScores,
    /// [`CompoundResult::parsers_reading`], over every compound.
    pub parsers_reading: StageScores,
    /// The two readings over the compounds with an accessory head only.
    pub accessory_with_modifier: StageScores,
    pub accessory_modifier_as_class: StageScores,
}

/// The compounds of the schema that the parser would read by their modifier: class names
/// of two words, each of them a class, the first a reference object the parser takes
/// from a compound ([`clarifind_parse::Parser::is_compound_modifier`]: an artifact) and no
/// value of another type (a "glass bottle" is made of glass, a "kitchen towel" is in the
/// kitchen: the parser reads those words so), nor a word that names the kind (a toy car
/// is a toy).
pub fn compounds(schema: &Schema, parser: &clarifind_parse::Parser) -> Vec<Compound> {
    let (Some(class), Some(reference)) =
        (schema.type_id("class"), schema.type_id("reference object"))
    else {
        return Vec::new();
    };
    let other_types: Vec<TypeId> = schema
        .type_ids()
        .filter(|&t| t != class && t != reference)
        .collect();
    let names_other = |w: &str| other_types.iter().any(|&t| schema.value_id(t, w).is_some());
    let mut out = Vec::new();
    for (i, v) in schema.feature_type(class).values.iter().enumerate() {
        let words: Vec<&str> = v.name.split(' ').collect();
        let [first, last] = words[..] else {
            continue;
        };
        if names_other(first)
            || clarifind_parse::KIND_MODIFIERS.contains(&first)
            || !parser.is_compound_modifier(first)
        {
            continue;
        }
        let (Some(head), Some(modifier)) = (
            schema.value_id(class, last),
            schema.value_id(reference, first),
        ) else {
            continue;
        };
        let Some(modifier_class) = schema.value_id(class, first) else {
            continue;
        };
        out.push(Compound {
            name: v.name.clone(),
            class: Feature::new(class, clarifind_core::ValueId(i)),
            head: Feature::new(class, head),
            modifier: Feature::new(reference, modifier),
            modifier_class: Feature::new(class, modifier_class),
            accessory: parser.is_accessory(Feature::new(class, head)),
        });
    }
    out
}

/// Room and location of each compound's scored instances of `split`, from the head noun
/// alone and with the modifier (see the module comment). Compounds without a scored
/// instance that states a room or a location are left out.
pub fn evaluate_compounds(
    model: &dyn KnowledgeModel,
    parser: &clarifind_parse::Parser,
    instances: &[Instance],
    split: Split,
) -> Result<CompoundEval, KnowledgeError> {
    let schema = model.schema();
    let (room, location) = (schema.room(), schema.location());
    let mut results = Vec::new();
    for c in compounds(schema, parser) {
        let own: Vec<&Instance> = instances
            .iter()
            .filter(|i| scored(i, split) && i.features.contains(&c.class))
            .collect();
        let head = Evidence::from_features([c.head]);
        let both = Evidence::from_features([c.head, c.modifier]);
        let served = Evidence::from_features([c.modifier_class]);
        let mut scores = [StageScores::default(); 3];
        let mut any = false;
        for target in [room, location] {
            let rows: Vec<(Vec<_>, f64)> = own
                .iter()
                .map(|i| (crate::truths(i, target), i.weight))
                .filter(|(t, _)| !t.is_empty())
                .collect();
            if rows.is_empty() {
                continue;
            }
            any = true;
            let d = model.distributions(&[head.clone(), both.clone(), served.clone()], target)?;
            for (k, dist) in d.iter().enumerate() {
                let mut hits = HitCounter::new();
                for (truths, w) in &rows {
                    hits.add(dist, truths, *w);
                }
                let s = if target == room {
                    &mut scores[k].room
                } else {
                    &mut scores[k].location
                };
                *s = hits.scores();
            }
        }
        if any {
            let [head_alone, with_modifier, modifier_as_class] = scores;
            results.push(CompoundResult {
                compound: c,
                head_alone,
                with_modifier,
                modifier_as_class,
            });
        }
    }
    let mean_of = |only: bool, pick: &dyn Fn(&CompoundResult) -> HitScores| {
        let xs: Vec<HitScores> = results
            .iter()
            .filter(|r| !only || r.compound.accessory)
            .map(pick)
            .filter(|s| s.n > 0)
            .collect();
        let n = xs.len().max(1) as f64;
        HitScores {
            n: xs.len(),
            hit1: xs.iter().map(|s| s.hit1).sum::<f64>() / n,
            hit3: xs.iter().map(|s| s.hit3).sum::<f64>() / n,
        }
    };
    let stage = |only: bool, pick: &dyn Fn(&CompoundResult) -> &StageScores| StageScores {
        room: mean_of(only, &|r| pick(r).room),
        location: mean_of(only, &|r| pick(r).location),
    };
    Ok(CompoundEval {
        model: model.name(),
        split: split.name().to_string(),
        head_alone: stage(false, &|r| &r.head_alone),
        with_modifier: stage(false, &|r| &r.with_modifier),
        modifier_as_class: stage(false, &|r| &r.modifier_as_class),
        parsers_reading: stage(false, &|r| r.parsers_reading()),
        accessory_with_modifier: stage(true, &|r| &r.with_modifier),
        accessory_modifier_as_class: stage(true, &|r| &r.modifier_as_class),
        compounds: results,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::inst;
    use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};

    #[test]
    fn compounds_are_the_names_the_parser_reads_by_their_modifier() {
        let s = Schema::default_schema();
        let parser = clarifind_parse::Parser::new(&s);
        let names: Vec<String> = compounds(&s, &parser).into_iter().map(|c| c.name).collect();
        assert!(names.contains(&"towel holder".to_string()), "{names:?}");
        // A food names no place, paper is a material, a toy car a toy.
        for no in ["apple pie", "paper towel", "toy car"] {
            assert!(!names.contains(&no.to_string()), "{no}");
        }
    }

    /// Holders are kitchen things, but the one by a towel is in the bathroom: a towel
    /// holder held out is missed by its head noun and found with its modifier. By hand,
    /// Co-Occur product, α = 1, 1,400 classes and reference objects, two instances a room:
    /// the rooms' priors tie; holder is (2+1)/(2+1400) in the kitchen against (1+1)/(2+1400)
    /// in the bathroom, so the kitchen leads 3 to 2; by a towel, (0+1)/(0+1400) against
    /// (2+1)/(2+1400), so the bathroom leads 3·2·3/1402 to 3·3·1/1400.
    #[test]
    fn the_modifier_finds_a_held_out_compound_by_hand() {
        let s = Schema::default_schema();
        let parser = clarifind_parse::Parser::new(&s);
        let instances = vec![
            inst(
                &s,
                &[("class", "holder"), ("room", "kitchen")],
                Split::Train,
            ),
            inst(
                &s,
                &[("class", "holder"), ("room", "kitchen")],
                Split::Train,
            ),
            inst(
                &s,
                &[
                    ("class", "holder"),
                    ("room", "bathroom"),
                    ("reference object", "towel"),
                ],
                Split::Train,
            ),
            inst(
                &s,
                &[
                    ("class", "soap"),
                    ("room", "bathroom"),
                    ("reference object", "towel"),
                ],
                Split::Train,
            ),
            inst(
                &s,
                &[
                    ("class", "towel holder"),
                    ("room", "bathroom"),
                    ("location", "shelf"),
                ],
                Split::Validation,
            ),
        ];
        let train: Vec<Instance> = instances
            .iter()
            .filter(|i| i.split == Some(Split::Train))
            .cloned()
            .collect();
        let config = CooccurConfig {
            combine: Combine::Product,
            ..CooccurConfig::default()
        };
        let model = CooccurModel::build(s.clone(), &train, config).unwrap();
        let r = evaluate_compounds(&model, &parser, &instances, Split::Validation).unwrap();
        assert_eq!(r.compounds.len(), 1);
        assert_eq!(r.compounds[0].compound.name, "towel holder");
        assert_eq!(r.head_alone.room.n, 1);
        assert_eq!(r.head_alone.room.hit1, 0.0);
        assert_eq!(r.with_modifier.room.hit1, 1.0);
        assert_eq!(r.head_alone.location.n, 1);
        // The towel as a class: no instance names one, so the rooms tie and only the count
        // is certain.
        assert_eq!(r.modifier_as_class.room.n, 1);
        // Nothing of the validation split is on the training split.
        let none = evaluate_compounds(&model, &parser, &instances, Split::Test).unwrap();
        assert!(none.compounds.is_empty());
        assert_eq!(none.head_alone.room.n, 0);
    }
}
