//! Free-text answers to a clarifying question, mapped onto the asked type's values.

use crate::lexicon::Lexicon;
use crate::parser::Negation;
use crate::text::{canon, is_boundary, is_stopword, tokenize};
use clarifind_core::{Answer, Schema, TypeId, ValueId};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AnswerError {
    #[error("the answer is empty; type a value, or \"don't know\"")]
    Empty,
    #[error("'{text}' is not a {type_name}; expected {expected}, or \"don't know\"")]
    NoValue {
        text: String,
        type_name: String,
        expected: String,
    },
    /// Asked for a thing, the answer names something of another type ("the coffee
    /// table", a location, when asked what the object is next to).
    #[error(
        "'{named}' is a {other_type}, not a {type_name}; expected {expected}, or \"don't know\""
    )]
    OtherType {
        named: String,
        other_type: String,
        type_name: String,
        expected: String,
    },
    /// The answer says only what the object is not, and that leaves several values.
    #[error(
        "'{text}' says what the {type_name} is not; say what it is: {expected}, or \"don't know\""
    )]
    OnlyRuledOut {
        text: String,
        type_name: String,
        expected: String,
    },
}

/// Types with at most this many values list them all when an answer fits none.
const LISTED_VALUES: usize = 24;
/// How many of a larger type's values the error names as examples.
const EXAMPLE_VALUES: usize = 6;

const UNKNOWN: &[&str] = &[
    "none",
    "n/a",
    "na",
    "unknown",
    "dont know",
    "don't know",
    "do not know",
    "i dont know",
    "i don't know",
    "i do not know",
    "not sure",
    "no idea",
    "idk",
    "skip",
    "pass",
    "unsure",
    "can't say",
    "cant say",
    "no clue",
    "?",
    "-",
];

/// Maps `text` onto values of type `t`. Several values may be given ("black, red",
/// "black and red"). Words around the value ("it is made of metal") are allowed; an
/// answer in which no value of the type is found is an error, so nothing a person says
/// is dropped silently.
pub fn parse_answer(
    schema: &Schema,
    lexicon: &Lexicon,
    t: TypeId,
    text: &str,
) -> Result<Answer, AnswerError> {
    let trimmed = text.trim().to_lowercase().replace('\u{2019}', "'");
    if trimmed.is_empty() {
        return Err(AnswerError::Empty);
    }
    let squashed = trimmed.trim_end_matches(['.', '!']).trim();
    if UNKNOWN.contains(&squashed) || UNKNOWN.contains(&squashed.replace('\'', "").as_str()) {
        return Ok(Answer::Unknown);
    }
    let toks: Vec<String> = tokenize(&trimmed).into_iter().map(|w| canon(&w)).collect();
    // Values after a negating word are what it is not ("not dirty", "it isn't red, it's
    // blue"), read as in a description ([`Negation`]).
    let mut values: Vec<ValueId> = Vec::new();
    let mut ruled_out: Vec<ValueId> = Vec::new();
    let mut negation = Negation::default();
    let mut other: Option<(String, TypeId)> = None;
    let names_things = ["class", "reference object"]
        .iter()
        .any(|n| schema.type_id(n) == Some(t));
    let mut i = 0;
    while i < toks.len() {
        if negation.at(&toks, i, lexicon) || is_boundary(&toks[i]) {
            i += 1;
            continue;
        }
        let found = if negation.is_on() {
            &mut ruled_out
        } else {
            &mut values
        };
        let mut matched = 0;
        for len in (1..=lexicon.max_len().min(toks.len() - i)).rev() {
            let span = &toks[i..i + len];
            if span.iter().any(|w| is_boundary(w)) {
                continue;
            }
            let phrase = span.join(" ");
            let mut vs = lexicon.of_type(&phrase, t);
            // Asked for a thing, a longer name of another type is what the answer names:
            // "the coffee table" (a place) is no coffee. Only its head noun may still be
            // a thing, as compounds are head-final. (Asked for an attribute, the word
            // before a thing's name is one: "a plastic bottle" is plastic.)
            let named_otherwise = (vs.is_empty() && len > 1 && names_things)
                .then(|| lexicon.lookup(&phrase).and_then(|f| f.first()))
                .flatten();
            if let Some(f) = named_otherwise {
                vs = (1..len)
                    .find_map(|start| {
                        let head = lexicon.of_type(&span[start..].join(" "), t);
                        (!head.is_empty()).then_some(head)
                    })
                    .unwrap_or_default();
                if vs.is_empty() {
                    other.get_or_insert((phrase.clone(), f.type_id));
                    matched = len;
                    break;
                }
            }
            if !vs.is_empty() {
                negation.read_one();
                for v in vs {
                    if !found.contains(&v) {
                        found.push(v);
                    }
                }
                matched = len;
                break;
            }
        }
        // One word no name matched: an "-ish" colour ("reddish" is red, as in a
        // description), else a typo's correction.
        if matched == 0 {
            let fs = lexicon.ish_colour(&toks[i], t).or_else(|| {
                (!is_stopword(&toks[i]))
                    .then(|| lexicon.correct(&toks[i]).map(|(_, fs)| fs))
                    .flatten()
            });
            if let Some(fs) = fs {
                if fs.iter().any(|f| f.type_id == t) {
                    negation.read_one();
                }
                for f in fs.iter().filter(|f| f.type_id == t) {
                    if !found.contains(&f.value) {
                        found.push(f.value);
                    }
                }
            }
        }
        i += matched.max(1);
    }
    values.retain(|v| !ruled_out.contains(v));
    let ft = schema.feature_type(t);
    if values.is_empty() && !ruled_out.is_empty() {
        // One value per object, and all but one ruled out: that one ("not dirty": clean).
        let left: Vec<ValueId> = (0..ft.values.len())
            .map(ValueId)
            .filter(|v| !ruled_out.contains(v))
            .collect();
        if let ([v], false) = (left.as_slice(), ft.multi_valued) {
            return Ok(Answer::Values(vec![*v]));
        }
        let names: Vec<&str> = left.iter().map(|v| ft.values[v.0].name.as_str()).collect();
        return Err(AnswerError::OnlyRuledOut {
            text: text.trim().to_string(),
            type_name: ft.name.clone(),
            expected: expected_values(&names),
        });
    }
    if values.is_empty() {
        let names: Vec<&str> = ft.values.iter().map(|v| v.name.as_str()).collect();
        if let Some((named, other_type)) = other {
            return Err(AnswerError::OtherType {
                named,
                other_type: schema.type_name(other_type).to_string(),
                type_name: ft.name.clone(),
                expected: expected_values(&names),
            });
        }
        return Err(AnswerError::NoValue {
            text: text.trim().to_string(),
            type_name: ft.name.clone(),
            expected: expected_values(&names),
        });
    }
    Ok(Answer::Values(values))
}

/// The values an answer may name, for an error: a type with hundreds of values (class,
/// reference object) is named by count and a few examples, as the whole list would bury
/// the prompt.
pub fn expected_values(names: &[&str]) -> String {
    if names.len() <= LISTED_VALUES {
        format!("one of: {}", names.join(", "))
    } else {
        format!(
            "any of its {} names (e.g. {})",
            names.len(),
            names[..EXAMPLE_VALUES].join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Schema, Lexicon) {
        let s = Schema::default_schema();
        let l = Lexicon::new(&s);
        (s, l)
    }

    fn names(s: &Schema, t: TypeId, a: &Answer) -> Vec<String> {
        match a {
            Answer::Values(v) => v
                .iter()
                .map(|&v| s.value_name(clarifind_core::Feature::new(t, v)).to_string())
                .collect(),
            Answer::Unknown => vec!["?".into()],
        }
    }

    #[test]
    fn answers_map_onto_values() {
        let (s, l) = setup();
        let material = s.type_id("material").unwrap();
        let colour = s.type_id("colour").unwrap();
        let a = parse_answer(&s, &l, material, "Stainless steel").unwrap();
        assert_eq!(names(&s, material, &a), vec!["metal"]);
        let a = parse_answer(&s, &l, material, "it's made of metal").unwrap();
        assert_eq!(names(&s, material, &a), vec!["metal"]);
        let a = parse_answer(&s, &l, colour, "black, red").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["black", "red"]);
        let a = parse_answer(&s, &l, colour, "Grey and white").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["gray", "white"]);
        // "orange" as a colour here, because the question is about colour.
        let a = parse_answer(&s, &l, colour, "orange").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["orange"]);
        // "-ish" colours, as in descriptions.
        let a = parse_answer(&s, &l, colour, "kind of reddish").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["red"]);
        let a = parse_answer(&s, &l, colour, "whitish, I think").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["white"]);
    }

    /// Asked what the object is next to, "the coffee table" names a place, not coffee (an
    /// error says so); a compound's head noun is still read ("the kitchen sink"), and an
    /// attribute before a thing's name still answers an attribute question.
    #[test]
    fn a_longer_name_of_another_type_is_not_read_by_its_first_word() {
        let (s, l) = setup();
        let reference = s.type_id("reference object").unwrap();
        let material = s.type_id("material").unwrap();
        let coffee = s
            .feature_type(reference)
            .values
            .iter()
            .any(|v| v.name == "coffee");
        assert!(coffee, "the fixture needs a reference object named coffee");
        let err = parse_answer(&s, &l, reference, "the coffee table").unwrap_err();
        assert!(
            matches!(&err, AnswerError::OtherType { named, other_type, .. }
                if named == "coffee table" && other_type == "location"),
            "{err:?}"
        );
        assert!(err
            .to_string()
            .starts_with("'coffee table' is a location, not a reference object"));
        let a = parse_answer(&s, &l, reference, "coffee").unwrap();
        assert_eq!(names(&s, reference, &a), vec!["coffee"]);
        let a = parse_answer(&s, &l, reference, "the kitchen sink").unwrap();
        assert_eq!(names(&s, reference, &a), vec!["sink"]);
        let a = parse_answer(&s, &l, reference, "the couch, near the coffee table").unwrap();
        assert_eq!(names(&s, reference, &a), vec!["couch"]);
        let a = parse_answer(&s, &l, material, "a paper towel").unwrap();
        assert_eq!(names(&s, material, &a), vec!["paper"]);
    }

    /// An answer may say what the object is not: the values it names after "not" are no
    /// answer ("it isn't red, it's blue": blue); when that is all it says, one value per
    /// object and one left is that one ("not dirty": clean), else it asks for what it is.
    #[test]
    fn negated_values_are_not_the_answer() {
        let (s, l) = setup();
        let cleanliness = s.type_id("cleanliness").unwrap();
        let fullness = s.type_id("fullness").unwrap();
        let colour = s.type_id("colour").unwrap();
        for text in ["not dirty", "it isn't dirty", "No, it's not dirty."] {
            let a = parse_answer(&s, &l, cleanliness, text).unwrap();
            assert_eq!(names(&s, cleanliness, &a), vec!["clean"], "{text}");
        }
        let a = parse_answer(&s, &l, colour, "it isn't red, it's blue").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["blue"]);
        let a = parse_answer(&s, &l, colour, "not red but blue").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["blue"]);
        // As in a description, "and" after a negated value ends the negation.
        let a = parse_answer(&s, &l, colour, "not red and blue").unwrap();
        assert_eq!(names(&s, colour, &a), vec!["blue"]);
        let err = parse_answer(&s, &l, fullness, "not empty").unwrap_err();
        assert_eq!(
            err.to_string(),
            "'not empty' says what the fullness is not; say what it is: one of: full, half, or \"don't know\""
        );
        assert!(matches!(
            parse_answer(&s, &l, colour, "not red"),
            Err(AnswerError::OnlyRuledOut { .. })
        ));
        // A negated verb negates no value.
        let a = parse_answer(&s, &l, cleanliness, "I can't tell, maybe dirty").unwrap();
        assert_eq!(names(&s, cleanliness, &a), vec!["dirty"]);
        // "not sure" is still not knowing.
        assert_eq!(
            parse_answer(&s, &l, colour, "not sure"),
            Ok(Answer::Unknown)
        );
    }

    /// An answer is read as a description is: "the skis" (a plural that folding keeps
    /// whole) names the ski.
    #[test]
    fn plurals_in_i_are_read_in_answers() {
        let (s, l) = setup();
        let reference = s.type_id("reference object").unwrap();
        let a = parse_answer(&s, &l, reference, "next to the skis").unwrap();
        assert_eq!(names(&s, reference, &a), vec!["ski"]);
    }

    #[test]
    fn dont_know_and_no_value() {
        let (s, l) = setup();
        let c = s.type_id("cleanliness").unwrap();
        for text in ["I don't know", "none", "N/A", "not sure.", "dont know"] {
            assert_eq!(parse_answer(&s, &l, c, text), Ok(Answer::Unknown), "{text}");
        }
        let err = parse_answer(&s, &l, c, "purple").unwrap_err();
        assert!(err.to_string().contains("one of: clean, dirty"), "{err}");
        assert_eq!(parse_answer(&s, &l, c, "   "), Err(AnswerError::Empty));
    }

    /// A type with hundreds of values is named by its count and six examples, not listed.
    #[test]
    fn no_value_of_a_large_type_is_a_short_message() {
        let (s, l) = setup();
        let class = s.type_id("class").unwrap();
        let names: Vec<&str> = s
            .feature_type(class)
            .values
            .iter()
            .map(|v| v.name.as_str())
            .collect();
        let err = parse_answer(&s, &l, class, "zzzq xqq")
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            format!(
                "'zzzq xqq' is not a class; expected any of its {} names (e.g. {}), or \"don't know\"",
                names.len(),
                names[..6].join(", ")
            )
        );
        assert!(err.len() < 200, "{err}");
    }
}
