//! The tokens of USD's text format: punctuation, words (identifiers,
//! keywords and numbers), strings, and asset and prim paths, with comments
//! skipped; and skipping a bracketed group or a value.

use super::MAX_DEPTH;
use crate::io::{ParseError, number};

/// A token of the text, with its byte offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Tok<'a> {
    Punct(u8),
    /// An identifier or keyword (`def`, `point3f`, `primvars:age`,
    /// `points.timeSamples`), or a number (`-1.5e-3`, `inf`).
    Word(&'a [u8]),
    /// A quoted string, its contents.
    Str(&'a [u8]),
    /// `@asset@` or `</path>`.
    Other,
    End,
}

pub(super) struct Lexer<'a> {
    pub(super) b: &'a [u8],
    pub(super) i: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn err(&self, at: usize, message: impl Into<String>) -> ParseError {
        ParseError::at_byte(at, message)
    }

    /// The next token and its offset.
    pub(super) fn next(&mut self) -> Result<(Tok<'a>, usize), ParseError> {
        let b = self.b;
        loop {
            while self.i < b.len() && b[self.i].is_ascii_whitespace() {
                self.i += 1;
            }
            if self.i < b.len() && b[self.i] == b'#' {
                while self.i < b.len() && b[self.i] != b'\n' {
                    self.i += 1;
                }
                continue;
            }
            break;
        }
        let at = self.i;
        let Some(&c) = b.get(at) else {
            return Ok((Tok::End, at));
        };
        let word =
            |c: u8| c.is_ascii_alphanumeric() || matches!(c, b'_' | b':' | b'.' | b'-' | b'+');
        match c {
            b'(' | b')' | b'[' | b']' | b'{' | b'}' | b',' | b'=' | b';' => {
                self.i += 1;
                Ok((Tok::Punct(c), at))
            }
            b'"' | b'\'' => {
                let triple = b.get(at..at + 3) == Some(&[c, c, c][..]);
                let (open, close): (usize, &[u8]) = if triple {
                    (3, &b[at..at + 3])
                } else {
                    (1, &b[at..=at])
                };
                let mut j = at + open;
                while j < b.len() {
                    if b[j] == b'\\' {
                        j += 2;
                        continue;
                    }
                    if b[j..].starts_with(close) {
                        self.i = j + close.len();
                        return Ok((Tok::Str(&b[at + open..j]), at));
                    }
                    if !triple && b[j] == b'\n' {
                        break;
                    }
                    j += 1;
                }
                Err(self.err(at, "a string is not closed"))
            }
            b'@' | b'<' => {
                let (close, skip): (&[u8], usize) = if c == b'<' {
                    (b">", 1)
                } else if b[at..].starts_with(b"@@@") {
                    (b"@@@", 3)
                } else {
                    (b"@", 1)
                };
                let rest = &b[at + skip..];
                let end = rest
                    .windows(close.len())
                    .position(|w| w == close)
                    .ok_or_else(|| self.err(at, "an asset path or a prim path is not closed"))?;
                self.i = at + skip + end + close.len();
                Ok((Tok::Other, at))
            }
            c if word(c) => {
                let mut j = at;
                while j < b.len() && word(b[j]) {
                    j += 1;
                }
                self.i = j;
                Ok((Tok::Word(&b[at..j]), at))
            }
            _ => Err(self.err(
                at,
                format!("unexpected byte {}", number::show_bytes(&b[at..at + 1])),
            )),
        }
    }

    pub(super) fn peek(&mut self) -> Result<Tok<'a>, ParseError> {
        let i = self.i;
        let t = self.next()?.0;
        self.i = i;
        Ok(t)
    }

    pub(super) fn expect(&mut self, p: u8, what: &str) -> Result<usize, ParseError> {
        match self.next()? {
            (Tok::Punct(q), at) if q == p => Ok(at),
            (_, at) => Err(self.err(at, format!("expected `{}` {what}", p as char))),
        }
    }

    /// Skips to the bracket closing the one just read (`open`), over any
    /// brackets, strings and comments between.
    pub(super) fn skip_group(&mut self, open: u8, at: usize) -> Result<(), ParseError> {
        let mut stack = vec![open];
        while let Some(&top) = stack.last() {
            match self.next()? {
                (Tok::Punct(c @ (b'(' | b'[' | b'{')), _) => {
                    if stack.len() >= MAX_DEPTH {
                        return Err(self.err(at, "brackets nested too deep"));
                    }
                    stack.push(c);
                }
                (Tok::Punct(c @ (b')' | b']' | b'}')), p) => {
                    let want = match top {
                        b'(' => b')',
                        b'[' => b']',
                        _ => b'}',
                    };
                    if c != want {
                        return Err(
                            self.err(p, format!("`{}` closes `{}`", c as char, top as char))
                        );
                    }
                    stack.pop();
                }
                (Tok::End, _) => return Err(self.err(at, "a bracket is not closed")),
                _ => {}
            }
        }
        Ok(())
    }

    /// Skips one value: a word, string or path, or a bracketed group.
    pub(super) fn skip_value(&mut self) -> Result<(), ParseError> {
        match self.next()? {
            (Tok::Punct(c @ (b'(' | b'[' | b'{')), at) => self.skip_group(c, at),
            (Tok::Word(_) | Tok::Str(_) | Tok::Other, _) => Ok(()),
            (_, at) => Err(self.err(at, "expected a value")),
        }
    }
}
