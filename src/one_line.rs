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

#[cfg(test)]
mod tests {
    use super::one_line;

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(
            one_line("unknown field `a\nb`\t\"x\""),
            "unknown field `a\\nb`\\t\"x\""
        );
        assert_eq!(one_line("P ± 1"), "P ± 1");
    }
}
