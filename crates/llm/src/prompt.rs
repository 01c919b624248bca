//! The paper's multiple-choice prompt.
//!
//! The candidate rooms (or locations) are options A, B, C, ...; one in-context example
//! shows the format; the description goes in as written, without parsing; answers to
//! clarifying questions follow as "Question: fullness / Answer: full" turns, and so do the
//! hypothetical answers of an information-gain decision. The prompt ends with "Answer:",
//! so the next token is an option letter.

use clarifind_core::{Evidence, Feature, Origin, Schema, TypeId};

pub const SYSTEM: &str =
    "You help a household robot find objects. Answer with the letter of the most likely option.";

/// The in-context example (a made-up object, not from any evaluation data).
const EXAMPLE: &str = "Description: a white towel that is damp\n\
Question: reference object\nAnswer: toilet\n\
Which room is the object most likely in?\n\
A. kitchen\nB. bathroom\nC. garage\n\
Answer: B\n";

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Prompt {
    pub system: String,
    /// Everything the user turn holds, ending with "Answer:".
    pub user: String,
}

impl Prompt {
    /// The whole prompt as one text, for completion endpoints.
    pub fn text(&self) -> String {
        format!("{}\n\n{}", self.system, self.user)
    }
}

/// The letter of option `i` (A..Z, then AA.. is never needed: a type has < 26 values).
pub fn letter(i: usize) -> String {
    char::from(b'A' + (i % 26) as u8).to_string()
}

/// The question line for a query type.
fn ask_line(schema: &Schema, query: TypeId) -> String {
    if query == schema.room() {
        "Which room is the object most likely in?".into()
    } else if query == schema.location() {
        "Where in the room is the object most likely?".into()
    } else {
        format!(
            "Which {} does the object most likely have?",
            schema.type_name(query)
        )
    }
}

/// Evidence beyond the description, as question/answer turns in the order it came.
pub fn turns(schema: &Schema, evidence: &Evidence) -> Vec<(String, String)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for item in &evidence.items {
        if item.origin == Origin::Description && evidence.description.is_some() {
            // The model reads the description itself.
            continue;
        }
        let t = schema.type_name(item.feature.type_id).to_string();
        let v = schema.value_name(item.feature).to_string();
        match out.iter_mut().find(|(k, _)| *k == t) {
            Some((_, vs)) => vs.push(v),
            None => out.push((t, vec![v])),
        }
    }
    out.into_iter().map(|(t, vs)| (t, vs.join(", "))).collect()
}

/// The prompt for `query` with the options in `order` (indices of the type's values).
pub fn build(schema: &Schema, evidence: &Evidence, query: TypeId, order: &[usize]) -> Prompt {
    let mut user = String::from(EXAMPLE);
    user.push('\n');
    let description = evidence.description.as_deref().unwrap_or("").trim();
    user.push_str(&format!("Description: {description}\n"));
    for (t, a) in turns(schema, evidence) {
        user.push_str(&format!("Question: {t}\nAnswer: {a}\n"));
    }
    user.push_str(&ask_line(schema, query));
    user.push('\n');
    for (i, &v) in order.iter().enumerate() {
        let name = schema.value_name(Feature::new(query, clarifind_core::ValueId(v)));
        user.push_str(&format!("{}. {name}\n", letter(i)));
    }
    user.push_str("Answer:");
    Prompt {
        system: SYSTEM.to_string(),
        user,
    }
}

/// The prompt of the "Clar" policy: the model sees every question it may ask with its
/// possible answers and picks one, or the last option, to predict now.
pub fn build_choice(
    schema: &Schema,
    evidence: &Evidence,
    query: TypeId,
    candidates: &[TypeId],
) -> Prompt {
    let mut user = String::new();
    let description = evidence.description.as_deref().unwrap_or("").trim();
    user.push_str(&format!("Description: {description}\n"));
    for (t, a) in turns(schema, evidence) {
        user.push_str(&format!("Question: {t}\nAnswer: {a}\n"));
    }
    let target = if query == schema.room() {
        "room"
    } else {
        "place in the room"
    };
    user.push_str(&format!(
        "The robot must find the object's {target}. It may ask the person one question first, or predict now. Which is most useful?\n"
    ));
    for (i, &t) in candidates.iter().enumerate() {
        let ft = schema.feature_type(t);
        let answers: Vec<&str> = ft.values.iter().map(|v| v.name.as_str()).collect();
        user.push_str(&format!(
            "{}. Ask \"{}\" (answers: {})\n",
            letter(i),
            ft.question,
            answers.join(", ")
        ));
    }
    user.push_str(&format!("{}. Predict now\n", letter(candidates.len())));
    user.push_str("Answer:");
    Prompt {
        system: SYSTEM.to_string(),
        user,
    }
}
