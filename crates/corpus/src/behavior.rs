//! BEHAVIOR-1K task set-ups (`raw/behavior/bddl-3.6.0/bddl/activity_definitions/*/problem0.bddl`).
//!
//! Each set-up is a house scene written by people: its `:init` block places objects with
//! `(ontop A B)` / `(inside A B)` and puts furniture in rooms with `(inroom B kitchen)`. One
//! instance per placed object: the class from its synset, the room from the first
//! `inroom` up its support chain (A on B, B in C, C in the kitchen), the location and
//! reference object from what it directly sits on or in (mapping file, then the schema
//! lexicon), `dirty` when it is `covered` with a dirt substance (dust, stain, ...; listed
//! in the mapping), `clean` under `(not (covered A dust...))`, `full` when `filled`,
//! `empty` under `(not (filled ...))`. Objects with no room anywhere up the chain are
//! counted and skipped; so are substances (water in a bottle), which sit on nothing.

use crate::mapping::Mapping;
use crate::names::words;
use crate::report::BuildReport;
use crate::{Progress, RawRecord};
use std::collections::HashMap;
use std::path::Path;

pub const SOURCE: &str = "behavior";

/// A parsed s-expression: an atom or a list.
#[derive(Debug, Clone, PartialEq)]
enum Sexp {
    Atom(String),
    List(Vec<Sexp>),
}

fn parse_sexp(text: &str) -> Result<Sexp, String> {
    let mut stack: Vec<Vec<Sexp>> = vec![Vec::new()];
    let mut atom = String::new();
    let flush = |atom: &mut String, stack: &mut Vec<Vec<Sexp>>| {
        if !atom.is_empty() {
            if let Some(top) = stack.last_mut() {
                top.push(Sexp::Atom(std::mem::take(atom)));
            }
        }
    };
    for line in text.lines() {
        // `;` starts a comment in PDDL.
        let line = line.split(';').next().unwrap_or("");
        for c in line.chars() {
            match c {
                '(' => {
                    flush(&mut atom, &mut stack);
                    stack.push(Vec::new());
                }
                ')' => {
                    flush(&mut atom, &mut stack);
                    let done = stack.pop().ok_or("unbalanced ')'")?;
                    stack
                        .last_mut()
                        .ok_or_else(|| "unbalanced ')'".to_string())?
                        .push(Sexp::List(done));
                }
                c if c.is_whitespace() => flush(&mut atom, &mut stack),
                c => atom.push(c),
            }
        }
        flush(&mut atom, &mut stack);
    }
    if stack.len() != 1 {
        return Err(format!("{} unclosed '('", stack.len() - 1));
    }
    let mut top = stack.pop().unwrap_or_default();
    match top.len() {
        1 => Ok(top.remove(0)),
        n => Err(format!("expected one (define ...) form, found {n}")),
    }
}

fn atoms(list: &[Sexp]) -> Option<Vec<&str>> {
    list.iter()
        .map(|x| match x {
            Sexp::Atom(a) => Some(a.as_str()),
            Sexp::List(_) => None,
        })
        .collect()
}

/// One ground fact of an `:init` block: predicate, arguments, negated.
#[derive(Debug, Clone, PartialEq)]
pub struct Fact {
    pub predicate: String,
    pub args: Vec<String>,
    pub negated: bool,
}

/// A parsed task set-up: object instance -> type, and the initial facts.
#[derive(Debug, Clone, Default)]
pub struct SetUp {
    pub objects: HashMap<String, String>,
    pub facts: Vec<Fact>,
}

pub fn parse_problem(text: &str) -> Result<SetUp, String> {
    let Sexp::List(define) = parse_sexp(text)? else {
        return Err("not a (define ...) form".into());
    };
    let mut setup = SetUp::default();
    for part in &define {
        let Sexp::List(items) = part else { continue };
        match items.first() {
            Some(Sexp::Atom(k)) if k == ":objects" => {
                let names = atoms(&items[1..]).ok_or(":objects holds a list")?;
                // `a b - type` declares a and b of that type.
                let mut pending: Vec<&str> = Vec::new();
                let mut i = 0;
                while i < names.len() {
                    if names[i] == "-" {
                        let ty = names.get(i + 1).ok_or("':objects' ends with '-'")?;
                        for n in pending.drain(..) {
                            setup.objects.insert(n.to_string(), ty.to_string());
                        }
                        i += 2;
                    } else {
                        pending.push(names[i]);
                        i += 1;
                    }
                }
            }
            Some(Sexp::Atom(k)) if k == ":init" => {
                for fact in &items[1..] {
                    let Sexp::List(f) = fact else { continue };
                    let (negated, body) = match f.as_slice() {
                        [Sexp::Atom(n), Sexp::List(inner)] if n == "not" => (true, inner),
                        _ => (false, f),
                    };
                    let Some(a) = atoms(body) else { continue };
                    let Some((p, args)) = a.split_first() else {
                        continue;
                    };
                    setup.facts.push(Fact {
                        predicate: p.to_string(),
                        args: args.iter().map(|s| s.to_string()).collect(),
                        negated,
                    });
                }
            }
            _ => {}
        }
    }
    Ok(setup)
}

/// The instance's type (`bowl.n.01_1` -> `bowl.n.01`), from the declarations or its name.
fn type_of<'a>(setup: &'a SetUp, inst: &'a str) -> &'a str {
    setup
        .objects
        .get(inst)
        .map(String::as_str)
        .unwrap_or_else(|| inst.rsplit_once('_').map(|(t, _)| t).unwrap_or(inst))
}

/// The first room up the support chain of `x` (it, what it is on, what that is on, ...).
fn room_up<'a>(
    room_of: &HashMap<&'a str, &'a str>,
    support: &HashMap<&'a str, &'a str>,
    mut x: &'a str,
) -> Option<&'a str> {
    for _ in 0..8 {
        if let Some(r) = room_of.get(x) {
            return Some(r);
        }
        x = support.get(x)?;
    }
    None
}

/// The task folders in name order, each with its `problem0.bddl`.
fn problems(dir: &Path) -> Result<Vec<(String, std::path::PathBuf)>, String> {
    let defs = if dir.join("activity_definitions").is_dir() {
        dir.join("activity_definitions")
    } else {
        dir.to_path_buf()
    };
    let entries = std::fs::read_dir(&defs).map_err(|e| format!("{}: {e}", defs.display()))?;
    let mut out = Vec::new();
    for e in entries.flatten() {
        let p = e.path().join("problem0.bddl");
        if p.is_file() {
            out.push((e.file_name().to_string_lossy().to_string(), p));
        }
    }
    out.sort();
    if out.is_empty() {
        return Err(format!(
            "{}: no <activity>/problem0.bddl found",
            defs.display()
        ));
    }
    Ok(out)
}

/// Reads every task set-up under `dir` (the `bddl` package folder or its
/// `activity_definitions/`).
pub fn read(
    dir: &Path,
    mapping: &Mapping,
    parser: &clarifind_parse::Parser,
    report: &mut BuildReport,
    progress: &Progress,
) -> Result<Vec<RawRecord>, String> {
    let list = problems(dir)?;
    let dirt: Vec<&str> = mapping.keys("dirt").collect();
    let skip: Vec<&str> = mapping.keys("not_objects").collect();
    let bar = progress.bar(list.len() as u64, "behavior task set-ups");
    let mut out = Vec::new();
    let mut no_room = 0usize;
    for (task, path) in list {
        bar.inc(1);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                report.skip(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let setup = match parse_problem(&text) {
            Ok(s) => s,
            Err(e) => {
                report.skip(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let mut room_of: HashMap<&str, &str> = HashMap::new();
        let mut support: HashMap<&str, &str> = HashMap::new();
        for f in setup
            .facts
            .iter()
            .filter(|f| !f.negated && f.args.len() == 2)
        {
            match f.predicate.as_str() {
                "inroom" => {
                    room_of.insert(&f.args[0], &f.args[1]);
                }
                "ontop" | "inside" => {
                    support.entry(&f.args[0]).or_insert(&f.args[1]);
                }
                _ => {}
            }
        }
        let mut insts: Vec<&String> = setup.objects.keys().collect();
        insts.sort();
        for inst in insts {
            let ty = type_of(&setup, inst);
            let name = words(ty);
            if skip.contains(&name.as_str()) {
                continue;
            }
            let placed = room_of.contains_key(inst.as_str()) || support.contains_key(inst.as_str());
            if !placed {
                continue;
            }
            let Some(room_name) = room_up(&room_of, &support, inst) else {
                no_room += 1;
                continue;
            };
            let room = mapping.get("rooms", room_name);
            if room.is_none() {
                report.unmapped(SOURCE, "room", room_name);
            }
            let mut f: Vec<(String, String)> = Vec::new();
            if let Some(r) = room {
                f.push(("room".into(), r.into()));
            }
            if let Some(sup) = support.get(inst.as_str()) {
                let sup_name = words(type_of(&setup, sup));
                let location = crate::value_of(&sup_name, "locations", "location", mapping, parser);
                let reference =
                    crate::value_of(&sup_name, "references", "reference object", mapping, parser);
                if location.is_none() && reference.is_none() {
                    report.unmapped(SOURCE, "support", &sup_name);
                }
                if let Some(l) = location {
                    f.push(("location".into(), l));
                }
                if let Some(r) = reference {
                    f.push(("reference object".into(), r));
                }
            }
            let Some(class) = crate::class_of(&name, mapping, parser) else {
                report.unmapped_object(SOURCE, &name, !f.is_empty());
                continue;
            };
            for fact in setup.facts.iter().filter(|x| x.args.first() == Some(inst)) {
                let second = fact.args.get(1).map(|a| words(type_of(&setup, a)));
                let value = match (fact.predicate.as_str(), fact.negated) {
                    ("covered", neg) if second.as_deref().is_some_and(|s| dirt.contains(&s)) => {
                        Some(("cleanliness", if neg { "clean" } else { "dirty" }))
                    }
                    ("filled", neg) => Some(("fullness", if neg { "empty" } else { "full" })),
                    _ => None,
                };
                if let Some((t, v)) = value {
                    if !f.iter().any(|(x, _)| x == t) {
                        f.push((t.into(), v.into()));
                    }
                }
            }
            if f.is_empty() {
                continue;
            }
            f.insert(0, ("class".into(), class));
            out.push(RawRecord {
                source: SOURCE,
                source_id: format!("{task}/{inst}"),
                group: task.clone(),
                features: f,
                weight: 1.0,
            });
        }
    }
    bar.finish();
    if no_room > 0 {
        report.skip(format!(
            "{}: {no_room} placed objects with no inroom fact up their support chain",
            dir.display()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_objects_and_init() {
        let s = parse_problem(
            "(define (problem p-0) (:domain omnigibson)
             (:objects fork.n.01_1 fork.n.01_2 - fork.n.01 floor.n.01_1 - floor.n.01)
             (:init (ontop fork.n.01_1 floor.n.01_1) ; a comment
                    (not (covered fork.n.01_2 dust.n.01_1))
                    (inroom floor.n.01_1 kitchen))
             (:goal (and (ontop ?fork.n.01_1 ?floor.n.01_1))))",
        )
        .unwrap();
        assert_eq!(s.objects["fork.n.01_2"], "fork.n.01");
        assert_eq!(s.objects.len(), 3);
        assert_eq!(s.facts.len(), 3);
        assert!(s.facts[1].negated);
        assert_eq!(s.facts[1].args, vec!["fork.n.01_2", "dust.n.01_1"]);
        assert!(parse_problem("(define (x)").is_err());
        assert!(parse_problem("(a) (b)").is_err());
    }
}
