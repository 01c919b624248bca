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
//! 3. A WordNet reading must be an object (under artifact, food, plant, cleansing agent,
//!    medicine or paper goods, and not a building or a part of one such as a room, a wall
//!    or a door): "mouse" the animal and "dust" are not classes. A source that lists its
//!    households' objects (the datasets, TidyBot) vouches for its names: any of their
//!    senses may be the object one ("plunger" is a person twice, then the tool), stuff
//!    counts (glue, bleach, ice), and a name WordNet knows only otherwise ("coin", a
//!    possession) is kept as written. A compound's head alone is read in its two
//!    common senses. A plural WordNet has as a word ("shoes") is read as its singular too.
//!    A reading that the closed schema already knows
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
//!    first sense to be an object and must not be a category above three or more classes
//!    ("equipment").
//!
//! Reference objects are every class (a thing next to the object is a thing), plus the
//! closed schema's own reference objects (car). The classes' WordNet kinds, for the
//! corpus's `kin` instances, are written beside by [`crate::taxonomy::Taxonomy::derive`].

use crate::mapping::Mapping;
use crate::report::BuildReport;
use crate::{build, BuildError, BuildOptions, Progress};
use clarifind_core::schema::{FeatureType, Value};
use clarifind_core::Schema;
use clarifind_parse::wordnet::WordNet;
use clarifind_parse::{LexiconSources, Parser};
use std::collections::{BTreeMap, BTreeSet};

/// The table of `data/mappings/vocabulary.toml` that moves a closed-schema synonym to an
/// added class.
const SYNONYMS_MOVED: &str = "synonyms_moved";
/// The tables of `data/mappings/vocabulary.toml` whose words, beginning a name, say what
/// kind of thing it names ("lego car": a toy), the second only before an animal's name
/// ("stuffed monkey": a teddy bear).
const KINDS: &str = "kinds";
const KINDS_OF_ANIMALS: &str = "kinds_of_animals";

/// Sources whose names are free text (brands, adjectives), read only through WordNet.
const FREE_TEXT: &[&str] = &[
    "tidybot",
    "visual_genome",
    "conceptnet",
    crate::conceptnet::CONCEPTS,
];

/// Sources whose names are any concept of a crowd-sourced graph, not objects some
/// dataset lists ("work" and "copy" are placed in offices): a name becomes a class only
/// when WordNet's first sense of it is an object. One assertion placing it is enough: two
/// were asked for until the 2026-12-17 build, which dropped 857 names, battery chargers,
/// dishcloths, hair gel and pills among them, for every store or engine it kept out.
const STRICT: &[&str] = &[crate::conceptnet::CONCEPTS];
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

/// WordNet regions that are artifacts but not things a robot fetches: buildings and their
/// parts (rooms, walls, doors, windows, floors), enclosures, shelters, shops. Other structures
/// are things: a picture frame or a towel rack (framework), a plug, a cork or a tampon
/// (obstruction).
const NOT_OBJECTS: &[&str] = &[
    "building#1",
    "area#5",
    "housing#1",
    "partition#1",
    "barrier#1",
    "window#1",
    "floor#2",
    "enclosure#1",
    "shelter#1",
    "mound#4",
    "tower#1",
    "place_of_business#1",
];
/// Paper goods are objects though WordNet files them under paper, a material: toilet
/// paper, tissues, notepads, cards.
const PAPER: &str = "paper#1";
/// Sources that list the objects of their households (datasets, TidyBot's scenarios),
/// unlike a graph of any concepts: a name of theirs is an object by the source's word, so
/// any of its senses may be the object one ("plunger": a person twice, then the tool), and
/// a substance is stuff the household keeps (glue, bleach, salt).
fn lists_objects(source: &str) -> bool {
    !GRAPH.contains(&source) && source != "visual_genome"
}
/// The stuff a listed name may be: substances (glue, bleach) and solids (ice).
const LISTED_STUFF: &[&str] = &["substance#1", "solid#1"];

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
    /// Synonyms of the closed schema that name an added class instead: word -> class
    /// (`[synonyms_moved]` of `data/mappings/vocabulary.toml`).
    pub synonyms_moved: BTreeMap<String, String>,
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

/// How a source reads its names: free text (brands, adjectives), strict (a graph of any
/// concepts), and whether it lists its households' objects ([`lists_objects`]).
#[derive(Debug, Clone, Copy)]
struct SourceKind {
    free_text: bool,
    strict: bool,
    listed: bool,
}

fn read_name(wn: &WordNet, name: &str, kind: SourceKind) -> Reading {
    let SourceKind {
        free_text, strict, ..
    } = kind;
    // "bottle of shampoo", "tube of toothpaste": people ask for the content.
    if let Some((_, content)) = name.split_once(" of ") {
        if !content.contains(" of ") {
            return read_name(wn, content, kind);
        }
    }
    let words: Vec<&str> = name.split(' ').filter(|w| !w.is_empty()).collect();
    // "toy car", "toy hammer": a toy, kept with the toys (the parser reads them so too).
    if words.len() > 1 && clarifind_parse::KIND_MODIFIERS.contains(&words[0]) {
        return read_name(wn, words[0], kind);
    }
    for start in 0..words.len() {
        let phrase = words[start..].join(" ");
        let senses = noun_senses(wn, &phrase);
        if senses.is_empty() {
            continue;
        }
        // The first two senses, as the lexicon does (the first only when strict), and the
        // first object sense wins. A listed source's whole name is an object by the
        // source's word, in any sense and as stuff too; a compound's head alone ("pad" of
        // "mouse pad", "card" of "graphics card") is read in its common senses only, else
        // the compound is kept as written.
        let whole = start == 0;
        let listed = kind.listed && whole;
        let object = |s: u64| match (whole, listed) {
            (true, true) => is_object(wn, s) || is_stuff(wn, s),
            (true, false) => is_object(wn, s),
            (false, _) => is_common_object(wn, s),
        };
        let tried = match (listed, strict) {
            (true, _) => senses.len(),
            (false, true) => 1,
            (false, false) => 2,
        };
        return match senses.iter().take(tried).find(|&&s| object(s)) {
            // A structured source's compound whose own words WordNet lacks: its head
            // alone ("jar", "machine") is read only when the words before it name no
            // object. "peanut butter jar" is what "jar of peanut butter" is, the
            // content; a "coffee machine" and a "shower door" are no machine or door of
            // any kind, but things of their own, kept as written.
            Some(&s) if start > 0 && !free_text && names_an_object(wn, &words[..start]) => {
                let modifier = words[..start].join(" ");
                if wn.is_below(s, CONTAINER) {
                    if let Reading::Sense(p, c) = read_name(wn, &modifier, kind) {
                        if STUFF.iter().any(|k| wn.is_below(c, k)) {
                            return Reading::Sense(p, c);
                        }
                    }
                }
                Reading::Verbatim(name.to_string())
            }
            Some(&s) => Reading::Sense(phrase, s),
            // A listed object that WordNet knows only otherwise ("coin": a possession,
            // "calendar", "board game": an act) is the source's thing, kept as written;
            // unless WordNet says it is a building or a part of one.
            None if listed && !senses.iter().any(|&s| not_object(wn, s)) => {
                Reading::Verbatim(name.to_string())
            }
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
        if let Some(Reading::Sense(p, s)) = split.map(|p| read_name(wn, &p, kind)) {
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

/// Whether `lemma` is a plural WordNet lists as a word of this sense while its singular
/// means something else first ("glasses" are spectacles, a "glass" is first the
/// material): the lexicon reads it as written, so it may name the class though its
/// folded form is known.
fn own_plural(wn: &WordNet, lemma: &str, sense: u64) -> bool {
    let folded: Vec<String> = lemma.split(' ').map(clarifind_parse::text::canon).collect();
    let folded = folded.join(" ");
    folded != lemma && wn.noun_senses(&folded).first() != Some(&sense)
}

/// A WordNet sense a class may have: under artifact, food, plant, cleansing agent,
/// medicine or paper, and not a building or a part of one.
fn is_object(wn: &WordNet, s: u64) -> bool {
    (wn.in_region(s, "class") || wn.is_below(s, PAPER)) && !not_object(wn, s)
}

/// An object in the sense of the WordNet regions the lexicon uses (no paper goods): what a
/// compound's head alone must be.
fn is_common_object(wn: &WordNet, s: u64) -> bool {
    wn.in_region(s, "class") && !not_object(wn, s)
}

fn not_object(wn: &WordNet, s: u64) -> bool {
    NOT_OBJECTS.iter().any(|k| wn.is_below(s, k))
}

/// A substance or a solid, an object when a source lists it (glue, bleach, ice).
fn is_stuff(wn: &WordNet, s: u64) -> bool {
    LISTED_STUFF.iter().any(|k| wn.is_below(s, k)) && !not_object(wn, s)
}

/// A phrase's noun senses, and its singular's when WordNet has the plural as a word of its
/// own: "shoes" is first a situation ("in her shoes"), then, as "shoe", footwear.
fn noun_senses(wn: &WordNet, phrase: &str) -> Vec<u64> {
    let mut senses = wn.noun_senses(phrase).to_vec();
    let (head, last) = phrase.rsplit_once(' ').unwrap_or(("", phrase));
    for singular in [last.strip_suffix('s'), last.strip_suffix("es")]
        .into_iter()
        .flatten()
    {
        let one = if head.is_empty() {
            singular.to_string()
        } else {
            format!("{head} {singular}")
        };
        for &s in wn.noun_senses(&one) {
            if !senses.contains(&s) {
                senses.push(s);
            }
        }
    }
    senses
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
/// "copper", "paper": a glass lantern is a lantern. Paper goods are things: a toilet paper
/// hanger is no hanger.)
fn names_an_object(wn: &WordNet, modifier: &[&str]) -> bool {
    // Paper itself is a material ("paper box": a box), its goods are things ("toilet
    // paper hanger").
    let paper = wn.sense_key(PAPER).ok();
    let first_is_object = |p: &str| {
        wn.noun_senses(p)
            .first()
            .is_some_and(|&s| is_object(wn, s) && Some(s) != paper)
    };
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

/// The kind a name's first words say it is ([`KINDS`], [`KINDS_OF_ANIMALS`]), when other
/// words follow them.
fn kind_named<'m>(wn: &WordNet, moves: &'m Mapping, name: &str) -> Option<&'m str> {
    if let Some(class) = kind_marked(moves, name) {
        return Some(class);
    }
    let (class, rest) = marked(moves, KINDS_OF_ANIMALS, name)?;
    let first = *wn.noun_senses(rest).first()?;
    wn.is_below(first, "animal#1").then_some(class)
}

/// The kind that the first words of a source name say it is, whatever follows them
/// ([`KINDS`]: "lego car", "rc truck": a toy); `vocabulary` is the mapping file
/// `data/mappings/vocabulary.toml`.
pub fn kind_marked<'m>(vocabulary: &'m Mapping, name: &str) -> Option<&'m str> {
    marked(vocabulary, KINDS, name).map(|(class, _)| class)
}

/// The class of `table` whose word begins `name` before other words, and those words.
fn marked<'m, 'n>(moves: &'m Mapping, table: &str, name: &'n str) -> Option<(&'m str, &'n str)> {
    moves.keys(table).find_map(|marker| {
        let rest = name.strip_prefix(marker)?.strip_prefix(' ')?;
        Some((moves.get(table, marker)?, rest))
    })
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
    let moves = Mapping::load(opts.mappings.as_deref(), "vocabulary", base).map_err(Box::new)?;
    for word in moves.keys(SYNONYMS_MOVED) {
        if let Some(class) = moves.get(SYNONYMS_MOVED, word) {
            vocab
                .synonyms_moved
                .insert(word.to_string(), class.to_string());
        }
    }
    // group key -> its sense, and spelling -> placed count per source.
    let mut groups: BTreeMap<String, (Option<u64>, Spellings)> = BTreeMap::new();
    for (source, names) in &b.report.unmapped_objects {
        let kind = SourceKind {
            free_text: FREE_TEXT.contains(&source.as_str()),
            strict: STRICT.contains(&source.as_str()),
            listed: lists_objects(source),
        };
        for (name, &[_, placed]) in names {
            if placed == 0 {
                vocab.drop("never placed in a room or at a location", name);
                continue;
            }
            let reading = match kind_named(wn, &moves, name) {
                Some(class) => read_name(wn, class, kind),
                None => read_name(wn, name, kind),
            };
            let (phrase, sense) = match reading {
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
                if l != name
                    && (!known(&l) || own_plural(wn, &l, s))
                    && wn.noun_senses(&l).first() == Some(&s)
                {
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
    // With fewer sources the class may not be added: the word then keeps its closed
    // schema's reading, and the report says so.
    let unplaced: Vec<String> = vocab
        .synonyms_moved
        .iter()
        .filter(|(_, class)| !names.contains(*class))
        .map(|(word, _)| word.clone())
        .collect();
    for word in unplaced {
        vocab.synonyms_moved.remove(&word);
        vocab.drop("a synonym to move whose class no source adds", &word);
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
            let mut synonyms = c.synonyms.clone();
            for (word, class) in &vocab.synonyms_moved {
                if *class == c.name && !synonyms.contains(word) {
                    synonyms.push(word.clone());
                }
            }
            types[ci].values.push(Value {
                name: c.name.clone(),
                synonyms,
            });
        }
    }
    // A moved word leaves the closed schema's classes and reference objects ("monitor"
    // no longer the TV) before the reference objects copy the classes.
    for t in types
        .iter_mut()
        .filter(|t| t.name == "class" || t.name == "reference object")
    {
        for v in &mut t.values {
            v.synonyms.retain(|s| {
                vocab
                    .synonyms_moved
                    .get(s)
                    .is_none_or(|class| *class == v.name)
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
    use super::{kind_marked, kind_named, read_name, Reading, SourceKind};
    use clarifind_parse::wordnet::WordNet;
    use std::path::Path;

    /// The first words of a name may say what kind of thing it is, but only before other
    /// words; "stuffed" and "plush" only before an animal's name.
    #[test]
    fn a_names_first_words_may_say_its_kind() {
        let schema = clarifind_core::Schema::paper();
        let moves = crate::mapping::Mapping::load(None, "vocabulary", &schema).unwrap();
        assert_eq!(kind_marked(&moves, "remote control car"), Some("toy"));
        assert_eq!(kind_marked(&moves, "rc truck"), Some("toy"));
        assert_eq!(kind_marked(&moves, "lego duplo set"), Some("toy"));
        // Alone, the words are their own thing; inside a word, no marker at all.
        assert_eq!(kind_marked(&moves, "remote control"), None);
        assert_eq!(kind_marked(&moves, "lego"), None);
        assert_eq!(kind_marked(&moves, "legos"), None);
        assert_eq!(kind_marked(&moves, "rcd"), None);
        let Some(wn) = wordnet() else { return };
        assert_eq!(
            kind_named(&wn, &moves, "stuffed monkey"),
            Some("teddy bear")
        );
        assert_eq!(kind_named(&wn, &moves, "plush zebra"), Some("teddy bear"));
        assert_eq!(kind_named(&wn, &moves, "stuffed peppers"), None);
        assert_eq!(kind_named(&wn, &moves, "stuffed olive"), None);
        assert_eq!(kind_named(&wn, &moves, "rc car"), Some("toy"));
    }

    fn wordnet() -> Option<WordNet> {
        let dir = Path::new("/usr/share/wordnet");
        if !dir.join("data.noun").exists() {
            eprintln!("skipped: WordNet is not installed (apt-get install wordnet-base)");
            assert!(std::env::var("CI").is_err(), "CI must install wordnet-base");
            return None;
        }
        Some(WordNet::load(dir).expect("installed WordNet loads"))
    }

    /// A dataset's name (`free_text` false) or a TidyBot scenario's; both list objects.
    fn read(wn: &WordNet, name: &str, free_text: bool) -> String {
        let kind = SourceKind {
            free_text,
            strict: false,
            listed: true,
        };
        read_as(wn, name, kind)
    }

    fn read_as(wn: &WordNet, name: &str, kind: SourceKind) -> String {
        match read_name(wn, name, kind) {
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

    /// A listed object is read in whichever WordNet sense makes it one, a graph's concept
    /// in its first; paper goods are objects, other stuff only when listed; a plural that
    /// WordNet has as a word of its own is also read as its singular.
    #[test]
    fn listed_objects_are_read_in_any_sense_graph_concepts_in_their_first() {
        let Some(wn) = wordnet() else { return };
        let graph = SourceKind {
            free_text: true,
            strict: true,
            listed: false,
        };
        // "plunger" and "rake" are persons first, then the tools.
        assert_eq!(read(&wn, "plunger", false), "sense plunger");
        assert_eq!(read(&wn, "rake", true), "sense rake");
        assert_eq!(
            read_as(&wn, "rake", graph),
            "dropped not an object in WordNet"
        );
        // Paper goods, under paper (a material), from any source.
        assert_eq!(read(&wn, "toilet paper", false), "sense toilet paper");
        assert_eq!(read_as(&wn, "toilet paper", graph), "sense toilet paper");
        // Stuff is an object when a source lists it, not when a graph names it.
        assert_eq!(read(&wn, "glue", true), "sense glue");
        assert_eq!(
            read_as(&wn, "glue", graph),
            "dropped not an object in WordNet"
        );
        // "shoes" is first a situation; as "shoe", footwear.
        assert_eq!(read(&wn, "shoes", true), "sense shoes");
        // Listed, no object sense, no building: the source's thing, as written.
        assert_eq!(read(&wn, "coin", false), "verbatim coin");
        assert_eq!(
            read(&wn, "house", false),
            "dropped not an object in WordNet"
        );
        // A compound's head is read in its common senses: a mouse pad is no notepad.
        assert_eq!(read(&wn, "mouse pad", false), "verbatim mouse pad");
        // A paper good names an object, so a toilet paper hanger is no hanger; paper
        // itself is a material, so a paper box is a box.
        assert_eq!(
            read(&wn, "toilet paper hanger", false),
            "verbatim toilet paper hanger"
        );
        assert_eq!(read(&wn, "paper box", false), "sense box");
        // Structures that are things: a picture frame, a tampon (a plug).
        assert_eq!(read(&wn, "picture frame", false), "sense picture frame");
        assert_eq!(read(&wn, "tampons", false), "sense tampons");
    }

    /// A plural WordNet lists as a word of the class's sense names it though its folded
    /// form is known ("glasses": spectacles, "glass" first the material); a plural of the
    /// same sense as its singular, or a singular, does not need to.
    #[test]
    fn a_plural_of_its_own_sense_may_name_a_class() {
        let Some(wn) = wordnet() else { return };
        let spectacles = wn.noun_senses("spectacles")[0];
        assert_eq!(wn.noun_senses("glasses").first(), Some(&spectacles));
        assert!(super::own_plural(&wn, "glasses", spectacles));
        let knife = wn.noun_senses("knife")[0];
        assert!(!super::own_plural(&wn, "knives", knife));
        assert!(!super::own_plural(&wn, "knife", knife));
    }

    /// A synonym `[synonyms_moved]` lists leaves the paper's classes and reference objects
    /// for the added class, in both types; the other synonyms stay where they were.
    #[test]
    fn a_moved_synonym_names_the_added_class_not_the_papers() {
        use super::{open_schema, NewClass, Vocabulary};
        use clarifind_core::Schema;
        let base = Schema::paper();
        let mut vocab = Vocabulary::default();
        vocab.classes.push(NewClass {
            name: "computer monitor".into(),
            synonyms: vec![],
            placed: Default::default(),
        });
        vocab
            .synonyms_moved
            .insert("monitor".into(), "computer monitor".into());
        let open = open_schema(&base, &vocab).expect("the open schema is valid");
        for type_name in ["class", "reference object"] {
            let t = open.feature_type(open.type_id(type_name).expect("type exists"));
            let synonyms = |name: &str| {
                t.values
                    .iter()
                    .find(|v| v.name == name)
                    .map(|v| v.synonyms.clone())
                    .unwrap_or_else(|| panic!("{type_name} {name} exists"))
            };
            assert!(
                !synonyms("tv").contains(&"monitor".to_string()),
                "{type_name}"
            );
            assert!(
                synonyms("tv").contains(&"television".to_string()),
                "{type_name}"
            );
            assert_eq!(synonyms("computer monitor"), vec!["monitor"], "{type_name}");
        }
        // The paper's schema itself is untouched: "monitor" is still its TV.
        let tv = base.feature_type(base.type_id("class").expect("class type"));
        assert!(tv
            .values
            .iter()
            .any(|v| v.name == "tv" && v.synonyms.contains(&"monitor".into())));
    }
}
