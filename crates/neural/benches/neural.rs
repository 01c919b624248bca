//! (a) One information-gain decision of the Transformer over every queryable candidate,
//!     batched (one forward pass) against one evidence set per call, by the hand-written
//!     pass that ships and by the same network in candle's generic ops (`_candle`).
//! (b) Training throughput (examples per second) of each network on 128-example batches;
//!     the Transformer's hand-written backward pass beside candle's autograd.
//!
//! Threads: rayon's pool, `RAYON_NUM_THREADS` (both paths). `bench/compare.sh` runs this
//! at 1 and 2 threads beside the PyTorch reference and prints the ratios.
//!
//! Untrained networks with the shipped default hyper-parameters and a fixed seed: the
//! work per call does not depend on the weights. Each is measured with the paper's closed
//! schema (140 values) and the open household schema (about 1,900 values), in one run, so
//! the cost of the larger embedding tables is a ratio. `cargo bench -p clarifind-neural`.

use clarifind_core::clarify::{candidate_types, information_gains, MAX_HYPOTHETICAL_ANSWERS};
use clarifind_core::corpus::{read_instances, Instance, Split};
use clarifind_core::{
    AnswerPrior, Distribution, Evidence, KnowledgeError, KnowledgeModel, Schema, TypeId,
};
use clarifind_neural::adam::Adam;
use clarifind_neural::average::WeightAverage;
use clarifind_neural::batch::{known, normalise};
use clarifind_neural::file::AnyNetwork;
use clarifind_neural::init::{default_rule, initialise};
use clarifind_neural::nalp::NalpConfig;
use clarifind_neural::transformer::{Transformer, TransformerConfig};
use clarifind_neural::tucker::TuckerConfig;
use clarifind_neural::{Network, NetworkKind};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::SeedableRng;
use std::path::Path;

/// The same model, asked one evidence set at a time.
struct OneByOne<'a>(&'a dyn KnowledgeModel);

impl KnowledgeModel for OneByOne<'_> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn schema(&self) -> &Schema {
        self.0.schema()
    }
    fn distributions(
        &self,
        e: &[Evidence],
        q: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        e.iter()
            .map(|x| Ok(self.0.distributions(std::slice::from_ref(x), q)?.remove(0)))
            .collect()
    }
}

/// The Transformer through candle's generic ops (`Transformer::reference_scores`).
struct CandleOps<'a>(&'a Transformer);

impl KnowledgeModel for CandleOps<'_> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn schema(&self) -> &Schema {
        self.0.schema()
    }
    fn distributions(
        &self,
        e: &[Evidence],
        q: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        let rows: Vec<_> = e.iter().map(|x| (known(x, q), q)).collect();
        let scores = self
            .0
            .reference_scores(&rows, q)
            .map_err(|e| KnowledgeError::Backend {
                model: "transformer".into(),
                message: e.to_string(),
            })?;
        scores.iter().map(|s| normalise("transformer", s)).collect()
    }
}

/// The two vocabularies measured: the paper's and the open one.
fn schemas() -> [(&'static str, Schema); 2] {
    [
        ("paper", Schema::paper()),
        ("open", Schema::default_schema()),
    ]
}

fn network(kind: NetworkKind, s: &Schema) -> AnyNetwork {
    let cfg = match kind {
        NetworkKind::Transformer => serde_json::to_value(TransformerConfig::default()),
        NetworkKind::Nalp => serde_json::to_value(NalpConfig::default()),
        NetworkKind::Tucker => serde_json::to_value(TuckerConfig::default()),
    }
    .expect("configs serialise");
    let net = AnyNetwork::build(kind, s, &cfg, 0.5).expect("default config builds");
    initialise(&net.parameters(), 0, &default_rule).expect("init");
    net
}

/// Multiply-adds ×2 of one Transformer row with `l` tokens (attention, feed-forward,
/// head and the scoring against every value).
fn transformer_flops(c: &TransformerConfig, l: usize, values: usize) -> f64 {
    let (d, f, l) = (c.d_model as f64, c.feed_forward as f64, l as f64);
    let layer =
        2.0 * l * d * 3.0 * d + 2.0 * 2.0 * l * l * d + 2.0 * l * d * d + 2.0 * 2.0 * l * d * f;
    c.layers as f64 * layer + 2.0 * d * d + 2.0 * d * values as f64
}

fn information_gain_decision(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("information_gain_decision");
    g.sample_size(20);
    for (label, s) in schemas() {
        let net = network(NetworkKind::Transformer, &s);
        let model = net.as_model();
        // "the silver fork": class and colour known; room unknown.
        let evidence = Evidence::from_features([
            s.feature("class", "fork").expect("schema has fork"),
            s.feature("colour", "silver").expect("schema has silver"),
        ]);
        let query = s.room();
        let current = model.distribution(&evidence, query).expect("prediction");
        let candidates = candidate_types(&s, &evidence, &[]);
        // Types with more values are asked through their most probable ones only.
        let rows: usize = candidates
            .iter()
            .map(|&t| s.num_values(t).min(MAX_HYPOTHETICAL_ANSWERS))
            .sum();
        let flops =
            rows as f64 * transformer_flops(&TransformerConfig::default(), 4, s.total_values());
        eprintln!(
            "information-gain decision ({label} schema, {} values): {} candidate types, {rows} hypothetical evidence sets, {:.1} MFLOP per decision",
            s.total_values(),
            candidates.len(),
            flops / 1e6
        );
        g.bench_function(format!("transformer_batched/{label}"), |b| {
            b.iter(|| {
                information_gains(
                    model,
                    &evidence,
                    query,
                    &current,
                    &candidates,
                    AnswerPrior::Uniform,
                )
                .expect("gains")
            })
        });
        let single = OneByOne(model);
        g.bench_function(format!("transformer_one_by_one/{label}"), |b| {
            b.iter(|| {
                information_gains(
                    &single,
                    &evidence,
                    query,
                    &current,
                    &candidates,
                    AnswerPrior::Uniform,
                )
                .expect("gains")
            })
        });
        let AnyNetwork::Transformer(t) = &net else {
            unreachable!("built as a Transformer")
        };
        let candle = CandleOps(t);
        g.bench_function(format!("transformer_batched_candle/{label}"), |b| {
            b.iter(|| {
                information_gains(
                    &candle,
                    &evidence,
                    query,
                    &current,
                    &candidates,
                    AnswerPrior::Uniform,
                )
                .expect("gains")
            })
        });
        if label == "open" {
            // The same decision through the wrapper every dialogue puts around its model
            // (`OneOfMixture`: evidence without a kind goes through as it is), and for a
            // kind of thing, "the silver toiletries": five classes, each asked in turn.
            let wrapped = clarifind_core::OneOfMixture::new(
                network(NetworkKind::Transformer, &s).into_model(),
            );
            g.bench_function(format!("transformer_batched_wrapped/{label}"), |b| {
                b.iter(|| {
                    information_gains(
                        &wrapped,
                        &evidence,
                        query,
                        &current,
                        &candidates,
                        AnswerPrior::Uniform,
                    )
                    .expect("gains")
                })
            });
            let mut kind = Evidence::from_features([s
                .feature("colour", "silver")
                .expect("schema has silver")]);
            kind.set_one_of(
                ["deodorant", "shampoo", "soap", "toilet paper", "toothbrush"]
                    .map(|c| s.feature("class", c).expect("schema has the toiletries")),
            );
            let kind_current = wrapped.distribution(&kind, query).expect("prediction");
            let kind_candidates = candidate_types(&s, &kind, &[]);
            g.bench_function(format!("transformer_batched_kind_of_five/{label}"), |b| {
                b.iter(|| {
                    information_gains(
                        &wrapped,
                        &kind,
                        query,
                        &kind_current,
                        &kind_candidates,
                        AnswerPrior::Uniform,
                    )
                    .expect("gains")
                })
            });
        }
        let candle_single = OneByOne(&candle);
        g.bench_function(format!("transformer_one_by_one_candle/{label}"), |b| {
            b.iter(|| {
                information_gains(
                    &candle_single,
                    &evidence,
                    query,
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

/// The hand-labelled tiny corpus: its values are the paper's, so both schemas read it and
/// both networks see the same batch.
fn corpus(s: &Schema) -> Vec<Instance> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    read_instances(&root.join("fixtures/tiny-corpus.jsonl"), s).expect("corpus reads")
}

fn training_throughput(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("training_step_128");
    g.sample_size(10);
    g.throughput(Throughput::Elements(128));
    for (label, s) in schemas() {
        let instances = corpus(&s);
        let train: Vec<&Instance> = instances
            .iter()
            .filter(|i| i.split.is_none_or(|x| x == Split::Train))
            .collect();
        for kind in [
            NetworkKind::Transformer,
            NetworkKind::Tucker,
            NetworkKind::Nalp,
        ] {
            let net = network(kind, &s);
            let mut adam = Adam::new(net.parameters(), 1e-4, 1.0).expect("adam");
            let mut rng = rand::rngs::StdRng::seed_from_u64(0);
            macro_rules! step {
                ($n:expr) => {{
                    let ex = $n.examples(&train);
                    let batch: Vec<_> = ex.iter().cycle().take(128).cloned().collect();
                    g.bench_function(format!("{}/{label}", kind.name()), |b| {
                        b.iter(|| {
                            let (_, grads) = $n.loss_and_gradients(&batch, &mut rng).expect("loss");
                            adam.step(&grads).expect("step")
                        })
                    });
                    if kind == NetworkKind::Transformer {
                        // The same step with Polyak averaging: the moving average's update
                        // after every Adam step is what `--average-decay` adds.
                        let mut average =
                            WeightAverage::new(net.parameters(), 0.9995).expect("average");
                        g.bench_function(format!("transformer_averaged/{label}"), |b| {
                            b.iter(|| {
                                let (_, grads) =
                                    $n.loss_and_gradients(&batch, &mut rng).expect("loss");
                                adam.step(&grads).expect("step");
                                average.update().expect("average")
                            })
                        });
                        g.bench_function(format!("transformer_candle/{label}"), |b| {
                            b.iter(|| {
                                let loss = $n.loss(&batch, &mut rng).expect("loss");
                                adam.step(&loss.backward().expect("backward"))
                                    .expect("step")
                            })
                        });
                    }
                }};
            }
            match &net {
                AnyNetwork::Transformer(n) => step!(n),
                AnyNetwork::Tucker(n) => step!(n),
                AnyNetwork::Nalp(n) => step!(n),
            }
        }
    }
    g.finish();
}

criterion_group!(benches, information_gain_decision, training_throughput);
criterion_main!(benches);
