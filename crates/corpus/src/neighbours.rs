//! Each class's nearest classes in the word vectors (GloVe 6B 50-d, `scripts/fetch-glove.sh`):
//! "chisel" → hammer, wrench, saw ... Written by `clarifind corpus neighbours` (which has the
//! vectors at hand) to `data/mappings/neighbours.tsv`, read by the corpus build for the
//! derived `neighbour` instances ([`crate::neighbour_rooms`]), so that a build needs no
//! word vectors.
//!
//! One line a (class, neighbour) pair, nearest first: `class \t neighbour \t cosine`. `#`
//! starts a comment line.

use crate::mapping::MappingError;
use clarifind_core::Schema;
use clarifind_parse::vectors::WordVectors;
use std::collections::BTreeMap;
use std::path::Path;

pub const FILE: &str = "neighbours.tsv";

/// How many neighbours a class lists: more than a build uses, since a build skips the
/// neighbours that no instance places in a room.
pub const LISTED: usize = 30;

/// The words whose vectors place a class name: GloVe's 100,000 most frequent, with which
/// the neighbour instances' count and weight were chosen (docs/corpus-sources.md). The
/// parser's back-off reads rarer words ([`clarifind_parse::vectors::MAX_RANK`]); the
/// neighbour list keeps the limit it was measured with.
pub const RANKED: usize = 100_000;

const SHIPPED: &str = include_str!("../../../data/mappings/neighbours.tsv");

/// Class -> its nearest classes and their cosine similarity, nearest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Neighbours {
    of: BTreeMap<String, Vec<(String, f64)>>,
}

impl Neighbours {
    /// `<dir>/neighbours.tsv` when `dir` is given, else the shipped file.
    pub fn load(dir: Option<&Path>) -> Result<Self, MappingError> {
        let (text, path) = crate::mapping::data_file(dir, FILE, SHIPPED)?;
        Self::parse(&text, &path)
    }

    pub fn parse(text: &str, path: &str) -> Result<Self, MappingError> {
        let mut of: BTreeMap<String, Vec<(String, f64)>> = BTreeMap::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            let invalid = |message: String| MappingError::Invalid {
                path: path.into(),
                message: format!("line {}: {message}", i + 1),
            };
            let cols: Vec<&str> = line.split('\t').map(str::trim).collect();
            let [class, neighbour, cosine] = cols[..] else {
                return Err(invalid(
                    "expected class, neighbour and cosine, tab-separated".into(),
                ));
            };
            let cosine: f64 = cosine
                .parse()
                .ok()
                .filter(|c: &f64| c.is_finite() && (-1.0..=1.0).contains(c))
                .ok_or_else(|| invalid(format!("'{cosine}' is not a cosine in [-1, 1]")))?;
            if class.is_empty() || neighbour.is_empty() || class == neighbour {
                return Err(invalid(format!(
                    "'{class}' and '{neighbour}' must be two different classes"
                )));
            }
            of.entry(class.to_string())
                .or_default()
                .push((neighbour.to_string(), cosine));
        }
        for list in of.values_mut() {
            // Nearest first whatever the file's order; ties by name, for determinism.
            list.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        }
        Ok(Self { of })
    }

    /// The classes with neighbours, in name order.
    pub fn classes(&self) -> impl Iterator<Item = &str> {
        self.of.keys().map(String::as_str)
    }

    /// The neighbours of `class`, nearest first (empty when it has none).
    pub fn of(&self, class: &str) -> &[(String, f64)] {
        self.of.get(class).map(|v| v.as_slice()).unwrap_or(&[])
    }

    /// The [`LISTED`] nearest other classes of every class of `schema` whose name has a
    /// vector (the mean of its words' vectors among the [`RANKED`] most frequent,
    /// [`WordVectors::phrase_within`]), by cosine; ties by name. Only positive cosines are
    /// kept.
    pub fn derive(vectors: &WordVectors, schema: &Schema) -> Self {
        let Some(class) = schema.type_id("class") else {
            return Self::default();
        };
        let named: Vec<(&str, Vec<f32>)> = schema
            .feature_type(class)
            .values
            .iter()
            .filter_map(|v| {
                vectors
                    .phrase_within(&v.name, RANKED)
                    .map(|x| (v.name.as_str(), x))
            })
            .collect();
        let mut of = BTreeMap::new();
        for (name, x) in &named {
            let mut near: Vec<(String, f64)> = named
                .iter()
                .filter(|(other, _)| other != name)
                .map(|(other, y)| {
                    let c: f32 = x.iter().zip(y).map(|(a, b)| a * b).sum();
                    (other.to_string(), f64::from(c))
                })
                .filter(|(_, c)| *c > 0.0)
                .collect();
            near.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            near.truncate(LISTED);
            if !near.is_empty() {
                of.insert(name.to_string(), near);
            }
        }
        Self { of }
    }

    /// The file [`Neighbours::parse`] reads.
    pub fn to_tsv(&self) -> String {
        let mut s = String::from(
            "# Each class's nearest classes in the GloVe 6B 50-d word vectors (cosine of the mean\n\
             # of the words' unit vectors), nearest first: class, neighbour, cosine. Written by\n\
             # `clarifind corpus neighbours` (scripts/regenerate.sh); read by the corpus build for\n\
             # the derived neighbour instances (data/mappings/neighbour.toml).\n",
        );
        for (class, list) in &self.of {
            for (n, c) in list {
                s.push_str(&format!("{class}\t{n}\t{c:.4}\n"));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sorts_and_reports_bad_lines() {
        let n = Neighbours::parse(
            "# c\nfork\tspoon\t0.8\nfork\tknife\t0.9\ncup\tmug\t0.7\n",
            "t",
        )
        .unwrap();
        assert_eq!(
            n.of("fork"),
            &[("knife".to_string(), 0.9), ("spoon".to_string(), 0.8)]
        );
        assert_eq!(n.classes().collect::<Vec<_>>(), vec!["cup", "fork"]);
        assert!(n.of("bed").is_empty());
        let round = Neighbours::parse(&n.to_tsv(), "t").unwrap();
        assert_eq!(round, n);
        for bad in [
            "fork\tspoon\n",
            "fork\tspoon\tnear\n",
            "fork\tfork\t1\n",
            "a\tb\t1.5\n",
        ] {
            let e = Neighbours::parse(bad, "t").unwrap_err().to_string();
            assert!(e.contains("line 1"), "{bad:?}: {e}");
        }
    }

    #[test]
    fn derives_the_nearest_classes_by_cosine() {
        let schema = Schema::paper();
        // A 2-d toy space: fork and spoon point one way, bed the other, cup between.
        let words = ["fork", "spoon", "bed", "cup"].map(String::from).to_vec();
        let data = vec![1.0, 0.0, 0.9, 0.1, 0.0, 1.0, 0.6, 0.8];
        let n = Neighbours::derive(&WordVectors::from_parts(words, 2, data), &schema);
        let fork = n.of("fork");
        assert_eq!(fork[0].0, "spoon");
        assert!((fork[0].1 - 0.9 / 0.82f64.sqrt()).abs() < 1e-6);
        assert_eq!(fork[1].0, "cup");
        // Orthogonal (cosine 0): not a neighbour.
        assert!(fork.iter().all(|(c, _)| c != "bed"));
        assert!(n.of("bed").iter().any(|(c, _)| c == "cup"));
        // Classes without a vector have no neighbours and are no neighbours.
        assert!(n.of("laptop").is_empty());
    }
}
