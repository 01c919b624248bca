//! The kinds each class is of: the WordNet hypernyms of its sense, one to
//! [`KIND_STEPS`] steps up ("lotion" → toiletry → artifact ...). Written by `clarifind
//! corpus vocabulary` (which has WordNet at hand) to `data/mappings/taxonomy.tsv`, read by
//! the corpus build for the derived `kin` instances ([`crate::kin_rooms`]), so that a build
//! needs no WordNet.
//!
//! One line a class: `class \t kinds 1 step up \t 2 steps \t 3 steps`, each column the
//! space-separated kinds (`lemma.offset`, WordNet 3.0 noun offsets, so that two senses of
//! one word stay apart). `#` starts a comment line.

use crate::mapping::MappingError;
use clarifind_core::Schema;
use clarifind_parse::wordnet::WordNet;
use std::collections::BTreeMap;
use std::path::Path;

/// How far up the hypernyms a class's kinds go.
pub const KIND_STEPS: usize = 3;

pub const FILE: &str = "taxonomy.tsv";

const SHIPPED: &str = include_str!("../../../data/mappings/taxonomy.tsv");

/// Class -> its kinds, by distance (index 0: one step up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Taxonomy {
    kinds: BTreeMap<String, Vec<Vec<String>>>,
}

impl Taxonomy {
    /// `<dir>/taxonomy.tsv` when `dir` is given, else the shipped file.
    pub fn load(dir: Option<&Path>) -> Result<Self, MappingError> {
        let (text, path) = crate::mapping::data_file(dir, FILE, SHIPPED)?;
        Self::parse(&text, &path)
    }

    pub fn parse(text: &str, path: &str) -> Result<Self, MappingError> {
        let mut kinds = BTreeMap::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            let mut cols = line.split('\t');
            let class = cols.next().unwrap_or_default().trim();
            let by_step: Vec<Vec<String>> = cols
                .map(|c| c.split_whitespace().map(str::to_string).collect())
                .collect();
            if class.is_empty() || by_step.is_empty() || by_step.len() > KIND_STEPS {
                return Err(MappingError::Invalid {
                    path: path.into(),
                    message: format!(
                        "line {}: expected a class and 1 to {KIND_STEPS} tab-separated columns of kinds",
                        i + 1
                    ),
                });
            }
            if kinds.insert(class.to_string(), by_step).is_some() {
                return Err(MappingError::Invalid {
                    path: path.into(),
                    message: format!("line {}: class '{class}' listed twice", i + 1),
                });
            }
        }
        Ok(Self { kinds })
    }

    /// The kinds of `class`, nearest first (empty when it has none).
    pub fn kinds(&self, class: &str) -> &[Vec<String>] {
        self.kinds.get(class).map(|v| v.as_slice()).unwrap_or(&[])
    }

    pub fn classes(&self) -> impl Iterator<Item = &str> {
        self.kinds.keys().map(String::as_str)
    }

    /// The kinds of every class of `schema`, from the first object sense of its name (or
    /// of its longest final part WordNet has, "dish sponge" → sponge, or of a synonym).
    pub fn derive(wn: &WordNet, schema: &Schema) -> Self {
        let mut kinds = BTreeMap::new();
        let Some(class) = schema.type_id("class") else {
            return Self { kinds };
        };
        for v in &schema.feature_type(class).values {
            let Some(s) = std::iter::once(&v.name)
                .chain(&v.synonyms)
                .find_map(|n| object_sense(wn, n))
            else {
                continue;
            };
            let mut by_step = vec![Vec::new(); KIND_STEPS];
            for (h, d) in wn.hypernyms_within(s, KIND_STEPS) {
                let lemma = wn.lemmas(h).first().cloned().unwrap_or_default();
                by_step[d - 1].push(format!("{}.{h:08}", lemma.replace(' ', "_")));
            }
            while by_step.last().is_some_and(|k| k.is_empty()) {
                by_step.pop();
            }
            if !by_step.is_empty() {
                kinds.insert(v.name.clone(), by_step);
            }
        }
        Self { kinds }
    }

    pub fn to_tsv(&self) -> String {
        let mut out = String::from(
            "# class\tits WordNet kinds 1, 2 and 3 hypernym steps up (lemma.offset), from\n\
             # `clarifind corpus vocabulary` (scripts/regenerate.sh); read by the corpus build\n\
             # for the derived kin instances (crates/corpus/src/taxonomy.rs).\n",
        );
        for (class, by_step) in &self.kinds {
            out.push_str(class);
            for k in by_step {
                out.push('\t');
                out.push_str(&k.join(" "));
            }
            out.push('\n');
        }
        out
    }
}

/// `schema` with each type's `of_classes` listed from its `of_kinds`: the classes whose
/// object sense (the one [`Taxonomy::derive`] reads) lies below one of those WordNet
/// senses. A class WordNet has no object sense for is listed too: knowing nothing of its
/// kind, a question about it stays allowed. An unknown sense key, or kinds no class lies
/// below, is an error, not an empty list (which would allow the type of every class).
pub fn list_classes_of_kinds(
    wn: &WordNet,
    schema: &Schema,
) -> Result<Schema, clarifind_core::SchemaError> {
    let Some(class) = schema.type_id(clarifind_core::schema::CLASS) else {
        return Ok(schema.clone());
    };
    let mut types = schema.types().to_vec();
    for t in types.iter_mut().filter(|t| !t.of_kinds.is_empty()) {
        let mut roots = Vec::new();
        for key in &t.of_kinds {
            roots.push(wn.sense_key(key).map_err(|e| {
                clarifind_core::SchemaError::Invalid(format!(
                    "type '{}': of_kinds '{key}': {e}",
                    t.name
                ))
            })?);
        }
        t.of_classes = schema
            .feature_type(class)
            .values
            .iter()
            .filter(|v| {
                match std::iter::once(&v.name)
                    .chain(&v.synonyms)
                    .find_map(|n| object_sense(wn, n))
                {
                    Some(s) => roots.iter().any(|&r| wn.is_within(s, r, 24)),
                    None => true,
                }
            })
            .map(|v| v.name.clone())
            .collect();
        // An empty list would mean every class, the opposite of what was asked.
        if t.of_classes.is_empty() {
            return Err(clarifind_core::SchemaError::Invalid(format!(
                "type '{}': no class lies below of_kinds {:?}",
                t.name, t.of_kinds
            )));
        }
    }
    Schema::new(schema.name().to_string(), types)
}

/// The first of a phrase's two most frequent senses that is an object, trying shorter
/// final parts of the phrase when WordNet lacks it or it names no object.
fn object_sense(wn: &WordNet, phrase: &str) -> Option<u64> {
    let words: Vec<&str> = phrase.split_whitespace().collect();
    (0..words.len()).find_map(|start| {
        wn.noun_senses(&words[start..].join(" "))
            .iter()
            .take(2)
            .copied()
            .find(|&s| wn.in_region(s, "class"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_round_trip_and_errors() {
        let text = "# comment\nlotion\ttoiletry.04446276\tartifact.00021939\nbed\tbedroom_furniture.02821627\n";
        let t = Taxonomy::parse(text, "t.tsv").unwrap();
        assert_eq!(t.kinds("lotion").len(), 2);
        assert_eq!(t.kinds("lotion")[0], vec!["toiletry.04446276".to_string()]);
        assert!(t.kinds("sofa").is_empty());
        assert_eq!(Taxonomy::parse(&t.to_tsv(), "t.tsv").unwrap(), t);
        let e = Taxonomy::parse("bed\ta\nbed\tb\n", "t.tsv").unwrap_err();
        assert!(
            e.to_string().contains("line 2: class 'bed' listed twice"),
            "{e}"
        );
        let e = Taxonomy::parse("bed\n", "t.tsv").unwrap_err();
        assert!(e.to_string().contains("t.tsv: line 1"), "{e}");
        let e = Taxonomy::parse("bed\ta\tb\tc\td\n", "t.tsv").unwrap_err();
        assert!(e.to_string().contains("1 to 3"), "{e}");
    }

    /// WordNet for the freshness checks; CI installs it, elsewhere they are skipped.
    fn installed_wordnet() -> Option<WordNet> {
        let dir = Path::new("/usr/share/wordnet");
        if !dir.join("data.noun").exists() {
            eprintln!("skipped the freshness check: WordNet is not installed (wordnet-base)");
            assert!(std::env::var("CI").is_err(), "CI must install wordnet-base");
            return None;
        }
        Some(WordNet::load(dir).unwrap())
    }

    #[test]
    fn shipped_taxonomy_parses_and_is_current() {
        let t = Taxonomy::load(None).unwrap();
        assert!(t.classes().count() > 0);
        let Some(wn) = installed_wordnet() else {
            return;
        };
        let fresh = Taxonomy::derive(&wn, &Schema::default_schema());
        assert!(
            fresh.to_tsv() == SHIPPED,
            "data/mappings/taxonomy.tsv is stale: run `clarifind corpus vocabulary` (scripts/regenerate.sh)"
        );
        // The kinds read as WordNet has them: lotion is a toiletry.
        assert_eq!(t.kinds("lotion")[0], vec!["toiletry.04447443".to_string()]);
    }

    /// The shipped schema lists the classes fullness is said of, as WordNet has them:
    /// containers, pots and pans, liquids, condiments and cleaning agents; no cutlery, no
    /// books, no fruit.
    #[test]
    fn shipped_schema_lists_what_can_be_full() {
        let shipped = Schema::default_schema();
        let fullness = shipped.type_id("fullness").unwrap();
        let may = |name: &str| {
            let f = shipped.feature("class", name).unwrap();
            shipped.may_have(f.value, fullness)
        };
        for c in [
            "cup",
            "wine glass",
            "bottle",
            "bowl",
            "pot",
            "pan",
            "milk",
            "shampoo",
            "honey",
        ] {
            assert!(may(c), "{c} can be full");
        }
        for c in [
            "fork",
            "knife",
            "book",
            "laptop",
            "remote",
            "chair",
            "toothbrush",
            "apple",
        ] {
            assert!(!may(c), "{c} is never full");
        }
        let Some(wn) = installed_wordnet() else {
            return;
        };
        let fresh = list_classes_of_kinds(&wn, &shipped).unwrap();
        assert!(
            fresh.feature_type(fullness).of_classes == shipped.feature_type(fullness).of_classes,
            "data/schema.toml's of_classes are stale: run `clarifind corpus vocabulary`"
        );
        // A sense WordNet lacks is an error, not an empty list.
        let mut types = shipped.types().to_vec();
        types[fullness.0].of_kinds = vec!["no_such_kind#1".into()];
        let bad = Schema::new("bad".into(), types).unwrap();
        let e = list_classes_of_kinds(&wn, &bad).unwrap_err().to_string();
        assert!(e.contains("no_such_kind#1"), "{e}");
        // Kinds no class lies below (the paper's 49 things are no feelings).
        let paper = Schema::paper();
        let mut types = paper.types().to_vec();
        types[fullness.0].of_kinds = vec!["feeling#1".into()];
        let none = Schema::new("none".into(), types).unwrap();
        let e = list_classes_of_kinds(&wn, &none).unwrap_err().to_string();
        assert!(e.contains("no class lies below"), "{e}");
    }
}
