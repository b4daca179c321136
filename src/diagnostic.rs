//! Errors that point into a file, rendered the way naga renders shader errors.

use codespan_reporting::diagnostic::{Diagnostic as Report, Label as Mark, Severity as Level};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use std::ops::Range;

/// A message about a place in a text file (a scene or a shader).
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// The file, as named in the rendered text.
    pub path: String,
    /// The headline, without location.
    pub message: String,
    /// 1-based line of the spot, when known.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the spot, when known.
    pub column: Option<usize>,
    /// The file annotated with the spot underlined (no colour).
    pub rendered: String,
}

/// Whether a diagnostic stops the compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The input is refused.
    Error,
    /// The input compiles, but probably not as meant.
    Warning,
}

/// A byte range of the file with a short text printed under it (may be empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Label {
    /// Bytes of the file; clamped to it and to character boundaries.
    pub range: Range<usize>,
    /// Printed under the range.
    pub text: String,
}

impl Label {
    /// A label over `range` reading `text`.
    pub fn new(range: Range<usize>, text: impl Into<String>) -> Self {
        Self { range, text: text.into() }
    }
}

impl Diagnostic {
    /// A message about the byte `offset` of `source`.
    pub fn at(path: &str, source: &str, offset: usize, message: String) -> Self {
        Self::spanning(path, source, char_at(source, offset), message, Vec::new())
    }

    /// A message about a byte range of `source`, with extra notes.
    pub fn spanning(path: &str, source: &str, range: Range<usize>, message: String, notes: Vec<String>) -> Self {
        Self::labelled(path, source, Severity::Error, message, Label::new(range, ""), Vec::new(), notes)
    }

    /// The general form: a primary label, secondary labels ("first defined
    /// here") and notes, as an error or a warning.
    pub fn labelled(
        path: &str,
        source: &str,
        severity: Severity,
        message: String,
        primary: Label,
        secondary: Vec<Label>,
        notes: Vec<String>,
    ) -> Self {
        let file = SimpleFile::new(path, source);
        let clamp = |r: Range<usize>| {
            let start = floor_char_boundary(source, r.start.min(source.len()));
            start..floor_char_boundary(source, r.end.clamp(start, source.len()))
        };
        let start = clamp(primary.range.clone()).start;
        let mut marks = vec![Mark::primary((), clamp(primary.range)).with_message(primary.text)];
        marks.extend(secondary.into_iter().map(|l| Mark::secondary((), clamp(l.range)).with_message(l.text)));
        let report = Report::new(level(severity)).with_message(&message).with_labels(marks).with_notes(notes);
        let mut rendered = String::new();
        if term::emit_to_string(&mut rendered, &term::Config::default(), &file, &report).is_err() {
            rendered = format!("{}: {message}\n  --> {path}\n", severity.word());
        }
        let (line, column) = line_column(source, start);
        Self { path: path.to_string(), message, line: Some(line), column: Some(column), rendered }
    }

    /// A message about a file as a whole, as an error or a warning.
    pub fn about_file(path: &str, severity: Severity, message: String) -> Self {
        let rendered = format!("{}: {message}\n  ┌─ {path}\n", severity.word());
        Self { path: path.to_string(), message, line: None, column: None, rendered }
    }
}

impl Severity {
    fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

fn level(severity: Severity) -> Level {
    match severity {
        Severity::Error => Level::Error,
        Severity::Warning => Level::Warning,
    }
}

/// The range of the character at `offset` (empty at the end of the file).
fn char_at(source: &str, offset: usize) -> Range<usize> {
    let offset = floor_char_boundary(source, offset.min(source.len()));
    let end = source[offset..].chars().next().map_or(offset, |c| offset + c.len_utf8());
    offset..end
}

/// 1-based line and column (in chars) of a byte offset.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = floor_char_boundary(source, offset.min(source.len()));
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}
