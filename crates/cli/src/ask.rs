//! `clarifind ask`: one object, asked about at the terminal or scripted.

use anyhow::{bail, Context, Result};
use clarifind_core::{
    AnswerPrior, DialogueConfig, Feature, Policy, Prediction, Question, Schema, Step, TypeId,
};
use clarifind_parse::Parser;
use clarifind_session::{Session, SessionError, SessionOptions};
use serde_json::json;
use std::collections::HashMap;
use std::io::{BufRead, IsTerminal, Write};
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PolicyArg {
    Informative,
    Random,
    None,
    /// The model chooses its own questions (LLMs only; the paper's "Clar").
    ModelChosen,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PriorArg {
    Uniform,
    Model,
}

impl From<PriorArg> for AnswerPrior {
    fn from(p: PriorArg) -> Self {
        match p {
            PriorArg::Uniform => AnswerPrior::Uniform,
            PriorArg::Model => AnswerPrior::Model,
        }
    }
}

/// The question budget and the information gain's answer prior, for the evaluations that
/// play dialogues with a simulated user.
#[derive(Debug, clap::Args)]
pub struct QuestionArgs {
    /// Confidence threshold for every model; default: each model's own.
    #[arg(long)]
    pub threshold: Option<f64>,
    #[arg(long, default_value_t = 2)]
    pub max_questions: usize,
    /// p'(v) in the information gain: uniform (the paper) or the model's prediction.
    #[arg(long, value_enum, default_value_t = PriorArg::Uniform)]
    pub answer_prior: PriorArg,
}

#[derive(Debug, clap::Args)]
pub struct AskArgs {
    /// What to find, in your own words ("the silver fork next to the sink").
    pub description: String,
    /// Knowledge model: a model file (its `format` says which kind), `KIND:PATH`, `llm:http`,
    /// `llm:gguf:PATH` or `llm:smollm2`. Default: the shipped model.
    #[arg(long)]
    pub model: Option<String>,
    /// Ask when the confidence (max probability) is at or below this. Default: the model's.
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Most questions over both stages together.
    #[arg(long, default_value_t = 2)]
    pub max_questions: usize,
    #[arg(long, value_enum, default_value_t = PolicyArg::Informative)]
    pub policy: PolicyArg,
    /// p'(v) in the information gain: uniform (the paper) or the model's prediction.
    #[arg(long, value_enum, default_value_t = PriorArg::Uniform)]
    pub answer_prior: PriorArg,
    /// Predict the location without the predicted room (ablation).
    #[arg(long)]
    pub non_iterative: bool,
    /// Scripted answers, e.g. `material=metal,cleanliness=dirty` (a part without `=`
    /// continues the previous value: `colour=black,red`). Questions without a scripted
    /// answer get "don't know".
    #[arg(long)]
    pub answers: Option<String>,
    /// What the object is not, e.g. `room=kitchen,bathroom` (the rooms already searched):
    /// those values get no probability and the rest is ranked. A part without `=` is
    /// another value of the previous type.
    #[arg(long)]
    pub rule_out: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// How many ranked rooms and locations to print.
    #[arg(long, default_value_t = 3)]
    pub top: usize,
    /// Seed for the random policy.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// The type a `--answers` or `--rule-out` part names ("color" is the colour).
fn type_named(schema: &Schema, flag: &str, name: &str) -> Result<TypeId> {
    let k = name.trim().to_lowercase();
    let k = if k == "color" {
        "colour".to_string()
    } else {
        k
    };
    match schema.type_id(&k) {
        Some(t) => Ok(t),
        None => bail!(
            "{flag} names unknown type '{k}'; types are: {}",
            schema
                .types()
                .iter()
                .map(|t| t.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Splits `type=value,...` into a map of type name -> answer text.
pub fn parse_scripted(schema: &Schema, text: &str) -> Result<HashMap<String, String>> {
    let mut map: HashMap<String, String> = HashMap::new();
    let mut last: Option<String> = None;
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        match part.split_once('=') {
            Some((k, v)) => {
                let t = type_named(schema, "--answers", k)?;
                let k = schema.type_name(t).to_string();
                if !schema.feature_type(t).queryable {
                    bail!("--answers: '{k}' is predicted, never asked");
                }
                map.insert(k.clone(), v.trim().to_string());
                last = Some(k);
            }
            None => match &last {
                Some(k) => {
                    let e = map.entry(k.clone()).or_default();
                    e.push_str(", ");
                    e.push_str(part);
                }
                None => bail!("--answers: '{part}' has no type (write type=value)"),
            },
        }
    }
    Ok(map)
}

/// `--rule-out`'s `type=value,...` as features; every name must be the schema's own.
pub fn parse_ruled_out(schema: &Schema, text: &str) -> Result<Vec<Feature>> {
    let mut out = Vec::new();
    let mut last: Option<TypeId> = None;
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (t, value) = match part.split_once('=') {
            Some((k, v)) => (type_named(schema, "--rule-out", k)?, v.trim()),
            None => match last {
                Some(t) => (t, part),
                None => bail!("--rule-out: '{part}' has no type (write type=value)"),
            },
        };
        let Some(v) = schema.value_id(t, &value.to_lowercase()) else {
            let ft = schema.feature_type(t);
            let names: Vec<&str> = ft.values.iter().map(|v| v.name.as_str()).collect();
            bail!(
                "--rule-out: '{value}' is not a {}; expected {}",
                ft.name,
                clarifind_parse::expected_values(&names)
            );
        };
        out.push(Feature::new(t, v));
        last = Some(t);
    }
    Ok(out)
}

pub fn run(args: AskArgs) -> Result<()> {
    let model = crate::models::load(args.model.as_deref())?;
    let schema = model.schema().clone();
    let mut parser = Parser::new(&schema);
    // Word vectors are optional (scripts/fetch-glove.sh) and 80 MB: loaded only when the
    // description names no class a word list reads as written (a word no list knows, or a
    // noun read only as an attribute, "the bleach", may name one; of a word's equally near
    // WordNet kin the vectors choose: "hairspray" is hair gel, not the first, deodorant),
    // or a word was read as a typo (the vectors tell a typo from a word: "paint" is not
    // "pants"), or a word no list knows may name what the object is next to ("next to
    // the fireplace").
    let first = parser.parse_lenient(&args.description);
    let class = schema.type_id("class");
    let reference = schema.type_id("reference object");
    let sure_class = first
        .features
        .iter()
        .any(|f| Some(f.feature.type_id) == class && !f.corrected && f.backoff.is_none());
    let typo = first.features.iter().any(|f| f.corrected);
    let unread_thing = !first.unrecognized.is_empty()
        && !first
            .features
            .iter()
            .any(|f| Some(f.feature.type_id) == reference);
    if !sure_class || typo || unread_thing {
        if let Some(v) = crate::models::word_vectors()? {
            parser = parser.with_vectors(v);
        }
    }
    let parser = Arc::new(parser);
    let scripted = match &args.answers {
        Some(a) => Some(parse_scripted(&schema, a)?),
        None => None,
    };
    let ruled_out = match &args.rule_out {
        Some(r) => parse_ruled_out(&schema, r)?,
        None => Vec::new(),
    };
    let threshold = args.threshold.unwrap_or_else(|| model.default_threshold());
    let config = DialogueConfig {
        threshold,
        max_questions: args.max_questions,
        policy: match args.policy {
            PolicyArg::Informative => Policy::Informative {
                prior: args.answer_prior.into(),
            },
            PolicyArg::Random => Policy::Random,
            PolicyArg::None => Policy::None,
            PolicyArg::ModelChosen => Policy::ModelChosen,
        },
        iterative: !args.non_iterative,
        unknown_counts: false,
        seed: args.seed,
    };
    let (mut session, mut step) = Session::start(
        model.clone(),
        parser,
        &args.description,
        SessionOptions {
            ruled_out,
            ..SessionOptions::new(config)
        },
    )?;
    let understood: Vec<String> = session
        .understood()
        .iter()
        .map(|f| {
            let name = format!("{}={}", f.type_name, f.value);
            if f.corrected {
                format!("{name} (read \"{}\" as a typo)", f.text)
            } else if f.backoff.as_deref() == Some(clarifind_parse::COMPOUND_MODIFIER) {
                format!(
                    "{name} (read from \"{}\": a thing named for another is kept by it)",
                    f.text
                )
            } else if let Some(object) = &f.object {
                let a = if object.starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "an"
                } else {
                    "a"
                };
                format!(
                    "{name} (read from \"{}\": {a} {object}, made for another thing, is looked for where that is)",
                    f.text
                )
            } else if f.backoff.as_deref() == Some(clarifind_parse::NEAR_PLACE) {
                format!(
                    "{name} (read \"{}\" as the place to look: the object is beside it)",
                    f.text
                )
            } else if f.backoff.as_deref() == Some(clarifind_parse::NOT_RULED_OUT) {
                format!(
                    "{name} (read \"{}\" as {}: {})",
                    f.text,
                    f.value,
                    clarifind_parse::NOT_RULED_OUT
                )
            } else if let Some(how) = f.backoff.as_ref().filter(|_| !f.one_of.is_empty()) {
                format!("{name} (read \"{}\" as {how})", f.text)
            } else if let Some(how) = &f.backoff {
                format!("{name} (read \"{}\" as {} by {how})", f.text, f.value)
            } else if !same_words(&f.text, &f.value) {
                format!("{name} (read \"{}\" as {})", f.text, f.value)
            } else {
                name
            }
        })
        .collect();
    // Human-facing text goes to stderr under --json so stdout stays one JSON document.
    let mut say: Box<dyn Write> = if args.json {
        Box::new(std::io::stderr())
    } else {
        Box::new(std::io::stdout())
    };
    writeln!(say, "Understood: {}", understood.join(", "))?;
    if !session.not_understood().is_empty() {
        writeln!(
            say,
            "Not understood: {}",
            session.not_understood().join(", ")
        )?;
    }
    if !session.not_used().is_empty() {
        writeln!(say, "Not used: {}", session.not_used().join("; "))?;
    }
    if !session.ruled_out().is_empty() {
        let ruled_out: Vec<String> = session
            .ruled_out()
            .iter()
            .map(|f| {
                let name = format!("{}={}", f.type_name, f.value);
                if same_words(&f.text, &f.value) {
                    name
                } else {
                    format!("{name} (from \"{}\")", f.text)
                }
            })
            .collect();
        writeln!(say, "Ruled out: {}", ruled_out.join(", "))?;
    }
    writeln!(say, "Model: {} (threshold {threshold})", model.name())?;

    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut n = 0;
    let mut room_told = false;
    let prediction = loop {
        match step {
            Step::Done(p) => break p,
            Step::Ask(q) => {
                n += 1;
                // Before the first question about where in the room: which room that is.
                if let (false, Some(room)) = (room_told, session.decided_room()) {
                    let how = if room.stated {
                        "stated".to_string()
                    } else {
                        format!("confidence {:.2}", room.confidence)
                    };
                    writeln!(say, "Room: {} ({how}); now where in it", room.predicted)?;
                    room_told = true;
                }
                step = match &scripted {
                    Some(map) => scripted_answer(&mut session, &q, map, &mut say)?,
                    None => interactive_answer(&mut session, &q, n, &mut lines, &mut say)?,
                };
            }
        }
    };
    if args.json {
        let out = json!({
            "description": args.description,
            "model": model.name(),
            "threshold": threshold,
            "understood": session.understood(),
            "not_understood": session.not_understood(),
            "not_used": session.not_used(),
            "ruled_out": session.ruled_out(),
            "prediction": prediction,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_prediction(&prediction, args.top, &mut say)?;
    }
    Ok(())
}

fn question_line(q: &Question, n: usize) -> String {
    format!(
        "Q{n} [{} stage, confidence {:.2}{}]: {} ({}; or \"don't know\")",
        match q.stage {
            clarifind_core::Stage::Room => "room",
            clarifind_core::Stage::Location => "location",
        },
        q.confidence,
        q.gain
            .map(|g| format!(", expected gain {g:.3} nats"))
            .unwrap_or_default(),
        q.text,
        if q.offered.is_empty() {
            choices(&q.values)
        } else {
            format!("{}, or any other name", choices(&q.offered))
        }
    )
}

/// Whether a phrase as written is the value's own name (case and plural aside).
fn same_words(text: &str, value: &str) -> bool {
    use clarifind_parse::text::{canon, tokenize};
    let norm = |s: &str| tokenize(s).iter().map(|w| canon(w)).collect::<Vec<_>>();
    norm(text) == norm(value)
}

/// The choices printed with a question: all of a short list; for the open vocabularies
/// (hundreds of objects) a reminder that any name will do, since free text is read.
fn choices(values: &[String]) -> String {
    const LISTED: usize = 16;
    if values.len() <= LISTED {
        values.join(", ")
    } else {
        format!("any of {} names, in your words", values.len())
    }
}

fn scripted_answer(
    session: &mut Session,
    q: &Question,
    map: &HashMap<String, String>,
    say: &mut dyn Write,
) -> Result<Step> {
    writeln!(say, "{}", question_line(q, 0).replacen("Q0 ", "Q ", 1))?;
    match map.get(&q.type_name) {
        Some(text) => {
            writeln!(say, "> {text}")?;
            let step = answer_reading_further(session, text)
                .with_context(|| format!("scripted answer for {}", q.type_name))?;
            say_also(session, q, say)?;
            Ok(step)
        }
        None => {
            writeln!(
                say,
                "> (no scripted answer for {}: don't know)",
                q.type_name
            )?;
            Ok(session.skip()?)
        }
    }
}

/// [`Session::answer_text`], and when the answer fits no value and the word vectors are
/// not loaded yet (the description needed none), once more with them: the thing an
/// answer names may be one no word list has ("next to the fireplace").
fn answer_reading_further(session: &mut Session, text: &str) -> Result<Step, SessionError> {
    let first = session.answer_text(text);
    if !matches!(first, Err(SessionError::Answer { .. })) || session.parser().has_vectors() {
        return first;
    }
    let Ok(Some(vectors)) = crate::models::word_vectors() else {
        return first;
    };
    let parser = Parser::clone(session.parser()).with_vectors(vectors);
    session.set_parser(Arc::new(parser))?;
    session.answer_text(text)
}

fn interactive_answer(
    session: &mut Session,
    q: &Question,
    n: usize,
    lines: &mut impl Iterator<Item = std::io::Result<String>>,
    say: &mut dyn Write,
) -> Result<Step> {
    writeln!(say, "{}", question_line(q, n))?;
    loop {
        write!(say, "> ")?;
        say.flush()?;
        let Some(line) = lines.next() else {
            bail!("no answer to \"{}\": input ended", q.text);
        };
        let line = line.context("cannot read the answer")?;
        if !std::io::stdin().is_terminal() {
            // Piped answers are not echoed by a terminal; show them so the transcript reads.
            writeln!(say, "{}", line.trim())?;
        }
        match answer_reading_further(session, &line) {
            Ok(step) => {
                say_also(session, q, say)?;
                return Ok(step);
            }
            // The question stays open: ask again.
            Err(SessionError::Answer { source, .. }) => writeln!(say, "{source}")?,
            Err(e) => return Err(e.into()),
        }
    }
}

/// What else the answer said and was taken as evidence, so the person sees how it was
/// read (and, when it stood in for the answer, why the question is not asked again).
fn say_also(session: &Session, q: &Question, say: &mut dyn Write) -> Result<()> {
    let Some(turn) = session.transcript().last() else {
        return Ok(());
    };
    if let Some(read_as) = &turn.read_as {
        writeln!(say, "Read {read_as}")?;
    }
    let said: Vec<String> = turn
        .also
        .iter()
        .cloned()
        .chain(turn.ruled_out.iter().map(|f| format!("not {f}")))
        .collect();
    if !said.is_empty() {
        let how = if turn.answer.is_empty() {
            format!("Read instead of the {}", q.type_name)
        } else {
            "Also read from the answer".to_string()
        };
        writeln!(say, "{how}: {}", said.join(", "))?;
    }
    Ok(())
}

fn print_prediction(p: &Prediction, top: usize, say: &mut dyn Write) -> Result<()> {
    for (title, stage) in [("Room", &p.room), ("Location", &p.location)] {
        let prefix = format!("{}=", title.to_lowercase());
        let answered = p
            .transcript
            .iter()
            .any(|t| t.also.iter().any(|f| f.starts_with(&prefix)));
        let how = if stage.stated && answered {
            " (stated in an answer)".to_string()
        } else if stage.stated {
            " (stated in the description)".to_string()
        } else {
            format!(" (confidence {:.2})", stage.confidence)
        };
        writeln!(say, "{title}: {}{how}", stage.predicted)?;
        for (i, r) in stage.ranked.iter().take(top).enumerate() {
            writeln!(say, "  {}. {:<14} {:.3}", i + 1, r.value, r.probability)?;
        }
    }
    writeln!(say, "Questions asked: {}", p.questions_asked)?;
    Ok(())
}
