//! What a build did: instances per source, names it could not map, lines it skipped.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct BuildReport {
    pub seed: u64,
    /// Instances written per source.
    pub instances: BTreeMap<String, usize>,
    /// source -> kind ("object type", "receptacle", "material", "room") -> name -> count.
    pub unmapped: BTreeMap<String, BTreeMap<String, BTreeMap<String, usize>>>,
    /// Object names that are no schema class, per source, with how many of their
    /// records also had a room or location (the candidates for an open vocabulary,
    /// `clarifind corpus vocabulary`): source -> name -> [records, placed records].
    #[serde(default)]
    pub unmapped_objects: BTreeMap<String, BTreeMap<String, [usize; 2]>>,
    /// Problems that skipped a line, a record or a whole source, with file and line.
    pub skipped: Vec<String>,
    /// Sources that were not found and so not used.
    pub missing: Vec<String>,
}

impl BuildReport {
    pub fn unmapped(&mut self, source: &str, kind: &str, name: &str) {
        *self
            .unmapped
            .entry(source.into())
            .or_default()
            .entry(kind.into())
            .or_default()
            .entry(name.into())
            .or_default() += 1;
    }

    /// An object name that is no schema class; `placed` when its record had a room or
    /// location besides.
    pub fn unmapped_object(&mut self, source: &str, name: &str, placed: bool) {
        self.unmapped(source, "object", name);
        let c = self
            .unmapped_objects
            .entry(source.into())
            .or_default()
            .entry(name.into())
            .or_default();
        c[0] += 1;
        if placed {
            c[1] += 1;
        }
    }

    pub fn skip(&mut self, message: String) {
        self.skipped.push(message);
    }
}
