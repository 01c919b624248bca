//! The open class vocabulary: every household object the sources name, added to the
//! paper's 49 classes (`clarifind corpus vocabulary`, written to `data/schema.toml`).
//!
//! The paper's schema closes the class type at 49 COCO names, so a corpus built on it
//! drops every towel, pan and shampoo the sources describe. This module builds the corpus
//! once on the closed schema and collects the object names the readers could not map
//! ([`BuildReport::unmapped_objects`]), then turns them into classes:
//!
//! 1. Only names that some record places in a room or at a location count: that is what
//!    makes a thing a household object for this task, and what a model can learn from.
//! 2. A name is read as WordNet reads it: the whole phrase when WordNet has it
//!    ("paper towel"), else its longest final part that WordNet has ("heavy duty gloves"
//!    -> "glove", "Kraft BBQ sauce" -> "sauce"). Free-text names (TidyBot) with no such
//!    part (brand names) are dropped; names of the structured sources are kept as written.
//!    A container "of" something is read as its content ("tube of toothpaste" ->
//!    toothpaste): that is what people ask for; a "toy car" is a toy. A structured
//!    source's compound is read by its final part only when the words before it name no
//!    object: a container of stuff is that stuff ("peanut butter jar", "milk carton"), any
//!    other compound of two things is a thing of its own, kept as written ("coffee
//!    machine" is no machine like a fax machine, a "soap bar" no bar, a "shoe box" no
//!    shoe). One word WordNet spells as two is read as those two ("coffeemaker").
//! 3. A WordNet reading must be an object (under artifact, food or plant, and not a
//!    structure such as a house or stairs): "mouse" the animal and "dust" are not classes. A reading that the closed schema already knows
//!    ("electric toothbrush" -> toothbrush) adds the source name as a synonym of that
//!    class instead of a new class; so does a reading that is a room or a location.
//! 4. Names with the same first WordNet sense are one class ("dishtowel", "dish towel",
//!    "tea towel"), named by the spelling with the most placed records; the synset's
//!    other lemmas whose most frequent sense it is become its synonyms ("skillet":
//!    frying pan, frypan; but not "top" for the spinning top).
//!
//! 5. ConceptNet names any concept, so its names are read warily: a place, surface or
//!    building material is no class (a road, the ceiling, concrete); a concept outside
//!    the household excerpt's objects ([`crate::conceptnet::CONCEPTS`]) needs WordNet's
//!    first sense to be an object, two assertions placing it, and must not be a category
//!    above three or more classes ("equipment").
//!
//! Reference objects are every class (a thing next to the object is a thing), plus the
//! closed schema's own reference objects (car). The classes' WordNet kinds, for the
//! corpus's `kin` instances, are written beside by [`crate::taxonomy::Taxonomy::derive`].

use crate::report::BuildReport;
use crate::{build, BuildError, BuildOptions, Progress};
use clarifind_core::schema::{FeatureType, Value};
use clarifind_core::Schema;
use clarifind_parse::wordnet::WordNet;
use clarifind_parse::{LexiconSources, Parser};
use std::collections::{BTreeMap, BTreeSet};

/// Sources whose names are free text (brands, adjectives), read only through WordNet.
const FREE_TEXT: &[&str] = &[
    "tidybot",
    "visual_genome",
    "conceptnet",
    crate::conceptnet::CONCEPTS,
];

/// Sources whose names are any concept of a crowd-sourced graph, not objects some
/// dataset lists ("work", "call" and "copy" are placed in offices): a name becomes a
/// class only when WordNet's first sense of it is an object and two assertions place it.
const STRICT: &[&str] = &[crate::conceptnet::CONCEPTS];
const STRICT_MIN_PLACED: usize = 2;
/// WordNet regions that a graph's object may not be a class from: places, surfaces and
/// building materials are artifacts a robot does not fetch (a road, a ceiling, concrete).
const GRAPH_NOT_OBJECTS: &[&str] = &[
    "way#6",
    "surface#1",
    "building_material#1",
    "facility#1",
    "excavation#3",
    "opening#10",
];
/// A graph concept (`STRICT`) at most `CATEGORY_STEPS` hypernym steps above
/// `CATEGORY_MEMBERS` other classes is a category of classes ("receptacle", "equipment"),
/// not a thing to fetch; one or two kinds below it ("drill": electric drill) leave it a
/// thing. (The household excerpt's categories stay: people do ask for the cutlery.)
const CATEGORY_STEPS: usize = 3;
const CATEGORY_MEMBERS: usize = 3;
/// Graph sources, whose objects are any artifact: `GRAPH_NOT_OBJECTS` applies to them.
const GRAPH: &[&str] = &[crate::conceptnet::SOURCE, crate::conceptnet::CONCEPTS];

/// WordNet regions that are artifacts but not things a robot fetches: buildings, rooms,
/// stairs (structure#1).
const NOT_OBJECTS: &[&str] = &["structure#1"];

/// A class the vocabulary adds, with where its name came from.
#[derive(Debug, Clone, PartialEq)]
pub struct NewClass {
    pub name: String,
    pub synonyms: Vec<String>,
    /// Placed records per source, before the vocabulary existed.
    pub placed: BTreeMap<String, usize>,
}

#[derive(Debug, Clone, Default)]
pub struct Vocabulary {
    pub classes: Vec<NewClass>,
    /// Source names read as a class the closed schema already has: class -> names.
    pub synonyms_of_known: BTreeMap<String, BTreeSet<String>>,
    /// Names left out, and why: reason -> names.
    pub dropped: BTreeMap<&'static str, BTreeSet<String>>,
}

/// Spelling -> source -> placed records.
type Spellings = BTreeMap<String, BTreeMap<String, usize>>;

impl Vocabulary {
    fn drop(&mut self, why: &'static str, name: &str) {
        self.dropped
            .entry(why)
            .or_default()
            .insert(name.to_string());
    }
}

/// How WordNet reads one source name.
enum Reading {
    /// A phrase WordNet has, with its first object sense.
    Sense(String, u64),
    /// A structured source's name that WordNet lacks, kept as written.
    Verbatim(String),
    Dropped(&'static str),
}

fn read_name(wn: &WordNet, name: &str, free_text: bool, strict: bool) -> Reading {
    // "bottle of shampoo", "tube of toothpaste": people ask for the content.
    if let Some((_, content)) = name.split_once(" of ") {
        if !content.contains(" of ") {
            return read_name(wn, content, free_text, strict);
        }
    }
    let words: Vec<&str> = name.split(' ').filter(|w| !w.is_empty()).collect();
    // "toy car", "toy hammer": a toy, kept with the toys (the parser reads them so too).
    if words.len() > 1 && clarifind_parse::KIND_MODIFIERS.contains(&words[0]) {
        return read_name(wn, words[0], free_text, strict);
    }
    for start in 0..words.len() {
        let phrase = words[start..].join(" ");
        let senses = wn.noun_senses(&phrase);
        if senses.is_empty() {
            continue;
        }
        // The first two senses, as the lexicon does (the first only when strict); the
        // first object sense wins.
        let object = |s: u64| is_object(wn, s);
        let tried = if strict { 1 } else { 2 };
        return match senses.iter().take(tried).find(|&&s| object(s)) {
            // A structured source's compound whose own words WordNet lacks: its head
            // alone ("jar", "machine") is read only when the words before it name no
            // object. "peanut butter jar" is what "jar of peanut butter" is, the
            // content; a "coffee machine" and a "shower door" are no machine or door of
            // any kind, but things of their own, kept as written.
            Some(&s) if start > 0 && !free_text && names_an_object(wn, &words[..start]) => {
                let modifier = words[..start].join(" ");
                if wn.is_below(s, CONTAINER) {
                    if let Reading::Sense(p, c) = read_name(wn, &modifier, free_text, strict) {
                        if STUFF.iter().any(|k| wn.is_below(c, k)) {
                            return Reading::Sense(p, c);
                        }
                    }
                }
                Reading::Verbatim(name.to_string())
            }
            Some(&s) => Reading::Sense(phrase, s),
            None if start == 0 => Reading::Dropped("not an object in WordNet"),
            // A trailing word that is no object ("... set", "... mix"): keep the whole
            // name when the source is structured.
            None if !free_text => Reading::Verbatim(name.to_string()),
            None => Reading::Dropped("not an object in WordNet"),
        };
    }
    // One word that WordNet spells as two ("coffeemaker": coffee maker, "motherboard"):
    // the same thing, which another source may name in WordNet's spelling.
    if let [word] = words.as_slice() {
        let split = (2..word.len().saturating_sub(1))
            .filter(|&i| word.is_char_boundary(i))
            .map(|i| format!("{} {}", &word[..i], &word[i..]))
            .find(|p| !wn.noun_senses(p).is_empty());
        if let Some(Reading::Sense(p, s)) = split.map(|p| read_name(wn, &p, free_text, strict)) {
            if p.contains(' ') {
                return Reading::Sense(p, s);
            }
        }
    }
    if free_text {
        Reading::Dropped("free text with no WordNet noun")
    } else {
        Reading::Verbatim(name.to_string())
    }
}

/// A WordNet sense a class may have: under artifact, food, plant, cleansing agent or
/// medicine, and not a structure.
fn is_object(wn: &WordNet, s: u64) -> bool {
    wn.in_region(s, "class") && !NOT_OBJECTS.iter().any(|k| wn.is_below(s, k))
}

/// The WordNet kind whose compounds ("honey jar", "milk carton") name their content,
/// when that is stuff (`STUFF`): a "shoe box", a "desk caddy" and a "mop bucket" hold no
/// shoe, desk or mop one asks for by the box's name.
const CONTAINER: &str = "container#1";
const STUFF: &[&str] = &[
    "food#1",
    "food#2",
    "substance#1",
    "cleansing_agent#1",
    "medicine#2",
];

/// Whether the words before a compound's head name an object ("coffee", "shower",
/// "toothbrush"): the first WordNet sense of some final part of them, or of one of them,
/// is one. ("heavy duty", "flat", "anti slip": no object; nor a material, "glass",
/// "copper", "toilet paper", which WordNet files under paper: a glass lantern is a lantern,
/// and a toilet paper hanger, alas, still a hanger.)
fn names_an_object(wn: &WordNet, modifier: &[&str]) -> bool {
    let first_is_object = |p: &str| wn.noun_senses(p).first().is_some_and(|&s| is_object(wn, s));
    (0..modifier.len())
        .any(|i| first_is_object(&modifier[i..].join(" ")) || first_is_object(modifier[i]))
}

/// A known class that `phrase` names a kind of, by its own words and by WordNet:
/// "table knife" and "tablefork" end with a class name that is at most two hypernym
/// steps above them. ("dish towel" stays a class of its own: towel is no class here.)
fn kind_of_known(wn: &WordNet, base: &Schema, phrase: &str, sense: Option<u64>) -> Option<String> {
    let s = sense?;
    let class = base.type_id("class")?;
    base.feature_type(class)
        .values
        .iter()
        .filter(|v| phrase.len() > v.name.len() && phrase.ends_with(v.name.as_str()))
        .find(|v| {
            wn.noun_senses(&v.name)
                .iter()
                .take(2)
                .any(|&a| wn.is_within(s, a, 2))
        })
        .map(|v| v.name.clone())
}

/// Builds the corpus on `base` and proposes the classes to add.
pub fn propose(
    base: &Schema,
    opts: &BuildOptions,
    wn: &WordNet,
    progress: &Progress,
) -> Result<(Vocabulary, BuildReport), BuildError> {
    let b = build(base, opts, progress)?;
    let parser = Parser::with_sources(base, LexiconSources::SCHEMA);
    let mut vocab = Vocabulary::default();
    // group key -> its sense, and spelling -> placed count per source.
    let mut groups: BTreeMap<String, (Option<u64>, Spellings)> = BTreeMap::new();
    for (source, names) in &b.report.unmapped_objects {
        let free = FREE_TEXT.contains(&source.as_str());
        let strict = STRICT.contains(&source.as_str());
        for (name, &[_, placed]) in names {
            if placed == 0 {
                vocab.drop("never placed in a room or at a location", name);
                continue;
            }
            if strict && placed < STRICT_MIN_PLACED {
                vocab.drop("a graph concept placed once", name);
                continue;
            }
            let (phrase, sense) = match read_name(wn, name, free, strict) {
                Reading::Sense(p, s) => (p, Some(s)),
                Reading::Verbatim(p) => (p, None),
                Reading::Dropped(why) => {
                    vocab.drop(why, name);
                    continue;
                }
            };
            let known = parser
                .values_named(&phrase, "class")
                .into_iter()
                .next()
                .or_else(|| kind_of_known(wn, base, &phrase, sense));
            if let Some(known) = known {
                vocab
                    .synonyms_of_known
                    .entry(known)
                    .or_default()
                    .insert(name.clone());
                continue;
            }
            let place = ["room", "location"]
                .iter()
                .any(|t| !parser.values_named(&phrase, t).is_empty());
            if place {
                vocab.drop("a room or location of the schema", name);
                continue;
            }
            let key = match sense {
                Some(s) => format!("wn:{s}"),
                None => format!("name:{phrase}"),
            };
            let g = groups
                .entry(key)
                .or_insert_with(|| (sense, BTreeMap::new()));
            *g.1.entry(phrase.clone())
                .or_default()
                .entry(source.clone())
                .or_default() += placed;
            if name != &phrase {
                g.1.entry(name.clone()).or_default();
            }
        }
    }
    let mut taken: BTreeSet<String> = BTreeSet::new();
    let known = |w: &str| {
        ["class", "room", "location"]
            .iter()
            .any(|t| !parser.values_named(w, t).is_empty())
    };
    // Every class's sense, to tell a category from a thing.
    let class_senses: Vec<u64> = groups
        .values()
        .filter_map(|(s, _)| *s)
        .chain(base.type_id("class").into_iter().flat_map(|c| {
            base.feature_type(c)
                .values
                .iter()
                .filter_map(|v| wn.noun_senses(&v.name).first().copied())
                .collect::<Vec<_>>()
        }))
        .collect();
    for (_, (sense, spellings)) in groups {
        let total = |m: &BTreeMap<String, usize>| m.values().sum::<usize>();
        let only = |of: &[&str]| {
            spellings
                .values()
                .flat_map(|m| m.iter())
                .filter(|(_, n)| **n > 0)
                .all(|(src, _)| of.contains(&src.as_str()))
        };
        if let (true, Some(s)) = (only(GRAPH), sense) {
            let why = if GRAPH_NOT_OBJECTS.iter().any(|k| wn.is_below(s, k)) {
                Some("a graph concept that is a place or surface")
            } else if only(STRICT)
                && class_senses
                    .iter()
                    .filter(|&&c| c != s && wn.is_within(c, s, CATEGORY_STEPS))
                    .count()
                    >= CATEGORY_MEMBERS
            {
                Some("a graph concept that is a category of classes")
            } else {
                None
            };
            if let Some(why) = why {
                for n in spellings.keys() {
                    vocab.drop(why, n);
                }
                continue;
            }
        }
        // The most placed spelling names the class; ties go to the shorter, then a-z.
        let Some(name) = spellings
            .iter()
            .max_by(|a, b| {
                total(a.1)
                    .cmp(&total(b.1))
                    .then(b.0.len().cmp(&a.0.len()))
                    .then(b.0.cmp(a.0))
            })
            .map(|(n, _)| n.clone())
        else {
            continue;
        };
        if !taken.insert(name.clone()) {
            continue;
        }
        let mut placed: BTreeMap<String, usize> = BTreeMap::new();
        for counts in spellings.values() {
            for (s, n) in counts {
                *placed.entry(s.clone()).or_default() += n;
            }
        }
        let mut synonyms: BTreeSet<String> =
            spellings.keys().filter(|s| **s != name).cloned().collect();
        if let Some(s) = sense {
            // Only lemmas whose most frequent sense is this one: "top" is first the
            // upper part of a thing, not the spinning top.
            for l in wn.lemmas(s) {
                if l != name && !known(&l) && wn.noun_senses(&l).first() == Some(&s) {
                    synonyms.insert(l);
                }
            }
        }
        vocab.classes.push(NewClass {
            name,
            synonyms: synonyms.into_iter().collect(),
            placed,
        });
    }
    // A synonym shared by two new classes would make the lexicon ambiguous: keep it
    // only where it is the class's own name, else on neither.
    let names: BTreeSet<String> = vocab.classes.iter().map(|c| c.name.clone()).collect();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for c in &vocab.classes {
        for s in &c.synonyms {
            *seen.entry(s.clone()).or_default() += 1;
        }
    }
    for c in &mut vocab.classes {
        c.synonyms
            .retain(|s| !names.contains(s) && seen.get(s).copied() == Some(1));
    }
    Ok((vocab, b.report))
}

/// The open schema: `base` with the new classes, their synonyms, and the source names
/// read as known classes; reference objects = every class plus `base`'s own.
pub fn open_schema(
    base: &Schema,
    vocab: &Vocabulary,
) -> Result<Schema, clarifind_core::SchemaError> {
    let mut types: Vec<FeatureType> = base.types().to_vec();
    let class_t = types.iter().position(|t| t.name == "class");
    let ref_t = types.iter().position(|t| t.name == "reference object");
    if let Some(ci) = class_t {
        for v in &mut types[ci].values {
            if let Some(extra) = vocab.synonyms_of_known.get(&v.name) {
                for s in extra {
                    if !v.synonyms.contains(s) && *s != v.name {
                        v.synonyms.push(s.clone());
                    }
                }
            }
        }
        for c in &vocab.classes {
            types[ci].values.push(Value {
                name: c.name.clone(),
                synonyms: c.synonyms.clone(),
            });
        }
    }
    if let (Some(ci), Some(ri)) = (class_t, ref_t) {
        let classes = types[ci].values.clone();
        let refs = &mut types[ri].values;
        for c in classes {
            if !refs.iter().any(|r| r.name == c.name) {
                refs.push(c);
            }
        }
    }
    Schema::new("open-household".into(), types)
}

#[cfg(test)]
mod tests {
    use super::{read_name, Reading};
    use clarifind_parse::wordnet::WordNet;
    use std::path::Path;

    fn wordnet() -> Option<WordNet> {
        let dir = Path::new("/usr/share/wordnet");
        if !dir.join("data.noun").exists() {
            eprintln!("skipped: WordNet is not installed (apt-get install wordnet-base)");
            assert!(std::env::var("CI").is_err(), "CI must install wordnet-base");
            return None;
        }
        Some(WordNet::load(dir).expect("installed WordNet loads"))
    }

    fn read(wn: &WordNet, name: &str, free_text: bool) -> String {
        match read_name(wn, name, free_text, false) {
            Reading::Sense(p, _) => format!("sense {p}"),
            Reading::Verbatim(p) => format!("verbatim {p}"),
            Reading::Dropped(why) => format!("dropped {why}"),
        }
    }

    /// How a structured source's compound that WordNet lacks is read: by its head only
    /// when the words before it name no object; a container of stuff as the stuff; a
    /// thing of its own kept as written; one word WordNet spells as two, as those two.
    #[test]
    fn compounds_are_read_by_what_their_modifier_names() {
        let Some(wn) = wordnet() else { return };
        // The head, when the modifier is no object: "heavy duty", "flat".
        assert_eq!(read(&wn, "heavy duty gloves", false), "sense gloves");
        assert_eq!(read(&wn, "flat screwdriver", false), "sense screwdriver");
        // A container of stuff is the stuff, as "jar of peanut butter" is.
        assert_eq!(read(&wn, "peanut butter jar", false), "sense peanut butter");
        assert_eq!(read(&wn, "milk carton", false), "sense milk");
        assert_eq!(read(&wn, "liquid soap bottle", false), "sense liquid soap");
        // A container of a thing, and a thing named by another thing, are their own.
        assert_eq!(read(&wn, "shoe box", false), "verbatim shoe box");
        assert_eq!(read(&wn, "mop bucket", false), "verbatim mop bucket");
        assert_eq!(
            read(&wn, "coffee machine", false),
            "verbatim coffee machine"
        );
        assert_eq!(
            read(&wn, "toothbrush holder", false),
            "verbatim toothbrush holder"
        );
        assert_eq!(read(&wn, "soap bar", false), "verbatim soap bar");
        // Free text (brands, adjectives) keeps its head: it has no name of its own.
        assert_eq!(read(&wn, "coffee machine", true), "sense machine");
        // One word, two in WordNet.
        assert_eq!(read(&wn, "coffeemaker", false), "sense coffee maker");
    }
}
