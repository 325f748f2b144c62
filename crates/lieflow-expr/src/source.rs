//! Positions in the model file: byte offsets to lines and columns, and offsets inside an
//! expression string back to the file.

use std::ops::Range;

use crate::error::{ErrorKind, Location, ModelError};

/// The text of a model file and its name, to turn byte offsets into [`Location`]s.
#[derive(Debug, Clone)]
pub struct Source<'a> {
    /// The file's name as shown in errors.
    pub file: &'a str,
    /// Its text.
    pub text: &'a str,
}

impl<'a> Source<'a> {
    /// The line and column (1-based, columns in characters) of byte `offset`.
    pub fn location(&self, offset: usize) -> Location {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Location { line, column }
    }

    /// An error at byte `offset` of the file.
    pub fn error_at(&self, offset: usize, kind: ErrorKind) -> ModelError {
        ModelError {
            file: self.file.to_string(),
            location: Some(self.location(offset)),
            kind,
        }
    }

    /// An error without a position.
    pub fn error(&self, kind: ErrorKind) -> ModelError {
        ModelError {
            file: self.file.to_string(),
            location: None,
            kind,
        }
    }

    /// Maps byte `offset` of the value of a TOML string whose source occupies `span` (quotes
    /// included) to a byte offset of the file. Exact for strings without escapes (basic,
    /// literal and multi-line); otherwise the start of the string.
    pub fn offset_in_string(&self, span: &Range<usize>, value: &str, offset: usize) -> usize {
        let Some(raw) = self.text.get(span.clone()) else {
            return span.start;
        };
        for quote in ["\"\"\"", "'''", "\"", "'"] {
            if raw.len() >= 2 * quote.len() && raw.starts_with(quote) && raw.ends_with(quote) {
                let inner = &raw[quote.len()..raw.len() - quote.len()];
                // A newline right after the opening delimiter of a multi-line string is
                // not part of the value.
                let (skip, inner) = if quote.len() == 3 && inner.starts_with('\n') {
                    (1, &inner[1..])
                } else if quote.len() == 3 && inner.starts_with("\r\n") {
                    (2, &inner[2..])
                } else {
                    (0, inner)
                };
                if inner == value {
                    return span.start + quote.len() + skip + offset.min(value.len());
                }
                return span.start;
            }
        }
        span.start
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_count_characters() {
        let s = Source {
            file: "m.toml",
            text: "a = 1\nθ = \"x + y\"\n",
        };
        assert_eq!(s.location(0), Location { line: 1, column: 1 });
        assert_eq!(s.location(6), Location { line: 2, column: 1 });
        // "θ" is two bytes, one column.
        assert_eq!(s.location(9), Location { line: 2, column: 3 });
        let span = 11..18; // "x + y" with its quotes
        assert_eq!(&s.text[span.clone()], "\"x + y\"");
        assert_eq!(s.offset_in_string(&span, "x + y", 4), 16);
        assert_eq!(
            s.location(16),
            Location {
                line: 2,
                column: 10
            }
        );
    }
}
