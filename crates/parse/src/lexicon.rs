//! Surface forms of every schema value: the schema's names and synonyms, and words mapped
//! onto them through WordNet (`data/lexicon/wordnet.tsv`, see [`crate::wordnet`]).

use crate::text::{canon, tokenize};
use clarifind_core::{Feature, Schema, TypeId, ValueId};
use std::collections::HashMap;

/// Phrase (canonical tokens joined by spaces) -> the features it can mean. One phrase may
/// mean several things ("orange": a class, a colour, a reference object); the parser
/// picks by position.
/// The WordNet-derived lexicon shipped with clarifind.
pub const SHIPPED_WORDNET: &str = include_str!("../../../data/lexicon/wordnet.tsv");

/// The same, derived for the paper's closed schema (`data/schema-paper.toml`): there a
/// towel has no class of its own, so WordNet carries words to the 49 COCO classes.
pub const SHIPPED_WORDNET_PAPER: &str = include_str!("../../../data/lexicon/wordnet-paper.tsv");

/// The parser's kin back-off, derived for the open schema (`clarifind lexicon wordnet`,
/// see [`crate::wordnet::derive_kin`]). The paper's schema has none: among its 49 COCO
/// classes a word's nearest kin is a stranger (a pot a bottle, a radio a TV), and the
/// paper's own parser read no word it did not know.
pub const SHIPPED_KIN: &str = include_str!("../../../data/lexicon/wordnet-kin.tsv");

/// The parser's kind back-off, derived for the open schema with the kin back-off
/// (`clarifind lexicon wordnet`, see [`crate::wordnet::KinReadings::kinds`]); none for the
/// paper's schema, as for kin.
pub const SHIPPED_KINDS: &str = include_str!("../../../data/lexicon/wordnet-kinds.tsv");

/// Kinds of things ConceptNet names members of ("soap IsA toiletry"), for the open schema
/// (`clarifind lexicon conceptnet`); a description naming one and no class is read as any
/// of its classes. None for the paper's schema, as for kin.
pub const SHIPPED_CONCEPTNET_KINDS: &str =
    include_str!("../../../data/lexicon/conceptnet-kinds.tsv");

/// What things ConceptNet says are used for ("pen UsedFor write"), for the open schema
/// (`clarifind lexicon conceptnet`): a thing named only by what it is for ("the writing
/// supplies") is read as any of them. None for the paper's schema.
pub const SHIPPED_CONCEPTNET_PURPOSES: &str =
    include_str!("../../../data/lexicon/conceptnet-purposes.tsv");

/// Head nouns that name a thing only by what it is for ("supplies", "products",
/// "equipment"), written by hand, for every schema.
pub const SHIPPED_GENERIC_HEADS: &str = include_str!("../../../data/lexicon/generic-heads.txt");

/// Words never guessed as objects (animals and body parts first, adjectives that name no
/// thing; see [`crate::wordnet::derive_not_objects`]), for every schema.
pub const SHIPPED_NOT_OBJECTS: &str = include_str!("../../../data/lexicon/wordnet-not-objects.txt");
/// The adjectives among them that name no thing (see
/// [`crate::wordnet::derive_describing`]): no compound's modifier.
pub const SHIPPED_DESCRIBING: &str = include_str!("../../../data/lexicon/wordnet-describing.txt");

/// One-word nouns one of whose two first WordNet senses is an artifact: the compound
/// modifiers read as reference objects ([`crate::wordnet::derive_artifacts`]), for every
/// schema.
pub const SHIPPED_ARTIFACTS: &str = include_str!("../../../data/lexicon/wordnet-artifacts.txt");

/// One-word nouns with a made-thing, food or substance sense, never read as typos
/// ([`crate::wordnet::derive_things`]), for every schema.
pub const SHIPPED_THINGS: &str = include_str!("../../../data/lexicon/wordnet-things.txt");

/// The artifact words mostly used as adjectives, never read as a compound's modifier
/// ([`crate::wordnet::derive_adjectival`]), for every schema.
pub const SHIPPED_ADJECTIVAL: &str = include_str!("../../../data/lexicon/wordnet-adjectival.txt");

/// Classes of a kind of things for another thing (a container, a holder, a support, a
/// covering, a charger), for the open schema ([`crate::wordnet::derive_accessories`]):
/// named by what they serve, they are looked for where it is. None for the paper's.
pub const SHIPPED_ACCESSORIES: &str = include_str!("../../../data/lexicon/wordnet-accessories.tsv");

/// The shipped accessory classes for `schema` (empty for the paper's).
pub fn shipped_accessories(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        ""
    } else {
        SHIPPED_ACCESSORIES
    }
}

/// The shipped kin back-off for `schema` (empty for the paper's).
pub fn shipped_kin(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        ""
    } else {
        SHIPPED_KIN
    }
}

/// The shipped kind back-off for `schema` (empty for the paper's).
pub fn shipped_kinds(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        ""
    } else {
        SHIPPED_KINDS
    }
}

/// The shipped ConceptNet kinds for `schema` (empty for the paper's).
pub fn shipped_conceptnet_kinds(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        ""
    } else {
        SHIPPED_CONCEPTNET_KINDS
    }
}

/// The shipped ConceptNet purposes for `schema` (empty for the paper's).
pub fn shipped_conceptnet_purposes(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        ""
    } else {
        SHIPPED_CONCEPTNET_PURPOSES
    }
}

/// The members of the ConceptNet kinds or purposes file, by kind or purpose (`kind \t
/// class \t votes`; a class the schema lacks is skipped), each one's classes in file
/// order; one with a single class left is dropped.
pub fn parse_conceptnet_members(
    text: &str,
    schema: &Schema,
) -> std::collections::HashMap<String, Vec<clarifind_core::ValueId>> {
    let mut out: std::collections::HashMap<String, Vec<clarifind_core::ValueId>> =
        Default::default();
    let Some(class) = schema.type_id("class") else {
        return out;
    };
    for l in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let mut c = l.split('\t');
        let (Some(kind), Some(name)) = (c.next(), c.next()) else {
            continue;
        };
        if let Some(v) = schema.value_id(class, name) {
            let e = out.entry(kind.to_string()).or_default();
            if !e.contains(&v) {
                e.push(v);
            }
        }
    }
    out.retain(|_, v| v.len() > 1);
    out
}

/// The shipped WordNet lexicon derived for `schema`: the paper's schema has its own.
pub fn shipped_wordnet(schema: &Schema) -> &'static str {
    if schema.name() == PAPER_SCHEMA_NAME {
        SHIPPED_WORDNET_PAPER
    } else {
        SHIPPED_WORDNET
    }
}

/// The name in `data/schema-paper.toml`.
pub const PAPER_SCHEMA_NAME: &str = "paper-objectFeatures";

/// Which word lists a lexicon is built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LexiconSources {
    /// The synonyms written in the schema (value names are always used).
    pub schema_synonyms: bool,
    /// Words mapped through WordNet, for words the schema does not list.
    pub wordnet: bool,
}

impl LexiconSources {
    pub const ALL: Self = Self {
        schema_synonyms: true,
        wordnet: true,
    };
    /// What the corpus readers use: names and schema synonyms only, so the corpus does not
    /// change when the WordNet lexicon is regenerated.
    pub const SCHEMA: Self = Self {
        schema_synonyms: true,
        wordnet: false,
    };
    /// Value names and WordNet only: what a general lexical resource gives without any
    /// hand-written synonym.
    pub const NAMES_AND_WORDNET: Self = Self {
        schema_synonyms: false,
        wordnet: true,
    };
}

/// Types with more values than this (the open class and reference-object vocabularies)
/// offer only their value names as typo targets, not their synonyms.
const TYPO_SYNONYM_TYPES_UP_TO: usize = 100;

#[derive(Debug, Clone)]
pub struct Lexicon {
    phrases: HashMap<String, Vec<Feature>>,
    max_len: usize,
    /// Single-word keys, for typo correction.
    words: Vec<String>,
    /// Phrases known only through WordNet (not the schema's names and synonyms).
    derived: std::collections::HashSet<String>,
    /// Phrases of several words the WordNet lexicon reads, also where the schema names
    /// them ([`Lexicon::is_wordnet_compound`]).
    wordnet_compounds: std::collections::HashSet<String>,
    /// Surfaces that folding would give another value of their type, kept as written
    /// (lower case, plural kept): "glasses" are spectacles, though "glass" is the wine
    /// glass's synonym.
    exact: HashMap<String, Vec<Feature>>,
}

impl Lexicon {
    pub fn new(schema: &Schema) -> Self {
        Self::with_sources(schema, LexiconSources::ALL)
    }

    pub fn with_sources(schema: &Schema, sources: LexiconSources) -> Self {
        // Each phrase's readings, with whether a value's own name gave them.
        let mut named: HashMap<String, Vec<(Feature, bool)>> = HashMap::new();
        // (surface as written, its folded phrase, the value) where the two differ.
        let mut unfolded: Vec<(String, String, Feature)> = Vec::new();
        let mut max_len = 1;
        for t in schema.type_ids() {
            for (j, v) in schema.feature_type(t).values.iter().enumerate() {
                let f = Feature::new(t, ValueId(j));
                let synonyms: &[String] = if sources.schema_synonyms {
                    &v.synonyms
                } else {
                    &[]
                };
                for (k, surface) in std::iter::once(&v.name).chain(synonyms).enumerate() {
                    let written: Vec<String> =
                        tokenize(surface).into_iter().filter(|t| t != ",").collect();
                    if written.is_empty() {
                        continue;
                    }
                    max_len = max_len.max(written.len());
                    let folded = written
                        .iter()
                        .map(|t| canon(t))
                        .collect::<Vec<_>>()
                        .join(" ");
                    let written = written.join(" ");
                    if written != folded {
                        unfolded.push((written, folded.clone(), f));
                    }
                    let entry = named.entry(folded).or_default();
                    match entry.iter_mut().find(|(g, _)| *g == f) {
                        Some((_, is_name)) => *is_name |= k == 0,
                        None => entry.push((f, k == 0)),
                    }
                }
            }
        }
        // A plural that a value lists, whose folded phrase means another value of the
        // type only as that value's synonym, means what the list says when written so:
        // "glasses" are spectacles, though the wine glass lists "glass". One that folds
        // to another value's name is that value's plural ("weeds" are weed, though a
        // mourning dress is called so).
        let mut exact: HashMap<String, Vec<Feature>> = HashMap::new();
        for (written, folded, f) in unfolded {
            let Some(readings) = named.get(&folded) else {
                continue;
            };
            let same_type = || readings.iter().filter(|(g, _)| g.type_id == f.type_id);
            if same_type().any(|(g, is_name)| *is_name && *g != f) {
                continue;
            }
            if same_type().any(|(g, _)| *g != f) {
                let e = exact.entry(written).or_default();
                if !e.contains(&f) {
                    e.push(f);
                }
            }
        }
        // Within a type, a value named by the phrase comes before one that lists it as a
        // synonym, plurals folded: "trunk" is the trunk, not the shorts whose synonyms
        // hold "trunks"; "rice cooker" the rice cooker, not an oven called one. Readers
        // and the parser take the first reading of the type they want.
        let mut phrases: HashMap<String, Vec<Feature>> = named
            .into_iter()
            .map(|(p, mut readings)| {
                readings.sort_by_key(|(f, is_name)| (f.type_id.0, !*is_name));
                (p, readings.into_iter().map(|(f, _)| f).collect())
            })
            .collect();
        let mut derived_only: std::collections::HashSet<String> = Default::default();
        let mut wordnet_compounds: std::collections::HashSet<String> = Default::default();
        if sources.wordnet {
            // Derived words only fill gaps: a word the schema lists keeps its meanings.
            let derived = crate::wordnet::parse_tsv(shipped_wordnet(schema), schema);
            let mut added: HashMap<String, Vec<Feature>> = HashMap::new();
            for (phrase, f) in derived {
                if phrase.contains(' ') {
                    wordnet_compounds.insert(phrase.clone());
                }
                if phrases.contains_key(&phrase) || crate::text::is_stopword(&phrase) {
                    continue;
                }
                // A WordNet compound made only of words the schema knows ("blue book")
                // would swallow a colour the person said; read its words one by one.
                let words: Vec<&str> = phrase.split(' ').collect();
                if words.len() > 1 && words.iter().all(|w| phrases.contains_key(*w)) {
                    continue;
                }
                max_len = max_len.max(phrase.split(' ').count());
                let e = added.entry(phrase).or_default();
                if !e.contains(&f) {
                    e.push(f);
                }
            }
            derived_only.extend(added.keys().cloned());
            phrases.extend(added);
        }
        // Typos are corrected towards the schema's own words only: WordNet's long tail
        // ("lounger") lies one edit away from too many ordinary words ("longer"). The open
        // class vocabulary carries WordNet's lemmas as synonyms ("ticker" for watch, one
        // edit from "sticker"), so for its large types only value names are targets.
        let names_only: std::collections::HashSet<String> = schema
            .type_ids()
            .filter(|&t| schema.num_values(t) > TYPO_SYNONYM_TYPES_UP_TO)
            .flat_map(|t| {
                schema.feature_type(t).values.iter().flat_map(|v| {
                    v.synonyms.iter().filter(|s| **s != v.name).map(|s| {
                        tokenize(s)
                            .iter()
                            .map(|x| canon(x))
                            .collect::<Vec<_>>()
                            .join(" ")
                    })
                })
            })
            .collect();
        let names: std::collections::HashSet<String> = schema
            .type_ids()
            .flat_map(|t| {
                schema.feature_type(t).values.iter().map(|v| {
                    tokenize(&v.name)
                        .iter()
                        .map(|x| canon(x))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
            })
            .collect();
        let mut words: Vec<String> = phrases
            .keys()
            .filter(|k| !k.contains(' ') && !derived_only.contains(*k))
            .filter(|k| names.contains(*k) || !names_only.contains(*k))
            .cloned()
            .collect();
        words.sort();
        Self {
            phrases,
            max_len,
            words,
            derived: derived_only,
            wordnet_compounds,
            exact,
        }
    }

    /// The readings of a phrase as written (lower case, plurals kept) that folding would
    /// lose ("glasses": spectacles); looked up before [`Lexicon::lookup`].
    pub fn lookup_exact(&self, written_phrase: &str) -> Option<&[Feature]> {
        self.exact.get(written_phrase).map(|v| v.as_slice())
    }

    /// The readings of the words `written` (lower case) and `folded` (the same words
    /// through [`canon`]): as written when folding would lose them, else as folded. Only
    /// a phrase that folding changed can have a reading as written.
    pub fn lookup_words(&self, written: &[String], folded: &[String]) -> Option<&[Feature]> {
        let changed = written.iter().zip(folded).any(|(w, f)| w != f);
        changed
            .then(|| self.lookup_exact(&written.join(" ")))
            .flatten()
            .or_else(|| self.lookup_folded(&folded.join(" ")))
    }

    /// [`Lexicon::lookup`], and failing that the phrase with its last word read as a plural
    /// in -i or -u ([`plural_in_i_or_u`]): how descriptions and answers look a folded
    /// phrase up.
    fn lookup_folded(&self, canon_phrase: &str) -> Option<&[Feature]> {
        self.lookup(canon_phrase)
            .or_else(|| self.lookup(&plural_in_i_or_u(canon_phrase)?))
    }

    /// Whether a (canonical) phrase is known only through WordNet's hypernyms, not by a
    /// schema name or synonym ("bleach" -> white, a colour).
    pub fn is_derived(&self, canon_phrase: &str) -> bool {
        self.derived.contains(canon_phrase)
    }

    /// Whether a (canonical) phrase of several words is a WordNet compound that the
    /// WordNet lexicon reads, whether or not the schema names it too ("alarm clock", a
    /// kind of clock).
    pub fn is_wordnet_compound(&self, canon_phrase: &str) -> bool {
        self.wordnet_compounds.contains(canon_phrase)
    }

    pub fn max_len(&self) -> usize {
        self.max_len
    }

    pub fn lookup(&self, canon_phrase: &str) -> Option<&[Feature]> {
        self.phrases.get(canon_phrase).map(|v| v.as_slice())
    }

    /// The lexicon word closest to `word` within a small edit distance (1 for words of 5
    /// to 7 letters, 2 from 8 letters; shorter words are never corrected, too many real
    /// words lie one edit apart). `None` when no word or several equally close words
    /// with different meanings qualify.
    pub fn correct(&self, word: &str) -> Option<(&str, &[Feature])> {
        let n = word.chars().count();
        let limit = match n {
            0..=4 => return None,
            5..=7 => 1,
            _ => 2,
        };
        let mut best: Option<(usize, &str)> = None;
        let mut tie = false;
        for w in &self.words {
            if w.chars().count().abs_diff(n) > limit {
                continue;
            }
            let d = strsim::damerau_levenshtein(word, w);
            if d == 0 || d > limit {
                continue;
            }
            match best {
                Some((bd, bw)) if d == bd => {
                    if self.phrases[bw] != self.phrases[w.as_str()] {
                        tie = true;
                    }
                }
                Some((bd, _)) if d > bd => {}
                _ => {
                    best = Some((d, w));
                    tie = false;
                }
            }
        }
        match best {
            Some((_, w)) if !tie => Some((w, self.phrases[w].as_slice())),
            _ => None,
        }
    }

    /// Colour words with the suffix "-ish" ("bluish", "reddish", "whitish"): the colour of
    /// the stem, tried as written, with a final "e" restored and with a doubled last
    /// consonant undone.
    pub fn ish_colour(&self, word: &str, colour: TypeId) -> Option<&[Feature]> {
        let stem = word.strip_suffix("ish")?;
        if stem.len() < 2 {
            return None;
        }
        let mut candidates = vec![stem.to_string(), format!("{stem}e")];
        let b = stem.as_bytes();
        if b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2] {
            candidates.push(stem[..stem.len() - 1].to_string());
        }
        candidates.iter().find_map(|c| {
            self.phrases
                .get(c)
                .filter(|fs| fs.iter().any(|f| f.type_id == colour))
                .map(|v| v.as_slice())
        })
    }

    /// Values of one type that a phrase can mean.
    pub fn of_type(&self, canon_phrase: &str, t: TypeId) -> Vec<ValueId> {
        self.lookup_folded(canon_phrase)
            .map(|fs| {
                fs.iter()
                    .filter(|f| f.type_id == t)
                    .map(|f| f.value)
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// The phrase with its last word read as the plural of a noun in -i or -u ("skis",
/// "kiwis", "menus", "tutus"), when it is one in form. [`canon`] keeps a final "-is" and
/// "-us" whole, since most such words are singular ("tennis", "iris", "cactus"), so these
/// plurals fold to themselves and name nothing; [`Lexicon::lookup_folded`] tries this form
/// only after the folded one has failed, so a singular keeps its reading.
fn plural_in_i_or_u(canon_phrase: &str) -> Option<String> {
    let (rest, last) = match canon_phrase.rsplit_once(' ') {
        Some((rest, last)) => (Some(rest), last),
        None => (None, canon_phrase),
    };
    let stem = last
        .strip_suffix('s')
        .filter(|s| s.len() >= 3 && (s.ends_with('i') || s.ends_with('u')))?;
    Some(match rest {
        Some(rest) => format!("{rest} {stem}"),
        None => stem.to_string(),
    })
}
