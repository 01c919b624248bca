//! Source object names as plain words, so one lexicon lookup serves every source.
//!
//! The sources spell objects five ways: AI2-THOR in CamelCase (`DishSponge`), Housekeep in
//! snake_case (`electric_toothbrush`), BEHAVIOR-1K as WordNet-style synsets with `__` for
//! compounds (`sodium_carbonate__jar.n.01`), ConceptNet as URIs (`/c/en/dish_towel/n`) and
//! TidyBot as free text with numbering (`pillow 2`). [`words`] turns each into lower-case
//! words separated by single spaces.

/// Lower-case words of a source name: CamelCase and snake_case split, a synset's
/// `.n.01` and a ConceptNet URI's `/c/en/` prefix and part-of-speech suffix removed,
/// trailing numbers ("pillow 2") dropped.
pub fn words(name: &str) -> String {
    let mut s = name.trim();
    if let Some(rest) = s.strip_prefix("/c/en/") {
        s = rest.split('/').next().unwrap_or(rest);
    }
    let s = strip_synset_suffix(s);
    let mut out = String::with_capacity(s.len() + 4);
    let mut prev: Option<char> = None;
    for c in s.chars() {
        let sep = matches!(c, '_' | '-' | ' ' | '\t');
        if sep {
            if !out.ends_with(' ') && !out.is_empty() {
                out.push(' ');
            }
        } else {
            // A capital after a lower-case letter starts a new CamelCase word.
            if c.is_uppercase() && prev.is_some_and(|p| p.is_lowercase()) && !out.ends_with(' ') {
                out.push(' ');
            }
            out.extend(c.to_lowercase());
        }
        prev = Some(c);
    }
    let mut parts: Vec<&str> = out.split_whitespace().collect();
    while parts.len() > 1
        && parts
            .last()
            .is_some_and(|w| w.chars().all(|c| c.is_ascii_digit()))
    {
        parts.pop();
    }
    parts.join(" ")
}

/// `tablefork.n.01` -> `tablefork`; `sodium_carbonate__jar.n.01` -> `sodium_carbonate__jar`.
pub fn strip_synset_suffix(s: &str) -> &str {
    let b = s.as_bytes();
    // name.n.NN (or .v. / .a.), possibly followed by an instance suffix `_1`.
    if let Some(i) = s.rfind(".n.").or_else(|| s.rfind(".a.")) {
        let tail = &s[i + 3..];
        let digits = tail.split('_').next().unwrap_or("");
        if !digits.is_empty()
            && digits.bytes().all(|c| c.is_ascii_digit())
            && i > 0
            && b[i - 1] != b'.'
        {
            return &s[..i];
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::words;

    #[test]
    fn every_source_spelling() {
        assert_eq!(words("DishSponge"), "dish sponge");
        assert_eq!(words("TVStand"), "tvstand");
        assert_eq!(words("electric_toothbrush"), "electric toothbrush");
        assert_eq!(words("tablefork.n.01"), "tablefork");
        assert_eq!(words("sodium_carbonate__jar.n.01"), "sodium carbonate jar");
        assert_eq!(words("bowl.n.01_1"), "bowl");
        assert_eq!(words("/c/en/dish_towel/n"), "dish towel");
        assert_eq!(words("/c/en/kitchen"), "kitchen");
        assert_eq!(words("pillow 2"), "pillow");
        assert_eq!(words("  Lego   brick "), "lego brick");
        assert_eq!(words("set-top_box"), "set top box");
        assert_eq!(words("2"), "2");
    }
}
