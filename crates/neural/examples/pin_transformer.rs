//! Writes the pins that `tests/shipped_transformer.rs` holds the shipped Transformer to:
//! its distributions on a few evidence sets, computed by the candle reference path
//! (`Transformer::reference_scores`, the network in candle's generic ops as it ran before
//! the hand-written pass). Rerun after shipping a retrained `models/transformer.json`:
//!
//! `cargo run --release -p clarifind-neural --example pin_transformer -- models/transformer.json crates/neural/tests/fixtures/shipped-transformer.json`

use anyhow::{anyhow, Context};
use clarifind_core::Evidence;
use clarifind_neural::batch::{known, normalise};
use clarifind_neural::file::{load_network, AnyNetwork};
use serde_json::json;
use std::path::PathBuf;

/// (features, query type): sparse and full descriptions, room and location stages.
const CASES: &[(&[(&str, &str)], &str)] = &[
    (&[], "room"),
    (&[("class", "fork")], "room"),
    (&[("class", "fork"), ("colour", "silver")], "room"),
    (&[("class", "toothbrush")], "room"),
    (&[("class", "book"), ("colour", "white")], "room"),
    (&[("class", "chair"), ("reference object", "car")], "room"),
    (
        &[
            ("class", "cup"),
            ("cleanliness", "dirty"),
            ("fullness", "empty"),
        ],
        "room",
    ),
    (&[("class", "fork"), ("room", "kitchen")], "location"),
    (
        &[
            ("class", "book"),
            ("room", "bedroom"),
            ("material", "paper"),
        ],
        "location",
    ),
    (&[("class", "towel")], "room"),
];

fn main() -> anyhow::Result<()> {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [model, out] = args.as_slice() else {
        return Err(anyhow!("usage: pin_transformer MODEL.json OUT.json"));
    };
    let (net, _) = load_network(model).with_context(|| format!("loading {}", model.display()))?;
    let AnyNetwork::Transformer(t) = net else {
        return Err(anyhow!("{} is not a Transformer", model.display()));
    };
    let s = clarifind_core::KnowledgeModel::schema(&t).clone();
    let mut cases = Vec::new();
    for (features, query) in CASES {
        let fs = features
            .iter()
            .map(|(ty, v)| {
                s.feature(ty, v)
                    .ok_or_else(|| anyhow!("schema lacks {ty} = {v}"))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let q = s
            .type_id(query)
            .ok_or_else(|| anyhow!("schema lacks {query}"))?;
        let e = Evidence::from_features(fs);
        let scores = t.reference_scores(&[(known(&e, q), q)], q)?;
        let p = normalise("transformer", &scores[0])?;
        cases.push(json!({ "features": features, "query": query, "probabilities": p.probs() }));
    }
    let doc = json!({ "model": model.display().to_string(), "cases": cases });
    std::fs::write(out, serde_json::to_string_pretty(&doc)? + "\n")?;
    eprintln!("wrote {} pins to {}", CASES.len(), out.display());
    Ok(())
}
