//! What the WordNet word lists cost the parser, as ratios within one run: building a
//! parser for the open household schema with every list (schema synonyms, the derived
//! lexicon, the kin and kind back-offs, the words never guessed as objects) against one with the
//! schema's own words only (`LexiconSources::SCHEMA`, what the corpus readers use), and
//! parsing a description that needs the kin back-off ("a dirty mop next to the sink") or
//! reads a compound's modifier ("the shower gel next to the sink", and in a compound the
//! schema lists as a synonym, "the toilet brush next to the sink") or a WordNet compound
//! by its kin ("the nail polish next to the sink", and one whose head names a class of
//! another kind, "the hand cream next to the sink"), or a negation ("the cup that is not
//! dirty next to the sink"), or a plural that folding keeps ("the skis next to the sink"),
//! or an attribute inside a class's synonym ("the red cutting board next to the sink"), or
//! a thing next to the object by its kin ("the cup next to the mop"), or a kind of thing
//! ConceptNet names members of ("the toiletries next to the sink") against one every
//! list reads alike
//! ("the silver fork next to the sink"); the kin, kinds, ConceptNet kinds, not-objects,
//! artifacts and describing lists are also read on their own.
//! `cargo bench -p clarifind-parse`.

use clarifind_core::Schema;
use clarifind_parse::lexicon::{
    parse_conceptnet_members, LexiconSources, SHIPPED_ARTIFACTS, SHIPPED_CONCEPTNET_KINDS,
    SHIPPED_DESCRIBING, SHIPPED_KIN, SHIPPED_KINDS, SHIPPED_NOT_OBJECTS,
};
use clarifind_parse::wordnet::{parse_artifacts, parse_kin_tsv, parse_not_objects};
use clarifind_parse::Parser;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn construction(c: &mut Criterion) {
    let schema = Schema::default_schema();
    let mut g = c.benchmark_group("parser_new");
    g.sample_size(20);
    g.bench_function("schema_words_only", |b| {
        b.iter(|| Parser::with_sources(black_box(&schema), LexiconSources::SCHEMA))
    });
    g.bench_function("every_word_list", |b| {
        b.iter(|| Parser::with_sources(black_box(&schema), LexiconSources::ALL))
    });
    // The two lists this build added, read on their own.
    g.bench_function("kin_list_alone", |b| {
        b.iter(|| parse_kin_tsv(black_box(SHIPPED_KIN), &schema))
    });
    g.bench_function("not_objects_list_alone", |b| {
        b.iter(|| parse_not_objects(black_box(SHIPPED_NOT_OBJECTS)))
    });
    g.bench_function("artifacts_list_alone", |b| {
        b.iter(|| parse_artifacts(black_box(SHIPPED_ARTIFACTS)))
    });
    // The describing adjectives (the 2026-12-24 build's compound reading by word vectors).
    g.bench_function("describing_list_alone", |b| {
        b.iter(|| parse_not_objects(black_box(SHIPPED_DESCRIBING)))
    });
    // The words that name a kind too broad for kin (the 2026-12-24 evening build).
    g.bench_function("kinds_list_alone", |b| {
        b.iter(|| parse_kin_tsv(black_box(SHIPPED_KINDS), &schema))
    });
    // The kinds ConceptNet names members of (the 2026-12-24 night build).
    g.bench_function("conceptnet_kinds_alone", |b| {
        b.iter(|| parse_conceptnet_members(black_box(SHIPPED_CONCEPTNET_KINDS), &schema))
    });
    g.finish();
}

fn parsing(c: &mut Criterion) {
    let schema = Schema::default_schema();
    let parser = Parser::new(&schema);
    let mut g = c.benchmark_group("parse");
    g.bench_function("known_words", |b| {
        b.iter(|| parser.parse(black_box("the silver fork next to the sink")))
    });
    g.bench_function("kin_back_off", |b| {
        b.iter(|| parser.parse(black_box("a dirty mop next to the sink")))
    });
    g.bench_function("compound_modifier", |b| {
        b.iter(|| parser.parse(black_box("the shower gel next to the sink")))
    });
    g.bench_function("listed_plural", |b| {
        b.iter(|| parser.parse(black_box("my glasses next to the sink")))
    });
    g.bench_function("compound_kin", |b| {
        b.iter(|| parser.parse(black_box("the nail polish next to the sink")))
    });
    // A thing made for another, read as what it serves (the third 2026-12-24 build).
    g.bench_function("accessory_compound", |b| {
        b.iter(|| parser.parse(black_box("the toothbrush charger next to the sink")))
    });
    g.bench_function("compound_synonym", |b| {
        b.iter(|| parser.parse(black_box("the toilet brush next to the sink")))
    });
    g.bench_function("joined_spelling", |b| {
        b.iter(|| parser.parse(black_box("the nail file next to the sink")))
    });
    g.bench_function("split_spelling", |b| {
        b.iter(|| parser.parse(black_box("the hairspray next to the sink")))
    });
    g.bench_function("class_head_compound_kin", |b| {
        b.iter(|| parser.parse(black_box("the hand cream next to the sink")))
    });
    g.bench_function("negation", |b| {
        b.iter(|| parser.parse(black_box("the cup that is not dirty next to the sink")))
    });
    g.bench_function("plural_in_i", |b| {
        b.iter(|| parser.parse(black_box("the skis next to the sink")))
    });
    // An attribute before a class's name that is also a synonym of the class, kept (the
    // 2026-12-24 build); and a thing next to the object read by its kin.
    g.bench_function("attribute_in_a_synonym", |b| {
        b.iter(|| parser.parse(black_box("the red cutting board next to the sink")))
    });
    g.bench_function("reference_kin_back_off", |b| {
        b.iter(|| parser.parse(black_box("the cup next to the mop")))
    });
    g.bench_function("conceptnet_kind", |b| {
        b.iter(|| parser.parse(black_box("the toiletries next to the sink")))
    });
    g.finish();
}

criterion_group!(benches, construction, parsing);
criterion_main!(benches);
