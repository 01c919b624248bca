//! How much each source weighs against the others, chosen on the validation split.

use crate::NEAR_SOURCE;
use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::Schema;
use clarifind_eval::{evaluate_class_only, evaluate_corpus};
use std::collections::BTreeMap;

/// The multipliers chosen, and the score (every feature, class alone) before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightChoice {
    pub multipliers: BTreeMap<String, f64>,
    pub start: (f64, f64),
    pub end: (f64, f64),
}

#[derive(Debug, thiserror::Error)]
pub enum WeightError {
    #[error(transparent)]
    Cooccur(#[from] clarifind_cooccur::CooccurError),
    #[error(transparent)]
    Knowledge(#[from] clarifind_core::KnowledgeError),
}

/// The mapping key that holds a source's weight.
pub fn weight_key(source: &str) -> &'static str {
    if source == NEAR_SOURCE {
        "near_weight"
    } else {
        "source_weight"
    }
}

/// Multipliers tried for each source's weight, relative to the corpus as built.
pub const WEIGHT_GRID: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// Coordinate ascent over per-source weight multipliers: Co-Occur (product) is counted on
/// the training split with each source's instances scaled, and scored on the validation
/// split as built (its weights do not move, so the scores stay comparable; derived
/// instances are left out of it): room and location HIT@1 with full evidence and from the
/// class alone (people mostly name a class and little else), averaged over the sources
/// with equal say.
///
/// A source's own multiplier is judged on the *other* sources' validation instances only:
/// scored on itself, every source asks to be weighted up (its held-out objects follow its
/// own conventions: TidyBot's scenario rooms, Housekeep's receptacle lists), which measures
/// how alike a source is to itself, not how much it knows.
pub fn choose_source_weights(
    instances: &[Instance],
    schema: &Schema,
    progress: &dyn Fn(),
) -> Result<WeightChoice, WeightError> {
    let mut sources: Vec<String> = instances.iter().map(|i| i.source.clone()).collect();
    sources.sort();
    sources.dedup();
    let train: Vec<_> = instances
        .iter()
        .filter(|i| i.split.is_none_or(|s| s == Split::Train))
        .collect();
    // Scored on observed instances only: the derived `near` ones would reward their own
    // weight.
    let validation_of = |source: &str| -> Vec<Instance> {
        instances
            .iter()
            .filter(|i| i.source == source && i.split == Some(Split::Validation))
            .cloned()
            .collect()
    };
    let judged: Vec<(String, Vec<Instance>)> = sources
        .iter()
        .filter(|s| s.as_str() != NEAR_SOURCE)
        .map(|s| (s.clone(), validation_of(s)))
        .filter(|(_, v)| !v.is_empty())
        .collect();
    let config = CooccurConfig {
        combine: Combine::Product,
        smoothing: 1.0,
        threshold: 0.65,
    };
    // Mean over the judged sources except `without` of (full evidence, class alone), each
    // the mean of room and location HIT@1 over the targets the source has instances of.
    let score = |m: &BTreeMap<String, f64>,
                 without: Option<&str>|
     -> Result<(f64, f64), WeightError> {
        let scaled: Vec<_> = train
            .iter()
            .map(|i| {
                let mut i = (*i).clone();
                i.weight *= m.get(&i.source).copied().unwrap_or(1.0);
                i
            })
            .collect();
        let model = CooccurModel::build(schema.clone(), &scaled, config.clone())?;
        let (mut full, mut sparse, mut n) = (0.0, 0.0, 0.0);
        for (_, val) in judged.iter().filter(|(s, _)| Some(s.as_str()) != without) {
            let refs: Vec<&Instance> = val.iter().collect();
            let f = evaluate_corpus(&model, val, Split::Validation)?;
            let c = evaluate_class_only(&model, &refs)?;
            let mean = |e: &clarifind_eval::CorpusEval| {
                let targets: Vec<f64> = [&e.room, &e.location]
                    .iter()
                    .filter(|t| t.instances > 0)
                    .map(|t| t.hit1)
                    .collect();
                (!targets.is_empty()).then(|| targets.iter().sum::<f64>() / targets.len() as f64)
            };
            // Sources with neither (ViComTe: colours and materials only) have no say.
            let (Some(fm), Some(cm)) = (mean(&f), mean(&c)) else {
                continue;
            };
            full += fm;
            sparse += cm;
            n += 1.0;
        }
        let n = if n > 0.0 { n } else { 1.0 };
        Ok((full / n, sparse / n))
    };
    // Only the weights relative to one another move: the multipliers are rescaled to keep
    // the training split's total weight, since the total against the smoothing count is a
    // smoothing choice, not a source's worth.
    let mass: BTreeMap<&str, f64> = train.iter().fold(BTreeMap::new(), |mut acc, i| {
        *acc.entry(i.source.as_str()).or_default() += i.weight;
        acc
    });
    let total: f64 = mass.values().sum();
    let relative = |mut m: BTreeMap<String, f64>| {
        let scaled: f64 = m
            .iter()
            .map(|(s, x)| x * mass.get(s.as_str()).copied().unwrap_or(0.0))
            .sum();
        if scaled > 0.0 {
            m.values_mut().for_each(|x| *x *= total / scaled);
        }
        m
    };
    let mut m: BTreeMap<String, f64> = sources.iter().map(|s| (s.clone(), 1.0)).collect();
    let start = score(&m, None)?;
    for _pass in 0..2 {
        for s in &sources {
            let (f, c) = score(&m, Some(s))?;
            let mut best = (f + c) / 2.0;
            for &x in &WEIGHT_GRID {
                progress();
                let mut trial = m.clone();
                trial.insert(s.clone(), x);
                let trial = relative(trial);
                let (f, c) = score(&trial, Some(s))?;
                if (f + c) / 2.0 > best + 1e-9 {
                    best = (f + c) / 2.0;
                    m = trial;
                }
            }
        }
    }
    let end = score(&m, None)?;
    Ok(WeightChoice {
        multipliers: m,
        start,
        end,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarifind_core::corpus::Instance;

    fn inst(schema: &Schema, source: &str, class: &str, room: &str, split: Split) -> Instance {
        Instance {
            features: vec![
                schema.feature("class", class).unwrap(),
                schema.feature("room", room).unwrap(),
            ],
            weight: 1.0,
            source: source.into(),
            source_id: format!("{source}/{class}/{room}"),
            split: Some(split),
        }
    }

    /// Source `good` agrees with `judge`'s held-out objects, `noise` contradicts them: the
    /// search must weight `good` over `noise`, and keep the training split's total weight.
    #[test]
    fn sources_are_judged_by_the_others_and_stay_relative() {
        let s = Schema::default_schema();
        let mut v = Vec::new();
        for (class, room, wrong) in [
            ("fork", "kitchen", "garage"),
            ("toothbrush", "bathroom", "office"),
            ("pillow", "bedroom", "kitchen"),
        ] {
            v.push(inst(&s, "good", class, room, Split::Train));
            v.push(inst(&s, "noise", class, wrong, Split::Train));
            v.push(inst(&s, "noise", class, wrong, Split::Train));
            v.push(inst(&s, "judge", class, room, Split::Validation));
            // `noise` on its own validation agrees with itself, which must not count.
            v.push(inst(&s, "noise", class, wrong, Split::Validation));
        }
        let choice = choose_source_weights(&v, &s, &|| {}).unwrap();
        let m = &choice.multipliers;
        assert!(m["good"] > m["noise"], "{m:?}");
        let mass = |src: &str| {
            v.iter()
                .filter(|i| i.source == src && i.split == Some(Split::Train))
                .count() as f64
        };
        let total: f64 = ["good", "noise"].iter().map(|s| m[*s] * mass(s)).sum();
        assert!(
            (total - (mass("good") + mass("noise"))).abs() < 1e-9,
            "{m:?}"
        );
    }
}
