//! Shared by the LLM tests: SmolLM2 when fetched, a llama-server ([`server`]), and one
//! information-gain decision's prompts, scored with and without reuse of their prefix.
#![allow(dead_code)] // each test binary uses its own part of these helpers

use clarifind_core::{Evidence, Origin, Schema};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::prompt::{build, letter, Prompt};
use clarifind_llm::{LetterEngine, LetterScores};
use std::path::PathBuf;

pub mod server;

pub fn gguf() -> Option<PathBuf> {
    server::smollm2(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// Three hypothetical answers of one decision (a shared prefix, different last turns),
/// scored with prefix reuse and with full recomputation.
pub fn reused_and_full(engine: &mut GgufEngine) -> (Vec<LetterScores>, Vec<LetterScores>) {
    let (prompts, letters) = decision_prompts();
    engine.reuse_prefix = true;
    let reused = engine.letter_scores(&prompts, &letters).unwrap();
    engine.reuse_prefix = false;
    let full = engine.letter_scores(&prompts, &letters).unwrap();
    (reused, full)
}

/// The prompts of three hypothetical answers for "the silver fork" at the room stage, and
/// the option letters.
pub fn decision_prompts() -> (Vec<Prompt>, Vec<String>) {
    let s = Schema::default_schema();
    let mut base = Evidence::new().with_description("the silver fork");
    base.push(s.feature("class", "fork").unwrap(), Origin::Description);
    let n = s.num_values(s.room());
    let order: Vec<usize> = (0..n).collect();
    let prompts: Vec<_> = ["clean", "dirty"]
        .iter()
        .map(|v| base.with(s.feature("cleanliness", v).unwrap(), Origin::Hypothetical))
        .chain([base.with(
            s.feature("material", "metal").unwrap(),
            Origin::Hypothetical,
        )])
        .map(|e| build(&s, &e, s.room(), &order))
        .collect();
    let letters: Vec<String> = (0..n).map(letter).collect();
    (prompts, letters)
}

pub fn max_difference(a: &[LetterScores], b: &[LetterScores]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.probs.iter().zip(&y.probs))
        .map(|(p, q)| (p.unwrap_or(0.0) - q.unwrap_or(0.0)).abs())
        .fold(0.0, f64::max)
}
