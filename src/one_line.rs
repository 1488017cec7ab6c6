//! Error text on one line: a parser's message can quote the input (an unknown JSON key with an
//! escaped newline in it), and a message must stay one line.

/// `text` with its control characters (newlines, tabs, ...) written as escapes (`\n`, `\t`).
pub fn one_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// The reason of a JSON parse error on one line: `line L, column C: message` (the position in
/// the file, then the parser's message with its control characters escaped).
pub fn json_error_reason(e: &serde_json::Error) -> String {
    format!(
        "line {}, column {}: {}",
        e.line(),
        e.column(),
        json_error_message(e)
    )
}

/// A JSON parse error's message on one line without the position serde_json appends to it
/// (` at line L column C`): the caller names the position once, in its own words.
pub fn json_error_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let position = format!(" at line {} column {}", e.line(), e.column());
    one_line(text.strip_suffix(&position).unwrap_or(&text))
}

#[cfg(test)]
mod tests {
    use super::{json_error_reason, one_line};

    #[test]
    fn a_json_error_names_its_position_on_one_line() {
        let e = serde_json::from_str::<serde_json::Value>("{\n  \"a\": x}").unwrap_err();
        let r = json_error_reason(&e);
        assert!(r.starts_with("line 2, column "), "{r}");
        assert!(!r.contains('\n'), "{r}");
        // the position once
        assert_eq!(r.matches("line 2").count(), 1, "{r}");
    }

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(
            one_line("unknown field `a\nb`\t\"x\""),
            "unknown field `a\\nb`\\t\"x\""
        );
        assert_eq!(one_line("P ± 1"), "P ± 1");
    }
}
