//! KV-cache reuse against full recomputation with the GGUF weights dequantized to f32
//! (`CANDLE_DEQUANTIZE_ALL=1`, set before the model loads; alone in this test binary so no
//! other thread reads the environment meanwhile).

use clarifind_core::{Evidence, Origin, Schema};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::prompt::{build, letter};
use clarifind_llm::LetterEngine;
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
fn kv_cache_reuse_equals_full_recomputation_in_f32() {
    let Some(path) = gguf() else { return };
    std::env::set_var("CANDLE_DEQUANTIZE_ALL", "1");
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
    for (a, b) in reused.iter().zip(&full) {
        for (x, y) in a.probs.iter().zip(&b.probs) {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!((x - y).abs() < 1e-4, "reused {x} vs full {y}");
        }
    }
    // The option letters take real probability mass after "Answer:".
    let mass: f64 = full[0].probs.iter().map(|p| p.unwrap()).sum();
    assert!(mass > 0.2, "letters get only {mass}");
}
