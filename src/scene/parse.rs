//! RON text -> [`Scene`], with errors that point at the file.

use super::Scene;
use crate::diagnostic::Diagnostic;

/// A scene file that is not valid RON or not a valid scene.
#[derive(Debug, thiserror::Error)]
#[error("{}", .0.message)]
pub struct ParseError(pub Diagnostic);

/// Parses a scene from RON source; `path` names the file in messages.
pub fn parse(source: &str, path: &str) -> Result<Scene, ParseError> {
    from_str::<Scene>(source).map_err(|err| {
        let offset = byte_offset(source, err.position.line, err.position.col);
        ParseError(super::explain::explain(source, path, &err.code, offset))
    })
}

/// ron reports 1-based line and column (in chars); codespan wants a byte offset.
fn byte_offset(source: &str, line: usize, col: usize) -> usize {
    let mut offset = 0;
    for (index, text) in source.split_inclusive('\n').enumerate() {
        if index + 1 == line {
            let in_line: usize = text.chars().take(col.saturating_sub(1)).map(char::len_utf8).sum();
            return (offset + in_line).min(source.len());
        }
        offset += text.len();
    }
    source.len()
}

/// Parses any part of a scene with the scene format's RON options.
///
/// `color: (..)` and `texture: Checker(..)` are optional fields written
/// without `Some(..)`, so implicit `Some` is on.
pub fn from_str<'a, T: serde::Deserialize<'a>>(source: &'a str) -> ron::error::SpannedResult<T> {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME).from_str(source)
}
