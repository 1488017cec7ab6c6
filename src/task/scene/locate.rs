//! The one error locator of scene files: every check names the file, the line and column of the
//! field or text at fault (`//` comments are skipped), and what is wrong.

use crate::task::error::TaskError;

/// Builds located errors for one scene file.
pub(super) struct Locator<'a> {
    /// The scene text.
    pub text: &'a str,
    /// The file name in messages.
    pub file: &'a str,
}

impl Locator<'_> {
    /// An error about the field `path` (e.g. `objects[0].damping`), at the `nth` (0-based)
    /// occurrence of its last field name written as a RON field (`damping:`).
    pub(crate) fn at_field(&self, path: &str, nth: usize, reason: String) -> TaskError {
        let field = path.rsplit('.').next().unwrap_or(path);
        let field = field.split('[').next().unwrap_or(field);
        let at = find(self.text, field, nth, |rest| {
            rest.trim_start().starts_with(':')
        });
        self.error(at, format!("{path}: {reason}"))
    }

    /// An error at the first occurrence of `needle` (a quoted name, an expression, a keyword)
    /// as a whole token.
    pub(crate) fn at_text(&self, needle: &str, reason: String) -> TaskError {
        self.error(find(self.text, needle, 0, |_| true), reason)
    }

    // the error at a (line, column), (0, 0) when the text was not found.
    fn error(&self, at: Option<(usize, usize)>, reason: String) -> TaskError {
        let (line, column) = at.unwrap_or((0, 0));
        TaskError::Scene {
            file: self.file.to_string(),
            line,
            column,
            reason,
        }
    }
}

// 1-based (line, column) of the `nth` (0-based) occurrence of `needle` outside `//` comments, not
// part of a longer name, whose remainder of the line passes `after`.
fn find(
    text: &str,
    needle: &str,
    nth: usize,
    after: impl Fn(&str) -> bool,
) -> Option<(usize, usize)> {
    if needle.is_empty() {
        return None;
    }
    let word = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut seen = 0;
    for (ln, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut from = 0;
        while let Some(off) = code[from..].find(needle) {
            let start = from + off;
            let end = start + needle.len();
            let starts_word = needle.chars().next().is_some_and(word);
            let ends_word = needle.chars().next_back().is_some_and(word);
            let before_ok =
                !starts_word || code[..start].chars().next_back().is_none_or(|c| !word(c));
            let after_ok = (!ends_word || code[end..].chars().next().is_none_or(|c| !word(c)))
                && after(&code[end..]);
            if before_ok && after_ok {
                if seen == nth {
                    return Some((ln + 1, start + 1));
                }
                seen += 1;
            }
            from = end;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_is_found_by_occurrence_not_in_comments_or_longer_names() {
        let text = "a: 1,\n// kn: 0\n(kn: 1, root_kn: 2)\n  kn : 3\n";
        let field = |f, n| find(text, f, n, |r: &str| r.trim_start().starts_with(':'));
        assert_eq!(field("kn", 0), Some((3, 2)));
        assert_eq!(field("kn", 1), Some((4, 3)));
        assert_eq!(field("kn", 2), None);
        assert_eq!(field("a", 0), Some((1, 1)));
    }

    #[test]
    fn text_is_found_outside_comments() {
        let text = "// \"box\" here is a comment\nobjects: [(name: \"box\")]\n";
        let l = Locator {
            text,
            file: "f.ron",
        };
        let e = l.at_text("\"box\"", "twice".into());
        assert!(e.to_string().contains("line 2, column 18"), "{e}");
    }
}
