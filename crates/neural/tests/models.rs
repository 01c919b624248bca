//! Every neural model on a tiny corpus where the answer is forced: toothbrushes are always
//! in the bathroom on the sink, forks in the kitchen on the counter, books in the bedroom
//! on the bedside table. Small dimensions and a high learning rate keep each training to
//! a second or two.

use clarifind_core::corpus::{Instance, Split};
use clarifind_core::{Evidence, KnowledgeModel, Schema};
use clarifind_neural::file::{load, save, AnyNetwork, NeuralFile, FORMAT, VERSION};
use clarifind_neural::init::{default_rule, initialise};
use clarifind_neural::train::{train, TrainConfig};
use clarifind_neural::{Network, NetworkKind};
use rand::SeedableRng;
use serde_json::json;

/// The paper's schema: small enough for networks trained in seconds; the networks
/// do not depend on the vocabulary's size.
fn schema() -> Schema {
    Schema::paper()
}

fn forced_corpus(s: &Schema) -> Vec<Instance> {
    let rows: &[&[(&str, &str)]] = &[
        &[
            ("class", "toothbrush"),
            ("room", "bathroom"),
            ("location", "sink"),
            ("material", "plastic"),
        ],
        &[
            ("class", "toothbrush"),
            ("room", "bathroom"),
            ("location", "sink"),
            ("colour", "blue"),
        ],
        &[
            ("class", "fork"),
            ("room", "kitchen"),
            ("location", "counter"),
            ("material", "metal"),
        ],
        &[
            ("class", "fork"),
            ("room", "kitchen"),
            ("location", "counter"),
            ("colour", "silver"),
        ],
        &[
            ("class", "book"),
            ("room", "bedroom"),
            ("location", "bedside table"),
            ("material", "paper"),
        ],
        &[
            ("class", "book"),
            ("room", "bedroom"),
            ("location", "bedside table"),
            ("colour", "white"),
        ],
    ];
    let mut out = Vec::new();
    for copy in 0..4 {
        for (i, r) in rows.iter().enumerate() {
            out.push(Instance {
                features: r.iter().map(|(t, v)| s.feature(t, v).unwrap()).collect(),
                weight: 1.0,
                source: "test".into(),
                source_id: format!("{copy}-{i}"),
                split: Some(if copy == 3 {
                    Split::Validation
                } else {
                    Split::Train
                }),
            });
        }
    }
    out
}

fn small_config(kind: NetworkKind) -> serde_json::Value {
    match kind {
        NetworkKind::Transformer => {
            json!({"d_model": 32, "heads": 4, "layers": 1, "feed_forward": 64, "dropout": 0.0, "label_smoothing": 0.1})
        }
        NetworkKind::Nalp => json!({"dim": 16, "filters": 4, "g_hidden": 32, "negatives": 4}),
        NetworkKind::Tucker => {
            json!({"entity_dim": 32, "relation_dim": 8, "input_dropout": 0.0, "hidden_dropout1": 0.0, "hidden_dropout2": 0.0, "label_smoothing": 0.1})
        }
    }
}

fn train_cfg(epochs: usize) -> TrainConfig {
    TrainConfig {
        learning_rate: 1e-2,
        batch_size: 8,
        max_epochs: epochs,
        patience: epochs,
        clip: 1.0,
        seed: 7,
        all_splits: false,
        average_decay: None,
    }
}

/// The corpus validation split, scored as `clarifind train` scores it.
fn validation(
    corpus: &[clarifind_core::corpus::Instance],
) -> impl FnMut(
    &dyn clarifind_core::KnowledgeModel,
) -> Result<clarifind_core::metrics::StageScores, clarifind_core::KnowledgeError>
       + '_ {
    move |m| {
        let e =
            clarifind_eval::evaluate_corpus(m, corpus, clarifind_core::corpus::Split::Validation)?;
        Ok(e.scores())
    }
}

fn trained(kind: NetworkKind, epochs: usize) -> AnyNetwork {
    let s = schema();
    let mut net = AnyNetwork::build(kind, &s, &small_config(kind), 0.5).unwrap();
    initialise(&net.parameters(), 7, &default_rule).unwrap();
    let corpus = forced_corpus(&s);
    let cfg = train_cfg(epochs);
    let c = small_config(kind);
    match &mut net {
        AnyNetwork::Transformer(n) => train(
            n,
            "transformer",
            c,
            &corpus,
            &cfg,
            None,
            &mut validation(&corpus),
            &mut (),
        ),
        AnyNetwork::Nalp(n) => train(
            n,
            "nalp",
            c,
            &corpus,
            &cfg,
            None,
            &mut validation(&corpus),
            &mut (),
        ),
        AnyNetwork::Tucker(n) => train(
            n,
            "tucker",
            c,
            &corpus,
            &cfg,
            None,
            &mut validation(&corpus),
            &mut (),
        ),
    }
    .unwrap();
    net
}

fn evidence(s: &Schema, pairs: &[(&str, &str)]) -> Evidence {
    Evidence::from_features(pairs.iter().map(|(t, v)| s.feature(t, v).unwrap()))
}

fn top(m: &dyn KnowledgeModel, e: &Evidence, q: &str) -> String {
    let s = m.schema();
    let t = s.type_id(q).unwrap();
    let d = m.distribution(e, t).unwrap();
    s.value_name(clarifind_core::Feature::new(t, d.argmax()))
        .to_string()
}

fn forced_answer_is_ranked_first(kind: NetworkKind) {
    let s = schema();
    let net = trained(kind, 25);
    let m = net.as_model();
    for (class, room, loc) in [
        ("toothbrush", "bathroom", "sink"),
        ("fork", "kitchen", "counter"),
        ("book", "bedroom", "bedside table"),
    ] {
        let e = evidence(&s, &[("class", class)]);
        assert_eq!(top(m, &e, "room"), room, "{kind:?}: room of a {class}");
        let e = evidence(&s, &[("class", class), ("room", room)]);
        assert_eq!(
            top(m, &e, "location"),
            loc,
            "{kind:?}: location of a {class}"
        );
    }
}

#[test]
fn transformer_learns_the_forced_answer() {
    forced_answer_is_ranked_first(NetworkKind::Transformer);
}

#[test]
fn nalp_learns_the_forced_answer() {
    forced_answer_is_ranked_first(NetworkKind::Nalp);
}

#[test]
fn tucker_learns_the_forced_answer() {
    forced_answer_is_ranked_first(NetworkKind::Tucker);
}

#[test]
fn loss_decreases_over_the_first_steps() {
    let s = schema();
    let corpus = forced_corpus(&s);
    let train_set: Vec<&Instance> = corpus
        .iter()
        .filter(|i| i.split == Some(Split::Train))
        .collect();
    for kind in [
        NetworkKind::Transformer,
        NetworkKind::Nalp,
        NetworkKind::Tucker,
    ] {
        let net = AnyNetwork::build(kind, &s, &small_config(kind), 0.5).unwrap();
        initialise(&net.parameters(), 1, &default_rule).unwrap();
        let mut adam = clarifind_neural::adam::Adam::new(net.parameters(), 1e-2, 1.0).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(0);
        let mut losses = Vec::new();
        for _ in 0..10 {
            let loss = match &net {
                AnyNetwork::Transformer(n) => n.loss(&n.examples(&train_set), &mut rng),
                AnyNetwork::Nalp(n) => n.loss(&n.examples(&train_set), &mut rng),
                AnyNetwork::Tucker(n) => n.loss(&n.examples(&train_set), &mut rng),
            }
            .unwrap();
            losses.push(loss.to_scalar::<f32>().unwrap());
            adam.step(&loss.backward().unwrap()).unwrap();
        }
        assert!(losses[9] < losses[0], "{kind:?}: {losses:?}");
    }
}

#[test]
fn batched_inference_equals_one_by_one() {
    let s = schema();
    for kind in [
        NetworkKind::Transformer,
        NetworkKind::Nalp,
        NetworkKind::Tucker,
    ] {
        let net = trained(kind, 3);
        let m = net.as_model();
        let batch = vec![
            evidence(&s, &[("class", "fork")]),
            evidence(&s, &[("class", "book"), ("colour", "white")]),
            Evidence::new(),
            evidence(
                &s,
                &[
                    ("material", "plastic"),
                    ("colour", "blue"),
                    ("class", "toothbrush"),
                ],
            ),
        ];
        for q in [s.room(), s.location()] {
            let together = m.distributions(&batch, q).unwrap();
            for (e, d) in batch.iter().zip(&together) {
                let alone = m.distribution(e, q).unwrap();
                for (a, b) in alone.probs().iter().zip(d.probs()) {
                    assert!((a - b).abs() < 1e-5, "{kind:?}: {a} vs {b}");
                }
            }
        }
    }
}

fn meta(kind: NetworkKind) -> NeuralFile {
    let s = schema();
    NeuralFile {
        format: FORMAT.into(),
        version: VERSION,
        kind,
        schema: s.to_toml(),
        schema_signature: s.signature(),
        config: small_config(kind),
        train: train_cfg(1),
        threshold: 0.5,
        weights: String::new(),
        corpus: "test".into(),
        report: Default::default(),
    }
}

#[test]
fn saved_then_loaded_gives_identical_outputs_and_bad_files_are_clear_errors() {
    let s = schema();
    let dir = tempfile::tempdir().unwrap();
    for kind in [
        NetworkKind::Transformer,
        NetworkKind::Nalp,
        NetworkKind::Tucker,
    ] {
        let net = trained(kind, 2);
        let path = dir.path().join(format!("{}.json", kind.name()));
        save(&path, &meta(kind), &net.parameters()).unwrap();
        let loaded = load(&path).unwrap();
        let e = evidence(&s, &[("class", "fork"), ("colour", "silver")]);
        let a = net.as_model().distribution(&e, s.room()).unwrap();
        let b = loaded.distribution(&e, s.room()).unwrap();
        assert_eq!(a.probs(), b.probs(), "{kind:?}");

        // Truncated weights.
        let w = path.with_extension("safetensors");
        let bytes = std::fs::read(&w).unwrap();
        std::fs::write(&w, &bytes[..bytes.len() / 3]).unwrap();
        let err = load(&path).err().unwrap().to_string();
        assert!(err.contains("truncated or corrupt"), "{err}");
        std::fs::write(&w, &bytes).unwrap();

        // Hyper-parameters that do not match the weights.
        let mut m = meta(kind);
        let key = match kind {
            NetworkKind::Transformer => "d_model",
            NetworkKind::Nalp => "dim",
            NetworkKind::Tucker => "entity_dim",
        };
        m.config[key] = json!(12);
        let text = serde_json::to_string(&m).unwrap().replace(
            "\"weights\":\"\"",
            &format!("\"weights\":\"{}.safetensors\"", kind.name()),
        );
        std::fs::write(&path, &text).unwrap();
        let err = match load(&path) {
            Ok(_) => panic!("{kind:?}: a mismatched file loaded: {text}"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains("has shape"), "{kind:?}: {err}");

        // Not a model file at all.
        std::fs::write(&path, "{\"format\": \"something-else\"}").unwrap();
        let err = load(&path).err().unwrap().to_string();
        assert!(err.contains("not a clarifind neural model file"), "{err}");
    }
}

#[test]
fn same_seed_gives_the_same_weights() {
    let a = trained(NetworkKind::Transformer, 2);
    let b = trained(NetworkKind::Transformer, 2);
    for ((na, va), (nb, vb)) in a.parameters().iter().zip(b.parameters().iter()) {
        assert_eq!(na, nb);
        let x: Vec<f32> = va.as_tensor().flatten_all().unwrap().to_vec1().unwrap();
        let y: Vec<f32> = vb.as_tensor().flatten_all().unwrap().to_vec1().unwrap();
        assert_eq!(x, y, "{na}");
    }
}

/// Also with Polyak averaging: its sums travel in the checkpoint, and the averaged
/// weights it keeps are not the last step's.
#[test]
fn resumed_training_equals_uninterrupted_training() {
    let s = schema();
    let corpus = forced_corpus(&s);
    let dir = tempfile::tempdir().unwrap();
    let kind = NetworkKind::Tucker;
    let run = |epochs: usize, average: Option<f64>, ck: Option<&std::path::Path>| {
        let mut net = AnyNetwork::build(kind, &s, &small_config(kind), 0.5).unwrap();
        initialise(&net.parameters(), 7, &default_rule).unwrap();
        let mut cfg = train_cfg(epochs);
        cfg.patience = 100;
        cfg.average_decay = average;
        if let AnyNetwork::Tucker(n) = &mut net {
            train(
                n,
                "tucker",
                small_config(kind),
                &corpus,
                &cfg,
                ck,
                &mut validation(&corpus),
                &mut (),
            )
            .unwrap();
        }
        net
    };
    let values = |net: &AnyNetwork| -> Vec<(String, Vec<f32>)> {
        net.parameters()
            .iter()
            .map(|(n, v)| {
                let x = v.as_tensor().flatten_all().unwrap().to_vec1().unwrap();
                (n.clone(), x)
            })
            .collect()
    };
    for (i, average) in [None, Some(0.9)].into_iter().enumerate() {
        let ck = dir.path().join(format!("t{i}.json"));
        let straight = run(4, average, None);
        let _ = run(2, average, Some(&ck));
        let resumed = run(4, average, Some(&ck));
        for ((n, x), (_, y)) in values(&straight).iter().zip(values(&resumed).iter()) {
            assert_eq!(x, y, "{n} (average {average:?})");
        }
    }
    assert_ne!(
        values(&run(4, None, None)),
        values(&run(4, Some(0.9), None)),
        "the averaged weights are the last step's"
    );
}

/// A Transformer small enough that only its examples matter.
fn tiny_transformer(
    sparse_views: usize,
    impute_from_class: Vec<String>,
) -> clarifind_neural::transformer::TransformerConfig {
    clarifind_neural::transformer::TransformerConfig {
        d_model: 8,
        heads: 2,
        layers: 1,
        feed_forward: 8,
        dropout: 0.0,
        label_smoothing: 0.0,
        sparse_views,
        impute_from_class,
    }
}

/// Sparse views: besides each full masked example, copies that keep the class and 0 to 3
/// of the other known features, as people describe; deterministic; none without the option.
#[test]
fn sparse_views_add_class_led_subsets() {
    use clarifind_neural::transformer::Transformer;
    let s = schema();
    let corpus = forced_corpus(&s);
    let refs: Vec<&Instance> = corpus.iter().collect();
    let cfg = |views: usize| tiny_transformer(views, Vec::new());
    let plain = Transformer::new(&s, cfg(0), 0.5).unwrap().examples(&refs);
    let sparse = Transformer::new(&s, cfg(1), 0.5).unwrap().examples(&refs);
    let again = Transformer::new(&s, cfg(1), 0.5).unwrap().examples(&refs);
    assert!(
        sparse.len() > plain.len(),
        "{} vs {}",
        sparse.len(),
        plain.len()
    );
    let key = |e: &clarifind_neural::transformer::MaskedExample| (e.known.clone(), e.query);
    assert_eq!(
        sparse.iter().map(key).collect::<Vec<_>>(),
        again.iter().map(key).collect::<Vec<_>>(),
        "the same views every time"
    );
    let class = s.type_id("class").unwrap();
    let full: Vec<_> = plain.iter().map(key).collect();
    for e in sparse.iter().filter(|e| !full.contains(&key(e))) {
        // A view: never the query, the class kept when the instance has one and it is
        // not the query, at most 3 other features.
        assert!(e.known.iter().all(|f| f.type_id != e.query));
        if e.query != class {
            assert!(e.known.iter().any(|f| f.type_id == class), "{:?}", e.known);
        }
        assert!(e.known.iter().filter(|f| f.type_id != class).count() <= 3);
    }
}

/// Imputed attributes: a sparse view of an instance that states no colour may state one
/// drawn from its class's colours in the corpus (about half the time), never one of a
/// type the instance states or the query hides, never without the class; the training
/// examples then hold colour and material together, which no instance of this corpus does.
#[test]
fn sparse_views_impute_colour_and_material_from_the_class() {
    use clarifind_neural::transformer::{ClassAttributes, Transformer};
    use rand::SeedableRng;
    let s = schema();
    let corpus = forced_corpus(&s);
    let refs: Vec<&Instance> = corpus.iter().collect();
    let class = s.type_id("class");
    let colour = s.type_id("colour").unwrap();
    let material = s.type_id("material").unwrap();
    let names = vec!["colour".to_string(), "material".to_string()];
    let table = ClassAttributes::count(&s, class, &names, &refs);
    let f = |t: &str, v: &str| s.feature(t, v).unwrap();
    // The toothbrush that states its material and no colour, asked for its room.
    let instance = &corpus[0].features;
    let hidden = [s.room(), s.location()];
    let mut added = 0;
    for seed in 0..200 {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let mut view = vec![f("class", "toothbrush")];
        table.add_to(&mut view, instance, &hidden, &mut rng);
        assert!(view.iter().all(|x| x.type_id != material), "{view:?}");
        if let Some(c) = view.iter().find(|x| x.type_id == colour) {
            assert_eq!(*c, f("colour", "blue"), "the toothbrush's only colour");
            added += 1;
        }
        // Without the class in the view, or with colour hidden, nothing is added.
        let mut bare = vec![f("material", "plastic")];
        table.add_to(&mut bare, instance, &hidden, &mut rng);
        assert_eq!(bare, vec![f("material", "plastic")]);
        let mut view = vec![f("class", "toothbrush")];
        table.add_to(&mut view, instance, &[colour], &mut rng);
        assert_eq!(view, vec![f("class", "toothbrush")]);
    }
    assert!((60..=140).contains(&added), "added {added} of 200");

    let cfg = |impute: Vec<String>| tiny_transformer(1, impute);
    let both = |examples: &[clarifind_neural::transformer::MaskedExample]| {
        examples
            .iter()
            .filter(|e| {
                e.known.iter().any(|x| x.type_id == colour)
                    && e.known.iter().any(|x| x.type_id == material)
            })
            .count()
    };
    let plain = Transformer::new(&s, cfg(Vec::new()), 0.5)
        .unwrap()
        .examples(&refs);
    let imputed = Transformer::new(&s, cfg(names.clone()), 0.5)
        .unwrap()
        .examples(&refs);
    let again = Transformer::new(&s, cfg(names), 0.5)
        .unwrap()
        .examples(&refs);
    assert_eq!(both(&plain), 0);
    assert!(both(&imputed) > 0);
    // A misspelt type, or the class itself, is refused by name, not ignored.
    for bad in ["colur", "class"] {
        let err = Transformer::new(&s, cfg(vec![bad.to_string()]), 0.5)
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains(&format!("impute_from_class names '{bad}'")),
            "{err}"
        );
    }
    let key = |e: &clarifind_neural::transformer::MaskedExample| (e.known.clone(), e.query);
    assert_eq!(
        imputed.iter().map(key).collect::<Vec<_>>(),
        again.iter().map(key).collect::<Vec<_>>(),
        "the same draws every time"
    );
}
