//! Vocabulary mappings from a source's names onto schema values, kept as data files
//! (`data/mappings/<source>.toml`).

use clarifind_core::Schema;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum MappingError {
    #[error("cannot read mapping {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("mapping {path} is not valid TOML: {source}")]
    Toml {
        path: String,
        #[source]
        source: toml::de::Error,
    },
    #[error("mapping {path}: [{table}] {name} -> '{value}': no such {type_name} in the schema")]
    UnknownValue {
        path: String,
        table: String,
        name: String,
        value: String,
        type_name: String,
    },
    #[error("mapping {path}: {message}")]
    Invalid { path: String, message: String },
}

/// Which schema type each table of a mapping file maps onto.
const TABLE_TYPES: &[(&str, &str)] = &[
    ("classes", "class"),
    ("rooms", "room"),
    ("locations", "location"),
    ("references", "reference object"),
    ("materials", "material"),
    ("colours", "colour"),
    ("room_cues", "room"),
];

/// The shipped mapping files, so a build works from any working directory.
pub fn shipped(source: &str) -> Option<&'static str> {
    Some(match source {
        "ai2thor" => include_str!("../../../data/mappings/ai2thor.toml"),
        "housekeep" => include_str!("../../../data/mappings/housekeep.toml"),
        "vicomte" => include_str!("../../../data/mappings/vicomte.toml"),
        "tidybot" => include_str!("../../../data/mappings/tidybot.toml"),
        "visual_genome" => include_str!("../../../data/mappings/visual_genome.toml"),
        "behavior" => include_str!("../../../data/mappings/behavior.toml"),
        "behavior_scenes" => include_str!("../../../data/mappings/behavior_scenes.toml"),
        "conceptnet" => include_str!("../../../data/mappings/conceptnet.toml"),
        "coco" => include_str!("../../../data/mappings/coco.toml"),
        "near" => include_str!("../../../data/mappings/near.toml"),
        "hop" => include_str!("../../../data/mappings/hop.toml"),
        "kin" => include_str!("../../../data/mappings/kin.toml"),
        "neighbour" => include_str!("../../../data/mappings/neighbour.toml"),
        "vocabulary" => include_str!("../../../data/mappings/vocabulary.toml"),
        _ => return None,
    })
}

/// The text of `<dir>/<file>` when `dir` is given, else `shipped` (the file as compiled
/// in), with the path to name in errors.
pub fn data_file(
    dir: Option<&Path>,
    file: &str,
    shipped: &'static str,
) -> Result<(std::borrow::Cow<'static, str>, String), MappingError> {
    match dir {
        Some(d) => {
            let path = d.join(file);
            let text = std::fs::read_to_string(&path).map_err(|source| MappingError::Io {
                path: path.display().to_string(),
                source,
            })?;
            Ok((text.into(), path.display().to_string()))
        }
        None => Ok((shipped.into(), format!("data/mappings/{file}"))),
    }
}

#[derive(Debug, Clone, Default)]
pub struct Mapping {
    pub path: String,
    tables: HashMap<String, BTreeMap<String, String>>,
    numbers: HashMap<String, f64>,
}

impl Mapping {
    /// Loads `<dir>/<source>.toml` when `dir` is given, else the shipped file.
    pub fn load(dir: Option<&Path>, source: &str, schema: &Schema) -> Result<Self, MappingError> {
        match dir {
            Some(d) => {
                let path: PathBuf = d.join(format!("{source}.toml"));
                let text = std::fs::read_to_string(&path).map_err(|e| MappingError::Io {
                    path: path.display().to_string(),
                    source: e,
                })?;
                Self::parse(&text, &path.display().to_string(), schema)
            }
            None => {
                let text = shipped(source).ok_or_else(|| MappingError::Invalid {
                    path: source.into(),
                    message: "no shipped mapping for this source".into(),
                })?;
                Self::parse(text, &format!("data/mappings/{source}.toml"), schema)
            }
        }
    }

    pub fn parse(text: &str, path: &str, schema: &Schema) -> Result<Self, MappingError> {
        let value: toml::Table = toml::from_str(text).map_err(|source| MappingError::Toml {
            path: path.into(),
            source,
        })?;
        let mut m = Mapping {
            path: path.into(),
            ..Default::default()
        };
        for (table, body) in value {
            let toml::Value::Table(body) = body else {
                return Err(MappingError::Invalid {
                    path: path.into(),
                    message: format!("'{table}' must be a table"),
                });
            };
            if table == "weights" {
                for (k, v) in body {
                    let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
                    let Some(x) = x else {
                        return Err(MappingError::Invalid {
                            path: path.into(),
                            message: format!("weights.{k} must be a number"),
                        });
                    };
                    m.numbers.insert(k, x);
                }
                continue;
            }
            let type_name = TABLE_TYPES
                .iter()
                .find(|(t, _)| *t == table)
                .map(|(_, n)| *n);
            let mut entries = BTreeMap::new();
            for (k, v) in body {
                let Some(v) = v.as_str() else {
                    return Err(MappingError::Invalid {
                        path: path.into(),
                        message: format!("[{table}] {k} must map to a string"),
                    });
                };
                if let Some(tn) = type_name {
                    let ok = schema
                        .type_id(tn)
                        .and_then(|t| schema.value_id(t, v))
                        .is_some();
                    if !ok {
                        return Err(MappingError::UnknownValue {
                            path: path.into(),
                            table: table.clone(),
                            name: k,
                            value: v.into(),
                            type_name: tn.into(),
                        });
                    }
                }
                entries.insert(k, v.to_string());
            }
            m.tables.insert(table, entries);
        }
        Ok(m)
    }

    pub fn get(&self, table: &str, name: &str) -> Option<&str> {
        self.tables.get(table)?.get(name).map(String::as_str)
    }

    /// The names listed in `table`, in name order (empty when the table is absent).
    pub fn keys<'a>(&'a self, table: &str) -> impl Iterator<Item = &'a str> + 'a {
        self.tables
            .get(table)
            .into_iter()
            .flat_map(|t| t.keys().map(String::as_str))
    }

    pub fn number(&self, key: &str, default: f64) -> f64 {
        self.numbers.get(key).copied().unwrap_or(default)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_mappings_are_valid() {
        let s = Schema::default_schema();
        for src in [
            "ai2thor",
            "housekeep",
            "vicomte",
            "tidybot",
            "visual_genome",
            "behavior",
            "behavior_scenes",
            "conceptnet",
            "coco",
            "near",
            "hop",
            "kin",
            "neighbour",
            "vocabulary",
        ] {
            Mapping::load(None, src, &s).unwrap();
        }
    }

    #[test]
    fn a_value_outside_the_schema_is_an_error() {
        let s = Schema::default_schema();
        let err = Mapping::parse("[classes]\nSpork = \"spork\"\n", "x.toml", &s).unwrap_err();
        assert!(err.to_string().contains("Spork -> 'spork'"), "{err}");
    }
}
