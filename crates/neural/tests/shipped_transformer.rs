//! The shipped Transformer (`models/transformer.json`) answers as it did before the
//! hand-written pass: its distributions on the pinned evidence sets, written by the candle
//! reference path (`examples/pin_transformer.rs`), to 1e-5, one set per call and batched.

use clarifind_core::Evidence;
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct Pins {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    features: Vec<(String, String)>,
    query: String,
    probabilities: Vec<f64>,
}

#[test]
fn shipped_transformer_matches_its_pins() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let pins: Pins = serde_json::from_str(
        &std::fs::read_to_string(root.join("tests/fixtures/shipped-transformer.json"))
            .expect("pins read"),
    )
    .expect("pins parse");
    let model = clarifind_neural::load(&root.join("../../models/transformer.json"))
        .expect("shipped Transformer loads");
    let s = model.schema().clone();
    let evidence = |case: &Case| {
        Evidence::from_features(case.features.iter().map(|(t, v)| {
            s.feature(t, v)
                .unwrap_or_else(|| panic!("schema lacks {t} = {v}"))
        }))
    };
    for case in &pins.cases {
        let q = s.type_id(&case.query).expect("query type");
        let p = model
            .distribution(&evidence(case), q)
            .expect("distribution");
        assert_eq!(p.len(), case.probabilities.len());
        for (i, (a, b)) in p.probs().iter().zip(&case.probabilities).enumerate() {
            assert!(
                (a - b).abs() < 1e-5,
                "{:?} → {}: value {i} is {a}, pinned {b}",
                case.features,
                case.query
            );
        }
    }
    // The cases of each query type in one call.
    for query in ["room", "location"] {
        let cases: Vec<&Case> = pins.cases.iter().filter(|c| c.query == query).collect();
        let sets: Vec<Evidence> = cases.iter().map(|c| evidence(c)).collect();
        let q = s.type_id(query).expect("query type");
        let batched = model.distributions(&sets, q).expect("batched");
        for (p, case) in batched.iter().zip(&cases) {
            for (a, b) in p.probs().iter().zip(&case.probabilities) {
                assert!((a - b).abs() < 1e-5, "batched: {a} vs pinned {b}");
            }
        }
    }
}
