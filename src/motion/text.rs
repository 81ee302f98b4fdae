//! A whitespace tokenizer that knows its line number, and number parsing with typed errors.

use super::error::{LoadErrorKind, ParseError, excerpt};
use std::borrow::Cow;

/// Walks a text token by token, counting lines (1-based).
pub(crate) struct Cursor<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(text: &'a str) -> Self {
        Self {
            text,
            pos: 0,
            line: 1,
        }
    }

    /// The line the cursor is on.
    pub fn line(&self) -> usize {
        self.line
    }

    /// The number of lines in the whole text.
    pub fn line_count(&self) -> usize {
        let body = self.text.strip_suffix('\n').unwrap_or(self.text);
        body.bytes().filter(|&b| b == b'\n').count() + 1
    }

    /// The text not yet read.
    pub fn remaining(&self) -> &'a str {
        self.text.get(self.pos..).unwrap_or("")
    }

    /// The next whitespace-separated token and its line, or None at the end.
    pub fn next_token(&mut self) -> Option<(&'a str, usize)> {
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(self.pos) {
            if b == b'\n' {
                self.line += 1;
            } else if !b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while let Some(&b) = bytes.get(self.pos) {
            if b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        if start == self.pos {
            return None;
        }
        self.text.get(start..self.pos).map(|t| (t, self.line))
    }

    /// The next token, or an end-of-file error saying what was expected.
    pub fn expect_token(&mut self, expected: &str) -> Result<(&'a str, usize), ParseError> {
        self.next_token().ok_or_else(|| {
            ParseError::at(
                self.line,
                LoadErrorKind::UnexpectedEof {
                    expected: expected.into(),
                },
            )
        })
    }

    /// The next token, which must be `word` (case-insensitive).
    pub fn expect_exact(&mut self, word: &str) -> Result<usize, ParseError> {
        let (token, line) = self.expect_token(&format!("'{word}'"))?;
        if token.eq_ignore_ascii_case(word) {
            Ok(line)
        } else {
            Err(ParseError::at(
                line,
                LoadErrorKind::Syntax {
                    expected: format!("'{word}'"),
                    found: excerpt(token),
                },
            ))
        }
    }

    /// The rest of the current line (without the newline and a trailing '\r'); the cursor stays
    /// before the newline.
    pub fn rest_of_line(&mut self) -> &'a str {
        let rest = self.remaining();
        let end = rest.find('\n').unwrap_or(rest.len());
        self.pos += end;
        let line = rest.get(..end).unwrap_or("");
        line.strip_suffix('\r').unwrap_or(line)
    }

    /// Moves past the end of the current line and returns everything after it.
    pub fn skip_line(&mut self) -> &'a str {
        self.rest_of_line();
        if self.remaining().starts_with('\n') {
            self.pos += 1;
            self.line += 1;
        }
        self.remaining()
    }
}

/// Parses a finite number, or says why the token is not one.
pub(crate) fn parse_finite(token: &str, line: usize) -> Result<f64, ParseError> {
    match token.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(ParseError::at(
            line,
            LoadErrorKind::NonFinite {
                token: excerpt(token),
            },
        )),
        Err(_) => Err(ParseError::at(
            line,
            LoadErrorKind::BadNumber {
                token: excerpt(token),
            },
        )),
    }
}

/// The bytes as text: UTF-8 as it is; other bytes read as Latin-1 (ISO 8859-1: every byte one
/// character), as archives write them (HDM05's AMC files begin with a Latin-1 comment). Numbers
/// and keywords are ASCII either way. Bytes that no text file holds (NUL, or a C0 control other
/// than tab, line feed, vertical tab, form feed, carriage return and the DOS end-of-file mark)
/// make it a binary file: an error naming the line of the first such byte.
pub(crate) fn as_text(bytes: &[u8]) -> Result<Cow<'_, str>, ParseError> {
    let binary = |b: u8| matches!(b, 0x00..=0x08 | 0x0E..=0x19 | 0x1B..=0x1F);
    if let Some(byte) = bytes.iter().position(|&b| binary(b)) {
        let line = bytes
            .get(..byte)
            .map(|b| b.iter().filter(|&&c| c == b'\n').count())
            .unwrap_or(0)
            + 1;
        return Err(ParseError::at(line, LoadErrorKind::NotText { byte }));
    }
    Ok(match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        Err(_) => Cow::Owned(bytes.iter().map(|&b| char::from(b)).collect()),
    })
}
