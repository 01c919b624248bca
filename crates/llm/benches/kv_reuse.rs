//! One information-gain decision of the embedded SmolLM2 engine, with and without reuse of
//! the common prompt prefix's KV cache: "the silver fork", room stage, class and colour
//! known, so material, reference object, fullness and cleanliness are scored: 32
//! hypothetical prompts.
//! Needs `scripts/fetch-smollm2.sh`; without the model it measures nothing.
//! `cargo bench -p clarifind-llm`; the weights run dequantized to f32 (`decoder.rs`).

use clarifind_core::clarify::{candidate_types, information_gains};
use clarifind_core::{AnswerPrior, Evidence, KnowledgeModel, Origin, Schema};
use clarifind_llm::embedded::GgufEngine;
use clarifind_llm::{LlmConfig, LlmModel};
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn decision(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/llm/SmolLM2-135M-Instruct.Q4_1.gguf");
    if !path.exists() {
        eprintln!(
            "skipped: {} absent (scripts/fetch-smollm2.sh)",
            path.display()
        );
        return;
    }
    let s = Schema::default_schema();
    let mut e = Evidence::new().with_description("the silver fork");
    e.push(
        s.feature("class", "fork").expect("fork"),
        Origin::Description,
    );
    e.push(
        s.feature("colour", "silver").expect("silver"),
        Origin::Description,
    );
    let candidates = candidate_types(&s, &e, &[]);
    let mut g = c.benchmark_group("llm_information_gain_decision");
    g.sample_size(10);
    for reuse in [true, false] {
        let mut engine = GgufEngine::load(&path).expect("gguf loads");
        engine.reuse_prefix = reuse;
        let m = LlmModel::new(
            s.clone(),
            Box::new(engine),
            LlmConfig::default(),
            "llm:smollm2".into(),
        );
        let current = m.distribution(&e, s.room()).expect("prediction");
        let name = if reuse {
            "smollm2_prefix_reuse"
        } else {
            "smollm2_full_recompute"
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                information_gains(
                    &m,
                    &e,
                    s.room(),
                    &current,
                    &candidates,
                    AnswerPrior::Uniform,
                )
                .expect("gains")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, decision);
criterion_main!(benches);
