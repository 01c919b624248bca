//! A probability distribution over the values of one feature type.

use crate::schema::ValueId;
use serde::{Deserialize, Serialize};

/// Stored as its list of probabilities; reading one back checks that it is one
/// (finite, non-negative, summing to 1) and keeps the numbers exactly as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<f64>", into = "Vec<f64>")]
pub struct Distribution {
    probs: Vec<f64>,
}

impl TryFrom<Vec<f64>> for Distribution {
    type Error = DistributionError;
    fn try_from(probs: Vec<f64>) -> Result<Self, Self::Error> {
        if probs.is_empty() {
            return Err(DistributionError::Empty);
        }
        if let Some(&bad) = probs.iter().find(|s| !s.is_finite() || **s < 0.0) {
            return Err(DistributionError::BadScore(bad));
        }
        let total: f64 = probs.iter().sum();
        if (total - 1.0).abs() > 1e-6 {
            return Err(DistributionError::NotNormalised(total));
        }
        Ok(Self { probs })
    }
}

impl From<Distribution> for Vec<f64> {
    fn from(d: Distribution) -> Self {
        d.probs
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DistributionError {
    #[error("a distribution needs at least one value")]
    Empty,
    #[error("scores must be finite and non-negative, got {0}")]
    BadScore(f64),
    #[error("probabilities must sum to 1, these sum to {0}")]
    NotNormalised(f64),
}

impl Distribution {
    /// Normalises non-negative scores. All-zero scores give the uniform distribution:
    /// a model that knows nothing says so, rather than failing.
    pub fn from_scores(scores: Vec<f64>) -> Result<Self, DistributionError> {
        if scores.is_empty() {
            return Err(DistributionError::Empty);
        }
        if let Some(&bad) = scores.iter().find(|s| !s.is_finite() || **s < 0.0) {
            return Err(DistributionError::BadScore(bad));
        }
        let total: f64 = scores.iter().sum();
        let n = scores.len() as f64;
        let probs = if total > 0.0 {
            scores.into_iter().map(|s| s / total).collect()
        } else {
            vec![1.0 / n; scores.len()]
        };
        Ok(Self { probs })
    }

    /// Softmax of real-valued logits (stable).
    pub fn from_logits(logits: &[f64]) -> Result<Self, DistributionError> {
        if logits.is_empty() {
            return Err(DistributionError::Empty);
        }
        if let Some(&bad) = logits.iter().find(|s| !s.is_finite()) {
            return Err(DistributionError::BadScore(bad));
        }
        let max = logits.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        Self::from_scores(logits.iter().map(|l| (l - max).exp()).collect())
    }

    pub fn uniform(n: usize) -> Result<Self, DistributionError> {
        Self::from_scores(vec![1.0; n])
    }

    pub fn probs(&self) -> &[f64] {
        &self.probs
    }

    pub fn len(&self) -> usize {
        self.probs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.probs.is_empty()
    }

    pub fn prob(&self, v: ValueId) -> f64 {
        self.probs.get(v.0).copied().unwrap_or(0.0)
    }

    /// The paper's confidence C = max p.
    pub fn confidence(&self) -> f64 {
        self.probs.iter().cloned().fold(0.0, f64::max)
    }

    /// The most probable value; the lowest index wins ties, so results are deterministic.
    pub fn argmax(&self) -> ValueId {
        let mut best = 0;
        for (i, &p) in self.probs.iter().enumerate() {
            if p > self.probs[best] {
                best = i;
            }
        }
        ValueId(best)
    }

    /// Shannon entropy in nats: H(P) = -sum p log p.
    pub fn entropy(&self) -> f64 {
        entropy(&self.probs)
    }

    /// Values from most to least probable (ties by index).
    pub fn ranked(&self) -> Vec<(ValueId, f64)> {
        let mut r: Vec<(ValueId, f64)> = self
            .probs
            .iter()
            .enumerate()
            .map(|(i, &p)| (ValueId(i), p))
            .collect();
        r.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        r
    }

    /// The pessimistic rank of `truth` (1 = best): every other value with a probability at
    /// least as high is counted ahead of it, as LINK's metrics do.
    pub fn pessimistic_rank(&self, truth: ValueId) -> usize {
        let p = self.prob(truth);
        1 + self
            .probs
            .iter()
            .enumerate()
            .filter(|&(i, &q)| i != truth.0 && q >= p)
            .count()
    }

    /// HIT@k with pessimistic ties.
    pub fn hit_at(&self, truth: ValueId, k: usize) -> bool {
        self.pessimistic_rank(truth) <= k
    }
}

/// Shannon entropy in nats; zero probabilities contribute nothing.
pub fn entropy(probs: &[f64]) -> f64 {
    probs
        .iter()
        .filter(|&&p| p > 0.0)
        .map(|&p| -p * p.ln())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entropy_of_known_distributions() {
        // Uniform over 4: ln 4.
        assert!((entropy(&[0.25; 4]) - 4f64.ln()).abs() < 1e-12);
        // A point mass: 0.
        assert_eq!(entropy(&[1.0, 0.0, 0.0]), 0.0);
        // (1/2, 1/4, 1/4): 1/2 ln 2 + 2 * 1/4 ln 4 = 1.5 ln 2.
        assert!((entropy(&[0.5, 0.25, 0.25]) - 1.5 * 2f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn pessimistic_ties() {
        // Truth (index 2) ties with index 0 at 0.4: pessimistic rank 2, so HIT@1 fails.
        let d = Distribution::from_scores(vec![0.4, 0.2, 0.4]).unwrap();
        assert_eq!(d.pessimistic_rank(ValueId(2)), 2);
        assert!(!d.hit_at(ValueId(2), 1));
        assert!(d.hit_at(ValueId(2), 2));
        // A uniform distribution over 7: every value has rank 7.
        let u = Distribution::uniform(7).unwrap();
        assert_eq!(u.pessimistic_rank(ValueId(3)), 7);
        assert!(!u.hit_at(ValueId(3), 3));
    }

    #[test]
    fn bad_scores_are_rejected() {
        assert_eq!(
            Distribution::from_scores(vec![]),
            Err(DistributionError::Empty)
        );
        assert!(Distribution::from_scores(vec![1.0, f64::NAN]).is_err());
        assert!(Distribution::from_scores(vec![1.0, -1.0]).is_err());
        let z = Distribution::from_scores(vec![0.0, 0.0]).unwrap();
        assert_eq!(z.probs(), &[0.5, 0.5]);
    }

    #[test]
    fn softmax_is_stable() {
        let d = Distribution::from_logits(&[1000.0, 1000.0]).unwrap();
        assert_eq!(d.probs(), &[0.5, 0.5]);
    }
}
