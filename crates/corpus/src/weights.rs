//! How much each source weighs against the others, chosen on the validation split.

use crate::{HOP_SOURCE, KIN_SOURCE, NEAR_SOURCE, NEIGHBOUR_SOURCE};
use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
use clarifind_core::corpus::{Instance, Split};
use clarifind_core::Schema;
use clarifind_eval::{evaluate_class_only, evaluate_corpus};
use std::collections::{BTreeMap, BTreeSet};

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
    match source {
        NEAR_SOURCE => "near_weight",
        HOP_SOURCE => "hop_weight",
        KIN_SOURCE => "kin_weight",
        NEIGHBOUR_SOURCE => "neighbour_weight",
        _ => "source_weight",
    }
}

/// Multipliers tried for each source's weight, relative to the corpus as built.
pub const WEIGHT_GRID: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// Coordinate ascent over per-source weight multipliers (two passes over the sources,
/// each tried at every multiplier of [`WEIGHT_GRID`]), every trial scored by
/// [`cross_source_score`]. Derived instances (`near`, `hop`, `kin`) have their own
/// multipliers: how much "things next to an X are where X is", "X is where its furniture
/// is" or "X is where its kind is" should count is a choice like a source's.
///
/// Only the weights relative to one another move: after each trial the multipliers are
/// rescaled to keep the training split's total weight, since the total against the
/// smoothing count is a smoothing choice, not a source's worth. A source that places
/// nothing (ViComTe: colours and materials of classes) cannot move a room or location
/// score except through that rescaling, where it would act as a smoothing knob for all
/// the others: it keeps its weight and stays out of the rescaling.
///
/// `builds` are one corpus built under one or more split seeds (`clarifind corpus build
/// --seed`); a trial's score is the mean of the judge over them. One split's validation
/// objects are a draw: on one build, the searches under two seeds moved the same source
/// 4.8× and 0.027× (docs/corpus-sources.md). The first build's training split sets the
/// total weight the rescaling keeps.
pub fn choose_source_weights(
    builds: &[&[Instance]],
    schema: &Schema,
    progress: &dyn Fn(),
) -> Result<WeightChoice, WeightError> {
    let (room, location) = (schema.room(), schema.location());
    let instances = builds.first().copied().unwrap_or(&[]);
    let mut sources: Vec<String> = builds
        .iter()
        .flat_map(|b| b.iter())
        .filter(|i| {
            i.features
                .iter()
                .any(|f| f.type_id == room || f.type_id == location)
        })
        .map(|i| i.source.clone())
        .collect();
    sources.sort();
    sources.dedup();
    let mass: BTreeMap<&str, f64> = instances
        .iter()
        .filter(|i| i.split.is_none_or(|s| s == Split::Train))
        .fold(BTreeMap::new(), |mut acc, i| {
            *acc.entry(i.source.as_str()).or_default() += i.weight;
            acc
        });
    let total: f64 = sources
        .iter()
        .map(|s| mass.get(s.as_str()).copied().unwrap_or(0.0))
        .sum();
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
    // Each build's (every feature, class alone) score; a trial is ranked by their mean.
    let judged = |m: &BTreeMap<String, f64>| -> Result<Vec<(f64, f64)>, WeightError> {
        builds
            .iter()
            .map(|b| cross_source_score(b, schema, m))
            .collect()
    };
    let combined =
        |p: &[(f64, f64)]| -> Vec<f64> { p.iter().map(|(f, c)| (f + c) / 2.0).collect() };
    let mut m: BTreeMap<String, f64> = sources.iter().map(|s| (s.clone(), 1.0)).collect();
    let mut best_pairs = judged(&m)?;
    let start = mean_of(&best_pairs);
    let mut best = combined(&best_pairs);
    for _pass in 0..2 {
        for s in &sources {
            for &x in &WEIGHT_GRID {
                progress();
                if x == 1.0 {
                    continue;
                }
                let mut trial = m.clone();
                trial.insert(s.clone(), x * m[s]);
                let trial = relative(trial);
                let pairs = judged(&trial)?;
                let t = combined(&pairs);
                // A move must help the judge under every split, not on their mean: the
                // surface is flat, and a mean gain can be one split's luck.
                if t.iter().zip(&best).all(|(x, b)| *x > b + 1e-9) {
                    best = t;
                    best_pairs = pairs;
                    m = trial;
                }
            }
        }
    }
    let end = mean_of(&best_pairs);
    Ok(WeightChoice {
        multipliers: m,
        start,
        end,
    })
}

/// The mean of (every feature, class alone) scores, of sources or of builds.
fn mean_of(pairs: &[(f64, f64)]) -> (f64, f64) {
    let n = pairs.len().max(1) as f64;
    let (f, c) = pairs
        .iter()
        .fold((0.0, 0.0), |(f, c), (x, y)| (f + x, c + y));
    (f / n, c / n)
}

/// How well the corpus, with each source's instances scaled by `multipliers` (absent:
/// 1), predicts each source from the others: for every source S with validation rooms or
/// locations, Co-Occur (product, smoothing 1) is counted on the training split plus the
/// validation instances of every *other* source (and those derived from them), and scores
/// S's validation instances: room and location HIT@1 from their full evidence and from
/// the class alone (people mostly name a class and little else). Returns (full evidence,
/// class alone), each the mean over S (equal say) of the mean over the targets S has.
///
/// This is how a deployed model meets an object: it has heard what other sources say
/// about it. Judging S on S's own held-out objects with a model counted on the training
/// split alone would measure two wrong things: how alike a source is to itself (scored on
/// itself, every source asks to be weighted up: TidyBot's scenario rooms, Housekeep's
/// receptacle lists), and, since the splits are by object, only the room prior for the
/// class alone (a held-out class is unknown to a train-only model), so class-level
/// knowledge such as where a stapler's desk stands could never earn its weight.
pub fn cross_source_score(
    instances: &[Instance],
    schema: &Schema,
    multipliers: &BTreeMap<String, f64>,
) -> Result<(f64, f64), WeightError> {
    let per_source = cross_source_scores(instances, schema, multipliers)?;
    Ok(mean_of(&per_source.into_values().collect::<Vec<_>>()))
}

/// [`cross_source_score`] source by source: each judged source's (every feature, class
/// alone) score, the mean of its room and location HIT@1. Two builds whose readers of one
/// source differ compare on the other sources, whose validation instances they share.
pub fn cross_source_scores(
    instances: &[Instance],
    schema: &Schema,
    multipliers: &BTreeMap<String, f64>,
) -> Result<BTreeMap<String, (f64, f64)>, WeightError> {
    use clarifind_core::corpus::original_source;
    let (room, location) = (schema.room(), schema.location());
    let mut judged: BTreeMap<&str, Vec<Instance>> = BTreeMap::new();
    for i in instances.iter().filter(|i| {
        clarifind_eval::scored(i, Split::Validation)
            && i.features
                .iter()
                .any(|f| f.type_id == room || f.type_id == location)
    }) {
        judged.entry(i.source.as_str()).or_default().push(i.clone());
    }
    let config = CooccurConfig {
        combine: Combine::Product,
        smoothing: 1.0,
        threshold: 0.65,
        shrinkage: Default::default(),
    };
    let mut scores = BTreeMap::new();
    for (source, val) in &judged {
        let counted: Vec<Instance> = instances
            .iter()
            .filter(|i| match i.split {
                None | Some(Split::Train) => true,
                Some(Split::Validation) => original_source(&i.source, &i.source_id) != *source,
                Some(Split::Test) => false,
            })
            .map(|i| {
                let mut i = i.clone();
                i.weight *= multipliers.get(&i.source).copied().unwrap_or(1.0);
                i
            })
            .filter(|i| i.weight > 0.0)
            .collect();
        // Only objects whose class the counted instances place somewhere are judged: of
        // a class no other source knows, the prediction is the room prior, and judging it
        // would tune the sources' room totals to S's floor plan, not what they know.
        let class = schema.type_id("class");
        let class_of = |i: &Instance| {
            i.features
                .iter()
                .find(|f| Some(f.type_id) == class)
                .map(|f| f.value)
        };
        let places = |i: &Instance| i.features.iter().any(|f| schema.is_target(f.type_id));
        let known: BTreeSet<_> = counted
            .iter()
            .filter(|i| places(i))
            .filter_map(class_of)
            .collect();
        let val: Vec<Instance> = val
            .iter()
            .filter(|i| class_of(i).is_none_or(|c| known.contains(&c)))
            .cloned()
            .collect();
        if val.is_empty() {
            continue;
        }
        let model = CooccurModel::build(schema.clone(), &counted, config.clone())?;
        let refs: Vec<&Instance> = val.iter().collect();
        let mean = |e: &clarifind_eval::CorpusEval| {
            let targets: Vec<f64> = [&e.room, &e.location]
                .iter()
                .filter(|t| t.instances > 0)
                .map(|t| t.hit1)
                .collect();
            (!targets.is_empty()).then(|| targets.iter().sum::<f64>() / targets.len() as f64)
        };
        let f = evaluate_corpus(&model, &val, Split::Validation)?;
        let c = evaluate_class_only(&model, &refs)?;
        let (Some(fm), Some(cm)) = (mean(&f), mean(&c)) else {
            continue;
        };
        scores.insert(source.to_string(), (fm, cm));
    }
    Ok(scores)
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

    /// Three objects: `good` places each in its room, `noise` (`noise_copies` times) in a
    /// wrong one, and `judge` holds them out in the room or, if not `judge_agrees_with_good`,
    /// in the wrong one.
    fn three_objects(
        s: &Schema,
        noise_copies: usize,
        judge_agrees_with_good: bool,
    ) -> Vec<Instance> {
        let mut v = Vec::new();
        for (class, room, wrong) in [
            ("fork", "kitchen", "garage"),
            ("toothbrush", "bathroom", "office"),
            ("pillow", "bedroom", "kitchen"),
        ] {
            v.push(inst(s, "good", class, room, Split::Train));
            for _ in 0..noise_copies {
                v.push(inst(s, "noise", class, wrong, Split::Train));
            }
            let truth = if judge_agrees_with_good { room } else { wrong };
            v.push(inst(s, "judge", class, truth, Split::Validation));
        }
        v
    }

    /// Source `good` agrees with `judge`'s held-out objects, `noise` contradicts them: the
    /// search must weight `good` over `noise`, and keep the training split's total weight.
    /// Splits are by object, as in the corpus: `noise`'s own held-out objects are others.
    #[test]
    fn sources_are_judged_by_the_others_and_stay_relative() {
        let s = Schema::default_schema();
        let mut v = three_objects(&s, 2, true);
        for (class, room) in [("cup", "garage"), ("book", "kitchen")] {
            v.push(inst(&s, "noise", class, room, Split::Validation));
        }
        // Source by source: every source with validation rooms of classes the others
        // place is judged (not `noise`: no other source has a cup or a book), the mean is
        // the score, and weighting the noise down helps the judged source it contradicts.
        let at = |noise: f64| {
            let m: BTreeMap<String, f64> = [("noise".to_string(), noise)].into();
            (
                cross_source_scores(&v, &s, &m).unwrap(),
                cross_source_score(&v, &s, &m).unwrap(),
            )
        };
        let (plain, mean) = at(1.0);
        assert_eq!(plain.keys().collect::<Vec<_>>(), ["judge"]);
        let n = plain.len() as f64;
        assert!((plain.values().map(|x| x.0).sum::<f64>() / n - mean.0).abs() < 1e-12);
        assert!((plain.values().map(|x| x.1).sum::<f64>() / n - mean.1).abs() < 1e-12);
        let (down, _) = at(0.25);
        assert!(down["judge"].0 > plain["judge"].0, "{plain:?} {down:?}");
        let choice = choose_source_weights(&[&v], &s, &|| {}).unwrap();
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

    /// Under several splits a move must help every one: where one split's held-out objects
    /// agree with `good` and another's with `noise`, neither is weighted up, though each
    /// build alone would move it (the first `good`, the second `noise`).
    #[test]
    fn a_weight_moves_only_when_it_helps_under_every_split() {
        let s = Schema::default_schema();
        let (a, b) = (three_objects(&s, 1, true), three_objects(&s, 1, false));
        let alone = |v: &[Instance]| choose_source_weights(&[v], &s, &|| {}).unwrap().multipliers;
        let (ma, mb) = (alone(&a), alone(&b));
        assert!(ma["good"] > ma["noise"], "{ma:?}");
        assert!(mb["noise"] > mb["good"], "{mb:?}");
        let both = choose_source_weights(&[&a, &b], &s, &|| {}).unwrap();
        assert!(both.multipliers.values().all(|&x| x == 1.0), "{both:?}");
        assert_eq!(both.start, both.end);
        // The reported score is the mean over the builds.
        let (fa, ca) = cross_source_score(&a, &s, &BTreeMap::new()).unwrap();
        let (fb, cb) = cross_source_score(&b, &s, &BTreeMap::new()).unwrap();
        assert!((both.start.0 - (fa + fb) / 2.0).abs() < 1e-12);
        assert!((both.start.1 - (ca + cb) / 2.0).abs() < 1e-12);
    }

    /// A held-out object whose class no other source places is not judged: its room
    /// could only come from the prior (here the kitchen, wrongly), which would make the
    /// search tune room totals. `b`'s fork is judged (kitchen, right: 1.0, not 0.5), and a
    /// source with only such objects is not judged at all.
    #[test]
    fn objects_no_other_source_knows_are_not_judged() {
        let s = Schema::default_schema();
        let v = vec![
            inst(&s, "a", "fork", "kitchen", Split::Train),
            inst(&s, "b", "fork", "kitchen", Split::Validation),
            inst(&s, "b", "teddy bear", "bedroom", Split::Validation),
            inst(&s, "c", "toothbrush", "bathroom", Split::Validation),
        ];
        let got = cross_source_scores(&v, &s, &BTreeMap::new()).unwrap();
        assert_eq!(got.keys().collect::<Vec<_>>(), ["b"], "{got:?}");
        assert_eq!(got["b"], (1.0, 1.0));
    }
}
