//! Co-Occur knowledge model (the paper's section "Knowledge Embedding Models", (ii)).
//!
//! A frequency table of how often every feature value occurs with every other value in
//! the same corpus instance (weighted). Rooms and locations are just values, so the same
//! table predicts any type, which the `model` answer prior needs.
//!
//! Inference, for a query type Q with values r and evidence features f_1..f_n (those of
//! type Q itself left out):
//!
//! * `mean` (default, the paper's "normalising the stored frequencies of the given
//!   features"): P(r | E) ∝ (1/n') Σ_i (N(f_i, r) + α) / (N(f_i, Q) + α|Q|), the average of
//!   the smoothed per-feature conditionals, over the n' features seen in the corpus with
//!   some value of Q. Features never seen with Q carry no information and are skipped.
//! * `product` (naive Bayes, not in the paper): P(r | E) ∝ P(r) Π_i P(f_i | r), with
//!   P(f_i | r) = (N(f_i, r) + α) / (N(r) + α|T(f_i)|).
//! * `product` with `shrinkage` m (the m-estimate): P(f_i | r) is counted among the
//!   instances of r that state some value of f_i's type T, and shrunk toward f_i's
//!   frequency over all of Q's values with m pseudo-instances:
//!   P(f_i | r) = (N(f_i, r) + m p(f_i)) / (N(T, r) + m), p(f_i) = (N(f_i, Q) + α) /
//!   (N(T, Q) + α|T|). Why: the corpus merges sources that state different types. Only one
//!   small source states colours together with rooms, only it and AI2-THOR (four room
//!   types) materials; with N(r) as the denominator "plastic" counts as evidence against
//!   every room those sources lack (a garage, an office). With the m-estimate, a room
//!   whose instances never state the type is neutral about that type's values, and a room
//!   with few such instances is nearly so.
//!
//! With no usable feature both fall back to the smoothed marginal P(r). α is additive
//! (Laplace) smoothing, 1.0 by default in units of instance weight.

use clarifind_core::corpus::Instance;
use clarifind_core::{Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

pub const FORMAT: &str = "clarifind-cooccur";
/// Version 2 stores the pair counts sparsely (version 1's dense table is still read);
/// version 3 may carry the m-estimate (`shrinkage`), which a reader of version 2 would
/// ignore and so predict otherwise than the file's trainer measured.
pub const VERSION: u32 = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    #[default]
    Mean,
    Product,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CooccurConfig {
    pub combine: Combine,
    /// Additive smoothing α.
    pub smoothing: f64,
    /// Confidence threshold theta suggested for this model.
    pub threshold: f64,
    /// Product only: the m-estimate's pseudo-instances per query type name (see the module
    /// docs), e.g. `room = 3`. A query type not named here keeps the plain Laplace rule, as
    /// did every model file before it.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub shrinkage: BTreeMap<String, f64>,
}

impl Default for CooccurConfig {
    fn default() -> Self {
        Self {
            combine: Combine::Mean,
            smoothing: 1.0,
            threshold: 0.65,
            shrinkage: BTreeMap::new(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CooccurError {
    #[error("cannot read model file {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("model file {path} is not a valid co-occurrence model: {message}")]
    Corrupt { path: String, message: String },
    #[error("smoothing must be finite and non-negative, got {0}")]
    BadSmoothing(f64),
    #[error("shrinkage for '{query}' must be finite and positive, got {value}")]
    BadShrinkage { query: String, value: f64 },
    #[error("shrinkage names '{0}', which is not a type of the schema")]
    UnknownShrinkageType(String),
}

fn check_config(config: &CooccurConfig, schema: &Schema) -> Result<(), CooccurError> {
    if !(config.smoothing.is_finite() && config.smoothing >= 0.0) {
        return Err(CooccurError::BadSmoothing(config.smoothing));
    }
    for (query, &value) in &config.shrinkage {
        if schema.type_id(query).is_none() {
            return Err(CooccurError::UnknownShrinkageType(query.clone()));
        }
        if !(value.is_finite() && value > 0.0) {
            return Err(CooccurError::BadShrinkage {
                query: query.clone(),
                value,
            });
        }
    }
    Ok(())
}

/// What gets written to disk.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ModelFile {
    format: String,
    version: u32,
    config: CooccurConfig,
    /// The schema, embedded so a model file is self-contained.
    schema_toml: String,
    schema_signature: String,
    /// Free-form provenance: corpus path, instance count, command.
    #[serde(default)]
    provenance: serde_json::Value,
    /// N(v): weighted count of instances holding each value (flat index).
    marginal: Vec<f64>,
    /// Version 1: N(a, b) as a dense row-major matrix over flat value indices.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pairs: Vec<f64>,
    /// Version 2: the non-zero N(a, b) with a < b (the table is symmetric). With an open
    /// class vocabulary the dense table has millions of cells, nearly all zero.
    #[serde(default)]
    pair_counts: Vec<(u32, u32, f64)>,
}

#[derive(Debug, Clone)]
pub struct CooccurModel {
    schema: Schema,
    config: CooccurConfig,
    offsets: Vec<usize>,
    n: usize,
    marginal: Vec<f64>,
    pairs: Vec<f64>,
    /// N(T, v) = Σ_{u ∈ T} N(u, v), row-major over (type, flat value): how much of v's
    /// weight states some value of type T. Derived from `pairs`, never stored.
    type_totals: Vec<f64>,
    provenance: serde_json::Value,
}

/// N(T, v) for every type T and flat value v (see `CooccurModel::type_totals`).
fn type_totals(schema: &Schema, offsets: &[usize], n: usize, pairs: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; schema.types().len() * n];
    for (t, &o) in offsets.iter().enumerate().take(schema.types().len()) {
        let k = schema.num_values(TypeId(t));
        for u in o..o + k {
            let row = &pairs[u * n..(u + 1) * n];
            for (v, &c) in row.iter().enumerate() {
                out[t * n + v] += c;
            }
        }
    }
    out
}

impl CooccurModel {
    /// Counts co-occurrences in `instances` (already resolved against `schema`).
    pub fn build(
        schema: Schema,
        instances: &[Instance],
        config: CooccurConfig,
    ) -> Result<Self, CooccurError> {
        check_config(&config, &schema)?;
        let offsets = schema.value_offsets();
        let n = schema.total_values();
        let mut marginal = vec![0.0; n];
        let mut pairs = vec![0.0; n * n];
        for inst in instances {
            let flat: Vec<usize> = inst
                .features
                .iter()
                .map(|f| offsets[f.type_id.0] + f.value.0)
                .collect();
            for &a in &flat {
                marginal[a] += inst.weight;
                for &b in &flat {
                    if a != b {
                        pairs[a * n + b] += inst.weight;
                    }
                }
            }
        }
        Ok(Self {
            type_totals: type_totals(&schema, &offsets, n, &pairs),
            schema,
            config,
            offsets,
            n,
            marginal,
            pairs,
            provenance: serde_json::Value::Null,
        })
    }

    pub fn with_provenance(mut self, provenance: serde_json::Value) -> Self {
        self.provenance = provenance;
        self
    }

    pub fn config(&self) -> &CooccurConfig {
        &self.config
    }

    pub fn set_config(&mut self, config: CooccurConfig) -> Result<(), CooccurError> {
        check_config(&config, &self.schema)?;
        self.config = config;
        Ok(())
    }

    pub fn provenance(&self) -> &serde_json::Value {
        &self.provenance
    }

    pub fn save(&self, path: &Path) -> Result<(), CooccurError> {
        let file = ModelFile {
            format: FORMAT.into(),
            version: VERSION,
            config: self.config.clone(),
            schema_toml: self.schema.to_toml(),
            schema_signature: self.schema.signature(),
            provenance: self.provenance.clone(),
            marginal: self.marginal.clone(),
            pairs: Vec::new(),
            pair_counts: self.sparse_pairs(),
        };
        let io = |source| CooccurError::Io {
            path: path.display().to_string(),
            source,
        };
        let text = serde_json::to_string(&file).map_err(|e| CooccurError::Corrupt {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        std::fs::write(path, text).map_err(io)
    }

    pub fn load(path: &Path) -> Result<Self, CooccurError> {
        let p = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| CooccurError::Io {
            path: p.clone(),
            source,
        })?;
        Self::from_bytes(&bytes, &p)
    }

    pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Self, CooccurError> {
        let corrupt = |message: String| CooccurError::Corrupt {
            path: path.to_string(),
            message,
        };
        let file: ModelFile = serde_json::from_slice(bytes).map_err(|e| corrupt(e.to_string()))?;
        if file.format != FORMAT {
            return Err(corrupt(format!(
                "format is '{}', expected '{FORMAT}'",
                file.format
            )));
        }
        if !(1..=VERSION).contains(&file.version) {
            return Err(corrupt(format!(
                "version {} is not supported (expected {VERSION})",
                file.version
            )));
        }
        let schema = Schema::from_toml(&file.schema_toml).map_err(|e| corrupt(e.to_string()))?;
        if schema.signature() != file.schema_signature {
            return Err(corrupt(
                "embedded schema does not match its signature".into(),
            ));
        }
        let n = schema.total_values();
        let pairs = if file.version == 1 {
            file.pairs
        } else {
            let mut dense = vec![0.0; n * n];
            for &(a, b, c) in &file.pair_counts {
                let (a, b) = (a as usize, b as usize);
                if a >= n || b >= n || a == b {
                    return Err(corrupt(format!(
                        "pair ({a}, {b}) is outside the schema's {n} values"
                    )));
                }
                dense[a * n + b] = c;
                dense[b * n + a] = c;
            }
            dense
        };
        if file.marginal.len() != n || pairs.len() != n * n {
            return Err(corrupt(format!(
                "table sizes {} and {} do not match the schema's {n} values",
                file.marginal.len(),
                pairs.len()
            )));
        }
        if file
            .marginal
            .iter()
            .chain(&pairs)
            .any(|x| !x.is_finite() || *x < 0.0)
        {
            return Err(corrupt("counts must be finite and non-negative".into()));
        }
        check_config(&file.config, &schema)?;
        let offsets = schema.value_offsets();
        Ok(Self {
            type_totals: type_totals(&schema, &offsets, n, &pairs),
            offsets,
            schema,
            config: file.config,
            n,
            marginal: file.marginal,
            pairs,
            provenance: file.provenance,
        })
    }

    fn sparse_pairs(&self) -> Vec<(u32, u32, f64)> {
        let mut out = Vec::new();
        for a in 0..self.n {
            for b in a + 1..self.n {
                let c = self.pair(a, b);
                if c != 0.0 {
                    out.push((a as u32, b as u32, c));
                }
            }
        }
        out
    }

    /// N(a, b) for flat indices.
    fn pair(&self, a: usize, b: usize) -> f64 {
        self.pairs[a * self.n + b]
    }

    /// Weighted count of value `a` (flat) co-occurring with any value of type `q`.
    fn with_type(&self, a: usize, q: TypeId) -> f64 {
        let o = self.offsets[q.0];
        (o..o + self.schema.num_values(q))
            .map(|r| self.pair(a, r))
            .sum()
    }

    fn scores(&self, evidence: &Evidence, query: TypeId) -> Vec<f64> {
        let alpha = self.config.smoothing;
        let o = self.offsets[query.0];
        let k = self.schema.num_values(query);
        let features: Vec<usize> = evidence
            .features()
            .filter(|f| f.type_id != query)
            .map(|f| self.offsets[f.type_id.0] + f.value.0)
            .collect();
        let prior_total: f64 = (o..o + k).map(|r| self.marginal[r]).sum();
        let prior: Vec<f64> = if prior_total + alpha * k as f64 > 0.0 {
            (o..o + k)
                .map(|r| (self.marginal[r] + alpha) / (prior_total + alpha * k as f64))
                .collect()
        } else {
            vec![1.0 / k as f64; k]
        };
        match self.config.combine {
            Combine::Mean => {
                let mut acc = vec![0.0; k];
                let mut used = 0usize;
                for &f in &features {
                    let denom = self.with_type(f, query);
                    if denom <= 0.0 {
                        continue;
                    }
                    used += 1;
                    for (j, a) in acc.iter_mut().enumerate() {
                        *a += (self.pair(f, o + j) + alpha) / (denom + alpha * k as f64);
                    }
                }
                if used == 0 {
                    prior
                } else {
                    acc
                }
            }
            Combine::Product => {
                let shrinkage = self
                    .config
                    .shrinkage
                    .get(&self.schema.types()[query.0].name)
                    .copied();
                // Log space: dozens of features would underflow a plain product.
                let mut log = prior.iter().map(|p| p.ln()).collect::<Vec<_>>();
                for (&f, feat) in features
                    .iter()
                    .zip(evidence.features().filter(|f| f.type_id != query))
                {
                    let seen = self.with_type(f, query);
                    if seen <= 0.0 {
                        continue;
                    }
                    let kt = self.schema.num_values(feat.type_id) as f64;
                    if let Some(m) = shrinkage {
                        let totals = &self.type_totals[feat.type_id.0 * self.n..];
                        let stated: f64 = (o..o + k).map(|r| totals[r]).sum();
                        let p_f = (seen + alpha) / (stated + alpha * kt);
                        for (j, l) in log.iter_mut().enumerate() {
                            let r = o + j;
                            *l += ((self.pair(f, r) + m * p_f) / (totals[r] + m)).ln();
                        }
                        continue;
                    }
                    for (j, l) in log.iter_mut().enumerate() {
                        let r = o + j;
                        let denom = self.marginal[r] + alpha * kt;
                        let p = if denom > 0.0 {
                            (self.pair(f, r) + alpha) / denom
                        } else {
                            0.0
                        };
                        *l += p.ln();
                    }
                }
                let max = log.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                if max == f64::NEG_INFINITY {
                    // Every value ruled out (only possible without smoothing): know nothing.
                    return vec![1.0; k];
                }
                log.iter().map(|l| (l - max).exp()).collect()
            }
        }
    }
}

impl KnowledgeModel for CooccurModel {
    fn name(&self) -> String {
        match self.config.combine {
            Combine::Mean => "cooccur".into(),
            Combine::Product => "cooccur-product".into(),
        }
    }

    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn default_threshold(&self) -> f64 {
        self.config.threshold
    }

    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        if query.0 >= self.schema.types().len() {
            return Err(KnowledgeError::UnsupportedQuery {
                model: self.name(),
                query: format!("#{}", query.0),
            });
        }
        evidence
            .iter()
            .map(|e| {
                Distribution::from_scores(self.scores(e, query)).map_err(|source| {
                    KnowledgeError::Distribution {
                        model: self.name(),
                        source,
                    }
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarifind_core::corpus::InstanceRecord;

    fn inst(schema: &Schema, pairs: &[(&str, &str)], w: f64) -> Instance {
        InstanceRecord::new(
            pairs
                .iter()
                .map(|(t, v)| (t.to_string(), v.to_string()))
                .collect(),
            w,
            "test",
            "x",
        )
        .resolve(schema, "test", 1)
        .unwrap()
    }

    fn fixture() -> (Schema, Vec<Instance>) {
        let s = Schema::default_schema();
        let i = vec![
            inst(
                &s,
                &[
                    ("class", "fork"),
                    ("room", "kitchen"),
                    ("location", "counter"),
                ],
                3.0,
            ),
            inst(
                &s,
                &[
                    ("class", "fork"),
                    ("room", "dining room"),
                    ("location", "kitchen table"),
                ],
                1.0,
            ),
            inst(
                &s,
                &[("class", "book"), ("room", "office"), ("location", "shelf")],
                2.0,
            ),
            inst(
                &s,
                &[("class", "book"), ("colour", "white"), ("room", "bedroom")],
                2.0,
            ),
        ];
        (s, i)
    }

    #[test]
    fn mean_rule_by_hand() {
        let (s, i) = fixture();
        let cfg = CooccurConfig {
            smoothing: 0.0,
            ..Default::default()
        };
        let m = CooccurModel::build(s.clone(), &i, cfg).unwrap();
        let e = Evidence::from_features([s.feature("class", "fork").unwrap()]);
        let d = m.distribution(&e, s.room()).unwrap();
        let kitchen = s.value_id(s.room(), "kitchen").unwrap();
        let dining = s.value_id(s.room(), "dining room").unwrap();
        assert!((d.prob(kitchen) - 0.75).abs() < 1e-12);
        assert!((d.prob(dining) - 0.25).abs() < 1e-12);
        // Two features averaged: fork gives kitchen 0.75; white gives bedroom 1.0.
        let e2 = e.with(
            s.feature("colour", "white").unwrap(),
            clarifind_core::Origin::Answer,
        );
        let d2 = m.distribution(&e2, s.room()).unwrap();
        assert!((d2.prob(kitchen) - 0.375).abs() < 1e-12);
        assert!((d2.prob(s.value_id(s.room(), "bedroom").unwrap()) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn smoothing_and_prior() {
        let (s, i) = fixture();
        let m = CooccurModel::build(s.clone(), &i, CooccurConfig::default()).unwrap();
        // No evidence: smoothed marginal. Kitchen 3, dining 1, office 2, bedroom 2, others 0;
        // total 8, alpha 1, 7 rooms: kitchen (3+1)/15.
        let d = m.distribution(&Evidence::new(), s.room()).unwrap();
        let kitchen = s.value_id(s.room(), "kitchen").unwrap();
        assert!((d.prob(kitchen) - 4.0 / 15.0).abs() < 1e-12);
        // An unseen value carries no information: same as the prior.
        let e = Evidence::from_features([s.feature("class", "toaster").unwrap()]);
        assert_eq!(m.distribution(&e, s.room()).unwrap(), d);
    }

    #[test]
    fn product_rule_by_hand() {
        let (s, i) = fixture();
        let cfg = CooccurConfig {
            smoothing: 0.0,
            combine: Combine::Product,
            ..Default::default()
        };
        let m = CooccurModel::build(s.clone(), &i, cfg).unwrap();
        // book: office 2, bedroom 2; white: bedroom 2 -> P(white|office)=0: bedroom only.
        let e = Evidence::from_features([
            s.feature("class", "book").unwrap(),
            s.feature("colour", "white").unwrap(),
        ]);
        let d = m.distribution(&e, s.room()).unwrap();
        assert!((d.prob(s.value_id(s.room(), "bedroom").unwrap()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn product_m_estimate_by_hand() {
        let (s, i) = fixture();
        let cfg = CooccurConfig {
            smoothing: 0.0,
            combine: Combine::Product,
            shrinkage: BTreeMap::from([("room".to_string(), 2.0)]),
            ..Default::default()
        };
        let m = CooccurModel::build(s.clone(), &i, cfg.clone()).unwrap();
        let e = Evidence::from_features([
            s.feature("class", "book").unwrap(),
            s.feature("colour", "white").unwrap(),
        ]);
        let d = m.distribution(&e, s.room()).unwrap();
        // Prior N(r)/8: kitchen 3, dining 1, office 2, bedroom 2. book: p = 4/8 over the 8
        // class-stating weight; P(book | r) = (N(book, r) + 2·0.5) / (N(class, r) + 2):
        // kitchen 1/5, dining 1/3, office 3/4, bedroom 3/4. white: only bedroom states a
        // colour, so p = 2/2 and P(white | r) = 1 everywhere (office (0+2)/(0+2), bedroom
        // (2+2)/(2+2)): a colour no other room's instances state is no evidence against
        // them. Scores 0.075, 0.041667, 0.1875, 0.1875 (sum 0.491667).
        let p = |room: &str| d.prob(s.value_id(s.room(), room).unwrap());
        let total = 0.075 + 1.0 / 24.0 + 0.1875 + 0.1875;
        assert!((p("office") - 0.1875 / total).abs() < 1e-12);
        assert!((p("bedroom") - 0.1875 / total).abs() < 1e-12);
        assert!((p("kitchen") - 0.075 / total).abs() < 1e-12);
        assert!((p("dining room") - (1.0 / 24.0) / total).abs() < 1e-12);
        // A query type not named keeps the Laplace rule, and the setting survives a file.
        let plain = CooccurModel::build(
            s.clone(),
            &i,
            CooccurConfig {
                shrinkage: BTreeMap::new(),
                ..cfg.clone()
            },
        )
        .unwrap();
        assert_eq!(
            m.distribution(&e, s.location()).unwrap(),
            plain.distribution(&e, s.location()).unwrap()
        );
        let dir = std::env::temp_dir().join(format!("clarifind-m-est-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        m.save(&dir.join("m.json")).unwrap();
        let back = CooccurModel::load(&dir.join("m.json")).unwrap();
        assert_eq!(back.config(), &cfg);
        assert_eq!(back.distribution(&e, s.room()).unwrap(), d);
        // Only the schema's types may be named, with a positive count.
        for (query, value) in [("rooom", 2.0), ("room", 0.0), ("room", f64::NAN)] {
            let bad = CooccurConfig {
                shrinkage: BTreeMap::from([(query.to_string(), value)]),
                ..cfg.clone()
            };
            assert!(
                CooccurModel::build(s.clone(), &i, bad).is_err(),
                "{query}={value}"
            );
        }
    }

    #[test]
    fn save_load_round_trip_and_corruption() {
        let (s, i) = fixture();
        let m = CooccurModel::build(s.clone(), &i, CooccurConfig::default()).unwrap();
        let dir = std::env::temp_dir().join(format!("clarifind-cooccur-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.json");
        m.save(&p).unwrap();
        let back = CooccurModel::load(&p).unwrap();
        let e = Evidence::from_features([s.feature("class", "fork").unwrap()]);
        assert_eq!(
            m.distribution(&e, s.room()).unwrap(),
            back.distribution(&e, s.room()).unwrap()
        );
        let bytes = std::fs::read(&p).unwrap();
        let truncated = &bytes[..bytes.len() / 2];
        assert!(matches!(
            CooccurModel::from_bytes(truncated, "t"),
            Err(CooccurError::Corrupt { .. })
        ));
        let wrong = String::from_utf8(bytes)
            .unwrap()
            .replace(FORMAT, "something-else");
        let err = CooccurModel::from_bytes(wrong.as_bytes(), "w").unwrap_err();
        assert!(err.to_string().contains("format"), "{err}");
        assert!(matches!(
            CooccurModel::load(&dir.join("missing.json")),
            Err(CooccurError::Io { .. })
        ));
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use clarifind_core::{Feature, ValueId};
    use proptest::prelude::*;

    fn model(combine: Combine, shrunk: bool) -> CooccurModel {
        let s = Schema::default_schema();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/tiny-corpus.jsonl");
        let instances = clarifind_core::corpus::read_instances(&path, &s).unwrap();
        let shrinkage = if shrunk {
            BTreeMap::from([("room".to_string(), 3.0), ("location".to_string(), 0.5)])
        } else {
            BTreeMap::new()
        };
        let cfg = CooccurConfig {
            combine,
            shrinkage,
            ..Default::default()
        };
        CooccurModel::build(s, &instances, cfg).unwrap()
    }

    proptest! {
        /// For any evidence, every distribution sums to one, and a batch gives exactly what
        /// the same evidence sets give one by one.
        #[test]
        fn batch_equals_one_by_one(
            picks in proptest::collection::vec(proptest::collection::vec((0usize..8, 0usize..49), 0..5), 1..6),
            product in any::<bool>(),
            shrunk in any::<bool>(),
        ) {
            let m = model(if product { Combine::Product } else { Combine::Mean }, shrunk);
            let s = m.schema().clone();
            let batch: Vec<Evidence> = picks
                .iter()
                .map(|p| {
                    Evidence::from_features(p.iter().map(|&(t, v)| {
                        let t = clarifind_core::TypeId(t);
                        Feature::new(t, ValueId(v % s.num_values(t)))
                    }))
                })
                .collect();
            for q in [s.room(), s.location(), s.type_id("colour").unwrap()] {
                let together = m.distributions(&batch, q).unwrap();
                prop_assert_eq!(together.len(), batch.len());
                for (e, d) in batch.iter().zip(&together) {
                    let sum: f64 = d.probs().iter().sum();
                    prop_assert!((sum - 1.0).abs() < 1e-9);
                    prop_assert_eq!(&m.distribution(e, q).unwrap(), d);
                }
            }
        }
    }
}
