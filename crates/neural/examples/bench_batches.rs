//! Writes the exact token batches that `cargo bench -p clarifind-neural` feeds the
//! Transformer, as JSON, so that the PyTorch reference in `bench/` runs the same shapes on
//! the same token ids: the evidence sets of one information-gain decision ("the silver
//! fork", room stage) and the 128-example training batch of the tiny corpus, for the
//! paper's schema and the open one.
//!
//! `cargo run --release -p clarifind-neural --example bench_batches -- OUT.json`

use clarifind_core::clarify::{candidate_types, information_gains};
use clarifind_core::corpus::{read_instances, Instance, Split};
use clarifind_core::{
    AnswerPrior, Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId,
};
use clarifind_neural::batch::{known, Vocab};
use clarifind_neural::transformer::{Transformer, TransformerConfig};
use clarifind_neural::Network;
use serde_json::json;
use std::path::Path;
use std::sync::Mutex;

/// Answers through the model and keeps every batch it was asked.
struct Recorder<'a> {
    model: &'a dyn KnowledgeModel,
    calls: Mutex<Vec<(Vec<Evidence>, TypeId)>>,
}

impl KnowledgeModel for Recorder<'_> {
    fn name(&self) -> String {
        self.model.name()
    }
    fn schema(&self) -> &Schema {
        self.model.schema()
    }
    fn distributions(
        &self,
        e: &[Evidence],
        q: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        if let Ok(mut calls) = self.calls.lock() {
            calls.push((e.to_vec(), q));
        }
        self.model.distributions(e, q)
    }
}

/// One row as the network reads it: the query token `(query, MASK)`, then the known pairs.
fn row(vocab: &Vocab, features: &[clarifind_core::Feature], query: TypeId) -> serde_json::Value {
    let mut types = vec![query.0];
    let mut values = vec![vocab.mask_value()];
    for f in features {
        types.push(f.type_id.0);
        values.push(vocab.flat(*f));
    }
    json!({ "types": types, "values": values, "query": query.0 })
}

fn batches(s: &Schema) -> anyhow::Result<serde_json::Value> {
    let vocab = Vocab::new(s);
    let net = Transformer::new(s, TransformerConfig::default(), 0.5)?;
    let evidence = Evidence::from_features([
        s.feature("class", "fork")
            .ok_or_else(|| anyhow::anyhow!("no fork"))?,
        s.feature("colour", "silver")
            .ok_or_else(|| anyhow::anyhow!("no silver"))?,
    ]);
    let query = s.room();
    let current = net.distribution(&evidence, query)?;
    let recorder = Recorder {
        model: &net,
        calls: Mutex::new(Vec::new()),
    };
    let candidates = candidate_types(s, &evidence, &[]);
    information_gains(
        &recorder,
        &evidence,
        query,
        &current,
        &candidates,
        AnswerPrior::Uniform,
    )?;
    let calls: Vec<serde_json::Value> = recorder
        .calls
        .lock()
        .map_err(|_| anyhow::anyhow!("recorder poisoned"))?
        .iter()
        .map(|(sets, q)| {
            let rows: Vec<_> = sets
                .iter()
                .map(|e| row(&vocab, &known(e, *q), *q))
                .collect();
            json!({ "query": q.0, "rows": rows })
        })
        .collect();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let instances = read_instances(&root.join("fixtures/tiny-corpus.jsonl"), s)?;
    let train: Vec<&Instance> = instances
        .iter()
        .filter(|i| i.split.is_none_or(|x| x == Split::Train))
        .collect();
    let examples = net.examples(&train);
    let training: Vec<_> = examples
        .iter()
        .cycle()
        .take(128)
        .map(|e| {
            let mut r = row(&vocab, &e.known, e.query);
            r["targets"] = json!(e.targets);
            r["weight"] = json!(e.weight);
            r
        })
        .collect();
    Ok(json!({
        "num_types": vocab.num_types,
        "num_values": vocab.num_values,
        "offsets": vocab.offsets,
        "sizes": vocab.sizes,
        "decision": calls,
        "training": training,
    }))
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("usage: bench_batches OUT.json"))?;
    let doc = json!({
        "config": TransformerConfig::default(),
        "paper": batches(&Schema::paper())?,
        "open": batches(&Schema::default_schema())?,
    });
    std::fs::write(&out, serde_json::to_string(&doc)?)?;
    eprintln!("wrote {out}");
    Ok(())
}
