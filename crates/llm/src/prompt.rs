//! The paper's multiple-choice prompt.
//!
//! The candidate rooms (or locations) are options A, B, C, ...; one in-context example
//! shows the format; the description goes in as written, without parsing. Answers to
//! clarifying questions follow as chat turns, as in the paper: the assistant asks
//! "Question: fullness", the user answers "Answer: full"; the hypothetical answers of an
//! information-gain decision are such turns too. The model then answers with an option
//! letter as the assistant's next turn.
//!
//! The options come in the first user turn, before the question/answer turns, so the
//! prompts of one information-gain decision differ only in their last two turns: the
//! shared prefix (reused from the KV cache by the embedded engine and by llama-server's
//! prompt cache) is long and each prompt's own part is about 20 tokens.

use clarifind_core::{Evidence, Feature, Origin, Schema, TypeId};

pub const SYSTEM: &str =
    "You help a household robot find objects. Answer with the letter of the most likely option.";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    System,
    User,
    Assistant,
}

impl Role {
    /// The role's name in OpenAI-style chat messages and in ChatML.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::System => "system",
            Role::User => "user",
            Role::Assistant => "assistant",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Role::System => "System",
            Role::User => "User",
            Role::Assistant => "Assistant",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    pub role: Role,
    pub content: String,
}

impl Message {
    pub fn new(role: Role, content: impl Into<String>) -> Self {
        Self {
            role,
            content: content.into(),
        }
    }
}

/// A conversation whose next turn is the assistant's option letter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Prompt {
    pub messages: Vec<Message>,
}

impl Prompt {
    /// The conversation as one transcript, for completion endpoints: the system text, then
    /// `User: ...` and `Assistant: ...` lines, ending with `Assistant:` so that the next
    /// token is the letter.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for m in &self.messages {
            match m.role {
                Role::System => out.push_str(&m.content),
                r => out.push_str(&format!("{}: {}", r.label(), m.content)),
            }
            out.push_str("\n\n");
        }
        out.push_str("Assistant:");
        out
    }

    /// Everything the user said, for tests and transcripts.
    pub fn user_text(&self) -> String {
        self.messages
            .iter()
            .filter(|m| m.role == Role::User)
            .map(|m| m.content.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// The most options one prompt can letter: A to Z, each letter one token.
pub const MAX_OPTIONS: usize = 26;

/// The letter of option `i` (callers keep `i` below [`MAX_OPTIONS`]).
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

/// The first user turn: a description, the question and the options.
fn question_turn(description: &str, ask: &str, options: &[String]) -> String {
    let mut user = format!("Description: {description}\n{ask}\n");
    for (i, name) in options.iter().enumerate() {
        user.push_str(&format!("{}. {name}\n", letter(i)));
    }
    user.push_str("Answer with the letter of an option.");
    user
}

/// A clarification as the paper writes it: the assistant asks, the user answers.
fn push_turn(messages: &mut Vec<Message>, type_name: &str, answer: &str) {
    messages.push(Message::new(
        Role::Assistant,
        format!("Question: {type_name}"),
    ));
    messages.push(Message::new(Role::User, format!("Answer: {answer}")));
}

/// The in-context example (a made-up object, not from any evaluation data).
fn example(messages: &mut Vec<Message>) {
    let options = ["kitchen", "bathroom", "garage"].map(String::from);
    messages.push(Message::new(
        Role::User,
        question_turn(
            "a white towel that is damp",
            "Which room is the object most likely in?",
            &options,
        ),
    ));
    push_turn(messages, "reference object", "toilet");
    messages.push(Message::new(Role::Assistant, "B"));
}

/// The prompt for `query` with the options in `order` (indices of the type's values).
pub fn build(schema: &Schema, evidence: &Evidence, query: TypeId, order: &[usize]) -> Prompt {
    let mut messages = vec![Message::new(Role::System, SYSTEM)];
    example(&mut messages);
    let description = evidence.description.as_deref().unwrap_or("").trim();
    let options: Vec<String> = order
        .iter()
        .map(|&v| {
            schema
                .value_name(Feature::new(query, clarifind_core::ValueId(v)))
                .to_string()
        })
        .collect();
    messages.push(Message::new(
        Role::User,
        question_turn(description, &ask_line(schema, query), &options),
    ));
    for (t, a) in turns(schema, evidence) {
        push_turn(&mut messages, &t, &a);
    }
    Prompt { messages }
}

/// The most answers a question of the "Clar" prompt lists. The paper lists every answer,
/// and its largest type, the 49 COCO classes, is listed in full; the open vocabulary's
/// classes and reference objects (over a thousand each) are said to be names instead, as
/// listing them would take some 8,000 tokens, more than a small model's context and
/// minutes of CPU time per choice.
pub const MAX_LISTED_ANSWERS: usize = 49;

/// A question's possible answers as the "Clar" prompt lists them.
fn answers_line(values: &[&str]) -> String {
    if values.len() <= MAX_LISTED_ANSWERS {
        values.join(", ")
    } else {
        format!("a name, one of {}", values.len())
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
            answers_line(&answers)
        ));
    }
    user.push_str(&format!("{}. Predict now\n", letter(candidates.len())));
    user.push_str("Answer with the letter of an option.");
    Prompt {
        messages: vec![
            Message::new(Role::System, SYSTEM),
            Message::new(Role::User, user),
        ],
    }
}
