//! Where a value is: the words an error uses ("object \"lens\", shape 2
//! (Sphere), radius") and the path that finds its text in the file, built
//! together so they cannot disagree.

use super::{Location, LowerError, Warning};
use crate::scene::{Step, ValuePath};

#[derive(Debug, Clone, Default)]
pub(crate) struct Place {
    text: String,
    path: Vec<Step>,
}

impl Place {
    /// The scene itself.
    pub fn root() -> Self {
        Self::default()
    }

    /// A field: `camera.eye` below a field, `object "x", material` below an item.
    pub fn field(&self, name: &'static str) -> Self {
        self.join(&Place { text: name.into(), path: vec![Step::Field(name)] })
    }

    /// Element `index` of the list or map `name`, called `label` in messages.
    pub fn item(&self, name: &'static str, index: usize, label: String) -> Self {
        let mut place = self.field(name);
        place.text = self.join_text(&label);
        place.path.push(Step::Index(index));
        place
    }

    /// Element `index` of the list this place is, called `label` in messages.
    pub fn entry(&self, index: usize, label: String) -> Self {
        let mut place = self.clone();
        place.text = self.join_text(&label);
        place.path.push(Step::Index(index));
        place
    }

    /// Component `index` of a vector: the path goes on, the words do not.
    pub fn component(&self, index: usize) -> Self {
        let mut place = self.clone();
        place.path.push(Step::Index(index));
        place
    }

    /// `inner`, a place relative to this one, made absolute.
    pub fn join(&self, inner: &Place) -> Self {
        let mut path = self.path.clone();
        path.extend_from_slice(&inner.path);
        Place { text: self.join_text(&inner.text), path }
    }

    /// Fields of a field read as `a.b`; fields of a named item as `item, b`.
    fn join_text(&self, inner: &str) -> String {
        match (self.text.is_empty(), inner.is_empty(), self.path.last()) {
            (true, _, _) => inner.to_string(),
            (_, true, _) => self.text.clone(),
            (_, _, Some(Step::Field(_))) => format!("{}.{inner}", self.text),
            _ => format!("{}, {inner}", self.text),
        }
    }

    pub fn path(&self) -> ValuePath {
        ValuePath(self.path.clone())
    }

    pub fn error(&self, message: impl Into<String>) -> LowerError {
        LowerError { place: self.text.clone(), message: message.into(), at: Location::at(self.path()) }
    }

    pub fn warning(&self, message: impl Into<String>) -> Warning {
        Warning { place: self.text.clone(), message: message.into(), at: Location::at(self.path()) }
    }
}

impl LowerError {
    /// This error, found relative to `prefix`, made absolute.
    pub(crate) fn within(self, prefix: &Place) -> Self {
        let inner = Place { text: self.place, path: self.at.path.0 };
        let outer = prefix.join(&inner);
        let related = self
            .at
            .related
            .into_iter()
            .map(|(p, text)| (prefix.join(&Place { text: String::new(), path: p.0 }).path(), text));
        LowerError {
            place: outer.text.clone(),
            message: self.message,
            at: Location { path: outer.path(), related: related.collect() },
        }
    }

    /// Adds another value to show, with a label.
    pub(crate) fn also(mut self, place: &Place, label: impl Into<String>) -> Self {
        self.at.related.push((place.path(), label.into()));
        self
    }
}
