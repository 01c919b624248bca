//! Surface forms of every schema value, built from the schema's names and synonyms.

use crate::text::{canon, tokenize};
use clarifind_core::{Feature, Schema, TypeId, ValueId};
use std::collections::HashMap;

/// Phrase (canonical tokens joined by spaces) -> the features it can mean. One phrase may
/// mean several things ("orange": a class, a colour, a reference object); the parser
/// picks by position.
#[derive(Debug, Clone)]
pub struct Lexicon {
    phrases: HashMap<String, Vec<Feature>>,
    max_len: usize,
    /// Single-word keys, for typo correction.
    words: Vec<String>,
}

impl Lexicon {
    pub fn new(schema: &Schema) -> Self {
        let mut phrases: HashMap<String, Vec<Feature>> = HashMap::new();
        let mut max_len = 1;
        for t in schema.type_ids() {
            for (j, v) in schema.feature_type(t).values.iter().enumerate() {
                let f = Feature::new(t, ValueId(j));
                for surface in std::iter::once(&v.name).chain(&v.synonyms) {
                    let toks: Vec<String> = tokenize(surface)
                        .iter()
                        .filter(|t| *t != ",")
                        .map(|t| canon(t))
                        .collect();
                    if toks.is_empty() {
                        continue;
                    }
                    max_len = max_len.max(toks.len());
                    let entry = phrases.entry(toks.join(" ")).or_default();
                    if !entry.contains(&f) {
                        entry.push(f);
                    }
                }
            }
        }
        let mut words: Vec<String> = phrases
            .keys()
            .filter(|k| !k.contains(' '))
            .cloned()
            .collect();
        words.sort();
        Self {
            phrases,
            max_len,
            words,
        }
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

    /// Values of one type that a phrase can mean.
    pub fn of_type(&self, canon_phrase: &str, t: TypeId) -> Vec<ValueId> {
        self.lookup(canon_phrase)
            .map(|fs| {
                fs.iter()
                    .filter(|f| f.type_id == t)
                    .map(|f| f.value)
                    .collect()
            })
            .unwrap_or_default()
    }
}
