//! Lowering errors and warnings pointed at the scene's text.
//!
//! Lowering works on parsed values and stays source-free; each error carries
//! a [`ValuePath`], and this module finds that path in the file with
//! [`crate::scene::spans`]. When the value is not written (a default), the
//! nearest written parent is underlined and a note says so.

use super::{Location, LowerError, Warning};
use crate::diagnostic::{Diagnostic, Label, Severity};
use crate::scene::{Step, spans};

/// The diagnostic for `error` in `source`, the file named `path`.
pub fn locate(source: &str, path: &str, error: &LowerError) -> Diagnostic {
    render(source, path, Severity::Error, error.to_string(), &error.at)
}

impl Warning {
    /// The warning as the terminal shows it, pointing into `source`.
    pub fn render(&self, source: &str, path: &str) -> String {
        render(source, path, Severity::Warning, format!("{}: {}", self.place, self.message), &self.at).rendered
    }
}

fn render(source: &str, path: &str, severity: Severity, message: String, at: &Location) -> Diagnostic {
    let Some(tree) = spans::read(source) else {
        return Diagnostic::about_file(path, severity, message);
    };
    let found = tree.find(&at.path);
    let mut notes = Vec::new();
    if let Some(Step::Field(missing)) = at.path.0.get(found.matched) {
        notes.push(format!("`{missing}` is not written here, so it has its default value"));
    }
    let secondary = at
        .related
        .iter()
        .filter_map(|(p, text)| {
            let f = tree.find(p);
            // A label inside the underlined text adds nothing but clutter.
            let inside = found.span.start <= f.span.start && f.span.end <= found.span.end;
            (f.matched == p.0.len() && !inside).then(|| Label::new(f.span, text.clone()))
        })
        .collect();
    Diagnostic::labelled(path, source, severity, message, Label::new(found.span, ""), secondary, notes)
}
