//! An ensemble knowledge model: a weighted product of other knowledge models (a product of
//! experts), P(v | E) ∝ Π_i P_i(v | E)^{w_i}. The paper has no such model.
//!
//! Why a product: the members know different things (Co-Occur counts every source's
//! co-occurrences, the Transformer generalises across similar objects), and a value that
//! one member rules out should stay unlikely. The weights set how far each is trusted;
//! their sum acts as an inverse temperature, so the same numbers also calibrate the
//! confidence C = max p that θ is compared with.
//!
//! [`fit`] chooses them on validation rows in two steps: the relative weights by HIT@1
//! (a grid on the simplex, step 0.1), then the overall scale by the weighted negative
//! log-likelihood of the true values (calibration; it leaves every ranking unchanged).
//! Members' distributions are computed once and combined in memory, so the search costs
//! one evaluation per member. A single member with a fitted scale is temperature scaling.

use clarifind_core::{
    Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId, ValueId,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

pub const FORMAT: &str = "clarifind-ensemble";
pub const VERSION: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("an ensemble needs at least one member")]
    Empty,
    #[error("member '{member}' has schema '{got}', the ensemble's first member '{first}' ('{expected}'): members must share one schema")]
    SchemaMismatch {
        member: String,
        got: String,
        first: String,
        expected: String,
    },
    #[error("weight {weight} of member '{member}' must be finite and non-negative")]
    BadWeight { member: String, weight: f64 },
    #[error("every weight is zero: the ensemble would know nothing")]
    AllZero,
    #[error("ensemble file {path}: {message}")]
    File { path: String, message: String },
    #[error(transparent)]
    Knowledge(#[from] KnowledgeError),
}

/// One member as written in an ensemble file: a model spec (a path relative to the file,
/// or anything `--model` accepts) and its weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberSpec {
    pub model: String,
    pub weight: f64,
}

/// What gets written to disk: the members by reference, not copied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleFile {
    pub format: String,
    pub version: u32,
    pub name: String,
    pub members: Vec<MemberSpec>,
    pub threshold: f64,
    /// How the weights were chosen: validation scores, the grid, the command.
    #[serde(default)]
    pub provenance: serde_json::Value,
}

impl EnsembleFile {
    pub fn parse(text: &str, path: &str) -> Result<Self, EnsembleError> {
        let bad = |message: String| EnsembleError::File {
            path: path.to_string(),
            message,
        };
        let f: EnsembleFile = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
        if f.format != FORMAT {
            return Err(bad(format!(
                "format is '{}', expected '{FORMAT}'",
                f.format
            )));
        }
        if f.version != VERSION {
            return Err(bad(format!("version {} is not supported", f.version)));
        }
        if !(f.threshold.is_finite() && (0.0..=1.0).contains(&f.threshold)) {
            return Err(bad(format!("threshold {} is not in [0, 1]", f.threshold)));
        }
        Ok(f)
    }
}

pub struct Ensemble {
    name: String,
    schema: Schema,
    members: Vec<(Arc<dyn KnowledgeModel>, f64)>,
    threshold: f64,
}

impl Ensemble {
    pub fn new(
        name: String,
        members: Vec<(Arc<dyn KnowledgeModel>, f64)>,
        threshold: f64,
    ) -> Result<Self, EnsembleError> {
        let first = members.first().ok_or(EnsembleError::Empty)?.0.clone();
        for (m, w) in &members {
            if !(w.is_finite() && *w >= 0.0) {
                return Err(EnsembleError::BadWeight {
                    member: m.name(),
                    weight: *w,
                });
            }
            if m.schema().signature() != first.schema().signature() {
                return Err(EnsembleError::SchemaMismatch {
                    member: m.name(),
                    got: m.schema().name().to_string(),
                    first: first.name(),
                    expected: first.schema().name().to_string(),
                });
            }
        }
        if members.iter().all(|(_, w)| *w == 0.0) {
            return Err(EnsembleError::AllZero);
        }
        Ok(Self {
            name,
            schema: first.schema().clone(),
            members,
            threshold,
        })
    }

    pub fn weights(&self) -> Vec<f64> {
        self.members.iter().map(|m| m.1).collect()
    }
}

/// Σ_i w_i ln p_i(v), normalised: the weighted product of the members' distributions.
/// Probabilities are floored at 1e-12 so that one member's zero is a strong vote, not a veto.
pub fn combine(dists: &[&Distribution], weights: &[f64]) -> Result<Distribution, KnowledgeError> {
    let k = dists.first().map(|d| d.probs().len()).unwrap_or(0);
    let mut log = vec![0.0; k];
    for (d, &w) in dists.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        for (l, p) in log.iter_mut().zip(d.probs()) {
            *l += w * p.max(1e-12).ln();
        }
    }
    let max = log.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let scores: Vec<f64> = log.iter().map(|l| (l - max).exp()).collect();
    Distribution::from_scores(scores).map_err(|source| KnowledgeError::Distribution {
        model: "ensemble".into(),
        source,
    })
}

impl KnowledgeModel for Ensemble {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn schema(&self) -> &Schema {
        &self.schema
    }

    fn default_threshold(&self) -> f64 {
        self.threshold
    }

    fn max_query_values(&self) -> Option<usize> {
        self.members
            .iter()
            .filter(|(_, w)| *w > 0.0)
            .filter_map(|(m, _)| m.max_query_values())
            .min()
    }

    fn distributions(
        &self,
        evidence: &[Evidence],
        query: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        let mut per_member = Vec::with_capacity(self.members.len());
        for (m, w) in &self.members {
            if *w == 0.0 {
                per_member.push(Vec::new());
                continue;
            }
            let d = m.distributions(evidence, query)?;
            if d.len() != evidence.len() {
                return Err(KnowledgeError::BatchMismatch {
                    model: m.name(),
                    asked: evidence.len(),
                    got: d.len(),
                });
            }
            per_member.push(d);
        }
        let used: Vec<(usize, f64)> = self
            .members
            .iter()
            .enumerate()
            .filter(|(_, (_, w))| *w > 0.0)
            .map(|(i, (_, w))| (i, *w))
            .collect();
        let weights: Vec<f64> = used.iter().map(|u| u.1).collect();
        (0..evidence.len())
            .map(|row| {
                let ds: Vec<&Distribution> =
                    used.iter().map(|&(i, _)| &per_member[i][row]).collect();
                combine(&ds, &weights)
            })
            .collect()
    }
}

/// One validation question: predict `target` from `evidence`; any of `truths` is right.
#[derive(Debug, Clone)]
pub struct Row {
    pub target: TypeId,
    pub evidence: Evidence,
    pub truths: Vec<ValueId>,
    pub weight: f64,
}

/// What [`fit`] chose and measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub weights: Vec<f64>,
    /// Weighted HIT@1 over all rows with these weights.
    pub hit1: f64,
    /// Weighted mean negative log-likelihood of the truth, after scaling.
    pub nll: f64,
    /// The HIT@1 of each member alone, for the record.
    pub member_hit1: Vec<f64>,
}

/// The simplex grid with step 1/steps over `n` members.
fn simplex(n: usize, steps: usize) -> Vec<Vec<f64>> {
    fn rec(n: usize, left: usize, steps: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<f64>>) {
        if n == 1 {
            cur.push(left);
            out.push(cur.iter().map(|&c| c as f64 / steps as f64).collect());
            cur.pop();
            return;
        }
        for c in 0..=left {
            cur.push(c);
            rec(n - 1, left - c, steps, cur, out);
            cur.pop();
        }
    }
    let mut out = Vec::new();
    rec(n, steps, steps, &mut Vec::new(), &mut out);
    out
}

/// Scales tried for calibration: the sum of the weights.
pub const SCALES: [f64; 12] = [
    0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0,
];

/// Chooses the members' weights on `rows` (see the module comment).
pub fn fit(members: &[Arc<dyn KnowledgeModel>], rows: &[Row]) -> Result<Fit, EnsembleError> {
    if members.is_empty() {
        return Err(EnsembleError::Empty);
    }
    // Every member's distributions, once: member -> row -> distribution.
    let mut dists: Vec<Vec<Distribution>> = Vec::with_capacity(members.len());
    for m in members {
        let mut all = Vec::with_capacity(rows.len());
        let mut i = 0;
        while i < rows.len() {
            // Batches of one target, in row order.
            let t = rows[i].target;
            let mut j = i;
            while j < rows.len() && rows[j].target == t && j - i < 256 {
                j += 1;
            }
            let ev: Vec<Evidence> = rows[i..j].iter().map(|r| r.evidence.clone()).collect();
            all.extend(m.distributions(&ev, t)?);
            i = j;
        }
        dists.push(all);
    }
    let score = |w: &[f64]| -> Result<(f64, f64), KnowledgeError> {
        let mut hits = clarifind_core::metrics::HitCounter::new();
        let (mut nll, mut total) = (0.0, 0.0);
        for (r, row) in rows.iter().enumerate() {
            let ds: Vec<&Distribution> = dists.iter().map(|d| &d[r]).collect();
            let d = combine(&ds, w)?;
            total += row.weight;
            hits.add(&d, &row.truths, row.weight);
            let p: f64 = row.truths.iter().map(|t| d.probs()[t.0]).sum();
            nll -= row.weight * p.max(1e-12).ln();
        }
        let z = if total > 0.0 { total } else { 1.0 };
        Ok((hits.scores().hit1, nll / z))
    };
    let n = members.len();
    let mut member_hit1 = Vec::with_capacity(n);
    for i in 0..n {
        let mut w = vec![0.0; n];
        w[i] = 1.0;
        member_hit1.push(score(&w)?.0);
    }
    let steps = if n <= 3 { 10 } else { 4 };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for w in simplex(n, steps) {
        if w.iter().all(|x| *x == 0.0) {
            continue;
        }
        let (h, _) = score(&w)?;
        // Strictly better only: of equally good points the first in grid order wins.
        if best.as_ref().is_none_or(|b| h > b.1 + 1e-12) {
            best = Some((w, h));
        }
    }
    let (rel, hit1) = best.ok_or(EnsembleError::AllZero)?;
    let mut chosen = (rel.clone(), f64::INFINITY);
    for s in SCALES {
        let w: Vec<f64> = rel.iter().map(|x| x * s).collect();
        let (_, nll) = score(&w)?;
        if nll < chosen.1 {
            chosen = (w, nll);
        }
    }
    Ok(Fit {
        weights: chosen.0,
        hit1,
        nll: chosen.1,
        member_hit1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_simplex_grid_covers_every_split() {
        let g = simplex(2, 10);
        assert_eq!(g.len(), 11);
        assert!(g
            .iter()
            .all(|w| (w.iter().sum::<f64>() - 1.0).abs() < 1e-12));
        assert_eq!(simplex(3, 10).len(), 66);
    }

    #[test]
    fn product_of_experts_by_hand() {
        // (0.8, 0.2) and (0.5, 0.5) at weights (1, 1): ∝ (0.4, 0.1) -> (0.8, 0.2).
        let a = Distribution::from_scores(vec![0.8, 0.2]).unwrap();
        let b = Distribution::from_scores(vec![0.5, 0.5]).unwrap();
        let d = combine(&[&a, &b], &[1.0, 1.0]).unwrap();
        assert!((d.probs()[0] - 0.8).abs() < 1e-12);
        // Weight 2 on the first alone sharpens it: ∝ (0.64, 0.04) -> (16/17, 1/17).
        let d = combine(&[&a, &b], &[2.0, 0.0]).unwrap();
        assert!((d.probs()[0] - 16.0 / 17.0).abs() < 1e-12);
        // Weight 0.5: flattens it: ∝ (√0.8, √0.2) -> (2/3, 1/3).
        let d = combine(&[&a], &[0.5]).unwrap();
        assert!((d.probs()[0] - 2.0 / 3.0).abs() < 1e-12);
    }
}
