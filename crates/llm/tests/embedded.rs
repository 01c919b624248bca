//! The embedded GGUF engine on SmolLM2-135M-Instruct, when `scripts/fetch-smollm2.sh` has
//! fetched it (skipped otherwise: the weights are never committed).

use clarifind_core::{Evidence, KnowledgeModel, Origin, Schema};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::prompt::{build, letter};
use clarifind_llm::{LetterEngine, LlmConfig, LlmModel};
use std::path::PathBuf;

fn gguf() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/llm/SmolLM2-135M-Instruct.Q4_1.gguf");
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipped: {} absent (scripts/fetch-smollm2.sh)", p.display());
        None
    }
}

#[test]
fn kv_cache_reuse_equals_full_recomputation() {
    let Some(path) = gguf() else { return };
    let s = Schema::default_schema();
    let mut engine = GgufEngine::load(&path).unwrap();
    let mut base = Evidence::new().with_description("the silver fork");
    base.push(s.feature("class", "fork").unwrap(), Origin::Description);
    let n = s.num_values(s.room());
    let order: Vec<usize> = (0..n).collect();
    // Three hypothetical answers of one decision: a shared prefix, different last turns.
    let prompts: Vec<_> = ["clean", "dirty"]
        .iter()
        .map(|v| base.with(s.feature("cleanliness", v).unwrap(), Origin::Hypothetical))
        .chain([base.with(s.feature("material", "metal").unwrap(), Origin::Hypothetical)])
        .map(|e| build(&s, &e, s.room(), &order))
        .collect();
    let letters: Vec<String> = (0..n).map(letter).collect();
    engine.reuse_prefix = true;
    let reused = engine.letter_scores(&prompts, &letters).unwrap();
    engine.reuse_prefix = false;
    let full = engine.letter_scores(&prompts, &letters).unwrap();
    // candle's quantized CPU kernels take other code paths for one row than for many, so
    // with Q4_1 weights the two differ by kernel numerics (seen: up to 0.034); with exact
    // f32 weights they agree to 1e-4 (tests/embedded_f32.rs).
    for (a, b) in reused.iter().zip(&full) {
        for (x, y) in a.probs.iter().zip(&b.probs) {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!((x - y).abs() < 0.05, "reused {x} vs full {y}");
        }
    }
    // The option letters take real probability mass after "Answer:".
    let mass: f64 = full[0].probs.iter().map(|p| p.unwrap()).sum();
    assert!(mass > 0.2, "letters get only {mass}");
}

#[test]
fn smollm2_gives_a_distribution_over_rooms() {
    let Some(path) = gguf() else { return };
    let s = Schema::default_schema();
    let engine = GgufEngine::load(&path).unwrap();
    // The tokenizer has no prefix space: "Answer:" is the same tokens alone or in a text.
    let a = engine.encode("Answer:").unwrap();
    let b = engine.encode("x\nAnswer:").unwrap();
    assert!(b.ends_with(&a), "{a:?} vs {b:?}");
    let m = LlmModel::new(s.clone(), Box::new(engine), LlmConfig::default(), "llm:smollm2".into());
    let e = Evidence::new().with_description("a toothbrush");
    let d = m.distribution(&e, s.room()).unwrap();
    assert!((d.probs().iter().sum::<f64>() - 1.0).abs() < 1e-9);
    assert_eq!(m.bounded_letters(), 0, "the embedded engine sees every token");
}
