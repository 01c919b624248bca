//! Feature types and values (the paper's Table "objectFeatures"), loaded from data.
//!
//! Types and values are addressed by dense indices (`TypeId`, `ValueId`) so the engine and
//! the knowledge models can work with plain vectors; names appear only at the edges.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// The schema the project ships: the paper's feature types, as data.
pub const DEFAULT_SCHEMA_TOML: &str = include_str!("../../../data/schema.toml");

/// Index of a feature type within a [`Schema`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct TypeId(pub usize);

/// Index of a value within its feature type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ValueId(pub usize);

/// One (type, value) pair: the unit of evidence and of corpus instances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Feature {
    pub type_id: TypeId,
    pub value: ValueId,
}

impl Feature {
    pub fn new(type_id: TypeId, value: ValueId) -> Self {
        Self { type_id, value }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Value {
    pub name: String,
    #[serde(default)]
    pub synonyms: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FeatureType {
    pub name: String,
    /// The open-ended question the robot asks for this type.
    pub question: String,
    /// Room and location are predicted, never asked.
    pub queryable: bool,
    /// Whether one object may hold several values (colours, reference objects).
    #[serde(default)]
    pub multi_valued: bool,
    pub values: Vec<Value>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
struct SchemaFile {
    name: String,
    types: Vec<FeatureType>,
}

#[derive(Debug, thiserror::Error)]
pub enum SchemaError {
    #[error("cannot read schema file {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("schema is not valid TOML: {0}")]
    Toml(#[from] toml::de::Error),
    #[error("schema is invalid: {0}")]
    Invalid(String),
}

/// The feature types and their values. Must contain the two target types `room` and
/// `location`, both non-queryable.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    name: String,
    types: Vec<FeatureType>,
    type_index: HashMap<String, TypeId>,
    value_index: Vec<HashMap<String, ValueId>>,
    room: TypeId,
    location: TypeId,
}

pub const ROOM: &str = "room";
pub const LOCATION: &str = "location";

impl Schema {
    /// The schema shipped with the project (`data/schema.toml`).
    pub fn default_schema() -> Self {
        // The shipped file is validated by the test suite; a failure here is a build defect.
        Self::from_toml(DEFAULT_SCHEMA_TOML).expect("shipped data/schema.toml is valid")
    }

    pub fn load(path: &Path) -> Result<Self, SchemaError> {
        let text = std::fs::read_to_string(path).map_err(|source| SchemaError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text)
    }

    pub fn from_toml(text: &str) -> Result<Self, SchemaError> {
        let file: SchemaFile = toml::from_str(text)?;
        Self::new(file.name, file.types)
    }

    pub fn new(name: String, types: Vec<FeatureType>) -> Result<Self, SchemaError> {
        let mut type_index = HashMap::new();
        let mut value_index = Vec::new();
        for (i, t) in types.iter().enumerate() {
            if t.values.is_empty() {
                return Err(SchemaError::Invalid(format!(
                    "type '{}' has no values",
                    t.name
                )));
            }
            if type_index.insert(t.name.clone(), TypeId(i)).is_some() {
                return Err(SchemaError::Invalid(format!(
                    "type '{}' listed twice",
                    t.name
                )));
            }
            let mut values = HashMap::new();
            for (j, v) in t.values.iter().enumerate() {
                if values.insert(v.name.clone(), ValueId(j)).is_some() {
                    return Err(SchemaError::Invalid(format!(
                        "value '{}' listed twice in type '{}'",
                        v.name, t.name
                    )));
                }
            }
            value_index.push(values);
        }
        let target = |name: &str| -> Result<TypeId, SchemaError> {
            let id = *type_index
                .get(name)
                .ok_or_else(|| SchemaError::Invalid(format!("schema lacks the '{name}' type")))?;
            if types[id.0].queryable {
                return Err(SchemaError::Invalid(format!(
                    "'{name}' is predicted and must not be queryable"
                )));
            }
            Ok(id)
        };
        let room = target(ROOM)?;
        let location = target(LOCATION)?;
        Ok(Self {
            name,
            types,
            type_index,
            value_index,
            room,
            location,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn types(&self) -> &[FeatureType] {
        &self.types
    }
    pub fn type_ids(&self) -> impl Iterator<Item = TypeId> {
        (0..self.types.len()).map(TypeId)
    }
    pub fn feature_type(&self, t: TypeId) -> &FeatureType {
        &self.types[t.0]
    }
    pub fn type_name(&self, t: TypeId) -> &str {
        &self.types[t.0].name
    }
    pub fn value_name(&self, f: Feature) -> &str {
        &self.types[f.type_id.0].values[f.value.0].name
    }
    pub fn num_values(&self, t: TypeId) -> usize {
        self.types[t.0].values.len()
    }
    pub fn type_id(&self, name: &str) -> Option<TypeId> {
        self.type_index.get(name).copied()
    }
    pub fn value_id(&self, t: TypeId, name: &str) -> Option<ValueId> {
        self.value_index.get(t.0)?.get(name).copied()
    }
    /// Looks a feature up by type and value names.
    pub fn feature(&self, type_name: &str, value_name: &str) -> Option<Feature> {
        let t = self.type_id(type_name)?;
        Some(Feature::new(t, self.value_id(t, value_name)?))
    }
    pub fn room(&self) -> TypeId {
        self.room
    }
    pub fn location(&self) -> TypeId {
        self.location
    }
    pub fn is_target(&self, t: TypeId) -> bool {
        t == self.room || t == self.location
    }
    /// Total number of values over all types; models that embed every value use it.
    pub fn total_values(&self) -> usize {
        self.types.iter().map(|t| t.values.len()).sum()
    }
    /// Offset of each type's first value in a flat enumeration of all values.
    pub fn value_offsets(&self) -> Vec<usize> {
        let mut offsets = Vec::with_capacity(self.types.len());
        let mut acc = 0;
        for t in &self.types {
            offsets.push(acc);
            acc += t.values.len();
        }
        offsets
    }
    /// Serialises back to TOML (models embed their schema so loading can check it).
    pub fn to_toml(&self) -> String {
        let file = SchemaFile {
            name: self.name.clone(),
            types: self.types.clone(),
        };
        toml::to_string(&file).unwrap_or_default()
    }
    /// A short, stable description of types and values, used to check that a model and
    /// a schema agree. Synonyms and wording do not matter to a model, so they are left out.
    pub fn signature(&self) -> String {
        let mut s = String::new();
        for t in &self.types {
            s.push_str(&t.name);
            s.push('=');
            let names: Vec<&str> = t.values.iter().map(|v| v.name.as_str()).collect();
            s.push_str(&names.join(","));
            s.push(';');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_schema_has_the_papers_sizes() {
        let s = Schema::default_schema();
        let count = |n: &str| s.num_values(s.type_id(n).unwrap());
        assert_eq!(count("class"), 49);
        assert_eq!(count("room"), 7);
        assert_eq!(count("location"), 8);
        assert_eq!(count("colour"), 15);
        assert_eq!(count("material"), 7);
        assert_eq!(count("reference object"), 20);
        assert_eq!(count("fullness"), 3);
        assert_eq!(count("cleanliness"), 2);
        assert!(!s.feature_type(s.room()).queryable);
        assert!(!s.feature_type(s.location()).queryable);
    }

    #[test]
    fn schema_round_trips_through_toml() {
        let s = Schema::default_schema();
        let again = Schema::from_toml(&s.to_toml()).unwrap();
        assert_eq!(s, again);
    }

    #[test]
    fn queryable_room_is_rejected() {
        let text = DEFAULT_SCHEMA_TOML.replacen(
            "name = \"room\"\nquestion = \"Which room is it in?\"\nqueryable = false",
            "name = \"room\"\nquestion = \"Which room is it in?\"\nqueryable = true",
            1,
        );
        assert!(matches!(
            Schema::from_toml(&text),
            Err(SchemaError::Invalid(_))
        ));
    }

    #[test]
    fn malformed_toml_is_an_error_not_a_panic() {
        assert!(matches!(
            Schema::from_toml("types = [[["),
            Err(SchemaError::Toml(_))
        ));
    }
}
