//! The word-vector back-off on the real GloVe vectors (`scripts/fetch-glove.sh`; CI fetches
//! them, so there this test runs).

use clarifind_core::Schema;
use clarifind_parse::vectors::{default_dir, WordVectors};
use clarifind_parse::{ParseError, Parser};

/// The shipped schema's parser with the real vectors; none (and a skip, except on CI)
/// when they have not been fetched.
fn parser_with_vectors() -> Option<(Schema, Parser)> {
    let Some(dir) = default_dir() else {
        eprintln!("skipped: no GloVe vectors (run scripts/fetch-glove.sh)");
        if std::env::var("CI").is_ok() {
            panic!("CI must fetch the GloVe vectors (scripts/fetch-glove.sh)");
        }
        return None;
    };
    let s = Schema::default_schema();
    let p = Parser::new(&s).with_vectors(WordVectors::load(&dir).unwrap());
    Some((s, p))
}

#[test]
fn brand_names_back_off_to_their_kind() {
    let Some((s, p)) = parser_with_vectors() else {
        return;
    };
    // Words in no source and no WordNet entry, read as the kind they name.
    // Rarer household words too, below the 150,000th (earbuds 129,578).
    for (word, class) in [
        ("ipad", "tablet"),
        ("vaseline", "lotion"),
        ("clorox", "detergent"),
        ("earbuds", "headphones"),
    ] {
        let got = p.parse(&format!("the {word}")).unwrap();
        let f = &got.features[0];
        assert_eq!(s.value_name(f.feature), class, "{word}");
        assert_eq!(f.backoff, Some("word vectors"));
    }
    // A word WordNet places beside several classes is read as the one nearest in the
    // vector space.
    for (word, class) in [("mop", "broom"), ("makeup", "lipstick")] {
        let got = p.parse(&format!("the {word}")).unwrap();
        let f = &got.features[0];
        assert_eq!(s.value_name(f.feature), class, "{word}");
        assert_eq!(f.backoff, Some("WordNet kin"));
    }
    // A word WordNet files under a class is that class, whatever the vectors say: a spork
    // lies nowhere near a fork in them (0.6 from an arepa), but it is cutlery.
    let got = p.parse("the spork").unwrap();
    assert_eq!(s.value_name(got.features[0].feature), "cutlery");
    assert_eq!(got.features[0].backoff, None);
    // Too rare for a trustworthy vector, or nothing near enough: still not understood,
    // never a wild guess.
    // Nor are animals and body parts, whatever lies near them ("cat" 0.7 from mouse).
    for word in ["roomba", "thingamajig", "cat", "rabbit", "finger"] {
        assert!(
            matches!(
                p.parse(&format!("the {word}")),
                Err(ParseError::NothingKnown { .. })
            ),
            "{word}"
        );
    }
}

/// What a "next to" names is read the way an unknown object is, as the reference object
/// nearest to it in the vectors; an animal stays unread.
#[test]
fn what_the_object_is_next_to_backs_off_too() {
    let Some((s, p)) = parser_with_vectors() else {
        return;
    };
    let read = |text: &str| -> Vec<(String, String)> {
        p.parse(text)
            .unwrap()
            .features
            .iter()
            .map(|f| {
                (
                    s.type_name(f.feature.type_id).to_string(),
                    s.value_name(f.feature).to_string(),
                )
            })
            .collect()
    };
    let got = read("the basket next to the fireplace");
    assert_eq!(got[0], ("class".to_string(), "basket".to_string()));
    assert_eq!(got[1].0, "reference object");
    assert!(got[1].1.ends_with("fireplace"), "{got:?}");
    assert_eq!(read("the cup next to the cat").len(), 1);
}

/// A head that names a thing only by what it is for ("supplies", "stuff", "things") is no
/// guess at a class by itself: the vectors put "supplies" 0.7 from an essential oil and
/// "stuff" near a garbage can, which says nothing of the office supplies or the bathroom
/// stuff. The room they name is read, and the head is reported as not understood.
#[test]
fn a_head_named_for_its_use_is_no_class_by_itself() {
    let Some((s, p)) = parser_with_vectors() else {
        return;
    };
    for (text, room, head) in [
        ("the office supplies", "office", "supplies"),
        ("the bathroom stuff", "bathroom", "stuff"),
        ("the kitchen things", "kitchen", "things"),
    ] {
        let got = p.parse(text).unwrap();
        let read: Vec<(&str, &str)> = got
            .features
            .iter()
            .map(|f| (s.type_name(f.feature.type_id), s.value_name(f.feature)))
            .collect();
        assert_eq!(read, [("room", room)], "{text}");
        assert!(got.kind.is_none(), "{text}");
        assert_eq!(got.unrecognized, [head], "{text}");
    }
    // Alone it names nothing known.
    for text in ["the supplies", "the stuff"] {
        assert!(
            matches!(p.parse(text), Err(ParseError::NothingKnown { .. })),
            "{text}"
        );
    }
    // With what it is for, it is still the things used for that ("the writing supplies").
    assert!(p.parse("the writing supplies").unwrap().kind.is_some());
}
