//! Description text -> evidence.
//!
//! The paper split each expression into main and relative clauses with spaCy and took the
//! class, colour, material, fullness and cleanliness from the main noun phrase and
//! reference objects from the rest. This parser does the same with a small phrase
//! grammar, which is enough for referring expressions ("the black bottle with an orange
//! lid next to the sink"):
//!
//! 1. Tokens are split into segments at relation markers ("next to", "with", "on",
//!    "that", ...) and at punctuation. Segments before any marker are *main* segments.
//! 2. Schema phrases are matched longest-first within each segment (plurals folded,
//!    synonyms from the schema, small typos corrected).
//! 3. The object's class is the last class word of the first main segment that has one
//!    (its head noun: "glass bottle" is a bottle); earlier words take their attribute
//!    reading ("glass" -> material). Attributes come from main and relative clauses. An
//!    artifact's name right before the head noun, in a compound the schema lacks, is what
//!    the object is kept by: a reference object ("shower gel": gel by a shower). A class
//!    word right before "of", ahead of the head noun, says what holds the object ("a glass
//!    of water" is water, not made of glass); what it is "made of" is its material.
//! 4. In spatial segments ("on the counter", "next to the sink") rooms and locations are
//!    read as such, and the segment's head noun as a reference object; after "with", only
//!    a head noun counts ("with the knife": reference; "with an orange lid": ignored);
//!    after "for", only an artifact's name, as for a compound's modifier ("the remote for
//!    the tv": by the tv; "the pot for pasta": ignored).
//!
//! Everything not used is reported, so the caller can say what was not understood.

use crate::lexicon::{Lexicon, LexiconSources};
use crate::text::{canon, is_boundary, is_stopword, tokenize};
use clarifind_core::{Evidence, Feature, Origin, Schema, TypeId, ValueId};
use serde::Serialize;

/// Nouns that, before another object's name, say what kind of thing it is: a toy car,
/// a toy hammer and a toy spatula are toys (and are kept with the toys), not a car, a
/// hammer or a spatula. (TidyBot's scenarios name 20 such toys.)
pub const KIND_MODIFIERS: &[&str] = &["toy"];

/// Words that say what the object is not: every word read after one, up to the next
/// punctuation, "but", or the next "and" or relation marker once a word has been negated
/// ("or" carries it on), is ruled out rather than used ("the cup that is not dirty", "a
/// fork that isn't in the kitchen", "the mug, not the blue one"). Contractions come
/// without their apostrophe, as the tokenizer writes them. "without" is a relation marker
/// that negates the same way. A negating word before a verb negates nothing
/// (`negates_what_follows`). Descriptions and answers read negations alike ([`Negation`]).
pub const NEGATORS: &[&str] = &[
    "not", "no", "never", "isnt", "arent", "wasnt", "werent", "dont", "doesnt", "didnt", "cannot",
    "cant", "nor", "neither",
];

/// Words that may stand between a negating word and what it negates ("not the blue one",
/// "not very dirty").
const NEGATION_GAP: &[&str] = &[
    "a", "an", "the", "my", "your", "his", "her", "its", "our", "their", "this", "that", "these",
    "those", "any", "very", "really", "quite", "so", "too", "at", "all", "even", "be", "been",
];

/// Whether the negating word at `i` negates what follows: the next word past
/// [`NEGATION_GAP`] is one the word lists read, or starts a relation marker ("isn't in
/// the kitchen"). A verb there is what is negated, the person's doing and not the object:
/// "I can't find my keys" asks for the keys, "I don't know where the remote is" for the
/// remote.
fn negates_what_follows(tokens: &[String], i: usize, lexicon: &Lexicon) -> bool {
    let Some(next) = (i + 1..tokens.len()).find(|&j| !NEGATION_GAP.contains(&tokens[j].as_str()))
    else {
        return false;
    };
    !is_boundary(&tokens[next])
        && (lexicon.lookup(&canon(&tokens[next])).is_some()
            || marker_at(tokens, next).is_some()
            || (next + 1 < tokens.len()
                && lexicon
                    .lookup(&format!(
                        "{} {}",
                        canon(&tokens[next]),
                        canon(&tokens[next + 1])
                    ))
                    .is_some()))
}

/// Where a reading of tokens stands with negation: whether the words read now are said of
/// what the object is not, and whether one has been since the negating word.
#[derive(Debug, Default)]
pub(crate) struct Negation {
    on: bool,
    negated_one: bool,
}

impl Negation {
    /// Takes token `i` into account before it is read; true when it is a negating word,
    /// which is then read as nothing else.
    pub(crate) fn at(&mut self, tokens: &[String], i: usize, lexicon: &Lexicon) -> bool {
        let t = tokens[i].as_str();
        if is_boundary(t) || t == "but" || (t == "and" && self.negated_one) {
            self.on = false;
        }
        if !NEGATORS.contains(&t) {
            return false;
        }
        if negates_what_follows(tokens, i, lexicon) {
            *self = Self {
                on: true,
                negated_one: false,
            };
        }
        true
    }

    /// At a relation marker: one after a negated word ends the negation, unless it is
    /// "or" ("not in the kitchen or the dining room": neither); "without" starts one.
    fn at_marker(&mut self, word: &str) {
        if self.negated_one && word != "or" {
            self.on = false;
        }
        if word == "without" {
            *self = Self {
                on: true,
                negated_one: false,
            };
        }
    }

    /// Whether the words read now are negated.
    pub(crate) fn is_on(&self) -> bool {
        self.on
    }

    /// Whether a word read now is negated (and, if so, that one has been).
    pub(crate) fn read_one(&mut self) -> bool {
        self.negated_one |= self.on;
        self.on
    }
}

/// The [`Found::backoff`] of a value read as the only one of its type the description did
/// not rule out: "not dirty" is clean.
pub const NOT_RULED_OUT: &str = "the one value not ruled out";

/// Pronouns that, after a function word the schema also names ("can", "will"), make it a
/// verb: "can you find the remote" asks for a remote, not a can.
const SUBJECT_PRONOUNS: &[&str] = &["you", "i", "we", "he", "she", "they", "it", "u"];

/// The [`Found::backoff`] of a reference object read from a compound's modifier: the
/// "dish" of "dish soap".
pub const COMPOUND_MODIFIER: &str = "compound modifier";

/// The [`Found::backoff`] of a class read from what a thing of a kind made for another
/// thing serves (`data/lexicon/wordnet-accessories.tsv`): "the toothbrush charger", "the
/// charger for the toothbrush" are looked for where the toothbrush is; `text` is then the
/// whole name.
pub const ACCESSORY_OF: &str = "what it serves";

/// The [`Found::backoff`] of a class read as a word's or a compound's WordNet kin ("mop":
/// a broom; "nail polish": lipstick).
const WORDNET_KIN: &str = "WordNet kin";

/// The [`Found::backoff`] of a class read as one of the kind a word names, the one
/// nearest to it in word vectors ("ornament", WordNet's decoration: the decor).
pub const WORDNET_KIND: &str = "the WordNet kind it names";

/// The [`FoundKind::backoff`] of a word or two read as any class of a kind ConceptNet
/// names members of ("toiletries": "soap IsA toiletry", "toothbrush IsA toiletry", ...).
pub const ANY_OF_CONCEPTNET_KIND: &str = "any class of the kind ConceptNet names it";

/// The [`FoundKind::backoff`] of a thing named only by what it is for ("the writing
/// supplies": a head of `data/lexicon/generic-heads.txt` after its purpose), read as any
/// class ConceptNet says is used for that ("pen UsedFor write", "pencil UsedFor write").
pub const ANY_USED_FOR: &str = "any class ConceptNet says is used for what it names";

/// The [`Found::backoff`] of a compound read through its other spelling: "nail file" as
/// WordNet's "nailfile", "hairspray" as its "hair spray".
pub const OTHER_SPELLING: &str = "its other spelling";

/// The [`Found::backoff`] of a location read from what the object is next to: "the bag
/// next to the coffee table" is found by looking at the coffee table, a piece of furniture
/// that no reference object names (a reference object, "next to the sink", stays one).
pub const NEAR_PLACE: &str = "the place it is next to";

/// A closed compound is split only into parts of at least this many letters: "hairspray"
/// is hair and spray, but no two-letter part ("ot", "an") is a word of its own.
const SPLIT_PART_MIN: usize = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum SegmentKind {
    Main,
    /// "that is dirty", "which is red": more about the object itself.
    Relative,
    /// "next to", "near", "beside", "by", "behind", "in front of", "against".
    Near,
    /// "on", "in", "at", "inside", "under", ...: where it is.
    Place,
    /// "with", "without": parts or accompanying objects.
    With,
    /// "for": what the object is used with ("the remote for the tv"), as a compound's
    /// modifier is ("the tv remote").
    For,
}

const MARKERS: &[(&str, SegmentKind)] = &[
    ("right next to", SegmentKind::Near),
    ("next to", SegmentKind::Near),
    ("close to", SegmentKind::Near),
    ("in front of", SegmentKind::Near),
    ("to the left of", SegmentKind::Near),
    ("to the right of", SegmentKind::Near),
    ("left of", SegmentKind::Near),
    ("right of", SegmentKind::Near),
    ("on top of", SegmentKind::Place),
    ("in between", SegmentKind::Near),
    ("near", SegmentKind::Near),
    ("nearby", SegmentKind::Near),
    ("beside", SegmentKind::Near),
    ("besides", SegmentKind::Near),
    ("by", SegmentKind::Near),
    ("behind", SegmentKind::Near),
    ("against", SegmentKind::Near),
    ("between", SegmentKind::Near),
    ("beneath", SegmentKind::Place),
    ("underneath", SegmentKind::Place),
    ("under", SegmentKind::Place),
    ("below", SegmentKind::Place),
    ("above", SegmentKind::Place),
    ("over", SegmentKind::Place),
    ("atop", SegmentKind::Place),
    ("on", SegmentKind::Place),
    ("upon", SegmentKind::Place),
    ("in", SegmentKind::Place),
    ("inside", SegmentKind::Place),
    ("within", SegmentKind::Place),
    ("at", SegmentKind::Place),
    ("from", SegmentKind::Place),
    ("with", SegmentKind::With),
    ("without", SegmentKind::With),
    ("for", SegmentKind::For),
    // "a cup made of glass": what it is made of is more about the object, never the
    // object ("glass" is a class too).
    ("made of", SegmentKind::Relative),
    ("made out of", SegmentKind::Relative),
    ("made from", SegmentKind::Relative),
    ("that", SegmentKind::Relative),
    ("which", SegmentKind::Relative),
    ("who", SegmentKind::Relative),
    ("it is", SegmentKind::Relative),
    // A subject pronoun after the object starts a relative clause without "that" ("the
    // pan I cooked eggs in": a pan, not eggs); before it, the object is still found, in
    // the clause ("I need the red cup").
    ("i", SegmentKind::Relative),
    ("you", SegmentKind::Relative),
    ("we", SegmentKind::Relative),
    ("he", SegmentKind::Relative),
    ("she", SegmentKind::Relative),
    ("they", SegmentKind::Relative),
    ("its", SegmentKind::Relative),
];

/// A feature found in the text, with the words it came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Found {
    pub feature: Feature,
    /// The words as written.
    pub text: String,
    /// Matched after correcting a typo.
    pub corrected: bool,
    /// Read through a back-off ("WordNet kin", "word vectors", "head noun") because no word
    /// list names it as a class, or (a reference object) from the modifier of a compound
    /// the schema lacks ([`COMPOUND_MODIFIER`]; `text` is then the whole compound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backoff: Option<&'static str>,
    /// The thing itself, when the class is what it serves ([`ACCESSORY_OF`]: "the
    /// toothbrush charger" is a battery charger, looked for where the toothbrush is): what
    /// a robot's perception should look for, while the knowledge models are asked about the
    /// class.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<Feature>,
}

/// A kind of thing the description names instead of a thing ("the toiletries"): the
/// object is one of `values`, all of one type (the class), and the models are asked about
/// each ([`clarifind_core::OneOfMixture`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundKind {
    pub values: Vec<Feature>,
    /// The words as written.
    pub text: String,
    /// How the words were read ([`ANY_OF_CONCEPTNET_KIND`], [`ANY_USED_FOR`]).
    pub backoff: &'static str,
}

#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Parsed {
    pub features: Vec<Found>,
    /// A kind of thing named where no class is: the object is one of its classes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<FoundKind>,
    /// Content words that matched nothing in the schema.
    pub unrecognized: Vec<String>,
    /// Words that were recognised but not used, and why.
    pub ignored: Vec<String>,
    /// What the description says the object is not ([`NEGATORS`]): ruled out of the
    /// predictions and of the questions' answers, never used as evidence.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ruled_out: Vec<Found>,
}

impl Parsed {
    /// The evidence for the dialogue, with the description kept for text-reading models.
    pub fn evidence(&self, description: &str) -> Evidence {
        let mut e = Evidence::new().with_description(description.trim());
        for f in &self.features {
            e.push(f.feature, Origin::Description);
        }
        for f in &self.ruled_out {
            e.rule_out(f.feature);
        }
        if let Some(k) = &self.kind {
            e.set_one_of(k.values.iter().copied());
        }
        e
    }

    /// Whether anything was read of what the object is: a feature, or a kind.
    pub fn is_empty(&self) -> bool {
        self.features.is_empty() && self.kind.is_none()
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ParseError {
    #[error("the description is empty")]
    Empty,
    /// Text with no word in it, only punctuation or symbols ("!!!", "?").
    #[error("the description has no words, only punctuation or symbols")]
    NoWords,
    #[error(
        "no word of the description is known ({})",
        nothing_known(unrecognized, ruled_out, function_words)
    )]
    NothingKnown {
        unrecognized: Vec<String>,
        /// What the description says the object is not ("not red"): known words, but no
        /// evidence of what it is.
        ruled_out: Vec<String>,
        /// The other words, read as names of nothing ("the", "a", "it"): said back when
        /// they are all there was, so that the user sees why nothing was read.
        function_words: Vec<String>,
    },
}

fn nothing_known(
    unrecognized: &[String],
    ruled_out: &[String],
    function_words: &[String],
) -> String {
    if !unrecognized.is_empty() {
        format!("not understood: {}", unrecognized.join(", "))
    } else if !ruled_out.is_empty() {
        format!(
            "it says only what the object is not: {}; say what it is, or something it is",
            ruled_out.join(", ")
        )
    } else {
        format!(
            "only words that name no thing, place or property: {}",
            function_words.join(", ")
        )
    }
}

#[derive(Debug, Clone)]
struct Mention {
    readings: Vec<Feature>,
    text: String,
    corrected: bool,
    /// Position among the segment's content words, and whether it is the last one.
    last_content: bool,
    /// The tokens it was read from.
    tokens: std::ops::Range<usize>,
    /// Read through a back-off ([`Found::backoff`]): a compound by its WordNet kin.
    backoff: Option<&'static str>,
    /// Said of what the object is not ([`NEGATORS`]).
    negated: bool,
}

/// `read()` in an `Arc` for a parser that reads the derived lists (WordNet's and
/// ConceptNet's), else the empty value: the corpus readers' parser reads none of them.
fn derived<T: Default>(on: bool, read: impl FnOnce() -> T) -> std::sync::Arc<T> {
    std::sync::Arc::new(if on { read() } else { T::default() })
}

/// The last of the unread words that `keep` lets through (by index and word) and `read`
/// reads, with its index: the back-offs guess from the end of a description, where
/// English puts the head noun.
fn last_unread<T>(
    unrecognized: &[String],
    keep: impl Fn(usize, &String) -> bool,
    read: impl Fn(&String) -> Option<T>,
) -> Option<(usize, T)> {
    unrecognized
        .iter()
        .enumerate()
        .rev()
        .filter(|(i, w)| keep(*i, w))
        .find_map(|(i, w)| read(w).map(|r| (i, r)))
}

/// Whether the word right before the last `word` of `tokens` is one no list reads.
fn follows_unread(tokens: &[String], unrecognized: &[String], word: &str) -> bool {
    tokens
        .iter()
        .rposition(|t| t == word)
        .and_then(|i| i.checked_sub(1))
        .is_some_and(|i| unrecognized.contains(&tokens[i]))
}

/// The forms a purpose may take in ConceptNet: the word as folded and, for a verb's
/// "-ing" form, its stem ("writing": write; "shaving": shave; "swimming": swim), since
/// ConceptNet 4's concepts are lemmatised.
fn purpose_keys(word: &str) -> Vec<String> {
    let mut keys = vec![canon(word)];
    if let Some(stem) = word.strip_suffix("ing").filter(|s| s.len() >= 3) {
        keys.push(stem.to_string());
        keys.push(format!("{stem}e"));
        let b = stem.as_bytes();
        if b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2] {
            keys.push(stem[..stem.len() - 1].to_string());
        }
    }
    keys
}

struct Segment {
    kind: SegmentKind,
    mentions: Vec<Mention>,
    /// The segment's last content word, when no word list reads it ("next to the
    /// fireplace"): the thing a relation names, for [`Parser::back_off_references`].
    unknown_head: Option<String>,
}

/// The description parser for one schema.
#[derive(Debug, Clone)]
pub struct Parser {
    schema: Schema,
    lexicon: Lexicon,
    class: Option<TypeId>,
    reference: Option<TypeId>,
    colour: Option<TypeId>,
    attributes: Vec<TypeId>,
    /// The word-vector back-off for object words no word list names.
    nearest: Option<std::sync::Arc<crate::vectors::NearestClass>>,
    /// The kin back-off: a word no word list names, read as a class of its WordNet kind
    /// (`data/lexicon/wordnet-kin.tsv`), nearest first.
    kin: std::sync::Arc<std::collections::HashMap<String, Vec<(ValueId, usize)>>>,
    /// Words that name a WordNet kind too broad for kin, with the classes below it
    /// (`data/lexicon/wordnet-kinds.tsv`, [`crate::wordnet::KinReadings::kinds`]).
    kinds: std::sync::Arc<std::collections::HashMap<String, Vec<(ValueId, usize)>>>,
    /// Kinds of things ConceptNet names members of, by their folded words
    /// (`data/lexicon/conceptnet-kinds.tsv`): a description naming one is any of them.
    conceptnet_kinds: std::sync::Arc<std::collections::HashMap<String, Vec<ValueId>>>,
    /// What things ConceptNet says are used for, by the purpose's folded word
    /// (`data/lexicon/conceptnet-purposes.tsv`), and the heads that name a thing only by
    /// its purpose (`data/lexicon/generic-heads.txt`): "the writing supplies".
    purposes: std::sync::Arc<std::collections::HashMap<String, Vec<ValueId>>>,
    generic_heads: std::sync::Arc<std::collections::HashSet<String>>,
    /// Words never guessed as objects, by typo or vectors: animals and body parts, and
    /// adjectives that name no thing (`data/lexicon/wordnet-not-objects.txt`).
    not_objects: std::sync::Arc<std::collections::HashSet<String>>,
    /// Of them, the adjectives (`data/lexicon/wordnet-describing.txt`): before a noun they
    /// describe it ("a wet rug"), where an animal or a body part makes a compound with it
    /// ("hair dye").
    describing: std::sync::Arc<std::collections::HashSet<String>>,
    /// Words that, right before the head noun, name what the object is kept by or used
    /// with (`data/lexicon/wordnet-artifacts.txt`; empty without the WordNet word lists).
    artifacts: std::sync::Arc<std::collections::HashSet<String>>,
    /// Classes of a kind of things for another thing (`data/lexicon/wordnet-accessories.tsv`):
    /// a charger, a case, a cover, a stand named by what it serves is where that is.
    accessories: std::sync::Arc<std::collections::HashSet<ValueId>>,
    /// Words with a made-thing, food or substance sense (`data/lexicon/wordnet-things.txt`),
    /// never read as a typo of a schema word: "cutter" is no butter.
    things: std::sync::Arc<std::collections::HashSet<String>>,
    /// Artifact words mostly used as adjectives, which describe the head noun and name
    /// nothing it is kept by (`data/lexicon/wordnet-adjectival.txt`: "spare", "portable").
    adjectival: std::sync::Arc<std::collections::HashSet<String>>,
    /// The head-noun reading ([`Parser::class_headed_by`]). Like the kin back-off it comes
    /// with the WordNet word lists: the corpus readers' parser guesses nothing, so that no
    /// guess becomes training data.
    head_nouns: bool,
    /// The other-spelling readings ([`Parser::joined_compound`], [`Parser::split_compound`]):
    /// with the WordNet word lists too, for the same reason. (The corpus readers would
    /// otherwise read TidyBot's "keychain" as the key chain: a change of the corpus, left
    /// for the next time the models are trained.)
    spellings: bool,
    /// The place read from what the object is next to ([`NEAR_PLACE`]): with the WordNet
    /// word lists too, so that the corpus readers' reading, and with it the training
    /// data, stays as it was.
    near_places: bool,
}

impl Parser {
    pub fn new(schema: &Schema) -> Self {
        Self::with_sources(schema, LexiconSources::ALL)
    }

    pub fn with_sources(schema: &Schema, sources: LexiconSources) -> Self {
        let class = schema.type_id("class");
        let reference = schema.type_id("reference object");
        let colour = schema.type_id("colour");
        let attributes = schema
            .type_ids()
            .filter(|&t| Some(t) != class && Some(t) != reference && !schema.is_target(t))
            .collect();
        Self {
            schema: schema.clone(),
            lexicon: Lexicon::with_sources(schema, sources),
            class,
            reference,
            colour,
            attributes,
            nearest: None,
            kin: derived(sources.wordnet, || {
                crate::wordnet::parse_kin_tsv(crate::lexicon::shipped_kin(schema), schema)
            }),
            kinds: derived(sources.wordnet, || {
                crate::wordnet::parse_kin_tsv(crate::lexicon::shipped_kinds(schema), schema)
            }),
            conceptnet_kinds: derived(sources.wordnet, || {
                crate::lexicon::parse_conceptnet_members(
                    crate::lexicon::shipped_conceptnet_kinds(schema),
                    schema,
                )
            }),
            purposes: derived(sources.wordnet, || {
                crate::lexicon::parse_conceptnet_members(
                    crate::lexicon::shipped_conceptnet_purposes(schema),
                    schema,
                )
            }),
            generic_heads: derived(sources.wordnet, || {
                crate::wordnet::parse_not_objects(crate::lexicon::SHIPPED_GENERIC_HEADS)
            }),
            not_objects: derived(sources.wordnet, || {
                crate::wordnet::parse_not_objects(crate::lexicon::SHIPPED_NOT_OBJECTS)
            }),
            describing: derived(sources.wordnet, || {
                crate::wordnet::parse_not_objects(crate::lexicon::SHIPPED_DESCRIBING)
            }),
            artifacts: derived(sources.wordnet, || {
                crate::wordnet::parse_artifacts(crate::lexicon::SHIPPED_ARTIFACTS)
            }),
            accessories: derived(sources.wordnet, || {
                let names =
                    crate::wordnet::parse_accessories(crate::lexicon::shipped_accessories(schema));
                names
                    .iter()
                    .filter_map(|n| schema.value_id(class?, n))
                    .collect()
            }),
            things: derived(sources.wordnet, || {
                crate::wordnet::parse_artifacts(crate::lexicon::SHIPPED_THINGS)
            }),
            adjectival: derived(sources.wordnet, || {
                crate::wordnet::parse_artifacts(crate::lexicon::SHIPPED_ADJECTIVAL)
            }),
            head_nouns: sources.wordnet,
            spellings: sources.wordnet,
            near_places: sources.wordnet,
        }
    }

    /// Adds the word-vector back-off: a description with no known class reads its last
    /// unknown word as the nearest class (see [`crate::vectors`]).
    pub fn with_vectors(mut self, vectors: crate::vectors::WordVectors) -> Self {
        self.nearest = self.class.map(|c| {
            std::sync::Arc::new(crate::vectors::NearestClass::new(vectors, &self.schema, c))
        });
        self
    }

    /// Whether a class is of a kind made for another thing (a charger, a case, a cover:
    /// [`ACCESSORY_OF`]); none is without the WordNet word lists.
    pub fn is_accessory(&self, class: Feature) -> bool {
        Some(class.type_id) == self.class && self.accessories.contains(&class.value)
    }

    /// Whether the word-vector back-off is loaded.
    pub fn has_vectors(&self) -> bool {
        self.nearest.is_some()
    }

    pub fn lexicon(&self) -> &Lexicon {
        &self.lexicon
    }

    pub fn schema(&self) -> &Schema {
        &self.schema
    }

    /// The values of `type_name` that a whole name can mean ("remote control" -> remote),
    /// by the schema lexicon: names and synonyms, plurals and case folded. Source readers
    /// use it so that common names need no hand-written mapping.
    pub fn values_named(&self, name: &str, type_name: &str) -> Vec<String> {
        let Some(t) = self.schema.type_id(type_name) else {
            return Vec::new();
        };
        let written: Vec<String> = tokenize(name)
            .into_iter()
            .filter(|w| !is_boundary(w))
            .collect();
        if let Some(fs) = self.lexicon.lookup_exact(&written.join(" ")) {
            let named: Vec<String> = fs
                .iter()
                .filter(|f| f.type_id == t)
                .map(|&f| self.schema.value_name(f).to_string())
                .collect();
            if !named.is_empty() {
                return named;
            }
        }
        let words: Vec<String> = written.iter().map(|w| canon(w)).collect();
        self.lexicon
            .of_type(&words.join(" "), t)
            .into_iter()
            .map(|v| self.schema.value_name(Feature::new(t, v)).to_string())
            .collect()
    }

    /// Parses a description; an empty one, or one with no known word, is an error.
    pub fn parse(&self, text: &str) -> Result<Parsed, ParseError> {
        let parsed = self.parse_lenient(text);
        if tokenize(text).iter().all(|t| is_boundary(t)) {
            return Err(if text.trim().is_empty() {
                ParseError::Empty
            } else {
                ParseError::NoWords
            });
        }
        if parsed.is_empty() {
            let ruled_out: Vec<String> = parsed.ruled_out.iter().map(|f| f.text.clone()).collect();
            let read: Vec<&str> = ruled_out
                .iter()
                .flat_map(|t| t.split_whitespace())
                .collect();
            let function_words = tokenize(text)
                .into_iter()
                .filter(|t| {
                    !is_boundary(t)
                        && !parsed.unrecognized.contains(t)
                        && !read.contains(&t.as_str())
                })
                .collect();
            return Err(ParseError::NothingKnown {
                unrecognized: parsed.unrecognized,
                ruled_out,
                function_words,
            });
        }
        Ok(parsed)
    }

    /// Parses without failing: whatever is found, possibly nothing.
    pub fn parse_lenient(&self, text: &str) -> Parsed {
        let tokens = tokenize(text);
        let mut parsed = Parsed::default();
        let segments = self.segments(&tokens, &mut parsed.unrecognized);
        self.interpret(&tokens, &segments, &mut parsed);
        self.back_off(&tokens, &segments, &mut parsed);
        self.back_off_references(&segments, &mut parsed);
        self.read_what_is_left(&mut parsed);
        parsed
    }

    /// A type that takes one value per object, with every value but one ruled out and none
    /// stated, has that one: "not dirty" is clean. (Of three fullness values, "not empty"
    /// leaves two, and only rules one out.)
    fn read_what_is_left(&self, parsed: &mut Parsed) {
        let types: Vec<TypeId> = parsed
            .ruled_out
            .iter()
            .map(|f| f.feature.type_id)
            .filter(|&t| !self.schema.feature_type(t).multi_valued)
            .collect();
        for t in types {
            if parsed.features.iter().any(|f| f.feature.type_id == t) {
                continue;
            }
            let out: Vec<&Found> = parsed
                .ruled_out
                .iter()
                .filter(|f| f.feature.type_id == t)
                .collect();
            let left: Vec<ValueId> = (0..self.schema.num_values(t))
                .map(ValueId)
                .filter(|&v| !out.iter().any(|f| f.feature.value == v))
                .collect();
            if let [v] = left.as_slice() {
                let text = out
                    .iter()
                    .map(|f| format!("not {}", f.text))
                    .collect::<Vec<_>>()
                    .join(", ");
                parsed.features.push(Found {
                    feature: Feature::new(t, *v),
                    text,
                    corrected: false,
                    backoff: Some(NOT_RULED_OUT),
                    object: None,
                });
            }
        }
    }

    /// With no class found, the last unknown word that WordNet places beside a class (its
    /// kin) is read as that class: "the mop" is a broom's kin, a cleaning implement. Else
    /// the last unknown word that lies near a class in the vector space is read as that
    /// class: in "the ipad on the desk" it is the object.
    fn back_off(&self, tokens: &[String], segments: &[Segment], parsed: &mut Parsed) {
        let Some(class) = self.class else {
            return;
        };
        if parsed.kind.is_none() && self.read_purpose(tokens, class, parsed) {
            return;
        }
        if parsed.kind.is_some() || parsed.features.iter().any(|f| f.feature.type_id == class) {
            return;
        }
        let read_as_class = |parsed: &mut Parsed, text: String, v, how| {
            parsed.features.insert(
                0,
                Found {
                    feature: Feature::new(class, v),
                    text,
                    corrected: false,
                    backoff: Some(how),
                    object: None,
                },
            );
        };
        let read_as_kind = |parsed: &mut Parsed, text: String, values: Vec<ValueId>| {
            parsed.kind = Some(FoundKind {
                values: values.into_iter().map(|v| Feature::new(class, v)).collect(),
                text,
                backoff: ANY_OF_CONCEPTNET_KIND,
            });
        };
        // English compounds are head-final: an unknown word right before another unknown
        // word, or before a word read as a thing or a place, modifies it, and is no guess
        // at the object ("the spirit level" is a level, whatever the spirit is near to;
        // "the blorft ipad" is an ipad; "the drying rack" is a rack, the shelf, not a
        // thing "drying" lies near).
        let names_a_thing = |next: &str| {
            parsed.features.iter().any(|f| {
                !self.attributes.contains(&f.feature.type_id)
                    && f.text.split_whitespace().next() == Some(next)
            })
        };
        // A verb's participle before a relation marker starts a clause about the object
        // ("the ipad charging on the desk", "the vaseline sitting next to the sink"): it
        // is no head noun the word before it modifies, nor a guess at the object. A word
        // WordNet has as a thing may be a noun there ("the icing in the fridge").
        let is_participle = |word: &str| {
            (word.ends_with("ing") || word.ends_with("ed"))
                && !self.is_wordnet_thing(word)
                && tokens
                    .iter()
                    .rposition(|t| t == word)
                    .is_some_and(|i| i + 1 < tokens.len() && marker_at(tokens, i + 1).is_some())
        };
        // The word after `word`, and whether it too is unread and no participle.
        let next_of = |word: &str| {
            tokens
                .iter()
                .rposition(|t| t == word)
                .and_then(|i| tokens.get(i + 1))
        };
        let next_unread =
            |next: &String| parsed.unrecognized.contains(next) && !is_participle(next);
        let before_unknown =
            |word: &str| next_of(word).is_some_and(|next| next_unread(next) || names_a_thing(next));
        // What a "next to" names is beside the object, never the object ("the
        // thingamajig next to the fireplace" is no fireplace): see back_off_references.
        let near_head = |word: &String| {
            segments
                .iter()
                .any(|s| s.kind == SegmentKind::Near && s.unknown_head.as_ref() == Some(word))
        };
        let guessable: Vec<bool> = parsed
            .unrecognized
            .iter()
            .map(|w| !before_unknown(w) && !is_participle(w) && !near_head(w))
            .collect();
        // A head that names a thing only by what it is for ("supplies", "stuff") is no
        // guess at a class by itself: "the office supplies" are no essential oil. It may
        // still head a compound the vectors read ("the pet supplies").
        let alone = |w: &String| !self.generic_heads.contains(w.as_str());
        // A kind of thing ConceptNet names members of ("the toiletries": soap, a
        // toothbrush, ...; "the kitchen utensils") is any of them: two words ending in an
        // unread head first, then one unread word.
        let two_words = tokens.windows(2).rev().find_map(|w| {
            let (first, head) = (&w[0], &w[1]);
            parsed
                .unrecognized
                .iter()
                .position(|u| u == head)
                .filter(|&i| guessable[i])?;
            let key = format!("{} {}", canon(first), canon(head));
            let values = self.conceptnet_kinds.get(&key)?;
            Some((first.clone(), head.clone(), values.clone()))
        });
        if let Some((first, head, values)) = two_words {
            parsed.unrecognized.retain(|w| *w != first && *w != head);
            read_as_kind(parsed, format!("{first} {head}"), values);
            return;
        }
        // One word, unless an unread word before it makes a compound of it: a modifier
        // narrows a kind to a thing that is none of its members (a power strip is no
        // ribbon, though a ribbon is a strip), left to the compound readings below.
        let one_word = last_unread(
            &parsed.unrecognized,
            |i, w| {
                guessable[i]
                    && alone(w)
                    && !self.is_no_object(w)
                    && !follows_unread(tokens, &parsed.unrecognized, w)
            },
            |w| self.conceptnet_kinds.get(&canon(w)).cloned(),
        );
        if let Some((i, values)) = one_word {
            let word = parsed.unrecognized.remove(i);
            read_as_kind(parsed, word, values);
            return;
        }
        let kin = last_unread(
            &parsed.unrecognized,
            |i, w| guessable[i] && alone(w),
            |w| self.kin_of(w),
        );
        if let Some((i, v)) = kin {
            let word = parsed.unrecognized.remove(i);
            read_as_class(parsed, word, v, WORDNET_KIN);
            return;
        }
        if let Some(n) = &self.nearest {
            let found = last_unread(
                &parsed.unrecognized,
                |i, w| guessable[i] && alone(w) && !self.is_no_object(w),
                |w| n.nearest(w).map(|(v, _)| v),
            );
            if let Some((i, v)) = found {
                let word = parsed.unrecognized.remove(i);
                read_as_class(parsed, word, v, "word vectors");
                return;
            }
            // A compound of two words neither of which is read as a thing ("hair dye",
            // or "drying rack", whose rack is only a place): the sum of its words'
            // vectors lies nearer its kind than either word does (hair colour 0.86,
            // towel rack 0.88), so the last such compound is read as that class. Its
            // modifier may be a body part or an animal ("hair dye", "cat litter"), not
            // an adjective ("a wet rug" is the floor), and its head is no animal; each
            // word has a vector of its own, or the compound would be one word's guess.
            // The head is a word of its own, unread or read alone as a place or a thing
            // ("rack"), never the first word of a longer reading ("kitchen" of "kitchen
            // table").
            let head_unread = |head: &String| {
                (parsed.unrecognized.contains(head) && !is_participle(head))
                    || parsed
                        .features
                        .iter()
                        .any(|f| !self.attributes.contains(&f.feature.type_id) && f.text == *head)
            };
            let compound = tokens.windows(2).rev().find_map(|w| {
                let (first, head) = (&w[0], &w[1]);
                if !parsed.unrecognized.contains(first)
                    || self.describing.contains(&canon(first))
                    || self.is_no_object(head)
                    || !head_unread(head)
                    || !(n.has_vector(first) && n.has_vector(head))
                {
                    return None;
                }
                let text = format!("{first} {head}");
                n.nearest(&text)
                    .map(|(v, _)| (first.clone(), head.clone(), text, v))
            });
            if let Some((first, head, text, v)) = compound {
                parsed.unrecognized.retain(|w| *w != first && *w != head);
                read_as_class(parsed, text, v, "word vectors");
                return;
            }
            // A word that names a kind too broad for kin ("ornament", WordNet's
            // decoration) and lies near no class is one of the kind's classes: the one
            // nearest to it, without a floor, since WordNet vouches for each.
            let kind = last_unread(
                &parsed.unrecognized,
                |i, w| guessable[i] && alone(w) && !self.is_no_object(w),
                |w| self.nearest_of_kind(w),
            );
            if let Some((i, v)) = kind {
                let word = parsed.unrecognized.remove(i);
                read_as_class(parsed, word, v, WORDNET_KIND);
                return;
            }
        }
        // A word read as another type's value may be the head noun of a class: "the
        // sponge" (a material) is a dish sponge, "the rug" (a floor) a throw rug. With no
        // class anywhere, the last such word that ends exactly one class's name is also
        // read as that class (the other reading stays); a head shared by several classes
        // (table, glass) says none of them, and one after a word nothing reads may be the
        // head of a compound the schema does not know ("yoga mat" is no place mat), so it
        // is left as it was. A reference object is what the object is by, never the object:
        // in "the ipad on the desk" the desk is no reception desk.
        let head = if self.head_nouns {
            last_plain_word(parsed, self.reference, |w| {
                if follows_unread(tokens, &parsed.unrecognized, w) {
                    None
                } else {
                    self.class_headed_by(class, w)
                }
            })
        } else {
            None
        };
        if let Some((word, v)) = head {
            read_as_class(parsed, word, v, "head noun");
            return;
        }
        if let Some(n) = &self.nearest {
            // A noun that WordNet reads only as an attribute names a thing too: bleach is
            // white, but "the bleach" is bleach. With no class anywhere, the last such word
            // is also read as the class nearest to it (the attribute stays).
            let noun = last_plain_word(parsed, None, |w| {
                if self.lexicon.is_derived(&canon(w)) {
                    n.nearest(w).map(|(v, _)| v)
                } else {
                    None
                }
            });
            if let Some((word, v)) = noun {
                read_as_class(parsed, word, v, "word vectors");
                return;
            }
        }
        // Last, a compound whose head nothing reads, not even the vectors ("the makeup
        // remover"): its modifier's kin stands in for it, as a modifier the word lists
        // name does ("furniture polish" is read as furniture when "polish" is unknown):
        // makeup is lipstick's kin, and the remover is kept where the makeup is. The head
        // is a word of its own that no list reads (a place's or an attribute's word, as
        // the rack of "drying rack", keeps the compound its own thing).
        let modifier = last_unread(
            &parsed.unrecognized,
            |_, w| !near_head(w) && !self.is_no_object(w) && next_of(w).is_some_and(next_unread),
            |w| self.kin_of(w),
        );
        if let Some((i, v)) = modifier {
            let word = parsed.unrecognized.remove(i);
            read_as_class(parsed, word, v, WORDNET_KIN);
        }
    }

    /// Whether a phrase the word lists name as a class is an attribute's word before that
    /// same class's name ("red cutting board", "plastic cutting board", "dark brown
    /// leather jacket": a source's name kept as a synonym): then the words are read one
    /// by one, so the colour or material the person said is not lost in the synonym. The
    /// phrase begins with words read only as attributes, or by no word list, and ends with
    /// words read as that class ("blue nitrile glove": blue, and the glove); one whose rest
    /// names another class ("brown sugar") or no class stays one name.
    fn describes_a_named_class(&self, span: &[String], key: &[String]) -> bool {
        let Some(class) = self.class else {
            return false;
        };
        let classes = |fs: Option<&[Feature]>| -> Vec<Feature> {
            fs.unwrap_or_default()
                .iter()
                .copied()
                .filter(|f| f.type_id == class)
                .collect()
        };
        let whole = classes(self.lexicon.lookup_words(span, key));
        if whole.is_empty() {
            return false;
        }
        // Each word before the class's name is an attribute's or no word list's ("dark"),
        // and one at least an attribute's.
        let reading = |i: usize| self.lexicon.lookup_words(&span[i..=i], &key[i..=i]);
        let attribute = |i: usize| {
            reading(i).is_some_and(|fs| fs.iter().all(|f| self.attributes.contains(&f.type_id)))
        };
        (1..span.len()).any(|j| {
            (0..j).all(|i| reading(i).is_none() || attribute(i))
                && (0..j).any(attribute)
                && classes(self.lexicon.lookup_words(&span[j..], &key[j..])) == whole
        })
    }

    /// The thing a "next to", "near" or "by" names is read as a reference object the way
    /// an unknown object is read as a class, through its WordNet kin, else its word
    /// vector's nearest class ("next to the fireplace": the wood fireplace), when no word
    /// list reads it and the description names no reference object otherwise. A word
    /// never guessed as an object (an animal, a body part, a describing adjective) stays
    /// unread.
    fn back_off_references(&self, segments: &[Segment], parsed: &mut Parsed) {
        let (Some(class), Some(reference)) = (self.class, self.reference) else {
            return;
        };
        if parsed
            .features
            .iter()
            .any(|f| f.feature.type_id == reference)
        {
            return;
        }
        let guess = segments
            .iter()
            .filter(|s| s.kind == SegmentKind::Near)
            .filter_map(|s| s.unknown_head.as_ref())
            .filter(|w| parsed.unrecognized.contains(w) && !self.is_no_object(w))
            .find_map(|w| {
                let (v, how) = match self.kin_of(w) {
                    Some(v) => (v, WORDNET_KIN),
                    None => (self.nearest.as_ref()?.nearest(w)?.0, "word vectors"),
                };
                let name = self.schema.value_name(Feature::new(class, v));
                let r = self.schema.value_id(reference, name)?;
                Some((w.clone(), Feature::new(reference, r), how))
            });
        if let Some((word, feature, how)) = guess {
            parsed.unrecognized.retain(|w| *w != word);
            parsed.features.push(Found {
                feature,
                text: word,
                corrected: false,
                backoff: Some(how),
                object: None,
            });
        }
    }

    /// Whether `word`, written right before an object's name the schema lacks, is read as
    /// what the object is kept by or used with (see [`COMPOUND_MODIFIER`]).
    pub fn is_compound_modifier(&self, word: &str) -> bool {
        self.names_a_keeper(&canon(word))
    }

    /// [`Parser::is_compound_modifier`] of a folded word: an artifact's name that is not
    /// mostly an adjective ("the spare batteries" are spare ones, not kept by a spare tire).
    fn names_a_keeper(&self, folded: &str) -> bool {
        self.artifacts.contains(folded) && !self.adjectival.contains(folded)
    }

    /// A compound the schema lists as a synonym of its head noun's class keeps what its
    /// modifier names: "toilet brush" is one of the brush's names (the corpus reads a
    /// toilet brush, a pastry brush and a brush as one class), and the toilet is what
    /// this brush is kept by, as in a compound the schema lacks ("shower gel"). The
    /// modifier is the artifact word right before the class's name, as written, not
    /// corrected and read by no other type ("pastry", a food, says what the brush is for,
    /// not where it is).
    fn synonym_modifier(&self, class: Feature, m: &Mention) -> Option<Found> {
        let reference = self.reference?;
        if m.corrected || !m.text.contains(char::is_whitespace) {
            return None;
        }
        let name: Vec<String> = self
            .schema
            .value_name(class)
            .split_whitespace()
            .map(canon)
            .collect();
        let folded: Vec<String> = m.text.split_whitespace().map(canon).collect();
        // WordNet's own compounds are kinds of their head, named for what they are or do
        // ("alarm clock", "pill bottle"): the lexicon reads them whole, and where the
        // schema lacks them the compound reading never sees them either.
        if self.lexicon.is_wordnet_compound(&folded.join(" ")) {
            return None;
        }
        let before = folded.len().checked_sub(name.len() + 1)?;
        let modifier = &folded[before];
        // `artifacts` is keyed by the folded word, as `modifier` already is.
        if folded[before + 1..] != name[..] || !self.names_a_keeper(modifier) {
            return None;
        }
        // As in a compound the schema lacks, a word another type reads keeps that
        // reading: a "glass lantern" is a glass one, not one by a glass.
        let readings = self.lexicon.lookup(modifier)?;
        let object = |f: &Feature| f.type_id == reference || Some(f.type_id) == self.class;
        if !readings.iter().all(object) {
            return None;
        }
        let f = readings.iter().copied().find(|f| f.type_id == reference)?;
        (self.schema.value_name(f) != self.schema.value_name(class)).then(|| Found {
            feature: f,
            text: m.text.clone(),
            corrected: false,
            backoff: Some(COMPOUND_MODIFIER),
            object: None,
        })
    }

    /// The one class whose name of several words ends with `word` ("dish sponge" for
    /// "sponge"), if exactly one does.
    fn class_headed_by(&self, class: TypeId, word: &str) -> Option<ValueId> {
        let word = canon(word);
        let mut found = self
            .schema
            .feature_type(class)
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| {
                let words: Vec<&str> = v.name.split_whitespace().collect();
                words.len() > 1 && words.last().is_some_and(|w| canon(w) == word)
            })
            .map(|(i, _)| ValueId(i));
        let first = found.next()?;
        found.next().is_none().then_some(first)
    }

    /// A typo correction's readings, less the objects when the word is never guessed as
    /// one: "parrot" is no carrot, but "yellowed" may still be yellow.
    fn no_object_guessed(&self, word: &str, readings: &[Feature]) -> Vec<Feature> {
        if !self.is_no_object(word) {
            return readings.to_vec();
        }
        let object =
            |f: &Feature| Some(f.type_id) == self.class || Some(f.type_id) == self.reference;
        readings.iter().copied().filter(|f| !object(f)).collect()
    }

    /// Whether WordNet has `word` as a thing of its own: a noun whose kin the kin back-off
    /// reads, an artifact, or a word with any made-thing, food or substance sense. Such a
    /// word is no typo of a schema word ("strainer" is a colander's kin, not "stained"
    /// misspelt; "cutter" is no butter).
    fn is_wordnet_thing(&self, word: &str) -> bool {
        let word = canon(word);
        self.kin.contains_key(&word)
            || self.artifacts.contains(&word)
            || self.things.contains(&word)
    }

    /// Whether WordNet names an animal or a body part first by this word, or it is an
    /// adjective that names no thing: then it is never guessed as an object ("the cat" is
    /// no mouse, "parrot" no typo of carrot, "old" no mother board).
    fn is_no_object(&self, word: &str) -> bool {
        self.not_objects.contains(&canon(word))
    }

    /// A compound of several words that WordNet has as one thing and no word list names
    /// ("nail polish", "extension cord"), read as its kin when no word list reads its
    /// head noun, the last word: the polish and the cord are nothing to the schema, and
    /// reading the compound as "nail" or as the cord's own kin (a clothesline) would lose
    /// what it is. A head read as a class is no bar when the compound has kin: the kin
    /// list has a compound with a class head only when WordNet files it apart from that
    /// class, a made thing of another kind ("hand cream", a toiletry, not the dairy
    /// cream: [`crate::wordnet::derive_kin`]); one the class covers has none and keeps its
    /// head ("sour cream"). A head read only as another type keeps its reading ("bath
    /// mat": word by word, the bath and the floor "mat" names).
    fn compound_kin(&self, folded: &[String]) -> Option<(Feature, &'static str)> {
        let class = self.class?;
        let head = folded.last()?;
        // Checked for every span the word lists miss: the cheap refusals first (a
        // stopword scan costs more than the two hash lookups).
        if !(2..=crate::wordnet::KIN_WORDS).contains(&folded.len())
            || (self.kin.is_empty() && self.kinds.is_empty())
            || self
                .lexicon
                .lookup(head)
                .is_some_and(|readings| !readings.iter().any(|f| f.type_id == class))
        {
            return None;
        }
        let phrase = folded.join(" ");
        // A compound that names a kind ("sport equipment", "measuring instrument") is
        // read as the kind's class nearest to it, as a word naming one is.
        let (list, of_kind) = match self.kin.get(&phrase) {
            Some(kin) => (kin, false),
            None => (self.kinds.get(&phrase)?, true),
        };
        if folded.iter().any(|w| is_stopword(w)) {
            return None; // "a line" is a dress to WordNet, not in "a line of cups"
        }
        Some(if of_kind {
            (
                Feature::new(class, self.nearest_among_kind(&phrase, list)?),
                WORDNET_KIND,
            )
        } else {
            (
                Feature::new(class, self.nearest_kin(&phrase, list)?),
                WORDNET_KIN,
            )
        })
    }

    /// A two-word compound the word lists miss, read as WordNet or a word list writes it,
    /// one word: "nail file" is WordNet's "nailfile" (a file, a tool), not a nail; "tea
    /// pot" the teapot, "pot holder" the potholder, a pad. The one-word form's kin count
    /// only when no word list reads the head noun, as for [`Parser::compound_kin`]: "chess
    /// board" stays the board, though WordNet's "chessboard" lies beside the dartboard.
    fn joined_compound(
        &self,
        written: &[String],
        folded: &[String],
    ) -> Option<(Vec<Feature>, &'static str)> {
        let ([first, _], [modifier, head]) = (written, folded) else {
            return None;
        };
        // Function words join into no compound: "hand it to me" names no tome.
        if !self.spellings || is_stopword(modifier) || is_stopword(head) {
            return None;
        }
        // Checked for every two-word span the word lists miss, so the cheap refusal first:
        // a first word read as an attribute ("silver", "dirty") describes the second.
        if self.lexicon.lookup(modifier).is_some_and(|readings| {
            readings
                .iter()
                .all(|f| self.attributes.contains(&f.type_id))
        }) {
            return None;
        }
        // The head's plural folds as a word's would ("nail files"); the first word stays as
        // written ("clothes pin" is WordNet's "clothespin").
        let joined = format!("{first}{head}");
        if let Some(readings) = self.lexicon.lookup(&joined) {
            return Some((readings.to_vec(), OTHER_SPELLING));
        }
        let class = self.class?;
        let kin = self.kin.get(&joined)?;
        if self.lexicon.lookup(head).is_some() || folded.iter().any(|w| is_stopword(w)) {
            return None;
        }
        let v = self.nearest_kin(&joined, kin)?;
        Some((vec![Feature::new(class, v)], WORDNET_KIN))
    }

    /// A one-word compound the word lists miss, read as WordNet or a word list writes it,
    /// two words: "hairspray" is WordNet's "hair spray" (a toiletry, read by its kin),
    /// "lunchbox" the open vocabulary's "lunch box". Not a word WordNet has whole
    /// ("potholder" is read by its own kin), and the two words' kin count as for a
    /// compound written as two ([`Parser::compound_kin`]: "nightlight" is WordNet's "night
    /// light", a light source beside the room light, not the class "lights"). Of several
    /// splits the one with the longer head is taken.
    fn split_compound(&self, written: &str) -> Option<(Vec<Feature>, &'static str)> {
        if !self.spellings {
            return None;
        }
        let chars: Vec<(usize, char)> = written.char_indices().collect();
        if chars.len() < 2 * SPLIT_PART_MIN
            || !chars.iter().all(|(_, c)| c.is_alphabetic())
            || self.is_wordnet_thing(written)
        {
            return None;
        }
        for &(at, _) in &chars[SPLIT_PART_MIN..=chars.len() - SPLIT_PART_MIN] {
            let (first, head) = (canon(&written[..at]), canon(&written[at..]));
            if is_stopword(&first) || is_stopword(&head) {
                continue;
            }
            let phrase = format!("{first} {head}");
            if let Some(readings) = self.lexicon.lookup(&phrase) {
                return Some((readings.to_vec(), OTHER_SPELLING));
            }
            if let Some((f, how)) = self.compound_kin(&[first, head]) {
                return Some((vec![f], how));
            }
        }
        None
    }

    /// The class a word that names a WordNet kind is read as: of the kind's classes, the
    /// one nearest to it in word vectors; none without vectors.
    fn nearest_of_kind(&self, word: &str) -> Option<ValueId> {
        self.nearest_among_kind(word, self.kinds.get(&canon(word))?)
    }

    /// Of a kind's classes (its lines of the kind back-off), the one nearest to `phrase`
    /// in word vectors; none without vectors.
    fn nearest_among_kind(&self, phrase: &str, kind: &[(ValueId, usize)]) -> Option<ValueId> {
        let members: Vec<ValueId> = kind.iter().map(|(v, _)| *v).collect();
        self.nearest.as_ref()?.nearest_among(phrase, &members)
    }

    /// The class a word is read as through its WordNet kin: the nearest kin, and among
    /// equally near ones the nearest in word vectors (without vectors, the first).
    fn kin_of(&self, word: &str) -> Option<ValueId> {
        self.nearest_kin(word, self.kin.get(&canon(word))?)
    }

    /// A thing named only by what it is for, "the writing supplies", "the hair products":
    /// the last head of `generic-heads.txt` right after a word no list reads, or one they
    /// read as a class ("the painting supplies", "the coffee things": no painting, no
    /// coffee), where no other class is named, is any class ConceptNet says is used for
    /// that word (the head's own reading as a class, "product", is dropped: it says nothing
    /// of the thing). Whether it read one.
    fn read_purpose(&self, tokens: &[String], class: TypeId, parsed: &mut Parsed) -> bool {
        if self.purposes.is_empty() {
            return false;
        }
        let found = tokens.windows(2).rev().find_map(|w| {
            let (purpose, head) = (&w[0], &w[1]);
            if !self.generic_heads.contains(head.as_str()) {
                return None;
            }
            let read_as_class = |word: &String| {
                parsed
                    .features
                    .iter()
                    .position(|f| f.feature.type_id == class && f.text == *word)
            };
            let (read_head, read_purpose) = (read_as_class(head), read_as_class(purpose));
            if read_purpose.is_none() && !parsed.unrecognized.contains(purpose) {
                return None;
            }
            let other_class = parsed.features.iter().enumerate().any(|(i, f)| {
                f.feature.type_id == class && Some(i) != read_head && Some(i) != read_purpose
            });
            if other_class || (read_head.is_none() && !parsed.unrecognized.contains(head)) {
                return None;
            }
            let mut values: Vec<ValueId> = Vec::new();
            for key in purpose_keys(purpose) {
                for v in self.purposes.get(&key).into_iter().flatten() {
                    if !values.contains(v) {
                        values.push(*v);
                    }
                }
            }
            let read: Vec<usize> = read_head.into_iter().chain(read_purpose).collect();
            (values.len() > 1).then(|| (purpose.clone(), head.clone(), read, values))
        });
        let Some((purpose, head, mut read, values)) = found else {
            return false;
        };
        // The same reading twice when the purpose repeats the head ("the kit kit").
        read.sort_unstable();
        read.dedup();
        for i in read.into_iter().rev() {
            parsed.features.remove(i);
        }
        parsed.unrecognized.retain(|w| *w != purpose && *w != head);
        parsed.kind = Some(FoundKind {
            values: values.into_iter().map(|v| Feature::new(class, v)).collect(),
            text: format!("{purpose} {head}"),
            backoff: ANY_USED_FOR,
        });
        true
    }

    /// Of a word's kin (nearest first), the one [`Parser::kin_of`] reads it as.
    fn nearest_kin(&self, word: &str, kin: &[(ValueId, usize)]) -> Option<ValueId> {
        let nearest = kin.first()?.1;
        let tied: Vec<ValueId> = kin
            .iter()
            .take_while(|(_, steps)| *steps == nearest)
            .map(|(v, _)| *v)
            .collect();
        self.nearest
            .as_ref()
            .and_then(|n| n.nearest_among(word, &tied))
            .or_else(|| tied.first().copied())
    }

    fn segments(&self, tokens: &[String], unrecognized: &mut Vec<String>) -> Vec<Segment> {
        let mut segments = vec![Segment {
            kind: SegmentKind::Main,
            mentions: Vec::new(),
            unknown_head: None,
        }];
        let mut pending: Vec<(Mention, usize)> = Vec::new();
        // The last unread content word of the open segment, with its index.
        let mut unknown: Option<(String, usize)> = None;
        let mut content_words = 0usize;
        let close = |segments: &mut Vec<Segment>,
                     pending: &mut Vec<(Mention, usize)>,
                     unknown: &mut Option<(String, usize)>,
                     n: usize| {
            if let Some(seg) = segments.last_mut() {
                for (mut m, idx) in pending.drain(..) {
                    m.last_content = idx + 1 == n;
                    seg.mentions.push(m);
                }
                seg.unknown_head = unknown
                    .take()
                    .filter(|(_, idx)| idx + 1 == n)
                    .map(|(w, _)| w);
            }
        };
        let mut negation = Negation::default();
        let mut i = 0;
        while i < tokens.len() {
            if negation.at(tokens, i, &self.lexicon) {
                i += 1;
                continue;
            }
            if is_boundary(&tokens[i]) {
                close(&mut segments, &mut pending, &mut unknown, content_words);
                content_words = 0;
                segments.push(Segment {
                    kind: SegmentKind::Main,
                    mentions: Vec::new(),
                    unknown_head: None,
                });
                i += 1;
                continue;
            }
            // "the cup and the saucer", "a pen or a pencil": a second thing named after the
            // object is one beside it, as after "with"; after any other marker it is more
            // of the same ("with a pillow and a blanket", "on the table or the chair").
            // Only once the phrase before has named a thing: "a red and a blue cup" is one
            // cup.
            let named_a_thing = pending
                .iter()
                .any(|(m, _)| m.readings.iter().any(|f| Some(f.type_id) == self.class));
            let another = (named_a_thing && coordinated_at(tokens, i)).then(|| {
                let kind = segments.last().map_or(SegmentKind::Main, |s| s.kind);
                (
                    1,
                    if kind == SegmentKind::Main {
                        SegmentKind::With
                    } else {
                        kind
                    },
                )
            });
            if let Some((len, kind)) = marker_at(tokens, i).or(another) {
                negation.at_marker(&tokens[i]);
                close(&mut segments, &mut pending, &mut unknown, content_words);
                content_words = 0;
                segments.push(Segment {
                    kind,
                    mentions: Vec::new(),
                    unknown_head: None,
                });
                i += len;
                continue;
            }
            let mut matched = 0;
            let max = self
                .lexicon
                .max_len()
                .max(crate::wordnet::KIN_WORDS)
                .min(tokens.len() - i);
            for len in (1..=max).rev() {
                let span = &tokens[i..i + len];
                if span.iter().any(|t| is_boundary(t)) {
                    continue;
                }
                // "can you look for the remote": a function word that is also a class
                // name ("can") is the verb when a subject pronoun follows it.
                if len == 1
                    && tokens
                        .get(i + 1)
                        .is_some_and(|t| SUBJECT_PRONOUNS.contains(&t.as_str()))
                    && is_stopword(&span[0])
                {
                    continue;
                }
                let key: Vec<String> = span.iter().map(|t| canon(t)).collect();
                if len > 1 && self.describes_a_named_class(span, &key) {
                    continue;
                }
                // A word list's reading of the other spelling ("pocket book": the
                // pocketbook, a wallet) comes before a WordNet kin's guess.
                let (readings, backoff) = match self.lexicon.lookup_words(span, &key) {
                    Some(readings) => (readings.to_vec(), None),
                    None => match self.joined_compound(span, &key) {
                        Some((readings, OTHER_SPELLING)) => (readings, Some(OTHER_SPELLING)),
                        joined => match self.compound_kin(&key) {
                            Some((f, how)) => (vec![f], Some(how)),
                            None => match joined {
                                Some((readings, how)) => (readings, Some(how)),
                                None => continue,
                            },
                        },
                    },
                };
                pending.push((
                    Mention {
                        readings,
                        text: span.join(" "),
                        corrected: false,
                        last_content: false,
                        tokens: i..i + len,
                        backoff,
                        negated: negation.read_one(),
                    },
                    content_words,
                ));
                content_words += 1;
                matched = len;
                break;
            }
            if matched == 0 {
                let tok = &tokens[i];
                if !is_stopword(tok) {
                    let ish = self
                        .colour
                        .and_then(|c| self.lexicon.ish_colour(&canon(tok), c));
                    // A mention of this one word, read one of the ways below.
                    let negated = negation.is_on();
                    let word = |readings, corrected, backoff| Mention {
                        readings,
                        text: tok.clone(),
                        corrected,
                        last_content: false,
                        tokens: i..i + 1,
                        backoff,
                        negated,
                    };
                    if let Some(readings) = ish {
                        let readings: Vec<Feature> = readings
                            .iter()
                            .copied()
                            .filter(|f| Some(f.type_id) == self.colour)
                            .collect();
                        pending.push((word(readings, false, None), content_words));
                    } else if let Some((readings, how)) = self.split_compound(tok) {
                        pending.push((word(readings, false, Some(how)), content_words));
                    } else if let Some(readings) =
                        (self.nearest.as_ref().is_none_or(|n| !n.is_common_word(tok))
                            && !self.is_wordnet_thing(tok))
                        .then(|| canon(tok))
                        .and_then(|folded| {
                            let (to, readings) = self.lexicon.correct(&folded)?;
                            let own_word = self.nearest.as_ref().is_some_and(|n| {
                                n.is_own_word(tok, to) || n.is_own_word(&folded, to)
                            });
                            (!own_word).then_some(readings)
                        })
                        .map(|readings| self.no_object_guessed(tok, readings))
                        .filter(|readings| !readings.is_empty())
                    {
                        pending.push((word(readings, true, None), content_words));
                    } else {
                        if !negated {
                            unknown = Some((tok.clone(), content_words));
                        }
                        if !unrecognized.contains(tok) {
                            unrecognized.push(tok.clone());
                        }
                    }
                    if pending.last().is_some_and(|(m, _)| m.tokens.start == i) {
                        negation.read_one();
                    }
                    content_words += 1;
                }
                matched = 1;
            }
            i += matched;
        }
        close(&mut segments, &mut pending, &mut unknown, content_words);
        segments
    }

    fn interpret(&self, tokens: &[String], segments: &[Segment], out: &mut Parsed) {
        let schema = &self.schema;
        let is_class = |f: &Feature| Some(f.type_id) == self.class;
        let is_ref = |f: &Feature| Some(f.type_id) == self.reference;
        let is_attr = |f: &Feature| self.attributes.contains(&f.type_id);
        let is_target = |f: &Feature| schema.is_target(f.type_id);
        // What a negated word would have given is what the object is not.
        let push = |out: &mut Parsed, f: Feature, m: &Mention| {
            let list = if m.negated {
                &mut out.ruled_out
            } else {
                &mut out.features
            };
            if !list.iter().any(|x| x.feature == f) {
                list.push(Found {
                    feature: f,
                    text: m.text.clone(),
                    corrected: m.corrected,
                    backoff: m.backoff,
                    object: None,
                });
            }
        };
        // The object's head noun: the last class word of the first main segment with one,
        // else of the first relative clause with one, else of the first "for" segment ("I
        // am looking for my keys"); but a toy car is a toy (a class word of KIND_MODIFIERS
        // earlier in the segment names the kind).
        let head = [SegmentKind::Main, SegmentKind::Relative, SegmentKind::For]
            .iter()
            .find_map(|&kind| {
                segments.iter().enumerate().find_map(|(si, s)| {
                    if s.kind != kind {
                        return None;
                    }
                    // "the cup, not the mug": a negated name is not the object.
                    let last = s
                        .mentions
                        .iter()
                        .rposition(|m| !m.negated && m.readings.iter().any(is_class))?;
                    let kind_word = s.mentions[..last].iter().position(|m| {
                        KIND_MODIFIERS.contains(&canon(&m.text).as_str())
                            && !m.negated
                            && m.readings.iter().any(is_class)
                    });
                    Some((si, kind_word.unwrap_or(last)))
                })
            });
        // Read after the rest, so that the object comes first in what was understood.
        let mut modifiers: Vec<Found> = Vec::new();
        let mut near_places: Vec<Found> = Vec::new();
        let mut served_for: Option<(Feature, String)> = None;
        for (si, seg) in segments.iter().enumerate() {
            for (mi, m) in seg.mentions.iter().enumerate() {
                let ignore = |out: &mut Parsed, why: &str| {
                    let why = if m.negated {
                        "said of what the object is not"
                    } else {
                        why
                    };
                    out.ignored.push(format!("'{}' ({why})", m.text));
                };
                // Room and location words are evidence wherever they stand, except that
                // after "next to" a location word names a reference object ("next to the sink").
                let targets: Vec<Feature> = m.readings.iter().copied().filter(is_target).collect();
                match seg.kind {
                    SegmentKind::For if head.is_some_and(|(hs, _)| hs != si) => {
                        // "the remote for the tv", "the key for the car": the head noun
                        // after "for", an artifact, is what the object is used with and
                        // kept by, as a compound's modifier is; a room or a place is
                        // where ("a towel for the kitchen"); a food or a creature says
                        // nothing of where ("the pot for pasta", "the food for the cat").
                        if !targets.is_empty() {
                            for f in targets {
                                push(out, f, m);
                            }
                            continue;
                        }
                        // The noun phrase's last word is its head, a noun even where the
                        // word is mostly an adjective before a noun ("the batteries for the
                        // remote", not "the remote batteries"): any artifact's name.
                        if m.last_content
                            && !m.corrected
                            && self.artifacts.contains(&canon(&m.text))
                        {
                            if let Some(f) = m.readings.iter().copied().find(is_ref) {
                                push(out, f, m);
                                if !m.negated {
                                    served_for.get_or_insert((f, m.text.clone()));
                                }
                                continue;
                            }
                        }
                        ignore(out, "says what the object is for, not the object");
                    }
                    SegmentKind::Main | SegmentKind::Relative | SegmentKind::For => {
                        if head == Some((si, mi)) {
                            if let Some(f) = m.readings.iter().copied().find(is_class) {
                                push(out, f, m);
                                if let Some(r) = self.synonym_modifier(f, m) {
                                    modifiers.push(r);
                                }
                            }
                            continue;
                        }
                        // "a glass of water", "a box of tissues": a class word right before
                        // "of", ahead of the head noun, says what holds the object or how
                        // much of it there is, and is neither its material nor another
                        // object.
                        let holds_the_object = tokens.get(m.tokens.end).is_some_and(|t| t == "of")
                            && m.readings.iter().any(is_class)
                            && head.is_some_and(|(hs, hm)| hs == si && hm > mi);
                        if holds_the_object {
                            ignore(out, "says what holds the object, not what it is");
                            continue;
                        }
                        let attrs: Vec<Feature> =
                            m.readings.iter().copied().filter(is_attr).collect();
                        if !attrs.is_empty() {
                            for f in attrs {
                                push(out, f, m);
                            }
                        } else if !targets.is_empty() {
                            for f in targets {
                                push(out, f, m);
                            }
                        } else if m.readings.iter().any(is_class) {
                            let head_mention = head.and_then(|(hs, hm)| {
                                segments[hs].mentions.get(hm).map(|h| (hs, hm, h))
                            });
                            let same = head_mention.is_some_and(|(_, _, h)| {
                                h.readings.iter().any(|r| m.readings.contains(r))
                            });
                            if same {
                                continue;
                            }
                            // A compound the schema lacks names the object by what it is
                            // used with or kept by ("shower gel", "dish soap", "laundry
                            // detergent"): the modifier, an artifact written right before the
                            // head noun and not a typo's guess, is read as a reference object
                            // (an "apple laptop" is no laptop by an apple).
                            // Measured on the corpus's compound class names with the
                            // compound held out (`clarifind eval compounds`).
                            let modifier = head_mention
                                .filter(|&(hs, _, h)| {
                                    hs == si
                                        && m.tokens.end == h.tokens.start
                                        && !m.corrected
                                        && !m.negated
                                        && self.is_compound_modifier(&m.text)
                                })
                                .zip(m.readings.iter().copied().find(is_ref));
                            if let Some(((_, _, h), f)) = modifier {
                                if !modifiers.iter().any(|x: &Found| x.feature == f) {
                                    modifiers.push(Found {
                                        feature: f,
                                        text: format!("{} {}", m.text, h.text),
                                        corrected: m.corrected,
                                        backoff: Some(COMPOUND_MODIFIER),
                                        object: None,
                                    });
                                }
                            } else {
                                ignore(out, "a second object name; the description's object is its head noun");
                            }
                        } else {
                            ignore(out, "not a property of the object here");
                        }
                    }
                    SegmentKind::Place | SegmentKind::Near => {
                        let place_targets: Vec<Feature> = if seg.kind == SegmentKind::Near {
                            targets
                                .iter()
                                .copied()
                                .filter(|f| f.type_id == schema.room())
                                .collect()
                        } else {
                            targets.clone()
                        };
                        if !place_targets.is_empty() {
                            for f in place_targets {
                                push(out, f, m);
                            }
                            continue;
                        }
                        if let Some(f) = m.readings.iter().copied().find(is_ref) {
                            if m.last_content
                                || seg.kind == SegmentKind::Near
                                || !is_followed_by_ref(seg, mi, &is_ref)
                            {
                                push(out, f, m);
                                continue;
                            }
                        }
                        // "next to the coffee table": a piece of furniture no reference
                        // object names is where to look, read as the place (below, unless
                        // the description says where the object is).
                        let near_place = (seg.kind == SegmentKind::Near
                            && self.near_places
                            && !m.negated
                            && (m.last_content || !is_followed_by_ref(seg, mi, &is_ref)))
                        .then(|| {
                            targets
                                .iter()
                                .copied()
                                .find(|f| f.type_id == schema.location())
                        })
                        .flatten();
                        if let Some(f) = near_place {
                            near_places.push(Found {
                                feature: f,
                                text: m.text.clone(),
                                corrected: m.corrected,
                                backoff: Some(NEAR_PLACE),
                                object: None,
                            });
                            continue;
                        }
                        if m.readings.iter().any(is_attr) {
                            ignore(out, "describes a nearby thing, not the object");
                        } else {
                            ignore(out, "not a reference object of the schema");
                        }
                    }
                    SegmentKind::With => {
                        // "with an orange lid" describes a part: a colour or material
                        // said of the noun after "with" makes it one ("with the knife"
                        // names a thing beside the object).
                        let described = seg.mentions[..mi]
                            .iter()
                            .any(|x| x.readings.iter().any(is_attr));
                        if m.last_content && !described {
                            if let Some(f) = m.readings.iter().copied().find(is_ref) {
                                push(out, f, m);
                                continue;
                            }
                            if !targets.is_empty() {
                                for f in targets {
                                    push(out, f, m);
                                }
                                continue;
                            }
                        }
                        ignore(out, "describes a part or another thing, not the object");
                    }
                }
            }
        }
        self.read_accessory(out, &mut modifiers, served_for);
        for f in modifiers {
            if !out.features.iter().any(|x| x.feature == f.feature) {
                out.features.push(f);
            }
        }
        // A place the description states ("on the counter, next to the shelf") is where
        // the object is; the furniture beside it says no more. The first of several is
        // read, as a single-valued type takes one value.
        let stated = out
            .features
            .iter()
            .any(|x| x.feature.type_id == schema.location());
        for (i, f) in near_places.into_iter().enumerate() {
            if stated {
                out.ignored.push(format!(
                    "'{}' (a place it is next to; the description says where it is)",
                    f.text
                ));
            } else if i > 0 {
                out.ignored.push(format!(
                    "'{}' (another place it is next to; the first is where to look)",
                    f.text
                ));
            } else {
                out.features.push(f);
            }
        }
    }

    /// A thing of a kind made for another thing (a charger, a case, a cover, a stand:
    /// [`crate::wordnet::derive_accessories`]) that the description names by what it
    /// serves, as a compound's modifier ("the toothbrush charger") or after "for" ("the
    /// charger for the toothbrush"), is looked for where that thing is: the class is the
    /// thing served ([`ACCESSORY_OF`]), not the head noun, whose own rooms are those of
    /// chargers and cases of every kind. Measured on the corpus's compound classes held
    /// out by name (`clarifind eval compounds`), not on the Expression Dataset. A compound
    /// the schema folds into its head's class keeps its modifier the same way
    /// ([`Parser::synonym_modifier`]): "the shampoo bottle" is looked for where the shampoo
    /// is. A head read as a typo keeps its reading, and so does a thing for another such
    /// thing ("the bag case").
    fn read_accessory(
        &self,
        out: &mut Parsed,
        modifiers: &mut Vec<Found>,
        served_for: Option<(Feature, String)>,
    ) {
        let Some(class) = self.class else {
            return;
        };
        let Some(ci) = out.features.iter().position(|x| x.feature.type_id == class) else {
            return;
        };
        let head = &out.features[ci];
        if head.corrected || !self.is_accessory(head.feature) {
            return;
        }
        let served = match modifiers
            .iter()
            .position(|m| m.backoff == Some(COMPOUND_MODIFIER))
        {
            Some(i) => Some((Some(i), modifiers[i].feature, modifiers[i].text.clone())),
            None => served_for.map(|(f, text)| (None, f, format!("{} for {text}", head.text))),
        };
        let Some((at, r, text)) = served else {
            return;
        };
        let Some(v) = self.schema.value_id(class, self.schema.value_name(r)) else {
            return;
        };
        if self.is_accessory(Feature::new(class, v)) {
            return;
        }
        let object = Some(head.feature);
        out.features[ci] = Found {
            feature: Feature::new(class, v),
            text,
            corrected: false,
            backoff: Some(ACCESSORY_OF),
            object,
        };
        match at {
            Some(i) => {
                modifiers.remove(i);
            }
            None => out.features.retain(|x| x.feature != r),
        }
    }
}

/// Whether a later mention of the same segment can be a reference object (then this one
/// is its modifier: "on the kitchen chair").
fn is_followed_by_ref(seg: &Segment, mi: usize, is_ref: &dyn Fn(&Feature) -> bool) -> bool {
    seg.mentions[mi + 1..]
        .iter()
        .any(|m| m.readings.iter().any(is_ref))
}

fn marker_at(tokens: &[String], i: usize) -> Option<(usize, SegmentKind)> {
    // Checked at every token against every marker: compared in place, as collecting each
    // marker's words first cost an allocation per marker and token, and most markers are
    // refused by their first word alone, a prefix comparison.
    let first = tokens[i].as_str();
    MARKERS
        .iter()
        .find_map(|(phrase, kind)| {
            let rest = phrase.strip_prefix(first)?;
            if rest.is_empty() {
                return Some((1, *kind));
            }
            let mut len = 1;
            rest.strip_prefix(' ')?
                .split(' ')
                .all(|w| {
                    len += 1;
                    tokens.get(i + len - 1).is_some_and(|t| t == w)
                })
                .then_some((len, *kind))
        })
        .or_else(|| purpose_at(tokens, i).then_some((1, SegmentKind::For)))
}

/// Whether an "and" or an "or" joins a second noun phrase ("and the saucer", "or a
/// pencil"), not a second word of the same one ("the salt and pepper shaker", "black and
/// white").
fn coordinated_at(tokens: &[String], i: usize) -> bool {
    matches!(tokens[i].as_str(), "and" | "or")
        && tokens
            .get(i + 1)
            .is_some_and(|next| DETERMINERS.contains(&next.as_str()))
}

/// Words that start a noun phrase.
const DETERMINERS: &[&str] = &[
    "the", "a", "an", "my", "your", "his", "her", "our", "their", "its", "this", "that", "these",
    "those", "some",
];

/// Words after which a "to" is no infinitive, besides a determiner's noun phrase ("to the
/// left of the sink"): a person ("hand it to me"), a side, or "to be".
const NOT_AN_INFINITIVE: &[&str] = &[
    "me", "him", "us", "them", "you", "it", "be", "left", "right",
];

/// Whether a "to" starts a purpose ("the pot to make soup in", "a knife to cut the bread"):
/// then what follows says what the object is for, as after "for" ("next to", "close to"
/// are markers of their own and matched first).
fn purpose_at(tokens: &[String], i: usize) -> bool {
    tokens[i] == "to"
        && tokens.get(i + 1).is_some_and(|next| {
            let next = next.as_str();
            !is_boundary(next) && !DETERMINERS.contains(&next) && !NOT_AN_INFINITIVE.contains(&next)
        })
}

/// The last feature read from one word as written (not a typo's correction, not itself a
/// back-off, not a value of type `skip`) that `read` takes for a class, with its word: what
/// the head-noun and the attribute-noun readings look at.
fn last_plain_word(
    parsed: &Parsed,
    skip: Option<TypeId>,
    read: impl Fn(&str) -> Option<ValueId>,
) -> Option<(String, ValueId)> {
    parsed
        .features
        .iter()
        .rev()
        .filter(|f| !f.text.contains(char::is_whitespace) && !f.corrected && f.backoff.is_none())
        .filter(|f| Some(f.feature.type_id) != skip)
        .find_map(|f| read(&f.text).map(|v| (f.text.clone(), v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Vec<String> {
        let s = Schema::default_schema();
        named(&s, &Parser::new(&s).parse_lenient(text).features)
    }

    /// `type=value` of each feature, sorted.
    fn named(s: &Schema, found: &[Found]) -> Vec<String> {
        let mut v: Vec<String> = found
            .iter()
            .map(|f| {
                format!(
                    "{}={}",
                    s.type_name(f.feature.type_id),
                    s.value_name(f.feature)
                )
            })
            .collect();
        v.sort();
        v
    }

    /// The class read from `text`, with the words and the back-off it came from.
    fn class_found(p: &Parser, text: &str) -> Found {
        let got = p.parse(text).unwrap();
        got.features
            .iter()
            .find(|f| p.schema().type_name(f.feature.type_id) == "class")
            .cloned()
            .unwrap_or_else(|| panic!("{text}: no class in {:?}", got.features))
    }

    /// The class `text` is read as, by name, and whether as a typo's correction.
    fn class_read(p: &Parser, text: &str) -> (String, bool) {
        let f = class_found(p, text);
        (p.schema().value_name(f.feature).to_string(), f.corrected)
    }

    #[test]
    fn simple_phrases() {
        assert_eq!(
            parse("the silver fork"),
            vec!["class=fork", "colour=silver"]
        );
        assert_eq!(parse("Silver Forks"), vec!["class=fork", "colour=silver"]);
        assert_eq!(
            parse("a stainless steel knife"),
            vec!["class=knife", "material=metal"]
        );
        assert_eq!(parse("the grey sofa"), vec!["class=couch", "colour=gray"]);
        assert_eq!(parse("my cell phone"), vec!["class=cell phone"]);
        assert_eq!(
            parse("the half full bottle"),
            vec!["class=bottle", "fullness=half"]
        );
        assert_eq!(
            parse("dirty coffee mug"),
            vec!["class=cup", "cleanliness=dirty"]
        );
    }

    #[test]
    fn head_noun_decides_the_class() {
        assert_eq!(
            parse("the glass bottle"),
            vec!["class=bottle", "material=glass"]
        );
        assert_eq!(parse("a glass"), vec!["class=wine glass"]);
        assert_eq!(parse("the orange"), vec!["class=orange"]);
        assert_eq!(
            parse("the orange fork"),
            vec!["class=fork", "colour=orange"]
        );
    }

    #[test]
    fn reference_objects_and_places() {
        assert_eq!(
            parse("the red apple next to the knife"),
            vec!["class=apple", "colour=red", "reference object=knife"]
        );
        assert_eq!(
            parse("remote near the couch"),
            vec!["class=remote", "reference object=couch"]
        );
        assert_eq!(
            parse("the laptop on the bed"),
            vec!["class=laptop", "reference object=bed"]
        );
        assert_eq!(
            parse("the cup by the sink"),
            vec!["class=cup", "reference object=sink"]
        );
        assert_eq!(
            parse("the cup in the sink"),
            vec!["class=cup", "location=sink"]
        );
        assert_eq!(
            parse("Silver fork on the counter"),
            vec!["class=fork", "colour=silver", "location=counter"]
        );
        assert_eq!(
            parse("book on the coffee table in the living room"),
            vec!["class=book", "location=coffee table", "room=living room"]
        );
        assert_eq!(
            parse("the fork with the knife"),
            vec!["class=fork", "reference object=knife"]
        );
    }

    #[test]
    fn attributes_of_other_things_are_not_the_objects() {
        assert_eq!(
            parse("the black bottle with an orange lid"),
            vec!["class=bottle", "colour=black"]
        );
        assert_eq!(
            parse("the chair next to the white bed"),
            vec!["class=chair", "reference object=bed"]
        );
        assert_eq!(
            parse("the bottle that is empty"),
            vec!["class=bottle", "fullness=empty"]
        );
    }

    /// Furniture that is a place and no reference object ("next to the coffee table") is
    /// where to look; a reference object stays one, a stated place wins, a negated one is
    /// not used, and the corpus readers' parser reads none.
    #[test]
    fn furniture_the_object_is_next_to_is_the_place_to_look() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let got = p.parse("the bag next to the coffee table").unwrap();
        let place = got
            .features
            .iter()
            .find(|f| f.feature.type_id == s.location())
            .expect("a location");
        assert_eq!(s.value_name(place.feature), "coffee table");
        assert_eq!(place.backoff, Some(NEAR_PLACE));
        assert_eq!(
            parse("the remote beside the nightstand"),
            vec!["class=remote", "location=bedside table"]
        );
        assert_eq!(
            parse("the cup next to the sink"),
            vec!["class=cup", "reference object=sink"]
        );
        let got = p.parse("the bag on the counter next to the shelf").unwrap();
        assert_eq!(
            named(&s, &got.features),
            vec!["class=bag", "location=counter"]
        );
        assert!(
            got.ignored
                .iter()
                .any(|i| i.starts_with("'shelf' (a place it is next to")),
            "{:?}",
            got.ignored
        );
        let got = p
            .parse("the bag next to the shelf or the coffee table")
            .unwrap();
        assert_eq!(
            named(&s, &got.features),
            vec!["class=bag", "location=shelf"]
        );
        assert_eq!(
            got.ignored,
            ["'coffee table' (another place it is next to; the first is where to look)"]
        );
        let got = p
            .parse("the bag that is not next to the coffee table")
            .unwrap();
        assert_eq!(named(&s, &got.features), vec!["class=bag"]);
        assert!(got.ruled_out.is_empty(), "{:?}", got.ruled_out);
        let readers = Parser::with_sources(&s, LexiconSources::SCHEMA);
        let got = readers.parse("the bag next to the coffee table").unwrap();
        assert_eq!(named(&s, &got.features), vec!["class=bag"]);
    }

    #[test]
    fn typos_and_unknown_words_are_reported() {
        let s = Schema::default_schema();
        let p = Parser::new(&s)
            .parse("the sliver laptopp with blorfts")
            .unwrap();
        let got: Vec<_> = p
            .features
            .iter()
            .map(|f| (s.value_name(f.feature), f.corrected))
            .collect();
        assert!(got.contains(&("laptop", true)), "{got:?}");
        assert!(
            p.unrecognized.contains(&"blorfts".to_string()),
            "{:?}",
            p.unrecognized
        );
        assert_eq!(Parser::new(&s).parse("   "), Err(ParseError::Empty));
        assert_eq!(Parser::new(&s).parse("  ..."), Err(ParseError::NoWords));
        assert!(matches!(
            Parser::new(&s).parse("the thingamajig"),
            Err(ParseError::NothingKnown { .. })
        ));
        // A description of function words alone says which words it had, not an empty
        // list of words not understood.
        let only = Parser::new(&s).parse("The one, it").unwrap_err();
        assert_eq!(
            only.to_string(),
            "no word of the description is known (only words that name no thing, place or \
             property: the, one, it)"
        );
        // One that says only what the object is not says so.
        let not = Parser::new(&s)
            .parse("the one that is not red")
            .unwrap_err();
        assert_eq!(
            not.to_string(),
            "no word of the description is known (it says only what the object is not: red; \
             say what it is, or something it is)"
        );
    }

    /// Words no source names reach a known class: through WordNet's hypernyms (the
    /// shipped lexicon), else through word vectors, and the result says how.
    #[test]
    fn unknown_words_back_off_to_a_known_class() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let got = p.parse("the penknife").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "knife");
        assert_eq!(got.features[0].text, "penknife");
        assert_eq!(got.features[0].backoff, None);
        // "blorft" (made up) is in no source and not in WordNet: no vectors, no reading.
        assert!(matches!(
            p.parse("the blorft"),
            Err(ParseError::NothingKnown { .. })
        ));
        // A toy vector space where "blorft" points at "remote" and "zzz" at nothing.
        // "nix" is blorft's opposite: a compound of the two has no direction at all.
        let words = vec![
            "remote".into(),
            "blorft".into(),
            "zzz".into(),
            "bed".into(),
            "nix".into(),
        ];
        let data = vec![1.0, 0.0, 0.95, 0.3, -1.0, 0.0, 0.0, 1.0, -0.95, -0.3];
        let v = crate::vectors::WordVectors::from_parts(words, 2, data);
        let p = Parser::new(&s).with_vectors(v);
        let got = p.parse("the blorft next to the bed").unwrap();
        let class = got
            .features
            .iter()
            .find(|f| s.type_name(f.feature.type_id) == "class")
            .unwrap();
        assert_eq!(s.value_name(class.feature), "remote");
        assert_eq!(class.backoff, Some("word vectors"));
        assert!(got.unrecognized.is_empty());
        // A participle before a relation marker starts a clause: the word before it is
        // the head noun, not its modifier, and the participle is no guess at the object.
        for text in [
            "the blorft charging on the bed",
            "the blorft sitting next to the bed",
        ] {
            let class = class_found(&p, text);
            assert_eq!(s.value_name(class.feature), "remote", "{text}");
            assert_eq!(class.text, "blorft", "{text}");
        }
        // Not before a marker, the word after is still the head ("the blorft zzz": a zzz).
        let got = p.parse_lenient("the blorft zzz");
        assert!(
            !got.features.iter().any(|f| f.text == "blorft"),
            "{:?}",
            got.features
        );
        assert!(matches!(
            p.parse("the zzz"),
            Err(ParseError::NothingKnown { .. })
        ));
        // A known class is never replaced by a guess.
        let got = p.parse("the blorft fork").unwrap();
        assert!(got.features.iter().all(|f| f.backoff.is_none()));
        // Compounds are head-final: an unknown word before another unknown word is no
        // guess at the object, whatever the vectors say of it; the two words together
        // are, where their vectors' sum lies near a class (blorft + zzz: the bed, 0.99),
        // and nothing is read where it lies nowhere (blorft + nix).
        let got = p.parse("the blorft zzz").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "bed");
        assert_eq!(got.features[0].text, "blorft zzz");
        assert_eq!(got.features[0].backoff, Some("word vectors"));
        assert!(got.unrecognized.is_empty(), "{:?}", got.unrecognized);
        assert!(matches!(
            p.parse("the blorft nix"),
            Err(ParseError::NothingKnown { .. })
        ));
        let got = p.parse("the zzz blorft").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "remote");
        assert_eq!(got.features[0].text, "blorft");
        assert_eq!(got.unrecognized, vec!["zzz".to_string()]);
        // Nor is one before a word read as a place or a thing: "the blorft rack" is a rack
        // (the shelf), whatever a blorft is.
        let got = p.parse("the blorft rack").unwrap();
        let read: Vec<&str> = got
            .features
            .iter()
            .map(|f| s.value_name(f.feature))
            .collect();
        assert_eq!(read, vec!["shelf"]);
        assert_eq!(got.unrecognized, vec!["blorft".to_string()]);
    }

    /// A compound is read whichever way it is written: two words as WordNet's one ("nail
    /// file", its "nailfile": a file, a tool, not a nail), one word as the two a list or
    /// WordNet has ("hairspray": WordNet's "hair spray", a toiletry). The output says so.
    #[test]
    fn a_compound_is_read_in_its_other_spelling() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let class_of = |text: &str| {
            let f = class_found(&p, text);
            (
                s.value_name(f.feature).to_string(),
                f.text,
                f.backoff,
                p.parse(text).unwrap().unrecognized,
            )
        };
        let (class, text, how, unknown) = class_of("the nail file");
        assert_eq!(class, "tool");
        assert_eq!((text.as_str(), how), ("nail file", Some(OTHER_SPELLING)));
        assert!(unknown.is_empty(), "{unknown:?}");
        // WordNet's "hair spray" is a toiletry; its kin are the toiletries the schema has.
        let (class, text, how, unknown) = class_of("the hairspray");
        assert!(
            ["deodorant", "hair gel", "lotion", "perfume", "sunscreen"].contains(&class.as_str()),
            "{class}"
        );
        assert_eq!((text.as_str(), how), ("hairspray", Some(WORDNET_KIN)));
        assert!(unknown.is_empty(), "{unknown:?}");
        // The one-word spelling's own reading counts even where the schema reads the head:
        // WordNet's "potholder" is a pad (the soft pad, the class's household sense), so
        // "the pot holder" is one, not a holder by a pot.
        assert_eq!(parse("the pot holder"), vec!["class=pad"]);
        // Its kin do not: "audio tape" stays the tape, though WordNet's "audiotape" lies
        // beside the phonograph record.
        assert_eq!(parse("the audio tape"), vec!["class=tape"]);
        // A word list's reading of the other spelling comes before the kin of a compound
        // WordNet files apart from its head's class: "pocket book" is the pocketbook, a
        // wallet, though WordNet's two-word "pocket book" (a paperback) is no book of the
        // class's kind.
        let (class, _, how, _) = class_of("the pocket book");
        assert_eq!((class.as_str(), how), ("wallet", Some(OTHER_SPELLING)));
        // A word WordNet has whole is read as itself, not split ("potholder" is the pad,
        // no pot and holder), and nonsense splits into nothing ("blorftzap").
        let (class, text, how, _) = class_of("the potholder");
        assert_eq!(
            (class.as_str(), text.as_str(), how),
            ("pad", "potholder", None)
        );
        assert!(matches!(
            p.parse("the blorftzap"),
            Err(ParseError::NothingKnown { .. })
        ));
        // The corpus readers' parser reads names as the word lists write them.
        let plain = Parser::with_sources(&s, LexiconSources::SCHEMA);
        assert!(plain.parse("the hairspray").is_err());
        assert!(plain
            .parse_lenient("the nail file")
            .features
            .iter()
            .all(|f| f.backoff.is_none()));
    }

    /// A compound the schema lacks is its head noun kept by its modifier, when the
    /// modifier is an artifact written right before it: "shower gel" is gel by a shower.
    /// What an object is for is kept by it, as a compound's modifier is: "the remote for
    /// the tv" is the tv remote, not the tv. A food or a creature says nothing of where;
    /// with no object before "for" the object is after it ("looking for my keys");
    /// "can you ..." asks, it names no can; and "the pan I cooked eggs in" is a pan.
    #[test]
    fn what_an_object_is_for_is_what_it_is_kept_by() {
        let read = parse;
        assert_eq!(
            read("the remote for the tv"),
            ["class=remote", "reference object=tv"]
        );
        assert_eq!(
            read("the key for the car"),
            ["class=key", "reference object=car"]
        );
        // The head of the noun phrase after "for" is a noun, even one mostly used as an
        // adjective before a noun ("the remote batteries").
        assert_eq!(
            read("the batteries for the remote"),
            ["class=battery", "reference object=remote"]
        );
        assert_eq!(
            read("a towel for the kitchen"),
            ["class=towel", "room=kitchen"]
        );
        assert_eq!(read("the big pot we use for pasta"), ["class=pot"]);
        assert_eq!(read("the food for the cat"), ["class=food"]);
        assert_eq!(read("I am looking for my keys"), ["class=key"]);
        assert_eq!(read("can you look for the remote"), ["class=remote"]);
        assert_eq!(read("can you bring me the can"), ["class=can"]);
        // A subject pronoun starts a relative clause without "that": the eggs are what
        // was cooked, the pan is the object.
        assert_eq!(read("the pan I cooked eggs in"), ["class=pan"]);
        assert_eq!(read("I need the red cup"), ["class=cup", "colour=red"]);
    }

    /// A thing of a kind made for another thing, named by what it serves, is looked for
    /// where that thing is: the toothbrush charger is read as the toothbrush, and so is the
    /// charger for it, with the whole name kept; a charger next to a laptop stays a charger.
    /// A head that is no accessory keeps the modifier as what it is kept by (shower gel),
    /// a class of its own stays one (soap dispenser), a covering worn is no accessory (a
    /// ski jacket is kept with clothes), nor a vehicle (WordNet's cars are containers). The
    /// corpus readers' parser, without the WordNet lists, reads compounds as before.
    #[test]
    fn a_thing_made_for_another_is_read_as_what_it_serves() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let read = |text: &str| p.parse(text).unwrap().features;
        let charger = read("the toothbrush charger");
        assert_eq!(charger.len(), 1, "{charger:?}");
        assert_eq!(s.value_name(charger[0].feature), "toothbrush");
        assert_eq!(charger[0].backoff, Some(ACCESSORY_OF));
        assert_eq!(charger[0].text, "toothbrush charger");
        assert_eq!(parse("the keyboard cover"), ["class=keyboard"]);
        assert_eq!(parse("the phone case"), ["class=cell phone"]);
        let for_it = read("the charger for the laptop");
        assert_eq!(for_it.len(), 1, "{for_it:?}");
        assert_eq!(s.value_name(for_it[0].feature), "laptop");
        assert_eq!(for_it[0].text, "charger for laptop");
        assert_eq!(
            parse("the charger next to the laptop"),
            ["class=battery charger", "reference object=laptop"]
        );
        // What it is not for stays ruled out, and the charger a charger.
        let not_for = p.parse("the charger, not for the laptop").unwrap();
        assert_eq!(named(&s, &not_for.features), ["class=battery charger"]);
        assert_eq!(named(&s, &not_for.ruled_out), ["reference object=laptop"]);
        assert_eq!(
            parse("the shower gel"),
            ["class=gel", "reference object=shower"]
        );
        assert_eq!(parse("the soap dispenser"), ["class=soap dispenser"]);
        assert_eq!(parse("the ski jacket"), ["class=ski jacket"]);
        assert!(p.is_accessory(s.feature("class", "battery charger").unwrap()));
        assert!(!p.is_accessory(s.feature("class", "car").unwrap()));
        assert!(!p.is_accessory(s.feature("class", "jacket").unwrap()));
        let plain = Parser::with_sources(&s, LexiconSources::SCHEMA);
        assert!(!plain.is_accessory(s.feature("class", "battery charger").unwrap()));
        let corpus = named(&s, &plain.parse("the toothbrush case").unwrap().features);
        assert_eq!(corpus, ["class=case"]);
        assert_eq!(parse("the toothbrush case"), ["class=toothbrush"]);
    }

    /// An artifact word people mostly use as an adjective describes the head noun and
    /// names nothing it is kept by: the spare batteries are no batteries by a spare tire,
    /// the portable heater none by a portable typewriter; "shower gel" keeps its shower.
    #[test]
    fn a_word_mostly_used_as_an_adjective_is_no_compound_modifier() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let refs = |text: &str| -> Vec<String> {
            p.parse(text)
                .unwrap()
                .features
                .iter()
                .filter(|f| s.type_name(f.feature.type_id) == "reference object")
                .map(|f| s.value_name(f.feature).to_string())
                .collect()
        };
        assert!(refs("the spare batteries").is_empty());
        assert!(refs("the portable heater").is_empty());
        assert!(refs("the automatic door").is_empty());
        assert_eq!(refs("the shower gel"), ["shower"]);
        assert!(!p.is_compound_modifier("spare") && p.is_compound_modifier("dish"));
    }

    /// A food or a brand says nothing of where ("apple laptop"), nor a word further off
    /// ("the sofa and pillow") or a typo's guess.
    #[test]
    fn a_compound_modifier_is_what_the_object_is_kept_by() {
        assert_eq!(
            parse("the shower gel"),
            vec!["class=gel", "reference object=shower"]
        );
        assert_eq!(
            parse("the laundry detergent next to the sink"),
            vec![
                "class=detergent",
                "reference object=laundry",
                "reference object=sink"
            ]
        );
        assert_eq!(parse("the apple laptop"), vec!["class=laptop"]);
        assert_eq!(parse("the sofa and pillow"), vec!["class=pillow"]);
        assert_eq!(parse("the showr gel"), vec!["class=gel"]);
        // Words the schema reads otherwise keep that reading.
        assert_eq!(
            parse("the glass bottle"),
            vec!["class=bottle", "material=glass"]
        );
        assert_eq!(parse("the toy car"), vec!["class=toy"]);
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let got = p.parse("the shower gel").unwrap();
        // The object first, then what it is kept by, with the compound as its words.
        assert_eq!(s.type_name(got.features[0].feature.type_id), "class");
        let modifier = &got.features[1];
        assert_eq!(modifier.backoff, Some(COMPOUND_MODIFIER));
        assert_eq!(modifier.text, "shower gel");
        assert!(got.ignored.is_empty(), "{:?}", got.ignored);
        let apple = p.parse("the apple laptop").unwrap();
        assert_eq!(apple.ignored.len(), 1, "{:?}", apple.ignored);
        // The corpus readers' parser guesses nothing: no WordNet lists, no modifier.
        let plain = Parser::with_sources(&s, LexiconSources::SCHEMA);
        let got = plain.parse("the shower gel").unwrap();
        assert!(got.features.iter().all(|f| f.backoff.is_none()));
    }

    /// A compound the open schema folds into its head's class ("toilet brush", one of the
    /// brush's synonyms) keeps its modifier as what the thing is kept by, like a compound
    /// the schema lacks; a food ("pastry brush"), a word another type reads and WordNet's
    /// own compounds ("alarm clock", a kind of clock) do not.
    #[test]
    fn a_compound_synonym_keeps_what_its_modifier_names() {
        assert_eq!(
            parse("the toilet brush"),
            vec!["class=brush", "reference object=toilet"]
        );
        // A bottle is made for another thing: a shampoo bottle is looked for where the
        // shampoo is (a_thing_made_for_another_is_read_as_what_it_serves), and what is said
        // of it stays evidence.
        assert_eq!(
            parse("the dirty shampoo bottle"),
            vec!["class=shampoo", "cleanliness=dirty"]
        );
        assert_eq!(
            parse("the dirty shampoo brush"),
            vec![
                "class=brush",
                "cleanliness=dirty",
                "reference object=shampoo"
            ]
        );
        assert_eq!(parse("the pastry brush"), vec!["class=brush"]);
        assert_eq!(parse("the alarm clock"), vec!["class=clock"]);
        // A synonym that starts with another type's word reads whole: no glass by it.
        assert_eq!(parse("the glass lantern"), vec!["class=lantern"]);
        assert_eq!(parse("the brush"), vec!["class=brush"]);
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let got = p.parse("the toilet brush").unwrap();
        assert_eq!(got.features[1].backoff, Some(COMPOUND_MODIFIER));
        assert_eq!(got.features[1].text, "toilet brush");
        let plain = Parser::with_sources(&s, LexiconSources::SCHEMA);
        assert_eq!(plain.parse("the toilet brush").unwrap().features.len(), 1);
    }

    /// A compound WordNet has as one thing, that no word list names and whose head noun
    /// the schema does not read, is read as the compound's kin, not as its first word or
    /// its head's kin; a head the schema reads keeps its reading.
    #[test]
    fn a_wordnet_compound_with_an_unknown_head_is_read_by_its_kin() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        // Nail polish is a cosmetic, as lipstick and mascara are (without word vectors
        // the first by name); "nail" alone is a class, "polish" nothing.
        let got = p.parse("the red nail polish").unwrap();
        let class = class_found(&p, "the red nail polish");
        assert_eq!(s.value_name(class.feature), "lipstick");
        assert_eq!(class.backoff, Some("WordNet kin"));
        assert_eq!(class.text, "nail polish");
        assert_eq!(
            parse("the red nail polish"),
            vec!["class=lipstick", "colour=red"]
        );
        assert!(got.unrecognized.is_empty(), "{:?}", got.unrecognized);
        // The extension cord is an electric cord, a conductor as a cable is; the cord
        // alone is a line, a clothesline's kin.
        assert_eq!(parse("the extension cord"), vec!["class=cable"]);
        assert_eq!(parse("the cord"), vec!["class=clothesline"]);
        // "mat" is a place to the schema (the floor): the bath mat is read word by word.
        assert_eq!(parse("the bath mat"), vec!["class=bath", "location=floor"]);
        // The corpus readers' parser has no kin.
        let plain = Parser::with_sources(&s, LexiconSources::SCHEMA);
        assert!(plain.parse("the nail polish").unwrap().features[0]
            .backoff
            .is_none());
    }

    /// What the description says the object is not is ruled out, not used: after "not",
    /// "no", "isn't", "without", ... up to punctuation, "but", or the next relation marker
    /// once a word has been negated. A type with one value per object and all but one
    /// ruled out has that one ("not dirty": clean); "not empty" leaves two fullnesses.
    #[test]
    fn what_the_object_is_not_is_ruled_out() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let ruled_out = |text: &str| named(&s, &p.parse(text).unwrap().ruled_out);
        assert_eq!(
            parse("the cup that is not dirty"),
            vec!["class=cup", "cleanliness=clean"]
        );
        assert_eq!(
            ruled_out("the cup that is not dirty"),
            vec!["cleanliness=dirty"]
        );
        let got = p.parse("the cup that is not dirty").unwrap();
        let clean = got
            .features
            .iter()
            .find(|f| f.backoff == Some(NOT_RULED_OUT))
            .unwrap();
        assert_eq!(clean.text, "not dirty");
        // The room is ruled out across the relation marker right after the negation.
        assert_eq!(
            parse("a fork that isn't in the kitchen"),
            vec!["class=fork"]
        );
        assert_eq!(
            ruled_out("a fork that isn't in the kitchen"),
            vec!["room=kitchen"]
        );
        assert!(p
            .parse("a fork that isn't in the kitchen")
            .unwrap()
            .unrecognized
            .is_empty());
        // Three fullnesses: "not empty" leaves two, so none is read.
        assert_eq!(parse("the bottle which is not empty"), vec!["class=bottle"]);
        assert_eq!(
            ruled_out("the bottle which is not empty"),
            vec!["fullness=empty"]
        );
        assert_eq!(parse("the mug, not the blue one"), vec!["class=cup"]);
        assert_eq!(ruled_out("the mug, not the blue one"), vec!["colour=blue"]);
        // "but" ends the negation; the next marker after a negated word does too.
        assert_eq!(
            parse("the towel that is not in the bathroom but in the kitchen"),
            vec!["class=towel", "room=kitchen"]
        );
        assert_eq!(
            ruled_out("the towel that is not in the bathroom but in the kitchen"),
            vec!["room=bathroom"]
        );
        assert_eq!(
            parse("the cup that is not dirty on the counter"),
            vec!["class=cup", "cleanliness=clean", "location=counter"]
        );
        // "or" carries it on ("neither"), "and" does not.
        assert_eq!(
            ruled_out("a fork that isn't in the kitchen or the dining room"),
            vec!["room=dining room", "room=kitchen"]
        );
        assert_eq!(
            ruled_out("the mug that is not red or blue"),
            vec!["colour=blue", "colour=red"]
        );
        assert_eq!(
            ruled_out("the cup that is not dirty and the saucer"),
            vec!["cleanliness=dirty"]
        );
        assert_eq!(
            ruled_out("the mug that is not red and is on the shelf"),
            vec!["colour=red"]
        );
        // A negated name is not the object's.
        assert_eq!(parse("not the mug, the glass"), vec!["class=wine glass"]);
        assert_eq!(
            ruled_out("the cup without a lid"),
            vec!["reference object=lid"]
        );
        // The evidence carries what is ruled out, not as a feature.
        let e = p
            .parse("a fork that isn't in the kitchen")
            .unwrap()
            .evidence("x");
        let kitchen = s.feature("room", "kitchen").unwrap();
        assert!(e.is_ruled_out(kitchen) && !e.features().any(|f| f == kitchen));
        // A negated verb is the person's doing, not the object's: nothing is ruled out.
        for text in [
            "I can't find my keys",
            "I don't know where the remote is",
            "I don't see the red cup anywhere",
            "the mug we never use",
        ] {
            let got = p.parse(text).unwrap();
            assert!(got.ruled_out.is_empty(), "{text}: {:?}", got.ruled_out);
            assert!(
                got.features
                    .iter()
                    .any(|f| f.feature.type_id == s.type_id("class").unwrap()),
                "{text}"
            );
        }
        assert_eq!(parse("I can't find my keys"), vec!["class=key"]);
        // Without a negation nothing is ruled out.
        assert!(p
            .parse("the dirty cup in the kitchen")
            .unwrap()
            .ruled_out
            .is_empty());
    }

    /// A WordNet compound whose head names a class of another kind is read by its kin, not
    /// by the head: hand cream is a toiletry (WordNet's "cream, ointment"), not the dairy
    /// cream the class "cream" is; a compound the head's class covers keeps it ("sour
    /// cream" is a class of its own, "whipped cream" the cream).
    #[test]
    fn a_compound_of_another_kind_than_its_head_class_is_read_by_its_kin() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let toiletries = ["deodorant", "hair gel", "lotion", "perfume", "sunscreen"];
        for text in ["the hand cream", "the face cream", "the shaving cream"] {
            let class = class_found(&p, text);
            let name = s.value_name(class.feature);
            assert!(toiletries.contains(&name), "{text}: {name}");
            assert_eq!(class.backoff, Some(WORDNET_KIN), "{text}");
            assert!(p.parse(text).unwrap().unrecognized.is_empty(), "{text}");
        }
        assert_eq!(parse("the whipped cream"), vec!["class=cream"]);
        assert_eq!(parse("the cream"), vec!["class=cream"]);
        // A compound of one word is split into it the same way: WordNet's "night light"
        // is a light source beside the room light, not the class "lights".
        assert_eq!(parse("the nightlight"), vec!["class=room light"]);
    }

    /// A phrase that is one value's name and, plurals folded, another's synonym of the same
    /// type reads as the named value first: the shorts list "trunks", an oven "rice cooker".
    #[test]
    fn a_value_named_by_the_phrase_comes_before_a_synonym() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        assert_eq!(
            p.values_named("trunk", "class").first().map(String::as_str),
            Some("trunk")
        );
        assert!(p
            .values_named("trunk", "class")
            .contains(&"shorts".to_string()));
        assert_eq!(
            p.values_named("rice cooker", "class")
                .first()
                .map(String::as_str),
            Some("rice cooker")
        );
        assert_eq!(parse("the rice cooker"), vec!["class=rice cooker"]);
        // A synonym alone still reads as its value.
        assert_eq!(p.values_named("cooker", "class"), vec!["oven".to_string()]);
    }

    /// A plural a value lists keeps that reading when written so, though its singular
    /// folds to another value's synonym: "glasses" are spectacles (WordNet's only sense
    /// of the word), a "glass" and "wine glasses" the wine glass. A plural that folds to
    /// another value's name is that value's: "trunks" the trunk, though the shorts list
    /// "trunks".
    #[test]
    fn a_listed_plural_is_read_as_written() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        assert_eq!(parse("the glasses"), vec!["class=spectacles"]);
        assert_eq!(
            parse("my glasses next to the glass"),
            vec!["class=spectacles", "reference object=wine glass"]
        );
        assert_eq!(parse("the wine glasses"), vec!["class=wine glass"]);
        assert_eq!(parse("the glass"), vec!["class=wine glass"]);
        assert_eq!(parse("the trunks"), vec!["class=trunk"]);
        assert_eq!(parse("the trunk"), vec!["class=trunk"]);
        // Source names are read the same way.
        assert_eq!(p.values_named("glasses", "class"), vec!["spectacles"]);
        assert_eq!(
            p.values_named("glass", "class").first().map(String::as_str),
            Some("wine glass")
        );
        // The corpus readers' lexicon (the schema alone) holds it too.
        let readers = Parser::with_sources(&s, crate::LexiconSources::SCHEMA);
        assert_eq!(readers.values_named("glasses", "class"), vec!["spectacles"]);
    }

    /// A plural WordNet lists with senses of its own gives its singular, which the parser
    /// folds it to, no reading: "cords" are corduroy trousers, but "the cord" is a line
    /// (read by its kin: string, lace, a clothesline), and "bones" (a percussion
    /// instrument) make no "bone" a cymbal.
    #[test]
    fn a_plural_of_its_own_gives_its_singular_no_reading() {
        let cord = parse("the cord");
        assert!(
            ["class=string", "class=lace", "class=clothesline"]
                .iter()
                .any(|c| cord == vec![c.to_string()]),
            "{cord:?}"
        );
        assert!(!parse("the bone").iter().any(|f| f == "class=cymbal"));
    }

    #[test]
    fn a_toy_car_is_a_toy() {
        assert_eq!(parse("the toy car"), vec!["class=toy"]);
        assert_eq!(parse("a red toy hammer"), vec!["class=toy", "colour=red"]);
        assert_eq!(parse("the car"), vec!["class=car"]);
    }

    /// A cupboard is a cabinet (`data/lexicon/wordnet-senses.toml`), so the closet, whose
    /// most frequent sense is the cupboard, is one too, and not the water closet of its
    /// second sense: the coat in the closet is no bathroom thing.
    #[test]
    fn a_closet_is_a_cupboard_not_a_toilet() {
        for (text, want) in [
            ("the coat in the closet", "class=coat"),
            ("the plates in the cupboard", "class=plate"),
            ("the broom in the broom closet", "class=broom"),
        ] {
            assert_eq!(
                parse(text),
                vec![want.to_string(), "reference object=cabinet".to_string()],
                "{text}"
            );
        }
    }

    /// What `p` reads in `text`, as `type=value`, with the back-off in brackets.
    fn readings(p: &Parser, s: &Schema, text: &str) -> Vec<String> {
        p.parse(text)
            .unwrap()
            .features
            .iter()
            .map(|f| {
                let how = f.backoff.map(|b| format!(" ({b})")).unwrap_or_default();
                format!(
                    "{}={}{how}",
                    s.type_name(f.feature.type_id),
                    s.value_name(f.feature)
                )
            })
            .collect()
    }

    /// A source's name kept as a synonym with an attribute's word before the class's own
    /// name ("red cutting board") keeps the attribute; a name whose rest is another class
    /// ("brown sugar") stays one name.
    #[test]
    fn an_attribute_before_a_named_class_is_not_lost_in_a_synonym() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let read = |text: &str| readings(&p, &s, text);
        assert_eq!(
            read("the red cutting board"),
            ["colour=red", "class=chopping board"]
        );
        assert_eq!(
            read("the plastic cutting board"),
            ["material=plastic", "class=chopping board"]
        );
        // A word no list reads may stand among the attributes ("dark"), and the class's
        // name may be any of its names ("glove", "leather jacket").
        assert_eq!(
            read("the blue nitrile glove"),
            ["colour=blue", "class=gloves"]
        );
        assert_eq!(
            read("the dark brown leather jacket"),
            ["colour=brown", "class=jacket"]
        );
        assert_eq!(read("the brown sugar"), ["class=brown sugar"]);
        assert_eq!(read("the green bean"), ["class=green bean"]);
    }

    #[test]
    fn words_beside_a_class_in_wordnet_are_read_as_their_kin() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        // The shipped kin back-off (data/lexicon/wordnet-kin.tsv): a mop, a broom and a
        // squeegee are cleaning implements; without word vectors the first is taken.
        let got = p.parse("a dirty mop next to the sink").unwrap();
        let class = &got.features[0];
        assert_eq!(s.value_name(class.feature), "broom");
        assert_eq!(class.backoff, Some("WordNet kin"));
        assert_eq!(class.text, "mop");
        let rest: Vec<String> = got.features[1..]
            .iter()
            .map(|f| s.value_name(f.feature).to_string())
            .collect();
        assert_eq!(rest, vec!["dirty", "sink"]);
        assert!(got.unrecognized.is_empty());
        // A known class leaves the unknown word to be what the relation names: the cup is
        // by a broom's kin, and no broom itself.
        let got = p.parse("the cup by the mop").unwrap();
        let read: Vec<(&str, &str, Option<&str>)> = got
            .features
            .iter()
            .map(|f| {
                (
                    s.type_name(f.feature.type_id),
                    s.value_name(f.feature),
                    f.backoff,
                )
            })
            .collect();
        assert_eq!(
            read,
            vec![
                ("class", "cup", None),
                ("reference object", "broom", Some("WordNet kin"))
            ]
        );
        assert!(got.unrecognized.is_empty());
        // Nor is an unknown word after "next to" the object when nothing names one: the
        // thing there is beside it.
        let got = p.parse_lenient("the blorft next to the mop");
        assert_eq!(got.features.len(), 1);
        assert_eq!(
            s.type_name(got.features[0].feature.type_id),
            "reference object"
        );
        assert_eq!(got.unrecognized, vec!["blorft"]);
        // An animal is no reference object either.
        let got = p.parse("the cup next to the cat").unwrap();
        assert_eq!(got.features.len(), 1);
        assert_eq!(got.unrecognized, vec!["cat"]);
        // An animal is no object ("cat" has artifact senses too), nor a typo of one
        // ("parrot" is one letter from "carrot").
        for animal in ["the cat", "the parrot"] {
            assert!(
                matches!(p.parse(animal), Err(ParseError::NothingKnown { .. })),
                "{animal}"
            );
        }
        assert_eq!(
            s.value_name(p.parse("the laptopp").unwrap().features[0].feature),
            "laptop"
        );
        // The paper's schema has no kin back-off.
        let paper = Parser::new(&Schema::paper());
        assert!(matches!(
            paper.parse("the mop"),
            Err(ParseError::NothingKnown { .. })
        ));
    }

    /// A compound whose head nothing reads is read, last, by its modifier's kin: "the
    /// makeup remover" is lipstick's kin (makeup, a cosmetic) with the remover unread,
    /// as "the furniture polish" is furniture. A head read as a place keeps the compound
    /// its own thing ("the mop rack" names no broom), a word alone has no modifier, and
    /// an animal is no modifier's kin.
    /// A kind of thing ConceptNet names members of, where no class is named, is any of
    /// its classes: "the toiletries" (soap IsA toiletry, toothbrush IsA toiletry, ...),
    /// with what else the description says; a two-word kind is read whole. A class named
    /// outright is that class, and the paper's schema reads no kinds.
    #[test]
    fn a_kind_conceptnet_names_is_any_of_its_classes() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let names = |k: &FoundKind| -> Vec<String> {
            k.values
                .iter()
                .map(|&f| s.value_name(f).to_string())
                .collect()
        };
        let labels = |parsed: &Parsed| -> Vec<String> {
            parsed
                .features
                .iter()
                .map(|f| {
                    format!(
                        "{}={}",
                        s.type_name(f.feature.type_id),
                        s.value_name(f.feature)
                    )
                })
                .collect()
        };
        let parsed = p.parse("the white toiletries").unwrap();
        let kind = parsed.kind.as_ref().expect("a kind");
        assert_eq!(
            names(kind),
            ["deodorant", "shampoo", "soap", "toilet paper", "toothbrush"]
        );
        assert_eq!(kind.text, "toiletries");
        assert_eq!(kind.backoff, ANY_OF_CONCEPTNET_KIND);
        assert!(parsed.unrecognized.is_empty(), "{parsed:?}");
        assert_eq!(labels(&parsed), ["colour=white"]);
        let evidence = parsed.evidence("the white toiletries");
        assert_eq!(evidence.one_of, kind.values);
        assert!(!evidence.is_empty());
        // Two words, read together: a beauty device is a comb, a hair drier, ...
        let parsed = p.parse("the beauty devices").unwrap();
        let kind = parsed.kind.as_ref().expect("a kind");
        assert_eq!(kind.text, "beauty devices");
        assert_eq!(names(kind), ["comb", "hair drier", "hairbrush", "razor"]);
        assert!(parsed.unrecognized.is_empty(), "{parsed:?}");
        // A class named outright is that class.
        let parsed = p.parse("the toothbrush").unwrap();
        assert!(parsed.kind.is_none());
        assert_eq!(labels(&parsed), ["class=toothbrush"]);
        assert!(matches!(
            Parser::new(&Schema::paper()).parse("the toiletries"),
            Err(ParseError::NothingKnown { .. })
        ));
    }

    /// A thing named only by what it is for ("the writing supplies") is any class
    /// ConceptNet says is used for the word before the head, the "-ing" form by its stem
    /// too; the head's own class ("product") is dropped. With another class named, or no
    /// purpose before the head, nothing changes; the paper's schema reads no purposes.
    #[test]
    fn a_thing_named_by_its_purpose_is_any_class_used_for_it() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let kind_of = |text: &str| -> Option<(Vec<String>, String, &'static str)> {
            let parsed = p.parse(text).ok()?;
            let k = parsed.kind?;
            Some((
                k.values
                    .iter()
                    .map(|&f| s.value_name(f).to_string())
                    .collect(),
                k.text,
                k.backoff,
            ))
        };
        let (values, text, how) = kind_of("the writing supplies").expect("a purpose");
        assert_eq!(text, "writing supplies");
        assert_eq!(how, ANY_USED_FOR);
        // "writing" in ConceptNet 5 (a book, a desk, a pen), "write" in ConceptNet 4.
        assert_eq!(values[..3], ["book", "desk", "pen"]);
        assert!(values.contains(&"pencil".to_string()), "{values:?}");
        let parsed = p.parse("the hair products").unwrap();
        assert!(parsed.features.is_empty(), "{parsed:?}");
        assert!(parsed.unrecognized.is_empty(), "{parsed:?}");
        assert_eq!(
            kind_of("the hair products").expect("a purpose").0,
            ["brush", "comb", "gel", "hairpin", "shampoo"]
        );
        // A purpose the word lists read as a class is the purpose all the same: the
        // painting supplies are no painting, the coffee things no coffee.
        for (text, purpose) in [
            ("the painting supplies", "painting supplies"),
            ("the coffee things", "coffee things"),
        ] {
            let (values, read, how) = kind_of(text).expect("a purpose");
            assert_eq!((read.as_str(), how), (purpose, ANY_USED_FOR));
            assert!(values.len() > 1, "{values:?}");
            let parsed = p.parse(text).unwrap();
            assert!(parsed.features.is_empty(), "{text}: {parsed:?}");
        }
        assert!(kind_of("the coffee things")
            .expect("a purpose")
            .0
            .contains(&"cup".to_string()));
        // Another class named: the purpose is not the object's.
        assert!(kind_of("the cup by the cleaning supplies").is_none());
        // No purpose before the head.
        assert!(kind_of("the supplies").is_none());
        assert!(matches!(
            Parser::new(&Schema::paper()).parse("the hair products"),
            Err(ParseError::NothingKnown { .. })
        ));
    }

    #[test]
    fn a_purpose_is_looked_up_by_its_stem_too() {
        assert_eq!(purpose_keys("writing"), ["writing", "writ", "write"]);
        assert_eq!(
            purpose_keys("swimming"),
            ["swimming", "swimm", "swimme", "swim"]
        );
        assert_eq!(purpose_keys("hair"), ["hair"]);
        assert_eq!(purpose_keys("ring"), ["ring"]);
    }

    #[test]
    fn a_compound_whose_head_nothing_reads_is_its_modifiers_kin() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let got = p.parse("the makeup remover").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "lipstick");
        assert_eq!(got.features[0].backoff, Some(WORDNET_KIN));
        assert_eq!(got.features[0].text, "makeup");
        assert_eq!(got.unrecognized, vec!["remover"]);
        let got = p.parse_lenient("the mop rack");
        assert!(
            !got.features
                .iter()
                .any(|f| s.type_name(f.feature.type_id) == "class"),
            "{got:?}"
        );
        for nothing in ["the blorft", "the cat blorft"] {
            assert!(
                matches!(p.parse(nothing), Err(ParseError::NothingKnown { .. })),
                "{nothing}"
            );
        }
    }

    /// A word that names a kind too broad for kin ("ornamentation", WordNet's decoration,
    /// ten classes below it, and no kind ConceptNet names members of) lies near no class in the vectors, but is one of its kind's
    /// classes: the nearest of them, even below the vectors' floor and though a class
    /// outside the kind lies nearer. Without vectors there is no way to choose, and the
    /// word stays unread. A compound naming a kind ("sport equipment") is read so too.
    #[test]
    fn a_word_naming_a_kind_is_its_nearest_class() {
        let s = Schema::default_schema();
        assert!(matches!(
            Parser::new(&s).parse("the ornamentation"),
            Err(ParseError::NothingKnown { .. })
        ));
        // Cosines to "ornamentation": vase 0.65 (no decoration), wreath 0.60, trinket 0.50;
        // "sport equipment" points at the dumbbell.
        let words = vec![
            "ornamentation".into(),
            "vase".into(),
            "wreath".into(),
            "trinket".into(),
            "sport".into(),
            "equipment".into(),
            "dumbbell".into(),
        ];
        let data = vec![
            1.0, 0.0, 0.0, //
            0.65, -0.76, 0.0, //
            0.6, 0.8, 0.0, //
            0.5, 0.866, 0.0, //
            0.0, 0.0, 1.0, //
            0.0, 0.1, 1.0, //
            0.0, 0.05, 1.0,
        ];
        let v = crate::vectors::WordVectors::from_parts(words, 3, data);
        let p = Parser::new(&s).with_vectors(v);
        let got = p.parse("the ornamentation").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "wreath");
        assert_eq!(got.features[0].backoff, Some(WORDNET_KIND));
        assert_eq!(got.features[0].text, "ornamentation");
        assert!(got.unrecognized.is_empty());
        let got = p.parse("the sport equipment").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "dumbbell");
        assert_eq!(got.features[0].backoff, Some(WORDNET_KIND));
    }

    /// "A glass of water" is water: the word before "of" says what holds it, and is no
    /// material ("glass") or second object; what it is "made of" is its material, never
    /// the object ("a cup made of glass" is a cup).
    #[test]
    fn what_holds_the_object_and_what_it_is_made_of() {
        assert_eq!(parse("bring me a glass of water"), vec!["class=water"]);
        assert_eq!(parse("a box of tissues"), vec!["class=tissue"]);
        let s = Schema::default_schema();
        let got = Parser::new(&s).parse("a glass of milk").unwrap();
        assert!(
            got.ignored
                .iter()
                .any(|w| w.starts_with("'glass' (says what holds")),
            "{:?}",
            got.ignored
        );
        // Not before "of", the same word is still the material it names.
        assert_eq!(
            parse("the glass bottle"),
            vec!["class=bottle", "material=glass"]
        );
        assert_eq!(
            parse("a cup made of glass"),
            vec!["class=cup", "material=glass"]
        );
        assert_eq!(
            parse("the plate made out of plastic"),
            vec!["class=plate", "material=plastic"]
        );
    }

    /// A "to" before a verb says what the object is for, as "for" does: "the big pot to
    /// make soup" is a pot (a food says nothing of where), "a cloth to clean the table" a
    /// cloth by the table. Before a place or a person it is none ("to the left of the
    /// sink" is beside the sink, "to me" no tome), and "to be" describes.
    #[test]
    fn a_purpose_after_to_is_what_the_object_is_for() {
        assert_eq!(parse("I need the big pot to make soup"), vec!["class=pot"]);
        assert_eq!(parse("a knife to cut the bread"), vec!["class=knife"]);
        assert_eq!(
            parse("the cup to the left of the sink"),
            vec!["class=cup", "reference object=sink"]
        );
        assert_eq!(
            parse("the mug right of the kettle"),
            vec!["class=cup", "reference object=kettle"]
        );
        assert_eq!(
            parse("decor that appears to be bricks"),
            vec!["class=decor"]
        );
        let s = Schema::default_schema();
        assert!(matches!(
            Parser::new(&s).parse("hand it to me"),
            Err(ParseError::NothingKnown { .. })
        ));
    }

    /// A second noun phrase after "and" or "or" is a thing beside the object, as after
    /// "with" ("the cup and the saucer" is the cup), or more of the same after another
    /// marker ("with a pillow and a blanket": both beside it); without a determiner the
    /// words are one phrase ("the salt and pepper shaker", "a black and white mug", whose
    /// colours are no photograph).
    #[test]
    fn a_second_thing_after_and_is_beside_the_object() {
        assert_eq!(
            parse("the cup and the saucer"),
            vec!["class=cup", "reference object=saucer"]
        );
        assert_eq!(
            parse("a pen or a pencil"),
            vec!["class=pen", "reference object=pencil"]
        );
        assert_eq!(
            parse("a loveseat with a pillow and a blanket"),
            vec![
                "class=couch",
                "reference object=blanket",
                "reference object=pillow"
            ]
        );
        assert_eq!(
            parse("the salt and pepper shaker"),
            vec!["class=pepper shaker"]
        );
        assert_eq!(
            parse("a black and white mug"),
            vec!["class=cup", "colour=black", "colour=white"]
        );
        assert_eq!(
            parse("a red and a blue cup"),
            vec!["class=cup", "colour=blue", "colour=red"]
        );
    }

    /// The shipped WordNet lexicon reads each class in the sense a house has
    /// (data/lexicon/wordnet-senses.toml, and a food before a plant): the iron is the
    /// smoothing iron, so a steam iron is one and a putter (a golf club) is not; gloves are
    /// handwear, so mittens are gloves; a cushion is the soft one, so a throw pillow is one.
    #[test]
    fn classes_are_read_in_their_household_sense() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let class_of = |text: &str| {
            let got = p.parse(text).unwrap();
            s.value_name(got.features[0].feature).to_string()
        };
        assert_eq!(class_of("the steam iron"), "iron");
        assert_eq!(class_of("the flatiron"), "iron");
        assert_eq!(class_of("the putter"), "golf club");
        assert_eq!(class_of("the mittens"), "gloves");
        assert_eq!(class_of("a throw pillow"), "cushion");
        assert_eq!(class_of("the washing machine"), "washer");
        // Words read in the sense a house has, not WordNet's first: the toy, the spice,
        // the vegetable (its plant sense first), the faucet.
        assert_eq!(class_of("the kite"), "toy");
        assert_eq!(class_of("the allspice"), "spice");
        assert_eq!(class_of("the parsnip"), "vegetable");
        assert_eq!(class_of("the tap"), "faucet");
        // Classes whose names WordNet files outside the made things (toilet tissue is a
        // paper, a credit card a document) still read their own synonyms and, for a
        // paper, its hyponyms.
        assert_eq!(class_of("the toilet roll"), "toilet paper");
        assert_eq!(class_of("the charge card"), "credit card");
        assert_eq!(class_of("the electrical outlet"), "wall socket");
    }

    /// A word taken as another type's value that ends exactly one class's name names that
    /// class when the description has none: "sponge" (a material) is the dish sponge,
    /// "rug" (the floor) the throw rug; the first reading stays, a class elsewhere in the
    /// description keeps the word what it was, a head of several classes is none, and a
    /// reference object is never the object.
    #[test]
    fn a_word_that_heads_one_class_name_is_that_class_when_none_is_named() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let read = |text: &str| readings(&p, &s, text);
        // "sponge" is a class of its own since the vocabulary reads listed stuff.
        assert_eq!(read("the sponge"), vec!["class=sponge"]);
        assert_eq!(
            read("a dirty rug"),
            vec![
                "class=throw rug (head noun)",
                "cleanliness=dirty",
                "location=floor"
            ]
        );
        assert_eq!(
            read("the cup on the rug"),
            vec!["class=cup", "location=floor"]
        );
        // "table" ends four class names (conference, console, pedestal, pool table).
        assert_eq!(read("the table"), vec!["location=kitchen table"]);
        // After a word nothing reads, the head may be a compound's the schema lacks: left
        // alone, also when the word was only an adjective.
        assert_eq!(read("the yoga mat"), vec!["location=floor"]);
        assert_eq!(read("a wet rug"), vec!["location=floor"]);
        assert_eq!(
            read("the rug by the sink"),
            vec![
                "class=throw rug (head noun)",
                "location=floor",
                "reference object=sink"
            ]
        );
        // What the object is by is never the object: "bed" ends one class name (sofa bed),
        // "desk" one (reception desk), but after "next to" and "on" they are reference
        // objects, and the object stays unknown.
        assert_eq!(
            read("the blorft next to the bed"),
            vec!["reference object=bed"]
        );
        assert_eq!(
            read("the blorft on the desk"),
            vec!["reference object=desk"]
        );
        // The corpus readers' parser (schema words only) guesses nothing.
        let readers = Parser::with_sources(&s, LexiconSources::SCHEMA);
        let got = readers.parse("the sponge").unwrap();
        assert_eq!(got.features.len(), 1, "{got:?}");
    }

    /// A noun that WordNet reads only as an attribute ("amber" -> gold) still names a
    /// thing: with no class in the description it is also read as the nearest class.
    /// ("bleach" was the example until bleach became a class of its own.)
    #[test]
    fn a_noun_read_as_an_attribute_backs_off_to_a_class() {
        let s = Schema::default_schema();
        let names = |p: &Parsed| {
            let mut v: Vec<String> = p
                .features
                .iter()
                .map(|f| {
                    format!(
                        "{}={}{}",
                        s.type_name(f.feature.type_id),
                        s.value_name(f.feature),
                        f.backoff.map(|b| format!(" ({b})")).unwrap_or_default()
                    )
                })
                .collect();
            v.sort();
            v
        };
        let plain = Parser::new(&s).parse("the amber").unwrap();
        assert_eq!(names(&plain), vec!["colour=gold"]);
        // In this toy space "amber" lies next to "detergent", the one class with a
        // vector, so that is the nearest class.
        let words = vec!["detergent".into(), "amber".into(), "gold".into()];
        let data = vec![1.0, 0.0, 0.95, 0.3, 0.0, 1.0];
        let v = crate::vectors::WordVectors::from_parts(words, 2, data);
        let p = Parser::new(&s).with_vectors(v);
        assert_eq!(
            names(&p.parse("the amber").unwrap()),
            vec!["class=detergent (word vectors)", "colour=gold"]
        );
        // A schema word ("gold") is an attribute, not a thing; and a class stays.
        assert_eq!(
            names(&p.parse("the gold one").unwrap()),
            vec!["colour=gold"]
        );
        assert_eq!(
            names(&p.parse("the amber cup").unwrap()),
            vec!["class=cup", "colour=gold"]
        );
    }

    /// Two unknown words make a compound read by the sum of their vectors when neither
    /// alone lies near a class; a body part may be its modifier ("hair dye"), an adjective
    /// that names no thing may not ("wet" describes the dye). By hand, in a toy space where
    /// "detergent" is (1, 0): "dye" (0.5, -0.8) lies 0.53 from it, under the floor; hair and
    /// wet (0.6, 0.8) add up with it to (1.1, 0), cosine 1.
    #[test]
    fn two_unknown_words_are_read_as_one_compound_unless_the_first_describes() {
        let s = Schema::default_schema();
        let words = vec![
            "detergent".into(),
            "hair".into(),
            "wet".into(),
            "dye".into(),
        ];
        let data = vec![1.0, 0.0, 0.6, 0.8, 0.6, 0.8, 0.5, -0.8];
        let v = crate::vectors::WordVectors::from_parts(words, 2, data);
        let p = Parser::new(&s).with_vectors(v);
        let got = p.parse("the hair dye").unwrap();
        assert_eq!(s.value_name(got.features[0].feature), "detergent");
        assert_eq!(got.features[0].text, "hair dye");
        assert!(matches!(
            p.parse("the wet dye"),
            Err(ParseError::NothingKnown { .. })
        ));
        assert!(matches!(
            p.parse("the dye"),
            Err(ParseError::NothingKnown { .. })
        ));
    }

    /// An adjective that names no thing is no guess at an object, however near a class
    /// its vector lies: "the old blue one" is blue, "a wet rug" the floor; a word that is
    /// an adjective and a thing ("orange", a fruit) is still a thing.
    #[test]
    fn describing_words_are_not_guessed_as_objects() {
        let s = Schema::default_schema();
        // In this toy space "old" and "wet" lie on "detergent", the one class with a vector.
        let words = vec!["detergent".into(), "old".into(), "wet".into()];
        let data = vec![1.0, 0.0, 1.0, 0.01, 0.99, 0.0];
        let v = crate::vectors::WordVectors::from_parts(words, 2, data);
        let p = Parser::new(&s).with_vectors(v);
        let types = |text: &str| -> Vec<String> {
            p.parse(text)
                .unwrap()
                .features
                .iter()
                .map(|f| s.type_name(f.feature.type_id).to_string())
                .collect()
        };
        assert_eq!(types("the old blue one"), vec!["colour"]);
        assert_eq!(types("a wet rug"), vec!["location"]);
        assert_eq!(types("the orange"), vec!["class"]);
        // Never guessed as an object, still corrected to an attribute: "yellowed" is
        // yellow (a typo's non-object readings stay).
        let plain = Parser::new(&s);
        let got = plain.parse("the yellowed alarm clock").unwrap();
        let yellow = s.feature("colour", "yellow").unwrap();
        assert!(got.features.iter().any(|f| f.feature == yellow), "{got:?}");
    }

    /// A common word is a word, not a typo: "paint" is one letter from "pant(s)". Without
    /// vectors, WordNet has it as a thing (the kin back-off reads it as acrylic paint;
    /// "strainer", two letters from "stained", is a kind ConceptNet names members of, a
    /// colander or a sieve, and nothing stained); with vectors that
    /// rank it among the common words it is left to the vector back-off, which reads it
    /// as a class named with "paint". A rare misspelling ("spoom") is still corrected.
    #[test]
    fn common_words_are_not_typos() {
        let s = Schema::default_schema();
        let class = class_read;
        assert_eq!(
            class(&Parser::new(&s), "the paint"),
            ("acrylic paint".into(), false)
        );
        let strainer = Parser::new(&s).parse("a strainer").unwrap();
        assert!(strainer.features.is_empty(), "{strainer:?}");
        let kind: Vec<&str> = strainer
            .kind
            .iter()
            .flat_map(|k| k.values.iter().map(|&f| s.value_name(f)))
            .collect();
        assert_eq!(kind, ["colander", "sieve"]);
        assert_eq!(class(&Parser::new(&s), "the spoom"), ("spoon".into(), true));
        // A word with a made-thing sense anywhere in WordNet is no typo either: the pizza
        // cutter is no butter (the pizza is the one class named), the stain remover no
        // stair.
        assert_eq!(
            class(&Parser::new(&s), "the pizza cutter"),
            ("pizza".into(), false)
        );
        assert!(Parser::new(&s).parse("the stain remover").is_err());
        let words = vec!["paintbrush".into(), "paint".into(), "pants".into()];
        let data = vec![1.0, 0.0, 0.9, 0.1, 0.0, 1.0];
        let v = crate::vectors::WordVectors::from_parts(words, 2, data);
        let p = Parser::new(&s).with_vectors(v);
        let (read, corrected) = class(&p, "the paint");
        assert!(read != "pants" && !corrected, "{read}");
        assert_eq!(class(&p, "the spoom"), ("spoon".into(), true));
    }

    /// Plurals of nouns in -i and -u keep the "s" through folding (which keeps "tennis" and
    /// "cactus" whole) and are read without it when the folded word names nothing: "the
    /// skis" (too short to be corrected as a typo) is a ski, "the menus" a menu, not a
    /// typo's guess; a singular in -us keeps its own reading.
    #[test]
    fn plurals_of_nouns_in_i_and_u_are_read() {
        let s = Schema::default_schema();
        let p = Parser::new(&s);
        let class = |text: &str| class_read(&p, text);
        assert_eq!(class("the skis"), ("ski".into(), false));
        assert_eq!(class("two menus"), ("menu".into(), false));
        assert_eq!(class("the cactus"), ("cactus".into(), false));
        assert_eq!(class("the khakis"), ("khakis".into(), false));
    }

    /// A misspelling is rarer than the word misspelt: a word the vectors rank above the
    /// word it would be corrected to is a word of its own ("humidifier" is no
    /// "dehumidifier" two letters off), while one they rank below it, or lack, is still a
    /// typo. Without vectors nothing tells them apart and both are corrected.
    #[test]
    fn a_word_more_frequent_than_its_correction_is_no_typo() {
        let s = Schema::default_schema();
        let plain = Parser::new(&s);
        assert_eq!(class_read(&plain, "the toastor"), ("toaster".into(), true));
        // Padding ranks the test words past the common words.
        let mut words: Vec<String> = (0..crate::vectors::COMMON_WORD_RANK)
            .map(|i| format!("w{i}"))
            .collect();
        words.extend([
            "toaster".into(),
            "toastor".into(),
            "spoom".into(),
            "spoon".into(),
        ]);
        let n = words.len();
        let data = vec![0.0; n * 2];
        // toastor is rarer than toaster: a typo; spoom is more frequent than spoon: a word.
        let p =
            Parser::new(&s).with_vectors(crate::vectors::WordVectors::from_parts(words, 2, data));
        assert_eq!(class_read(&p, "the toastor"), ("toaster".into(), true));
        // Not corrected, and near nothing in these vectors: not understood at all.
        assert!(p.parse("the spoom").is_err());
        assert_eq!(class_read(&plain, "the spoom"), ("spoon".into(), true));
    }
}
