//! ron's errors reworded for people: the whole offending name underlined,
//! the names the format expects listed, and the nearest one suggested.

use super::named::DUPLICATE;
use super::spans::{self, Kind, Node};
use super::suggest::{closest, quoted_list};
use crate::diagnostic::{Diagnostic, Label, Severity};
use std::ops::Range;

/// The diagnostic for ron's `code`, which it reported at byte `offset`.
pub(super) fn explain(source: &str, path: &str, code: &ron::Error, offset: usize) -> Diagnostic {
    use ron::Error as E;
    let error = |range: Range<usize>, message: String, label: &str, notes: Vec<String>| {
        Diagnostic::labelled(path, source, Severity::Error, message, Label::new(range, label), Vec::new(), notes)
    };
    // ron reports these just after the name it read.
    let name = |text: &str| name_before(source, offset, text);
    let within = |outer: &Option<String>| outer.as_deref().map(|o| format!(" in `{o}`")).unwrap_or_default();
    match code {
        E::NoSuchStructField { expected, found, outer } => error(
            name(found),
            hinted(format!("unknown field `{found}`{}", within(outer)), found, expected),
            "unknown field",
            vec![format!("{} has the fields {}", owner(outer), quoted_list(expected.iter().copied()))],
        ),
        E::NoSuchEnumVariant { expected, found, outer } => error(
            name(found),
            hinted(format!("unknown variant `{found}`{}", within(outer)), found, expected),
            "unknown variant",
            vec![format!("{} is one of {}", owner(outer), quoted_list(expected.iter().copied()))],
        ),
        E::DuplicateStructField { field, outer } => error(
            name(field),
            format!("the field `{field}` is given twice{}", within(outer)),
            "given again here",
            Vec::new(),
        ),
        E::MissingStructField { field, outer } => error(
            char_at(source, offset),
            format!("{} needs the field `{field}`", owner(outer)),
            "missing before here",
            Vec::new(),
        ),
        E::ExpectedDifferentStructName { expected, found } => error(
            name(found),
            format!("expected `{expected}(..)`, found `{found}(..)`"),
            "",
            vec![format!("write `{expected}(..)`, or leave the name out")],
        ),
        E::IntegerOutOfBounds => error(
            number_before(source, offset),
            "this integer does not fit the field (sizes and counts are whole numbers >= 0)".into(),
            "out of range",
            Vec::new(),
        ),
        E::Message(message) if message.starts_with(DUPLICATE) => duplicate(source, path, offset, message.clone())
            .unwrap_or_else(|| Diagnostic::at(path, source, offset, message.clone())),
        other => Diagnostic::at(path, source, offset, sentence_case(other.to_string())),
    }
}

/// `message`, plus "; did you mean `x`?" when one expected name is near.
fn hinted(message: String, found: &str, expected: &[&str]) -> String {
    match closest(found, expected.iter().copied()) {
        Some(near) => format!("{message}; did you mean `{near}`?"),
        None => message,
    }
}

fn owner(outer: &Option<String>) -> String {
    outer.as_deref().map_or_else(|| "this value".into(), |o| format!("`{o}`"))
}

/// The range of `text` if it ends at `offset`, else the character there.
fn name_before(source: &str, offset: usize, text: &str) -> Range<usize> {
    for candidate in [text.to_string(), format!("r#{text}")] {
        if let Some(start) = offset.checked_sub(candidate.len()) {
            if source.get(start..offset) == Some(candidate.as_str()) {
                return start..offset;
            }
        }
    }
    char_at(source, offset)
}

/// The number that ends at `offset` (ron stops just after it).
fn number_before(source: &str, offset: usize) -> Range<usize> {
    let Some(before) = source.get(..offset) else { return char_at(source, offset) };
    let start = before
        .char_indices()
        .rev()
        .take_while(|&(_, c)| c.is_ascii_alphanumeric() || "+-_.".contains(c))
        .last()
        .map_or(offset, |(i, _)| i);
    if start < offset { start..offset } else { char_at(source, offset) }
}

fn char_at(source: &str, offset: usize) -> Range<usize> {
    let offset = offset.min(source.len());
    let end = source.get(offset..).and_then(|s| s.chars().next()).map_or(offset, |c| offset + c.len_utf8());
    offset..end
}

/// Both entries of a repeated name: ron stops in the second entry's value,
/// so the second is the last key before the offset in the map around it.
fn duplicate(source: &str, path: &str, offset: usize, message: String) -> Option<Diagnostic> {
    let tree = spans::read(source)?;
    let entries = innermost_map(&tree, offset)?;
    let keys: Vec<Range<usize>> = entries.iter().map(|(k, _)| k.span.clone()).collect();
    let second = keys.iter().rposition(|k| k.start < offset)?;
    let text = |r: &Range<usize>| source.get(r.clone());
    let first = keys[..second].iter().find(|k| text(k) == text(&keys[second]));
    let secondary = first.map(|r| Label::new(r.clone(), "first used here")).into_iter().collect();
    let primary = Label::new(keys[second].clone(), "used again here");
    Some(Diagnostic::labelled(path, source, Severity::Error, message, primary, secondary, Vec::new()))
}

/// The entries of the innermost map whose span holds `offset`.
fn innermost_map(node: &Node, offset: usize) -> Option<&[(Node, Node)]> {
    if !(node.span.start <= offset && offset <= node.span.end) {
        return None;
    }
    let children: Vec<&Node> = match &node.kind {
        Kind::Atom => Vec::new(),
        Kind::Struct(fields) => fields.iter().map(|f| &f.value).collect(),
        Kind::Seq(items) => items.iter().collect(),
        Kind::Map(entries) => entries.iter().flat_map(|(k, v)| [k, v]).collect(),
    };
    children.into_iter().find_map(|child| innermost_map(child, offset)).or(match &node.kind {
        Kind::Map(entries) => Some(entries.as_slice()),
        _ => None,
    })
}

/// ron's "Expected comma" as "expected comma", like every other message.
fn sentence_case(message: String) -> String {
    let mut chars = message.chars();
    match chars.next() {
        Some(first) if first.is_uppercase() && !chars.next().is_some_and(char::is_uppercase) => {
            first.to_lowercase().chain(message[first.len_utf8()..].chars()).collect()
        }
        _ => message,
    }
}
