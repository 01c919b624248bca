//! KV-cache reuse against full recomputation with the GGUF weights dequantized to f32
//! (`CANDLE_DEQUANTIZE_ALL=1`, set before the model loads; alone in this test binary so no
//! other thread reads the environment meanwhile).

mod common;

use clarifind_llm::embedded::GgufEngine;
use common::{gguf, max_difference, reused_and_full};

#[test]
fn kv_cache_reuse_equals_full_recomputation_in_f32() {
    let Some(path) = gguf() else { return };
    std::env::set_var("CANDLE_DEQUANTIZE_ALL", "1");
    let mut engine = GgufEngine::load(&path).unwrap();
    let (reused, full) = reused_and_full(&mut engine);
    let d = max_difference(&reused, &full);
    assert!(d < 1e-4, "reused and full differ by {d}");
}
