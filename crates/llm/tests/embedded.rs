//! The embedded GGUF engine on SmolLM2-135M-Instruct, when `scripts/fetch-smollm2.sh` has
//! fetched it (skipped otherwise: the weights are never committed).

mod common;

use clarifind_core::{Evidence, KnowledgeModel, Schema};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::{LetterEngine, LlmConfig, LlmModel};
use common::{decision_prompts, gguf, max_difference, reused_and_full};

#[test]
fn prefix_reuse_equals_full_recomputation() {
    let Some(path) = gguf() else { return };
    let mut engine = GgufEngine::load(&path).unwrap();
    let (reused, full) = reused_and_full(&mut engine);
    // The weights run dequantized to f32 on both paths: only summation order differs.
    let d = max_difference(&reused, &full);
    assert!(d < 1e-4, "reused and full differ by {d}");
    // The option letters take real probability mass after "Answer:".
    let mass: f64 = full[0].probs.iter().map(|p| p.unwrap()).sum();
    assert!(mass > 0.2, "letters get only {mass}");
}

#[test]
fn prompts_scored_together_equal_prompts_scored_alone() {
    let Some(path) = gguf() else { return };
    let engine = GgufEngine::load(&path).unwrap();
    let (prompts, letters) = decision_prompts();
    let together = engine.letter_scores(&prompts, &letters).unwrap();
    for (p, t) in prompts.iter().zip(&together) {
        let alone = engine
            .letter_scores(std::slice::from_ref(p), &letters)
            .unwrap();
        let d = max_difference(&alone, std::slice::from_ref(t));
        assert!(d < 1e-4, "alone and together differ by {d}");
    }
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
    let m = LlmModel::new(
        s.clone(),
        Box::new(engine),
        LlmConfig::default(),
        "llm:smollm2".into(),
    );
    let e = Evidence::new().with_description("a toothbrush");
    let d = m.distribution(&e, s.room()).unwrap();
    assert!((d.probs().iter().sum::<f64>() - 1.0).abs() < 1e-9);
    assert_eq!(
        m.bounded_letters(),
        0,
        "the embedded engine sees every token"
    );
}
