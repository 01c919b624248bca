//! Precision and recall of the description parser against hand labels.
//!
//! The labels file keeps only (object, line, hash of the text, labels): the expression texts
//! are third-party data and stay in the dataset folder; the hash catches a label that no
//! longer lines up with its text.

use crate::expressions::ExpressionDataset;
use clarifind_core::Schema;
use clarifind_parse::Parser;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LabelError {
    #[error("labels line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error("labels line {line}: object {object} line {text_line} is not in the dataset")]
    NoSuchExpression {
        line: usize,
        object: u32,
        text_line: usize,
    },
    #[error("labels line {line}: the text of object {object} line {text_line} changed (hash {found:08x}, labelled {expected:08x})")]
    TextChanged {
        line: usize,
        object: u32,
        text_line: usize,
        expected: u32,
        found: u32,
    },
}

/// FNV-1a, 32 bits: a stable fingerprint of a line (not for security).
pub fn fnv1a32(s: &str) -> u32 {
    s.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

#[derive(Debug, Clone, PartialEq)]
pub struct Labelled {
    pub object: u32,
    pub line: usize,
    pub hash: u32,
    /// (type name, value name).
    pub labels: Vec<(String, String)>,
    labels_line: usize,
}

/// Reads `object \t line \t fnv1a32 \t type=value; type=value` (or `-`), `#` comments.
pub fn read_labels(text: &str, schema: &Schema) -> Result<Vec<Labelled>, LabelError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let line = raw.trim_end();
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let syntax = |m: String| LabelError::Syntax {
            line: n,
            message: m,
        };
        let cols: Vec<&str> = line.split('\t').collect();
        if cols.len() != 4 {
            return Err(syntax(format!(
                "expected 4 tab-separated columns, got {}",
                cols.len()
            )));
        }
        let object = cols[0]
            .parse()
            .map_err(|_| syntax(format!("object '{}' is not a number", cols[0])))?;
        let text_line = cols[1]
            .parse()
            .map_err(|_| syntax(format!("line '{}' is not a number", cols[1])))?;
        let hash = u32::from_str_radix(cols[2], 16)
            .map_err(|_| syntax(format!("hash '{}' is not hexadecimal", cols[2])))?;
        let mut labels = Vec::new();
        if cols[3].trim() != "-" {
            for part in cols[3].split(';').map(str::trim).filter(|p| !p.is_empty()) {
                let (t, v) = part
                    .split_once('=')
                    .ok_or_else(|| syntax(format!("label '{part}' is not type=value")))?;
                let (t, v) = (t.trim(), v.trim());
                if schema.feature(t, v).is_none() {
                    return Err(syntax(format!("'{t}={v}' is not a schema feature")));
                }
                labels.push((t.to_string(), v.to_string()));
            }
        }
        out.push(Labelled {
            object,
            line: text_line,
            hash,
            labels,
            labels_line: n,
        });
    }
    Ok(out)
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct TypeScore {
    pub type_name: String,
    pub true_positives: usize,
    pub false_positives: usize,
    pub false_negatives: usize,
    pub precision: f64,
    pub recall: f64,
}

impl TypeScore {
    fn finish(mut self) -> Self {
        let tp = self.true_positives as f64;
        let p = tp + self.false_positives as f64;
        let r = tp + self.false_negatives as f64;
        // No prediction and nothing to find is perfect, not undefined.
        self.precision = if p > 0.0 { tp / p } else { 1.0 };
        self.recall = if r > 0.0 { tp / r } else { 1.0 };
        self
    }
}

/// One expression where the parser and the labels disagree.
#[derive(Debug, Clone, Serialize)]
pub struct Disagreement {
    pub object: u32,
    pub line: usize,
    pub text: String,
    pub missed: Vec<String>,
    pub extra: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ParserScores {
    pub expressions: usize,
    pub per_type: Vec<TypeScore>,
    pub overall: TypeScore,
    /// Expressions whose parse equals the labels exactly.
    pub exact: usize,
    pub disagreements: Vec<Disagreement>,
}

fn score_of<'a>(per: &'a mut BTreeMap<String, TypeScore>, t: &str) -> &'a mut TypeScore {
    per.entry(t.to_string()).or_insert_with(|| TypeScore {
        type_name: t.to_string(),
        ..Default::default()
    })
}

/// Parses every labelled expression and counts matches per feature type.
pub fn score_parser(
    parser: &Parser,
    dataset: &ExpressionDataset,
    labels: &[Labelled],
) -> Result<ParserScores, LabelError> {
    let schema = parser.schema();
    let mut per: BTreeMap<String, TypeScore> = schema
        .types()
        .iter()
        .map(|t| {
            (
                t.name.clone(),
                TypeScore {
                    type_name: t.name.clone(),
                    ..Default::default()
                },
            )
        })
        .collect();
    let mut disagreements = Vec::new();
    let mut exact = 0;
    for l in labels {
        let expr = dataset
            .object(l.object)
            .and_then(|o| o.expressions.iter().find(|e| e.line == l.line))
            .ok_or(LabelError::NoSuchExpression {
                line: l.labels_line,
                object: l.object,
                text_line: l.line,
            })?;
        let found = fnv1a32(&expr.text);
        if found != l.hash {
            return Err(LabelError::TextChanged {
                line: l.labels_line,
                object: l.object,
                text_line: l.line,
                expected: l.hash,
                found,
            });
        }
        let parsed = parser.parse_lenient(&expr.text);
        let got: Vec<(String, String)> = parsed
            .features
            .iter()
            .map(|f| {
                (
                    schema.type_name(f.feature.type_id).to_string(),
                    schema.value_name(f.feature).to_string(),
                )
            })
            .collect();
        let mut missed = Vec::new();
        let mut extra = Vec::new();
        // Types outside the parser's schema (labels read against another schema) are
        // scored under their own name rather than dropped.
        for g in &got {
            let s = score_of(&mut per, &g.0);
            if l.labels.contains(g) {
                s.true_positives += 1;
            } else {
                s.false_positives += 1;
                extra.push(format!("{}={}", g.0, g.1));
            }
        }
        for w in &l.labels {
            if !got.contains(w) {
                score_of(&mut per, &w.0).false_negatives += 1;
                missed.push(format!("{}={}", w.0, w.1));
            }
        }
        if missed.is_empty() && extra.is_empty() {
            exact += 1;
        } else {
            disagreements.push(Disagreement {
                object: l.object,
                line: l.line,
                text: expr.text.clone(),
                missed,
                extra,
            });
        }
    }
    let mut overall = TypeScore {
        type_name: "all".into(),
        ..Default::default()
    };
    for s in per.values() {
        overall.true_positives += s.true_positives;
        overall.false_positives += s.false_positives;
        overall.false_negatives += s.false_negatives;
    }
    let mut per_type: Vec<TypeScore> = schema
        .types()
        .iter()
        .filter_map(|t| per.remove(&t.name))
        .map(TypeScore::finish)
        .collect();
    per_type.extend(per.into_values().map(TypeScore::finish));
    Ok(ParserScores {
        expressions: labels.len(),
        per_type,
        overall: overall.finish(),
        exact,
        disagreements,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_reference_values() {
        // Published FNV-1a 32-bit test vectors.
        assert_eq!(fnv1a32(""), 0x811c9dc5);
        assert_eq!(fnv1a32("a"), 0xe40c292c);
        assert_eq!(fnv1a32("foobar"), 0xbf9cf968);
    }

    #[test]
    fn labels_are_checked_against_the_schema() {
        let s = Schema::default_schema();
        let ok = read_labels(
            "# c\n1\t2\t0000abcd\tclass=fork; colour=silver\n3\t4\t1\t-\n",
            &s,
        )
        .unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[0].labels.len(), 2);
        assert!(ok[1].labels.is_empty());
        let e = read_labels("1\t2\t0\tcolour=plaid\n", &s).unwrap_err();
        assert!(e.to_string().contains("colour=plaid"), "{e}");
        let e = read_labels("1\t2\tzz\tclass=fork\n", &s).unwrap_err();
        assert!(e.to_string().contains("hexadecimal"), "{e}");
    }

    #[test]
    fn precision_and_recall_by_hand() {
        let s = TypeScore {
            true_positives: 3,
            false_positives: 1,
            false_negatives: 2,
            ..Default::default()
        }
        .finish();
        assert_eq!(s.precision, 0.75);
        assert_eq!(s.recall, 0.6);
        let empty = TypeScore::default().finish();
        assert_eq!((empty.precision, empty.recall), (1.0, 1.0));
    }
}
