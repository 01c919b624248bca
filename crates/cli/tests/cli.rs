//! Drives the `clarifind` binary as a person or a script would.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_clarifind"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clarifind-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A co-occurrence model from the hand-labelled fixture corpus.
fn fixture_model(name: &str) -> PathBuf {
    cooccur_on(
        &root().join("fixtures/tiny-corpus.jsonl"),
        &[],
        &tmp(name).join("tiny.json"),
    )
}

/// `clarifind train --model cooccur` on `corpus` with `args`, written to `out`.
fn cooccur_on(corpus: &Path, args: &[&str], out: &Path) -> PathBuf {
    let o = bin()
        .args(["train", "--model", "cooccur", "--corpus"])
        .arg(corpus)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.to_path_buf()
}

fn run_with_stdin(args: &[&str], stdin: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// `ask DESCRIPTION --policy none --model MODEL`, which must succeed: its stdout.
fn ask_without_questions(model: &str, description: &str) -> String {
    let o = bin()
        .args(["ask", description, "--policy", "none", "--model", model])
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    out
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn piped_answer_is_read_and_ranking_printed() {
    let m = fixture_model("piped");
    let m = m.to_str().unwrap();
    // The fixture fork is dirty in the kitchen and clean in the dining room: the model
    // asks about cleanliness first.
    let o = run_with_stdin(&["ask", "the silver fork", "--model", m], "purple\ndirty\n");
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        out.contains("Understood: colour=silver, class=fork"),
        "{out}"
    );
    assert!(out.contains("Is it clean or dirty?"), "{out}");
    // The invalid answer is explained and the question asked again.
    assert!(out.contains("'purple' is not a cleanliness"), "{out}");
    let room = out.lines().find(|l| l.starts_with("Room:")).unwrap();
    assert!(room.starts_with("Room: kitchen"), "{out}");
    assert!(out.contains("Location: "), "{out}");
}

/// Full cups stand on the dining table and empty ones in the kitchen, so fullness is the
/// question that tells a cup's rooms apart; the same question about a fork would only
/// puzzle the person: the shipped schema says fullness of containers alone.
#[test]
fn a_fork_is_never_asked_whether_it_is_full() {
    let dir = tmp("fullness-of");
    let corpus = dir.join("corpus.jsonl");
    let line = |class: &str, fullness: &str, room: &str, i: usize| {
        format!(
            "{{\"features\": [[\"class\", \"{class}\"], [\"fullness\", \"{fullness}\"], [\"room\", \"{room}\"]], \"weight\": 1.0, \"source\": \"hand\", \"source_id\": \"hand-{i}\"}}\n"
        )
    };
    let rows: String = [
        ("cup", "full", "dining room"),
        ("cup", "empty", "kitchen"),
        ("fork", "full", "dining room"),
        ("fork", "empty", "kitchen"),
    ]
    .iter()
    .cycle()
    .take(12)
    .enumerate()
    .map(|(i, (class, fullness, room))| line(class, fullness, room, i))
    .collect();
    std::fs::write(&corpus, rows).unwrap();
    let m = cooccur_on(&corpus, &["--combine", "product"], &dir.join("m.json"));
    let m = m.to_str().unwrap();
    let ask = |description: &str| {
        let o = run_with_stdin(&["ask", description, "--model", m], "don't know\n");
        let (out, err) = text(&o);
        assert!(o.status.success(), "{out}\n{err}");
        out
    };
    let cup = ask("the cup");
    assert!(cup.contains("Is it full, half full or empty?"), "{cup}");
    let fork = ask("the fork");
    assert!(!fork.contains("full"), "{fork}");
    assert!(fork.contains("Room: "), "{fork}");
}

/// Every cup is in the kitchen, full ones on the counter and empty ones in the sink: the
/// room needs no question, and `ask` says which room it decided before it asks where in it.
#[test]
fn the_decided_room_is_told_before_the_location_questions() {
    let dir = tmp("room-told");
    let corpus = dir.join("corpus.jsonl");
    let rows: String = [("full", "counter"), ("empty", "sink")]
        .iter()
        .cycle()
        .take(8)
        .enumerate()
        .map(|(i, (fullness, location))| {
            format!(
                "{{\"features\": [[\"class\", \"cup\"], [\"fullness\", \"{fullness}\"], [\"room\", \"kitchen\"], [\"location\", \"{location}\"]], \"weight\": 1.0, \"source\": \"hand\", \"source_id\": \"hand-{i}\"}}\n"
            )
        })
        .collect();
    std::fs::write(&corpus, rows).unwrap();
    let m = cooccur_on(&corpus, &["--combine", "product"], &dir.join("m.json"));
    let o = run_with_stdin(
        &["ask", "the cup", "--model", m.to_str().unwrap()],
        "empty\n",
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    let told = out
        .find("Room: kitchen (confidence")
        .unwrap_or_else(|| panic!("{out}"));
    let asked = out
        .find("Q1 [location stage")
        .unwrap_or_else(|| panic!("{out}"));
    assert!(told < asked, "{out}");
    assert!(out.contains("now where in it"), "{out}");
    assert!(out.contains("Location: sink"), "{out}");
}

/// Asked what the basket is next to, the person names a thing no word list has: `ask`
/// reads it as the description parser would (a mop is a broom's WordNet kin), says so,
/// and the broom's room follows.
#[test]
fn an_answer_no_word_list_names_is_read_by_its_kin() {
    let dir = tmp("kin-answer");
    let corpus = dir.join("corpus.jsonl");
    let line = |room: &str, reference: &str, i: usize| {
        format!(
            "{{\"features\": [[\"class\", \"basket\"], [\"room\", \"{room}\"], [\"reference object\", \"{reference}\"]], \"weight\": 1.0, \"source\": \"hand\", \"source_id\": \"hand-{i}\"}}\n"
        )
    };
    let rows: String = [("garage", "broom"), ("kitchen", "sink"), ("bedroom", "bed")]
        .iter()
        .cycle()
        .take(9)
        .enumerate()
        .map(|(i, (room, reference))| line(room, reference, i))
        .collect();
    std::fs::write(&corpus, rows).unwrap();
    let m = cooccur_on(
        &corpus,
        &["--combine", "product"],
        &dir.join("baskets.json"),
    );
    let m = m.to_str().unwrap();
    let o = run_with_stdin(
        &["ask", "the basket", "--model", m],
        "the blorft\nthe mop\ndon't know\ndon't know\n",
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("What is it next to?"), "{out}");
    assert!(
        out.contains("'the blorft' is not a reference object"),
        "{out}"
    );
    assert!(
        out.contains("Read \"mop\" as broom by WordNet kin"),
        "{out}"
    );
    let room = out.lines().find(|l| l.starts_with("Room:")).unwrap();
    assert!(room.starts_with("Room: garage"), "{out}");
}

/// Asked whether the fork is clean, the person says where it is: `ask` takes that, says
/// how it read it, and the room is the one said; an answer that says more than its value
/// has the rest taken too.
#[test]
fn an_answer_that_says_where_the_object_is_is_taken() {
    let m = fixture_model("instead");
    let m = m.to_str().unwrap();
    // `ask` with `first` answering the first question and "don't know" the rest: stdout.
    let answering = |first: &str| {
        let o = run_with_stdin(
            &["ask", "the silver fork", "--model", m],
            &format!("{first}\ndon't know\ndon't know\ndon't know\n"),
        );
        let (out, err) = text(&o);
        assert!(o.status.success(), "{out}\n{err}");
        out
    };
    let out = answering("it's in the dining room");
    assert!(out.contains("Is it clean or dirty?"), "{out}");
    assert!(
        out.contains("Read instead of the cleanliness: room=dining room"),
        "{out}"
    );
    assert!(
        out.contains("Room: dining room (stated in an answer)"),
        "{out}"
    );
    // What else an answer says is taken beside its value, and said.
    let out = answering("dirty, and it's metal");
    assert!(
        out.contains("Also read from the answer: material=metal"),
        "{out}"
    );
    let out = answering("dirty, but not in the kitchen");
    assert!(
        out.contains("Also read from the answer: not room=kitchen"),
        "{out}"
    );
    let room = out.lines().find(|l| l.starts_with("Room:")).unwrap();
    assert!(!room.starts_with("Room: kitchen"), "{out}");
}

#[test]
fn scripted_answers_and_json() {
    let m = fixture_model("json");
    let o = bin()
        .args([
            "ask",
            "the silver fork",
            "--json",
            "--answers",
            "cleanliness=dirty,material=metal",
            "--model",
        ])
        .arg(&m)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    assert_eq!(
        v["prediction"]["transcript"][0]["question"]["type_name"],
        "cleanliness"
    );
    assert_eq!(v["prediction"]["transcript"][0]["answer"][0], "dirty");
    assert_eq!(v["prediction"]["room"]["predicted"], "kitchen");
    let evidence: Vec<&str> = v["prediction"]["evidence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    assert!(
        evidence.contains(&"cleanliness=dirty") && evidence.contains(&"room=kitchen"),
        "{evidence:?}"
    );
    let ranked = v["prediction"]["room"]["ranked"].as_array().unwrap();
    assert_eq!(ranked.len(), 7);
    let total: f64 = ranked
        .iter()
        .map(|r| r["probability"].as_f64().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-9);
}

/// "Not dirty" is read as clean and "isn't in the kitchen" keeps the kitchen out of the
/// ranking, and the output says both.
#[test]
fn what_the_description_rules_out_is_said_and_kept_out() {
    let o = bin()
        .args([
            "ask",
            "a fork that is not dirty and isn't in the kitchen",
            "--json",
        ])
        .args(["--max-questions", "0"])
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("Ruled out: cleanliness=dirty, room=kitchen"),
        "{err}"
    );
    assert!(
        err.contains("cleanliness=clean (read \"not dirty\" as clean"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["ruled_out"][1]["value"], "kitchen", "{out}");
    let ranked = v["prediction"]["room"]["ranked"].as_array().unwrap();
    assert_ne!(ranked[0]["value"], "kitchen", "{out}");
    let kitchen = ranked.iter().find(|r| r["value"] == "kitchen").unwrap();
    assert_eq!(kitchen["probability"].as_f64(), Some(0.0));
}

/// `--rule-out` keeps what the caller knows the object is not (the rooms already
/// searched) out of the ranking; a name the schema lacks is a clear error.
#[test]
fn rooms_already_searched_are_ruled_out() {
    let o = bin()
        .args(["ask", "the cup", "--json", "--max-questions", "0"])
        .args(["--rule-out", "room=kitchen,dining room"])
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("Ruled out: room=kitchen, room=dining room"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["ruled_out"][0]["backoff"], "given by the caller", "{out}");
    for r in v["prediction"]["room"]["ranked"].as_array().unwrap() {
        if r["value"] == "kitchen" || r["value"] == "dining room" {
            assert_eq!(r["probability"].as_f64(), Some(0.0), "{out}");
        }
    }
    let o = bin()
        .args(["ask", "the cup", "--rule-out", "room=attic"])
        .output()
        .unwrap();
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("'attic' is not a room; expected one of: bedroom"),
        "{err}"
    );
}

#[test]
fn dont_know_is_accepted() {
    let m = fixture_model("dontknow");
    let o = run_with_stdin(
        &["ask", "the silver fork", "--model", m.to_str().unwrap()],
        "don't know\n",
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(out.contains("Questions asked: 0"), "{out}");
}

fn fails_with(args: &[&str], stdin: &str, needle: &str) {
    let o = run_with_stdin(args, stdin);
    let (out, err) = text(&o);
    assert!(!o.status.success(), "expected failure for {args:?}: {out}");
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains(needle), "stderr lacks '{needle}': {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_input_gives_clear_errors() {
    let m = fixture_model("bad");
    let m = m.to_str().unwrap();
    fails_with(&["ask", "", "--model", m], "", "description is empty");
    // The ConceptNet kinds need the raw files, and say where they looked.
    fails_with(
        &[
            "lexicon",
            "conceptnet",
            "--conceptnet-dir",
            "/nonexistent/conceptnet",
        ],
        "",
        "no ConceptNet folder at /nonexistent/conceptnet",
    );
    let empty = tmp("no-conceptnet-files");
    fails_with(
        &[
            "lexicon",
            "conceptnet",
            "--conceptnet-dir",
            empty.to_str().unwrap(),
            "--out",
            empty.join("kinds.tsv").to_str().unwrap(),
        ],
        "",
        "conceptnet5-household-edges.tsv",
    );
    fails_with(
        &["ask", "?!", "--model", m],
        "",
        "the description has no words, only punctuation or symbols",
    );
    fails_with(
        &["ask", "the thingamajig", "--model", m],
        "",
        "no word of the description is known",
    );
    fails_with(&["ask", "the silver fork", "--model", m], "", "input ended");
    fails_with(
        &[
            "ask",
            "the silver fork",
            "--model",
            m,
            "--answers",
            "cleanliness=purple",
        ],
        "",
        "'purple' is not a cleanliness",
    );
    fails_with(
        &[
            "ask",
            "the silver fork",
            "--model",
            m,
            "--answers",
            "smell=bad",
        ],
        "",
        "unknown type 'smell'",
    );
    fails_with(
        &["ask", "fork", "--model", "/nonexistent/model.json"],
        "",
        "does not exist",
    );
    let corrupt = tmp("corrupt").join("corrupt.json");
    std::fs::write(
        &corrupt,
        "{\"format\": \"clarifind-cooccur\", \"version\": 1",
    )
    .unwrap();
    fails_with(
        &["ask", "fork", "--model", corrupt.to_str().unwrap()],
        "",
        "is not a clarifind model: not JSON",
    );
    // Whole JSON that says it is Co-Occur but holds none of it.
    std::fs::write(
        &corrupt,
        "{\"format\": \"clarifind-cooccur\", \"version\": 1}",
    )
    .unwrap();
    fails_with(
        &["ask", "fork", "--model", corrupt.to_str().unwrap()],
        "",
        "not a valid co-occurrence model",
    );
    fails_with(
        &["ask", "fork", "--model", m, "--threshold", "2"],
        "",
        "threshold must lie in [0, 1]",
    );
    // The m-estimate names a query type of the schema, with a positive count.
    let corpus = root().join("fixtures/tiny-corpus.jsonl");
    let corpus = corpus.to_str().unwrap();
    let out = tmp("bad-shrinkage").join("m.json");
    let out = out.to_str().unwrap();
    let train = |shrinkage: &'static str| {
        [
            "train",
            "--model",
            "cooccur",
            "--combine",
            "product",
            "--corpus",
            corpus,
            "--out",
            out,
            "--shrinkage",
            shrinkage,
        ]
    };
    fails_with(
        &train("rooom=3"),
        "",
        "shrinkage names 'rooom', which is not a type of the schema",
    );
    // Malformed values are argument errors (clap's exit status 2, with the usage line).
    for (shrinkage, needle) in [
        ("room", "'room' is not TYPE=M (e.g. room=3)"),
        ("room=-1", "must be positive"),
        ("room=lots", "'lots' in 'room=lots' is not a number"),
    ] {
        let o = run_with_stdin(&train(shrinkage), "");
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "stderr lacks '{needle}': {err}");
        assert!(err.contains("--shrinkage"), "{err}");
    }
}

/// "The toiletries" names a kind of thing, no class: `ask` says it reads it as any of
/// the kind's classes (ConceptNet's soap, toothbrush, ...), and a question of what it is
/// offers those classes first; the answer is read as any name would be.
#[test]
fn a_kind_of_thing_is_read_as_any_of_its_classes_and_asked_about() {
    let m = fixture_model("kind");
    let o = bin()
        .args([
            "ask",
            "the toiletries",
            "--answers",
            "class=toothbrush",
            "--model",
        ])
        .arg(&m)
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        out.contains(
            r#"class=any of deodorant, shampoo, soap, toilet paper, toothbrush (read "toiletries" as any class of the kind ConceptNet names it)"#
        ),
        "{out}"
    );
    assert!(
        out.contains(
            "What kind of object is it? (deodorant, shampoo, soap, toilet paper, toothbrush, or any other name;"
        ),
        "{out}"
    );
    assert!(out.contains("> toothbrush"), "{out}");
    assert!(out.contains("Room: "), "{out}");
}

#[test]
fn unknown_words_are_read_through_wordnet_and_the_output_says_so() {
    let m = fixture_model("kin");
    let m = m.to_str().unwrap();
    // No source names a mop; WordNet files it beside the broom (cleaning implements).
    let out = ask_without_questions(m, "a dirty mop by the sink");
    assert!(
        out.contains(r#"class=broom (read "mop" as broom by WordNet kin)"#),
        "{out}"
    );
    assert!(out.contains("Room: "), "{out}");
    // Of equally near kin the word vectors choose, so `ask` loads them for a class read
    // through a back-off too: WordNet's "hair spray" is a toiletry like the deodorant (the
    // first of its kin) and the hair gel, nearest in the vectors.
    if clarifind_parse::vectors::default_dir().is_some() {
        // The shipped Co-Occur model, with the vectors `ask` loads from models/glove.
        let shipped = |description: &str| {
            let o = bin()
                .current_dir(root())
                .args([
                    "ask",
                    description,
                    "--policy",
                    "none",
                    "--model",
                    "models/cooccur.json",
                ])
                .output()
                .unwrap();
            let (out, err) = text(&o);
            assert!(o.status.success(), "{out}\n{err}");
            out
        };
        let out = shipped("the hairspray");
        assert!(
            out.contains(r#"class=hair gel (read "hairspray" as hair gel by WordNet kin)"#),
            "{out}"
        );
        // "sport equipment" names a WordNet kind too broad for kin, and lies near no
        // class: the member nearest to it in the vectors is the golf club, and `ask` says
        // it read it by its kind. ("The ornament", such a kind too, is first a kind
        // ConceptNet names members of: a_kind_of_thing_is_read_as_any_of_its_classes.)
        let out = shipped("the sport equipment");
        assert!(
            out.contains(
                r#"class=golf club (read "sport equipment" as golf club by the WordNet kind it names)"#
            ),
            "{out}"
        );
        let out = shipped("the ornament");
        assert!(
            out.contains(
                r#"class=any of potted plant, wreath (read "ornament" as any class of the kind ConceptNet names it)"#
            ),
            "{out}"
        );
        assert!(out.contains("1. living room"), "{out}");
    } else if std::env::var("CI").is_ok() {
        panic!("CI must fetch the GloVe vectors (scripts/fetch-glove.sh)");
    }
    // An animal is never guessed as an object.
    fails_with(
        &["ask", "the cat", "--model", m],
        "",
        "no word of the description is known (not understood: cat)",
    );
}

#[test]
fn a_thing_made_for_another_is_looked_for_where_that_is() {
    let m = fixture_model("accessory");
    let m = m.to_str().unwrap();
    // A charger is a kind of thing made for another (data/lexicon/wordnet-accessories.tsv):
    // named by what it serves, it is looked for where that is, and `ask` says so.
    let out = ask_without_questions(m, "the toothbrush charger");
    assert!(
        out.contains(
            r#"Understood: class=toothbrush (read from "toothbrush charger": a battery charger, made for another thing, is looked for where that is)"#
        ),
        "{out}"
    );
    // Beside a toothbrush, a charger is still a charger.
    let out = ask_without_questions(m, "the charger next to the toothbrush");
    assert!(
        out.contains("class=battery charger") && out.contains("reference object=toothbrush"),
        "{out}"
    );
}

#[test]
fn furniture_the_object_is_next_to_is_where_to_look() {
    let m = fixture_model("near-place");
    let out = ask_without_questions(m.to_str().unwrap(), "the fork next to the coffee table");
    assert!(
        out.contains(
            r#"location=coffee table (read "coffee table" as the place to look: the object is beside it)"#
        ),
        "{out}"
    );
    assert!(
        out.contains("Location: coffee table (stated in the description)"),
        "{out}"
    );
    // A thing both a place and a reference object is still what it is next to.
    let out = ask_without_questions(m.to_str().unwrap(), "the fork next to the sink");
    assert!(out.contains("reference object=sink"), "{out}");
    assert!(!out.contains("location=sink"), "{out}");
}

#[test]
fn shipped_default_model_answers() {
    // A fresh clone has a default model: `clarifind ask` needs no --model.
    let o = bin()
        .current_dir(root())
        .args([
            "ask",
            "the silver fork",
            "--answers",
            "material=metal,cleanliness=dirty,reference object=sink",
        ])
        .output()
        .unwrap();
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        out.contains("Room: ") && out.contains("Location: "),
        "{out}"
    );
}

#[test]
fn shipped_model_is_rebuilt_from_the_shipped_corpus() {
    // models/cooccur.json must be what scripts/regenerate.sh makes from corpus/: the final
    // fit, counted on every split.
    let out = tmp("rebuild").join("cooccur.json");
    let shipped = std::fs::read(root().join("models/cooccur.json")).unwrap();
    let meta: serde_json::Value = serde_json::from_slice(&shipped).unwrap();
    let theta = meta["config"]["threshold"].as_f64().unwrap().to_string();
    // The m-estimate per query type, as `--shrinkage TYPE=M` (room=3 when shipped).
    let shrinkage: Vec<String> = meta["config"]["shrinkage"]
        .as_object()
        .map(|m| {
            m.iter()
                .flat_map(|(t, v)| ["--shrinkage".to_string(), format!("{t}={v}")])
                .collect()
        })
        .unwrap_or_default();
    let o = bin()
        .current_dir(root())
        .args([
            "train",
            "--model",
            "cooccur",
            "--corpus",
            "corpus",
            "--fit-on",
            "all",
            "--combine",
            "product",
            "--smoothing",
            "1",
            "--threshold",
            &theta,
        ])
        .args(&shrinkage)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(&out).unwrap() == shipped,
        "models/cooccur.json is stale: run scripts/regenerate.sh"
    );
}

/// `clarifind corpus neighbours` on a hand-made 2-d vector file: the nearest classes by
/// cosine, written in the file the corpus build reads; without vectors, a clear error.
#[test]
fn corpus_neighbours_lists_the_nearest_classes_and_needs_vectors() {
    let dir = tmp("neighbours");
    let vectors = dir.join("glove");
    std::fs::create_dir_all(&vectors).unwrap();
    // fork (1, 0), spoon (0.9, 0.1), bed (0, 1): float32, row-major, npy format 1.0.
    let rows: [[f32; 2]; 3] = [[1.0, 0.0], [0.9, 0.1], [0.0, 1.0]];
    let mut header = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }".to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend_from_slice(&(header.len() as u16).to_le_bytes());
    npy.extend_from_slice(header.as_bytes());
    for x in rows.iter().flatten() {
        npy.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(vectors.join("vectors.npy"), npy).unwrap();
    std::fs::write(vectors.join("words.txt"), "fork\nspoon\nbed\n").unwrap();
    let out = dir.join("neighbours.tsv");
    let o = bin()
        .args(["corpus", "neighbours", "--schema"])
        .arg(root().join("data/schema-paper.toml"))
        .arg("--vectors")
        .arg(&vectors)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("3 of 49 classes have neighbours"));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    // cos(fork, spoon) = 0.9 / sqrt(0.82) = 0.9939, cos(spoon, bed) = 0.1 / sqrt(0.82) =
    // 0.1104; fork and bed are orthogonal, no neighbours of each other.
    assert_eq!(
        lines,
        [
            "bed\tspoon\t0.1104",
            "fork\tspoon\t0.9939",
            "spoon\tfork\t0.9939",
            "spoon\tbed\t0.1104"
        ]
    );
    let o = bin()
        .args(["corpus", "neighbours", "--schema"])
        .arg(root().join("data/schema-paper.toml"))
        .arg("--vectors")
        .arg(dir.join("nowhere"))
        .arg("--out")
        .arg(dir.join("x.tsv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot read the word vectors") && err.contains("nowhere"),
        "{err}"
    );
}
