//! Word vectors (GloVe 6B 50-d, fetched by `scripts/fetch-glove.sh`): the last back-off for
//! an object word that no source and no WordNet entry names ("the ipad", "the vaseline";
//! GloVe's text is older than "airpods" or "chromecast", which stay unread). The word is
//! read as the class whose name lies nearest in the vector space (cosine similarity of the
//! word's vector and the mean vector of the class name's words), when that similarity
//! reaches [`MIN_SIMILARITY`]; the output says so.

use clarifind_core::{Schema, TypeId, ValueId};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// GloVe's rows are in order of corpus frequency; the vectors of rarer words than this are
/// too noisy to place a word by ("thingamajig", rank 369,016, lies 0.71 from mousepad,
/// and 0.50 from its nearest class), so such words are left unread. Brand names a
/// household robot hears are more frequent (ipad 22,596; clorox 66,653; vaseline 89,979),
/// and so are the household words WordNet lacks that the probe lists name (earbuds
/// 129,578, 0.80 from headphones; sanitizer 109,467, 0.76 from the dispenser). Until the
/// 2026-12-20 evening build the limit was 100,000, which left those two unread.
pub const MAX_RANK: usize = 150_000;

/// Below this cosine similarity a word is left unread rather than guessed. In GloVe's
/// 50-d space brand names sit 0.75 to 0.85 from their kind ("ipad" -> tablet 0.78,
/// "vaseline" -> lotion 0.83, "clorox" -> detergent 0.73) while loose associations reach
/// 0.6 ("spork" -> arepa, "roomba" -> toaster 0.63); 0.7 keeps the first and refuses
/// most of the second. Set on such probe words, never on evaluation expressions.
pub const MIN_SIMILARITY: f32 = 0.7;

/// A word among GloVe's this many most frequent is a word in its own right, not a typo of
/// a schema word: "paint" (rank 5,310) is not "pant(s)" one letter off. Misspellings do
/// reach GloVe's vocabulary, but lower ("teh" 19,882), so they are still corrected, unless
/// the word they would be corrected to is rarer still ([`WordVectors::is_own_word`]).
pub const COMMON_WORD_RANK: usize = 10_000;

#[derive(Debug, thiserror::Error)]
pub enum VectorError {
    #[error("cannot read word vectors {path}: {message}")]
    Read { path: String, message: String },
}

/// Unit-length vectors of every class name that has one, for nearest-class look-ups.
#[derive(Debug, Clone)]
pub struct WordVectors {
    index: HashMap<String, usize>,
    dim: usize,
    data: Vec<f32>,
}

/// Where `scripts/fetch-glove.sh` puts the vectors: `$CLARIFIND_GLOVE`, `models/glove`,
/// or the checkout's `models/glove`.
pub fn default_dir() -> Option<PathBuf> {
    let mut c = Vec::new();
    if let Ok(p) = std::env::var("CLARIFIND_GLOVE") {
        c.push(PathBuf::from(p));
    }
    c.push(PathBuf::from("models/glove"));
    c.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/glove"));
    c.into_iter()
        .find(|d| d.join("vectors.npy").exists() && d.join("words.txt").exists())
}

impl WordVectors {
    /// Reads `vectors.npy` (rows of float32) and `words.txt` (one word a line, row order).
    pub fn load(dir: &Path) -> Result<Self, VectorError> {
        let err = |p: &Path, m: String| VectorError::Read {
            path: p.display().to_string(),
            message: m,
        };
        let wpath = dir.join("words.txt");
        let words = std::fs::read_to_string(&wpath).map_err(|e| err(&wpath, e.to_string()))?;
        let vpath = dir.join("vectors.npy");
        let file = std::fs::File::open(&vpath).map_err(|e| err(&vpath, e.to_string()))?;
        let npy = npyz::NpyFile::new(std::io::BufReader::new(file))
            .map_err(|e| err(&vpath, e.to_string()))?;
        let shape = npy.shape().to_vec();
        let [rows, dim] = shape[..] else {
            return Err(err(
                &vpath,
                format!("expected a 2-d array, got shape {shape:?}"),
            ));
        };
        let fortran = npy.order() == npyz::Order::Fortran;
        let raw: Vec<f32> = npy.into_vec().map_err(|e| err(&vpath, e.to_string()))?;
        // The package writes column-major (fortran_order): transpose to one row a word.
        let data = if fortran && raw.len() as u64 == rows * dim {
            let (r, d) = (rows as usize, dim as usize);
            let mut t = vec![0f32; raw.len()];
            for j in 0..d {
                for i in 0..r {
                    t[i * d + j] = raw[j * r + i];
                }
            }
            t
        } else {
            raw
        };
        let lines: Vec<&str> = words.lines().collect();
        if lines.len() as u64 != rows || data.len() as u64 != rows * dim {
            return Err(err(
                dir,
                format!("{} words for {rows} vectors of {dim}", lines.len()),
            ));
        }
        let mut index = HashMap::with_capacity(lines.len());
        for (i, w) in lines.iter().enumerate() {
            index.entry(w.to_string()).or_insert(i);
        }
        Ok(Self {
            index,
            dim: dim as usize,
            data,
        })
    }

    pub fn from_parts(words: Vec<String>, dim: usize, data: Vec<f32>) -> Self {
        let index = words.into_iter().enumerate().map(|(i, w)| (w, i)).collect();
        Self { index, dim, data }
    }

    /// Whether `word` is among the [`COMMON_WORD_RANK`] most frequent words.
    pub fn is_common(&self, word: &str) -> bool {
        self.index
            .get(&word.to_lowercase())
            .is_some_and(|&i| i < COMMON_WORD_RANK)
    }

    /// Whether `word` is a word in its own right rather than a misspelling of
    /// `correction`: it is common ([`COMMON_WORD_RANK`]), or more frequent than the word it
    /// would be corrected to. A misspelling is rarer than the word misspelt (the prior of a
    /// noisy-channel speller), so a word the corpus uses more often than its correction
    /// is not one: "humidifier" (rank 138,055) is no "dehumidifier" (175,961) misspelt,
    /// while "spoom", absent, is a spoon.
    pub fn is_own_word(&self, word: &str, correction: &str) -> bool {
        let rank = |w: &str| self.index.get(&w.to_lowercase()).copied();
        match (rank(word), rank(correction)) {
            (None, _) => false,
            (Some(w), Some(c)) => w < COMMON_WORD_RANK || w < c,
            (Some(_), None) => true,
        }
    }

    /// The unit vector of a phrase: the mean of its known words' vectors (words rarer
    /// than the [`MAX_RANK`] most frequent count as unknown).
    pub fn phrase(&self, phrase: &str) -> Option<Vec<f32>> {
        self.phrase_within(phrase, MAX_RANK)
    }

    /// [`WordVectors::phrase`] with words rarer than the `max_rank` most frequent counting
    /// as unknown.
    pub fn phrase_within(&self, phrase: &str, max_rank: usize) -> Option<Vec<f32>> {
        let mut acc = vec![0f32; self.dim];
        let mut n = 0;
        for w in phrase.split_whitespace() {
            if let Some(&i) = self.index.get(&w.to_lowercase()).filter(|&&i| i < max_rank) {
                for (a, x) in acc
                    .iter_mut()
                    .zip(&self.data[i * self.dim..(i + 1) * self.dim])
                {
                    *a += x;
                }
                n += 1;
            }
        }
        let norm = acc.iter().map(|x| x * x).sum::<f32>().sqrt();
        (n > 0 && norm > 0.0).then(|| acc.iter().map(|x| x / norm).collect())
    }
}

/// The class names of one type as unit vectors, for [`NearestClass::nearest`].
#[derive(Debug, Clone)]
pub struct NearestClass {
    vectors: WordVectors,
    type_id: TypeId,
    names: Vec<(ValueId, Vec<f32>)>,
}

impl NearestClass {
    /// [`MAX_RANK`] keeps rare words from being guessed at; a class name is no guess (the
    /// schema vouches for it), so its vector is kept whatever its rank: "humidifier" (rank
    /// 138,055) lies 0.80 from the dehumidifier (rank 175,961), which under the limit had
    /// no vector, so the humidifier was left unread.
    pub fn new(vectors: WordVectors, schema: &Schema, type_id: TypeId) -> Self {
        let names = schema
            .feature_type(type_id)
            .values
            .iter()
            .enumerate()
            .filter_map(|(j, v)| {
                vectors
                    .phrase_within(&v.name, usize::MAX)
                    .map(|x| (ValueId(j), x))
            })
            .collect();
        Self {
            vectors,
            type_id,
            names,
        }
    }

    pub fn type_id(&self) -> TypeId {
        self.type_id
    }

    /// Whether `word` is a common word of the vectors' corpus (see [`COMMON_WORD_RANK`]):
    /// then it is never looked up as a typo.
    pub fn is_common_word(&self, word: &str) -> bool {
        self.vectors.is_common(word)
    }

    /// Whether `word` is a word of its own, not a misspelling of `correction` (see
    /// [`WordVectors::is_own_word`]).
    pub fn is_own_word(&self, word: &str, correction: &str) -> bool {
        self.vectors.is_own_word(word, correction)
    }

    /// Whether `word` has a vector (it is among the [`MAX_RANK`] most frequent).
    pub fn has_vector(&self, word: &str) -> bool {
        self.vectors.phrase(word).is_some()
    }

    /// The nearest value to `word` and its cosine similarity, when at least
    /// [`MIN_SIMILARITY`]. Ties go to the earlier value.
    pub fn nearest(&self, word: &str) -> Option<(ValueId, f32)> {
        self.best(word, |_| true).filter(|b| b.1 >= MIN_SIMILARITY)
    }

    /// Of `candidates`, the value nearest to `word` (no floor: WordNet already vouches for
    /// each); none when the word has no vector. Ties go to the earlier value.
    pub fn nearest_among(&self, word: &str, candidates: &[ValueId]) -> Option<ValueId> {
        self.best(word, |v| candidates.contains(&v)).map(|b| b.0)
    }

    /// The value among those `keep` admits with the largest cosine to `word`, and the
    /// cosine; ties go to the earlier value.
    fn best(&self, word: &str, keep: impl Fn(ValueId) -> bool) -> Option<(ValueId, f32)> {
        let q = self.vectors.phrase(word)?;
        let mut best: Option<(ValueId, f32)> = None;
        for (v, x) in self.names.iter().filter(|(v, _)| keep(*v)) {
            let c: f32 = q.iter().zip(x).map(|(a, b)| a * b).sum();
            if best.is_none_or(|b| c > b.1) {
                best = Some((*v, c));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_by_cosine_with_a_floor() {
        let schema = Schema::paper();
        let class = schema.type_id("class").unwrap();
        // A 2-d toy space: "cup" and "mug-ish" point one way, "bed" the other.
        let words = vec!["cup".into(), "bed".into(), "beaker".into(), "zzz".into()];
        let data = vec![1.0, 0.0, 0.0, 1.0, 0.9, 0.1, 0.7, 0.7];
        let v = WordVectors::from_parts(words, 2, data);
        let n = NearestClass::new(v, &schema, class);
        let (val, c) = n.nearest("beaker").unwrap();
        assert_eq!(
            schema.value_name(clarifind_core::Feature::new(class, val)),
            "cup"
        );
        assert!((c - 0.9 / (0.82f32).sqrt()).abs() < 1e-6);
        // cos 45° = 0.707 to both: just above the floor, the earlier value (cup) wins.
        assert_eq!(n.nearest("zzz").map(|x| x.0), Some(val));
        assert!(n.nearest("unknownword").is_none());
    }

    /// A word rarer than [`MAX_RANK`] is not guessed at, but a class name that rare is
    /// still a place to land: "beaker" (common) is read as the cup even when "cup" comes
    /// after the first MAX_RANK words, and the rare word itself is not read.
    #[test]
    fn a_rare_class_name_keeps_its_vector_and_a_rare_word_is_not_guessed() {
        let schema = Schema::paper();
        let class = schema.type_id("class").unwrap();
        let mut words: Vec<String> = vec!["beaker".into()];
        words.extend((1..MAX_RANK).map(|i| format!("filler{i}")));
        words.push("cup".into());
        words.push("beakerish".into());
        let mut data = vec![0.9, 0.1];
        data.extend(std::iter::repeat_n([0.0, 1.0], MAX_RANK - 1).flatten());
        data.extend([1.0, 0.0, 0.9, 0.1]);
        let n = NearestClass::new(WordVectors::from_parts(words, 2, data), &schema, class);
        let (val, _) = n.nearest("beaker").unwrap();
        assert_eq!(
            schema.value_name(clarifind_core::Feature::new(class, val)),
            "cup"
        );
        assert!(n.nearest("beakerish").is_none());
    }
}
