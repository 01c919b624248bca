//! Tokenising and canonical word forms shared by the lexicon and the input.

/// Lower-cases, maps typographic quotes, drops possessive 's, splits on anything that is
/// not a letter or digit, and keeps sentence punctuation as its own token (`,` `.` `;`),
/// because the parser uses it as a clause boundary.
pub fn tokenize(text: &str) -> Vec<String> {
    let lowered = text
        .to_lowercase()
        .replace(['\u{2019}', '\u{2018}', '`'], "'");
    let mut tokens = Vec::new();
    let mut cur = String::new();
    let flush = |cur: &mut String, tokens: &mut Vec<String>| {
        if !cur.is_empty() {
            let w = cur.trim_matches('\'');
            let w = w.strip_suffix("'s").unwrap_or(w);
            if !w.is_empty() {
                tokens.push(w.replace('\'', ""));
            }
            cur.clear();
        }
    };
    for ch in lowered.chars() {
        if ch.is_alphanumeric() || ch == '\'' {
            cur.push(ch);
        } else {
            flush(&mut cur, &mut tokens);
            if matches!(ch, ',' | '.' | ';' | '!' | '?' | ':' | '(' | ')') {
                tokens.push(",".into());
            }
        }
    }
    flush(&mut cur, &mut tokens);
    tokens
}

pub fn is_boundary(tok: &str) -> bool {
    tok == ","
}

/// A canonical singular form. Applied to the lexicon and to the input alike, so an
/// imperfect rule still matches "knives" with "knife" and "glasses" with "glass".
pub fn canon(tok: &str) -> String {
    let t = tok;
    let n = t.len();
    if n <= 3 || t.ends_with("ss") || t.ends_with("us") || t.ends_with("is") {
        return t.to_string();
    }
    if let Some(stem) = t.strip_suffix("ies") {
        if n > 4 {
            return format!("{stem}y");
        }
    }
    if let Some(stem) = t.strip_suffix("lves") {
        return format!("{stem}lf");
    }
    if let Some(stem) = t.strip_suffix("ives") {
        return format!("{stem}ife");
    }
    // "shoes", "toes", "canoes" are "shoe", "toe", "canoe" with an s, "tomatoes" and
    // "heroes" are "tomato" and "hero" with es: both read as the form without the e (a
    // final "oe" folds too, below), so singular and plural meet either way.
    if let Some(stem) = t.strip_suffix("oes") {
        return if n <= 4 {
            format!("{stem}oe")
        } else {
            format!("{stem}o")
        };
    }
    if n >= 4 {
        if let Some(stem) = t.strip_suffix("oe") {
            return format!("{stem}o");
        }
    }
    for suf in ["sses", "ches", "shes", "xes", "zes"] {
        if let Some(stem) = t.strip_suffix(suf) {
            return format!("{stem}{}", &suf[..suf.len() - 2]);
        }
    }
    if let Some(stem) = t.strip_suffix('s') {
        return stem.to_string();
    }
    t.to_string()
}

/// Function words: understood as grammar, never reported as "not understood".
pub const STOPWORDS: &[&str] = &[
    "a",
    "an",
    "the",
    "this",
    "that",
    "these",
    "those",
    "it",
    "its",
    "is",
    "are",
    "was",
    "were",
    "be",
    "been",
    "being",
    "am",
    "my",
    "your",
    "our",
    "his",
    "her",
    "their",
    "me",
    "you",
    "i",
    "we",
    "he",
    "she",
    "they",
    "them",
    "please",
    "bring",
    "get",
    "find",
    "fetch",
    "grab",
    "pick",
    "up",
    "go",
    "and",
    "or",
    "of",
    "to",
    "for",
    "can",
    "could",
    "would",
    "will",
    "some",
    "any",
    "one",
    "ones",
    "there",
    "here",
    "also",
    "just",
    "really",
    "very",
    "so",
    "then",
    "than",
    "as",
    "if",
    "do",
    "does",
    "did",
    "have",
    "has",
    "had",
    "must",
    "should",
    "might",
    "may",
    "want",
    "need",
    "like",
    "looks",
    "look",
    "looking",
    "kind",
    "sort",
    "type",
    "object",
    "item",
    "thing",
    "something",
    "s",
    "it's",
    "its",
    "im",
    "ive",
    "dont",
    "right",
    "left",
    "side",
    "which",
    "who",
    "where",
    "what",
    "while",
    "out",
    "off",
    "into",
    "onto",
    "all",
    "both",
    "each",
    "color",
    "colour",
    "colored",
    "coloured",
    "made",
    "pair",
    "set",
    "piece",
    "too",
    "other",
    "another",
    "not",
    "no",
    "but",
    "yes",
    "robot",
    "hey",
    "hi",
    "hello",
    "thanks",
    "thank",
    // Numerals are counts, not features ("two black remotes").
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "several",
    "many",
    "few",
];

pub fn is_stopword(tok: &str) -> bool {
    STOPWORDS.contains(&tok) || tok.chars().all(|c| c.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_and_plurals() {
        assert_eq!(
            tokenize("The Silver-fork, next to Mom's cup."),
            vec!["the", "silver", "fork", ",", "next", "to", "mom", "cup", ","]
        );
        assert_eq!(canon("knives"), "knife");
        assert_eq!(canon("knife"), "knife");
        assert_eq!(canon("shelves"), "shelf");
        assert_eq!(canon("glasses"), "glass");
        assert_eq!(canon("glass"), "glass");
        assert_eq!(canon("couches"), "couch");
        assert_eq!(canon("batteries"), "battery");
        assert_eq!(canon("forks"), "fork");
        assert_eq!(canon("shoes"), canon("shoe"));
        assert_eq!(canon("canoes"), canon("canoe"));
        assert_eq!(canon("toes"), canon("toe"));
        assert_eq!(canon("tomatoes"), canon("tomato"));
        assert_eq!(canon("potatoes"), "potato");
        assert_ne!(canon("toe"), canon("to"));
        assert_eq!(canon("bus"), "bus");
        assert_eq!(canon("scissors"), canon("scissor"));
    }
}
