//! Role-value instances: the training-corpus format every knowledge model reads.
//!
//! One JSON object per line:
//! `{"features": [["class", "fork"], ["room", "kitchen"]], "weight": 1.0,
//!   "source": "ai2thor", "source_id": "kitchens/3/Fork|...", "split": "train"}`.
//! Names, not indices, are stored so a corpus stays readable and survives schema edits;
//! they are resolved against a schema when loaded.

use crate::schema::{Feature, Schema};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    Train,
    Validation,
    Test,
}

impl Split {
    pub const ALL: [Split; 3] = [Split::Train, Split::Validation, Split::Test];
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
            Split::Test => "test",
        }
    }
}

/// The corpus's derived sources: instances computed from other instances at build time,
/// each with the id `<source of the original>/<id of the original>`, except `kin` and
/// `neighbour`, whose instances mix every source's (ids `wordnet/<kind>/<class>/<room>`
/// and `vectors/<class>/<room>`).
pub const NEAR_SOURCE: &str = "near";
pub const HOP_SOURCE: &str = "hop";
pub const KIN_SOURCE: &str = "kin";
pub const NEIGHBOUR_SOURCE: &str = "neighbour";
pub const DERIVED_SOURCES: [&str; 4] = [NEAR_SOURCE, HOP_SOURCE, KIN_SOURCE, NEIGHBOUR_SOURCE];

/// Whether instances of `source` mix the knowledge of every observed source (a class's
/// kin's or neighbours' rooms), so that leaving any source out leaves them out too.
pub fn mixes_every_source(source: &str) -> bool {
    source == KIN_SOURCE || source == NEIGHBOUR_SOURCE
}

/// The source an instance's knowledge comes from: its own, or for a derived instance the
/// source of the instance it was derived from (for `kin`, "wordnet", for `neighbour`,
/// "vectors": they draw on every source at once).
pub fn original_source<'a>(source: &'a str, source_id: &'a str) -> &'a str {
    if DERIVED_SOURCES.contains(&source) {
        source_id.split('/').next().unwrap_or(source)
    } else {
        source
    }
}

/// One instance as written in a corpus file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstanceRecord {
    pub features: Vec<(String, String)>,
    #[serde(default = "one")]
    pub weight: f64,
    #[serde(default)]
    pub source: String,
    #[serde(default)]
    pub source_id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<Split>,
}

fn one() -> f64 {
    1.0
}

/// An instance resolved against a schema.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    pub features: Vec<Feature>,
    pub weight: f64,
    pub source: String,
    pub source_id: String,
    pub split: Option<Split>,
}

#[derive(Debug, thiserror::Error)]
pub enum CorpusError {
    #[error("cannot read corpus {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: not a corpus instance: {message}")]
    Malformed {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}:{line}: unknown {what} '{name}'")]
    Unknown {
        path: String,
        line: usize,
        what: &'static str,
        name: String,
    },
    #[error("{path}:{line}: weight must be finite and positive, got {weight}")]
    BadWeight {
        path: String,
        line: usize,
        weight: f64,
    },
}

impl InstanceRecord {
    pub fn new(
        features: Vec<(String, String)>,
        weight: f64,
        source: &str,
        source_id: impl Into<String>,
    ) -> Self {
        Self {
            features,
            weight,
            source: source.to_string(),
            source_id: source_id.into(),
            split: None,
        }
    }

    pub fn resolve(
        &self,
        schema: &Schema,
        path: &str,
        line: usize,
    ) -> Result<Instance, CorpusError> {
        if !(self.weight.is_finite() && self.weight > 0.0) {
            return Err(CorpusError::BadWeight {
                path: path.to_string(),
                line,
                weight: self.weight,
            });
        }
        let mut features = Vec::with_capacity(self.features.len());
        for (t, v) in &self.features {
            let tid = schema.type_id(t).ok_or_else(|| CorpusError::Unknown {
                path: path.to_string(),
                line,
                what: "feature type",
                name: t.clone(),
            })?;
            let vid = schema
                .value_id(tid, v)
                .ok_or_else(|| CorpusError::Unknown {
                    path: path.to_string(),
                    line,
                    what: "value",
                    name: format!("{t}={v}"),
                })?;
            let f = Feature::new(tid, vid);
            if !features.contains(&f) {
                features.push(f);
            }
        }
        Ok(Instance {
            features,
            weight: self.weight,
            source: self.source.clone(),
            source_id: self.source_id.clone(),
            split: self.split,
        })
    }
}

/// Reads a JSONL corpus file as written, with the line number of each record. Blank
/// lines are skipped; any other bad line is an error naming the file and line.
pub fn read_records(path: &Path) -> Result<Vec<(usize, InstanceRecord)>, CorpusError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| CorpusError::Io {
        path: name.clone(),
        source,
    })?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|source| CorpusError::Io {
            path: name.clone(),
            source,
        })?;
        if line.trim().is_empty() {
            continue;
        }
        let record: InstanceRecord =
            serde_json::from_str(&line).map_err(|e| CorpusError::Malformed {
                path: name.clone(),
                line: i + 1,
                message: e.to_string(),
            })?;
        out.push((i + 1, record));
    }
    Ok(out)
}

/// Reads a JSONL corpus file and resolves every instance against `schema`.
pub fn read_instances(path: &Path, schema: &Schema) -> Result<Vec<Instance>, CorpusError> {
    let name = path.display().to_string();
    read_records(path)?
        .into_iter()
        .map(|(line, r)| r.resolve(schema, &name, line))
        .collect()
}

pub fn write_records<W: Write>(out: &mut W, records: &[InstanceRecord]) -> std::io::Result<()> {
    for r in records {
        serde_json::to_writer(&mut *out, r)?;
        out.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_value_names_file_and_line() {
        let dir = std::env::temp_dir().join(format!("clarifind-corpus-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.jsonl");
        std::fs::write(
            &p,
            "{\"features\":[[\"class\",\"fork\"],[\"room\",\"kitchen\"]]}\n\n{\"features\":[[\"class\",\"spork\"]]}\n",
        )
        .unwrap();
        let err = read_instances(&p, &Schema::default_schema()).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(":3:") && msg.contains("class=spork"), "{msg}");
        std::fs::write(&p, "{not json}\n").unwrap();
        let err = read_instances(&p, &Schema::default_schema()).unwrap_err();
        assert!(matches!(err, CorpusError::Malformed { line: 1, .. }));
    }
}
