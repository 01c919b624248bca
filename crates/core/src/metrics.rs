//! HIT@k and the paper's confidence analysis: the one place they are computed.
//!
//! A prediction is scored by the pessimistic rank of its best true value (ties count
//! against the model, [`Distribution::pessimistic_rank`]); HIT@k is the (weighted) share of
//! predictions ranked k or better. Training, `eval corpus` and `eval expressions` all count
//! with [`HitCounter`].

use crate::distribution::Distribution;
use crate::schema::ValueId;
use serde::{Deserialize, Serialize};

/// The rank (1 = first) of the best-ranked of `truths`, ties pessimistic; `None` when
/// there is no true value to rank.
pub fn best_rank(distribution: &Distribution, truths: &[ValueId]) -> Option<usize> {
    truths
        .iter()
        .map(|&v| distribution.pessimistic_rank(v))
        .min()
}

/// Mean and standard deviation (weighted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct MeanStd {
    pub mean: f64,
    pub std: f64,
    pub n: usize,
}

impl MeanStd {
    /// Of (value, weight) pairs; zero everywhere when there are none.
    pub fn of(values: &[(f64, f64)]) -> Self {
        let w: f64 = values.iter().map(|v| v.1).sum();
        if values.is_empty() || w <= 0.0 {
            return Self::default();
        }
        let mean = values.iter().map(|(x, w)| x * w).sum::<f64>() / w;
        let var = values
            .iter()
            .map(|(x, w)| w * (x - mean).powi(2))
            .sum::<f64>()
            / w;
        Self {
            mean,
            std: var.sqrt(),
            n: values.len(),
        }
    }
}

/// HIT@1 / HIT@3 of one target, and how many predictions they are over.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct HitScores {
    pub n: usize,
    pub hit1: f64,
    pub hit3: f64,
}

/// HIT@k for both targets of the dialogue.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct StageScores {
    pub room: HitScores,
    pub location: HitScores,
}

/// Counts weighted hits, and the confidence C = max p of correct and incorrect
/// predictions (the paper's confidence analysis, from which θ is chosen).
#[derive(Debug, Clone, Default)]
pub struct HitCounter {
    n: usize,
    total: f64,
    hits1: f64,
    hits3: f64,
    correct: Vec<(f64, f64)>,
    incorrect: Vec<(f64, f64)>,
}

impl HitCounter {
    pub fn new() -> Self {
        Self::default()
    }

    /// One prediction whose best true value has `rank`, made with `confidence`.
    pub fn add_rank(&mut self, rank: usize, confidence: f64, weight: f64) {
        self.n += 1;
        self.total += weight;
        if rank <= 1 {
            self.hits1 += weight;
            self.correct.push((confidence, weight));
        } else {
            self.incorrect.push((confidence, weight));
        }
        if rank <= 3 {
            self.hits3 += weight;
        }
    }

    /// One prediction, scored against any of `truths`; `false` (and nothing counted) when
    /// `truths` is empty.
    pub fn add(&mut self, distribution: &Distribution, truths: &[ValueId], weight: f64) -> bool {
        match best_rank(distribution, truths) {
            Some(rank) => {
                self.add_rank(rank, distribution.confidence(), weight);
                true
            }
            None => false,
        }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Weighted HIT@1 and HIT@3; zero when nothing was counted.
    pub fn scores(&self) -> HitScores {
        let d = if self.total > 0.0 { self.total } else { 1.0 };
        HitScores {
            n: self.n,
            hit1: self.hits1 / d,
            hit3: self.hits3 / d,
        }
    }

    pub fn confidence_correct(&self) -> MeanStd {
        MeanStd::of(&self.correct)
    }

    pub fn confidence_incorrect(&self) -> MeanStd {
        MeanStd::of(&self.incorrect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_count_against_the_model() {
        // (0.4, 0.4, 0.2): either of the tied values has rank 2.
        let d = Distribution::from_scores(vec![0.4, 0.4, 0.2]).unwrap();
        assert_eq!(best_rank(&d, &[ValueId(0)]), Some(2));
        assert_eq!(best_rank(&d, &[ValueId(2), ValueId(1)]), Some(2));
        assert_eq!(best_rank(&d, &[]), None);
    }

    #[test]
    fn weighted_hits_by_hand() {
        let mut c = HitCounter::new();
        c.add_rank(1, 0.9, 1.0); // hit@1
        c.add_rank(3, 0.5, 2.0); // hit@3 only
        c.add_rank(5, 0.2, 1.0); // miss
        let s = c.scores();
        assert_eq!(s.n, 3);
        assert!((s.hit1 - 0.25).abs() < 1e-12);
        assert!((s.hit3 - 0.75).abs() < 1e-12);
        assert!((c.confidence_correct().mean - 0.9).abs() < 1e-12);
        // (0.5 * 2 + 0.2 * 1) / 3 = 0.4
        assert!((c.confidence_incorrect().mean - 0.4).abs() < 1e-12);
    }

    #[test]
    fn nothing_counted_is_zero_not_nan() {
        let c = HitCounter::new();
        assert_eq!(c.scores(), HitScores::default());
        assert!(c.is_empty());
    }
}
