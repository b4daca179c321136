//! Errors that point into a file, rendered the way naga renders shader errors.

use codespan_reporting::diagnostic::{Diagnostic as Report, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;

/// A message about a place in a text file (a scene or a shader).
#[derive(Debug, Clone)]
pub struct Diagnostic {
    pub path: String,
    pub message: String,
    /// 1-based line and column of the spot, when known.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// The file annotated with the spot underlined (no colour).
    pub rendered: String,
}

impl Diagnostic {
    /// A message about the byte `offset` of `source`.
    pub fn at(path: &str, source: &str, offset: usize, message: String) -> Self {
        let offset = floor_char_boundary(source, offset.min(source.len()));
        let end = source[offset..].chars().next().map_or(offset, |c| offset + c.len_utf8());
        Self::spanning(path, source, offset..end, message, Vec::new())
    }

    /// A message about a byte range of `source`, with extra notes.
    pub fn spanning(
        path: &str,
        source: &str,
        range: std::ops::Range<usize>,
        message: String,
        notes: Vec<String>,
    ) -> Self {
        let file = SimpleFile::new(path, source);
        let report = Report::error()
            .with_message(&message)
            .with_labels(vec![Label::primary((), range.clone())])
            .with_notes(notes);
        let mut rendered = String::new();
        if term::emit_to_string(&mut rendered, &term::Config::default(), &file, &report).is_err() {
            rendered = format!("error: {message}\n  --> {path}\n");
        }
        let (line, column) = line_column(source, range.start);
        Self { path: path.to_string(), message, line: Some(line), column: Some(column), rendered }
    }

    /// A message about a file as a whole.
    pub fn whole_file(path: &str, message: String) -> Self {
        let rendered = format!("error: {message}\n  ┌─ {path}\n");
        Self { path: path.to_string(), message, line: None, column: None, rendered }
    }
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
