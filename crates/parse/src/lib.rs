//! Description text and free-text answers -> schema features.

pub mod answer;
pub mod lexicon;
pub mod parser;
pub mod text;
pub mod vectors;
pub mod wordnet;

pub use answer::{expected_values, parse_answer, AnswerError};
pub use lexicon::{Lexicon, LexiconSources};
pub use parser::{
    Found, FoundKind, ParseError, Parsed, Parser, ACCESSORY_OF, ANY_OF_CONCEPTNET_KIND,
    ANY_USED_FOR, COMPOUND_MODIFIER, KIND_MODIFIERS, NEAR_PLACE, NEGATORS, NOT_RULED_OUT,
    OTHER_SPELLING,
};
