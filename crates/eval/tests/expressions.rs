//! The Expression Dataset reader and harness on a fixture in the upstream layout, and on the
//! development half when `../shared/data/expression-dataset-dev` is present.

use clarifind_core::{Answer, Distribution, Evidence, Feature, KnowledgeError, KnowledgeModel};
use clarifind_core::{Schema, TypeId};
use clarifind_eval::expressions::{
    evaluate_expressions, Condition, ExpressionDataset, ExpressionOptions, FeatureMapping,
};
use clarifind_eval::pickle::read_object_features;
use clarifind_parse::Parser;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/expressions")
}

/// Copies the fixture into the upstream layout (the fixture's own names differ, so no file
/// of the repository is named like the upstream data).
fn upstream_layout() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let src = fixture_dir();
    std::fs::create_dir(tmp.path().join("expression_data")).unwrap();
    std::fs::copy(
        src.join("features.pkl"),
        tmp.path().join("object_features_data.obj"),
    )
    .unwrap();
    for id in [3, 5, 19] {
        std::fs::copy(
            src.join(format!("object{id}.lines")),
            tmp.path().join(format!("expression_data/object{id}.txt")),
        )
        .unwrap();
    }
    tmp
}

fn load(dir: &Path) -> ExpressionDataset {
    ExpressionDataset::load(dir, &Schema::default_schema(), &FeatureMapping::shipped()).unwrap()
}

#[test]
fn fixture_filter_and_truth() {
    let tmp = upstream_layout();
    let schema = Schema::default_schema();
    let ds = load(tmp.path());
    // Object 19 is skipped; "on countertop", "kitchen", "on bedside table" and a blank
    // line are dropped.
    assert_eq!(ds.objects.iter().map(|o| o.id).collect::<Vec<_>>(), [3, 5]);
    assert_eq!(ds.kept(), 5);
    let cup = ds.object(3).unwrap();
    let kept: Vec<&str> = cup.expressions.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(kept, ["a white mug", "the blue and white cup", "cup"]);
    assert_eq!(cup.dropped.len(), 3);
    // The simulated user: lists become several values, none / N/A become don't know.
    let colour = schema.type_id("colour").unwrap();
    let Answer::Values(v) = cup.truth.answer(colour) else {
        panic!("colour is known")
    };
    let names: Vec<&str> = v
        .iter()
        .map(|&x| schema.value_name(Feature::new(colour, x)))
        .collect();
    assert_eq!(names, ["white", "blue"]);
    let book = ds.object(5).unwrap();
    assert_eq!(
        book.truth.answer(schema.type_id("fullness").unwrap()),
        Answer::Unknown
    );
    assert_eq!(book.truth.answer(schema.location()), Answer::Unknown);
    assert_eq!(book.truth.answer(colour), Answer::Unknown);
}

#[test]
fn missing_and_corrupt_data_are_clear_errors() {
    let schema = Schema::default_schema();
    let m = FeatureMapping::shipped();
    let err = ExpressionDataset::load(Path::new("/no/such/folder"), &schema, &m).unwrap_err();
    assert!(err.to_string().contains("does not exist"), "{err}");
    let tmp = upstream_layout();
    let p = tmp.path().join("object_features_data.obj");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let err = ExpressionDataset::load(tmp.path(), &schema, &m).unwrap_err();
    assert!(err.to_string().contains("ends early"), "{err}");
    std::fs::write(&p, b"\x80\x04cos\nsystem\n.").unwrap();
    let err = ExpressionDataset::load(tmp.path(), &schema, &m).unwrap_err();
    assert!(err.to_string().contains("os.system"), "{err}");
}

/// A model whose room distribution ties kitchen with bedroom and whose location prefers
/// "counter" only once "dirty" is known, so an informative question changes the answer.
struct Scripted {
    schema: Schema,
}

impl KnowledgeModel for Scripted {
    fn name(&self) -> String {
        "scripted".into()
    }
    fn schema(&self) -> &Schema {
        &self.schema
    }
    fn default_threshold(&self) -> f64 {
        0.9
    }
    fn distributions(
        &self,
        ev: &[Evidence],
        q: TypeId,
    ) -> Result<Vec<Distribution>, KnowledgeError> {
        let s = &self.schema;
        let dirty = s.feature("cleanliness", "dirty").unwrap();
        ev.iter()
            .map(|e| {
                let mut p = vec![1.0; s.num_values(q)];
                if q == s.room() {
                    p[s.value_id(q, "kitchen").unwrap().0] = 5.0;
                    p[s.value_id(q, "bedroom").unwrap().0] = 5.0;
                } else if q == s.location() {
                    // "dirty" makes the model surer (lower entropy), so asking gains.
                    let (best, w) = if e.features().any(|f| f == dirty) {
                        ("counter", 500.0)
                    } else {
                        ("floor", 50.0)
                    };
                    p[s.value_id(q, best).unwrap().0] = w;
                }
                Distribution::from_scores(p).map_err(|source| KnowledgeError::Distribution {
                    model: "scripted".into(),
                    source,
                })
            })
            .collect()
    }
}

#[test]
fn hit_scores_use_pessimistic_ties_and_answers_change_predictions() {
    let tmp = upstream_layout();
    let schema = Schema::default_schema();
    let ds = load(tmp.path());
    let parser = Arc::new(Parser::new(&schema));
    let model: Arc<dyn KnowledgeModel> = Arc::new(Scripted {
        schema: schema.clone(),
    });
    let run = |c| {
        evaluate_expressions(
            &model,
            &ds,
            c,
            &ExpressionOptions::default(),
            &parser,
            &mut || {},
        )
        .unwrap()
    };
    let base = run(Condition::Base);
    // Kitchen (cup) and bedroom (book) tie at the top: pessimistic rank 2 for the truth,
    // so HIT@1 = 0 and HIT@3 = 1 on all five expressions.
    assert_eq!(base.room.n, 5);
    assert_eq!(base.room.hit1, 0.0);
    assert_eq!(base.room.hit3, 1.0);
    // Only the cup has a location (counter); without "dirty" the model says floor.
    assert_eq!(base.location.n, 3);
    assert_eq!(base.location.hit1, 0.0);
    // The book's two expressions have no true location: counted as unscored, not lost.
    assert_eq!(base.unscored.location, 2);
    assert_eq!(base.unscored.room, 0);
    assert_eq!(base.mean_questions, 0.0);
    let inf = run(Condition::Informative);
    // Every gain but cleanliness' is zero, so cleanliness is asked; "dirty" moves the cup
    // to the counter.
    assert_eq!(inf.location.hit1, 1.0, "{:?}", inf.outcomes);
    assert!(inf.outcomes.iter().filter(|o| o.object == 3).all(|o| o
        .asked
        .iter()
        .any(|(t, a)| t == "cleanliness" && a == "dirty")));
    assert_eq!(inf.per_object.len(), 2);
    assert_eq!(inf.per_object[0].expressions, 3);
}

fn dev_half() -> Option<PathBuf> {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/expression-dataset-dev");
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("skipped: {} is not present", p.display());
        None
    }
}

#[test]
fn development_half_keeps_349_expressions() {
    let Some(dir) = dev_half() else { return };
    let ds = load(&dir);
    assert_eq!(ds.objects.len(), 10);
    assert_eq!(ds.kept(), 349);
    // The pickle and the JSON copy beside it hold the same features.
    let bytes = std::fs::read(dir.join("object_features_data.obj")).unwrap();
    let table = read_object_features(&bytes).unwrap();
    let text = std::fs::read_to_string(dir.join("object_features_data.json")).unwrap();
    let json: BTreeMap<String, BTreeMap<String, String>> = serde_json::from_str(&text).unwrap();
    assert_eq!(table.len(), json.len());
    for (id, f) in &table {
        assert_eq!(&json[&id.to_string()], f);
    }
}

/// The levels reported in docs/results.md (`clarifind eval parser`); the parser must not
/// fall below them.
#[test]
fn parser_precision_and_recall_on_the_hand_labels() {
    use clarifind_eval::parser_eval::{read_labels, score_parser};
    use clarifind_parse::LexiconSources;
    let Some(dir) = dev_half() else { return };
    // The labels name the paper's vocabulary; the open schema's extra words are not in them.
    let schema = Schema::paper();
    let ds = ExpressionDataset::load(&dir, &schema, &FeatureMapping::shipped()).unwrap();
    let text = std::fs::read_to_string(fixture_dir().join("../expression-labels.tsv")).unwrap();
    let labels = read_labels(&text, &schema).unwrap();
    assert!(labels.len() >= 150);
    // With every list the schema's synonym "tv remote" is read as the remote kept by the
    // TV too (a compound synonym keeps its modifier), which the labels do not state: two
    // readings counted false (0.978 before the 2026-12-18 evening build).
    let full = score_parser(&Parser::new(&schema), &ds, &labels).unwrap();
    assert!(full.overall.precision >= 0.97, "{:?}", full.overall);
    assert!(full.overall.recall >= 0.98, "{:?}", full.overall);
    let class = &full.per_type[schema.type_id("class").unwrap().0];
    assert!(class.precision >= 0.99 && class.recall >= 0.98, "{class:?}");
    let colour = &full.per_type[schema.type_id("colour").unwrap().0];
    assert!(
        colour.precision >= 0.97 && colour.recall >= 0.99,
        "{colour:?}"
    );
    // Without a single hand-written synonym: value names and WordNet. No synonym makes
    // "tv remote" one name here, so it is a compound: a remote kept by the TV. The labels
    // state what was said, not that, so its two readings count as false (0.977 before).
    let general = Parser::with_sources(&schema, LexiconSources::NAMES_AND_WORDNET);
    let g = score_parser(&general, &ds, &labels).unwrap();
    assert!(g.overall.precision >= 0.965, "{:?}", g.overall);
    assert!(g.overall.recall >= 0.92, "{:?}", g.overall);
}
