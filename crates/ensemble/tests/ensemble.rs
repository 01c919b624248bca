//! The ensemble over real Co-Occur models counted from the hand-labelled tiny corpus.

use clarifind_cooccur::{Combine, CooccurConfig, CooccurModel};
use clarifind_core::corpus::{read_instances, Split};
use clarifind_core::{Evidence, KnowledgeModel, Schema};
use clarifind_ensemble::{fit, Ensemble, EnsembleError, Row};
use proptest::prelude::*;
use std::path::Path;
use std::sync::Arc;

fn cooccur(schema: &Schema, combine: Combine) -> Arc<dyn KnowledgeModel> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tiny-corpus.jsonl");
    let inst = read_instances(&file, schema).unwrap();
    let config = CooccurConfig {
        combine,
        smoothing: 1.0,
        threshold: 0.6,
        shrinkage: Default::default(),
    };
    Arc::new(CooccurModel::build(schema.clone(), &inst, config).unwrap())
}

fn pair(schema: &Schema, w: (f64, f64)) -> Ensemble {
    Ensemble::new(
        "ens".into(),
        vec![
            (cooccur(schema, Combine::Product), w.0),
            (cooccur(schema, Combine::Mean), w.1),
        ],
        0.6,
    )
    .unwrap()
}

/// Evidence sets over the paper's classes, colours and materials.
fn evidence_sets(schema: &Schema) -> Vec<Evidence> {
    let f = |t: &str, v: &str| schema.feature(t, v).unwrap();
    vec![
        Evidence::new(),
        Evidence::from_features([f("class", "fork")]),
        Evidence::from_features([f("class", "toothbrush"), f("colour", "blue")]),
        Evidence::from_features([f("class", "book"), f("material", "paper")]),
        Evidence::from_features([f("class", "cup"), f("cleanliness", "dirty")]),
    ]
}

proptest! {
    /// One batch gives what one call per evidence set gives, for any weights.
    #[test]
    fn batched_equals_one_by_one(a in 0.0f64..3.0, b in 0.0f64..3.0) {
        prop_assume!(a + b > 0.0);
        let schema = Schema::paper();
        let e = pair(&schema, (a, b));
        let sets = evidence_sets(&schema);
        for q in [schema.room(), schema.location()] {
            let batch = e.distributions(&sets, q).unwrap();
            for (s, d) in sets.iter().zip(&batch) {
                let one = e.distribution(s, q).unwrap();
                for (x, y) in one.probs().iter().zip(d.probs()) {
                    prop_assert!((x - y).abs() < 1e-12);
                }
                prop_assert!((d.probs().iter().sum::<f64>() - 1.0).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn a_lone_member_at_weight_one_is_that_member() {
    let schema = Schema::paper();
    let m = cooccur(&schema, Combine::Product);
    let e = Ensemble::new("one".into(), vec![(m.clone(), 1.0)], 0.6).unwrap();
    for s in evidence_sets(&schema) {
        let (a, b) = (
            m.distribution(&s, schema.room()).unwrap(),
            e.distribution(&s, schema.room()).unwrap(),
        );
        for (x, y) in a.probs().iter().zip(b.probs()) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn bad_ensembles_are_refused() {
    let paper = Schema::paper();
    let open = Schema::default_schema();
    let a = cooccur(&paper, Combine::Product);
    let b = cooccur(&open, Combine::Product);
    let err = Ensemble::new("x".into(), vec![(a.clone(), 1.0), (b, 1.0)], 0.6)
        .err()
        .unwrap();
    assert!(matches!(err, EnsembleError::SchemaMismatch { .. }), "{err}");
    assert!(matches!(
        Ensemble::new("x".into(), vec![(a.clone(), 0.0)], 0.6).err(),
        Some(EnsembleError::AllZero)
    ));
    assert!(matches!(
        Ensemble::new("x".into(), vec![(a, f64::NAN)], 0.6).err(),
        Some(EnsembleError::BadWeight { .. })
    ));
    assert!(matches!(
        Ensemble::new("x".into(), vec![], 0.6).err(),
        Some(EnsembleError::Empty)
    ));
}

#[test]
fn fit_is_at_least_as_good_as_its_best_member() {
    let schema = Schema::paper();
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tiny-corpus.jsonl");
    let inst = read_instances(&file, &schema).unwrap();
    let members = vec![
        cooccur(&schema, Combine::Product),
        cooccur(&schema, Combine::Mean),
    ];
    let rows: Vec<Row> = inst
        .iter()
        .filter(|i| i.split.is_none_or(|s| s != Split::Train))
        .flat_map(|i| {
            let room = schema.room();
            let truths: Vec<_> = i
                .features
                .iter()
                .filter(|f| f.type_id == room)
                .map(|f| f.value)
                .collect();
            let ev = Evidence::from_features(
                i.features
                    .iter()
                    .copied()
                    .filter(|f| !schema.is_target(f.type_id)),
            );
            (!truths.is_empty()).then_some(Row {
                target: room,
                evidence: ev,
                truths,
                weight: i.weight,
            })
        })
        .collect();
    assert!(!rows.is_empty());
    let f = fit(&members, &rows).unwrap();
    let best_member = f.member_hit1.iter().cloned().fold(0.0, f64::max);
    assert!(f.hit1 >= best_member - 1e-12, "{f:?}");
    assert_eq!(f.weights.len(), 2);
    assert!(f.weights.iter().all(|w| *w >= 0.0) && f.weights.iter().sum::<f64>() > 0.0);
}
