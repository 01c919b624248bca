//! The Transformer's hand-written pass (`clarifind_neural::fast`, used for every decision
//! and training step) held to the same network in candle's ops: the scores of both paths,
//! and the hand-written gradients against candle's autograd, on random weights, rows of
//! different lengths in one batch, and both vocabularies.

use clarifind_core::corpus::{read_instances, Instance, Split};
use clarifind_core::{Evidence, Feature, KnowledgeModel, Schema, TypeId};
use clarifind_neural::init::{default_rule, initialise};
use clarifind_neural::transformer::{Transformer, TransformerConfig};
use clarifind_neural::Network;
use rand::SeedableRng;
use std::path::Path;

fn network(s: &Schema, dropout: f64, layers: usize) -> Transformer {
    let config = TransformerConfig {
        dropout,
        layers,
        ..TransformerConfig::default()
    };
    let net = Transformer::new(s, config, 0.5).expect("builds");
    initialise(&net.parameters(), 7, &default_rule).expect("init");
    net
}

fn feature(s: &Schema, t: &str, v: &str) -> Feature {
    s.feature(t, v)
        .unwrap_or_else(|| panic!("schema has {t} = {v}"))
}

/// Rows of 1 to 5 tokens, mixed in one batch: the fast path packs them without padding.
fn rows(s: &Schema) -> Vec<(Vec<Feature>, TypeId)> {
    let fork = feature(s, "class", "fork");
    let silver = feature(s, "colour", "silver");
    let metal = feature(s, "material", "metal");
    let dirty = feature(s, "cleanliness", "dirty");
    vec![
        (vec![], s.room()),
        (vec![fork], s.room()),
        (vec![fork, silver], s.room()),
        (vec![fork, silver, metal, dirty], s.room()),
        (vec![silver, dirty], s.room()),
    ]
}

fn corpus(s: &Schema) -> Vec<Instance> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    read_instances(&root.join("fixtures/tiny-corpus.jsonl"), s).expect("corpus reads")
}

#[test]
fn fast_scores_equal_candle_scores() {
    for s in [Schema::paper(), Schema::default_schema()] {
        for layers in [1, 2] {
            let net = network(&s, 0.1, layers);
            let r = rows(&s);
            let reference = net.reference_scores(&r, s.room()).expect("reference");
            let evidence: Vec<Evidence> = r
                .iter()
                .map(|(f, _)| Evidence::from_features(f.iter().copied()))
                .collect();
            let fast = net.distributions(&evidence, s.room()).expect("fast");
            for (i, (a, b)) in fast.iter().zip(&reference).enumerate() {
                let total: f64 = b.iter().map(|&x| f64::from(x)).sum();
                for (j, (p, q)) in a.probs().iter().zip(b).enumerate() {
                    let q = f64::from(*q) / total;
                    assert!((p - q).abs() < 1e-6, "row {i} value {j}: {p} vs {q}");
                }
            }
        }
    }
}

#[test]
fn batched_rows_equal_one_by_one_rows() {
    let s = Schema::default_schema();
    let net = network(&s, 0.1, 2);
    let evidence: Vec<Evidence> = rows(&s)
        .iter()
        .map(|(f, _)| Evidence::from_features(f.iter().copied()))
        .collect();
    let batched = net.distributions(&evidence, s.location()).expect("batched");
    for (e, b) in evidence.iter().zip(&batched) {
        let one = net.distribution(e, s.location()).expect("one");
        for (p, q) in one.probs().iter().zip(b.probs()) {
            assert!((p - q).abs() < 1e-6, "{p} vs {q}");
        }
    }
}

#[test]
fn hand_written_gradients_equal_autograd() {
    for s in [Schema::paper(), Schema::default_schema()] {
        // No dropout: both paths then compute the same function.
        let net = network(&s, 0.0, 2);
        let instances = corpus(&s);
        let train: Vec<&Instance> = instances
            .iter()
            .filter(|i| i.split.is_none_or(|x| x == Split::Train))
            .collect();
        let batch: Vec<_> = net.examples(&train).into_iter().take(40).collect();
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let loss = net.loss(&batch, &mut rng).expect("loss");
        let expected = f64::from(loss.to_scalar::<f32>().expect("scalar"));
        let autograd = loss.backward().expect("backward");
        let (value, fast) = net.loss_and_gradients(&batch, &mut rng).expect("fast");
        assert!(
            (value - expected).abs() < 1e-5,
            "loss {value} vs {expected}"
        );
        for (name, var) in net.parameters() {
            let a: Vec<f32> = autograd
                .get(var.as_tensor())
                .map(|g| g.flatten_all().and_then(|g| g.to_vec1()).expect("grad"))
                .unwrap_or_else(|| vec![0.0; var.as_tensor().elem_count()]);
            let b: Vec<f32> = fast
                .get(var.as_tensor())
                .unwrap_or_else(|| panic!("no fast gradient for {name}"))
                .flatten_all()
                .and_then(|g| g.to_vec1())
                .expect("grad");
            let scale = a.iter().fold(0f32, |m, x| m.max(x.abs())).max(1e-6);
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-4 * scale + 1e-7,
                    "{name}[{i}]: autograd {x}, by hand {y} (largest {scale})"
                );
            }
        }
    }
}

#[test]
fn dropout_is_seeded_and_changes_the_loss() {
    let s = Schema::paper();
    let net = network(&s, 0.1, 2);
    let instances = corpus(&s);
    let all: Vec<&Instance> = instances.iter().collect();
    let batch: Vec<_> = net.examples(&all);
    let run = |seed| {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        net.loss_and_gradients(&batch, &mut rng).expect("loss").0
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}
