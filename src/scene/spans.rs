//! Where each value of a scene file is written.
//!
//! serde hands the lowering stage plain values with no positions, so errors
//! found there (a negative radius, a duplicate name) would otherwise have no
//! place in the file. This is a small structural reader of RON: it keeps only
//! the byte range of every value, field and map entry, and a [`ValuePath`]
//! (`objects[2].shape[0].radius`) finds the text the user wrote. It never
//! fails loudly: on anything it does not understand it returns `None`, and
//! the caller falls back to a coarser place.

use std::ops::Range;

/// One step from a value to a part of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// A named field of a struct or struct variant.
    Field(&'static str),
    /// An element of a list or tuple, or the entry of a map in file order.
    Index(usize),
}

/// A path from the scene's root to a value, e.g. `objects[2].shape[0].radius`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ValuePath(pub Vec<Step>);

impl ValuePath {
    /// A path of field names only, e.g. `["image", "samples"]`.
    pub fn fields(names: &[&'static str]) -> Self {
        ValuePath(names.iter().map(|n| Step::Field(n)).collect())
    }
}

impl std::fmt::Display for ValuePath {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        for (i, step) in self.0.iter().enumerate() {
            match step {
                Step::Field(name) if i == 0 => write!(f, "{name}")?,
                Step::Field(name) => write!(f, ".{name}")?,
                Step::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A value and where it is.
#[derive(Debug, Clone)]
pub struct Node {
    /// Byte range of the value's text, name included (`Sphere(..)`).
    pub span: Range<usize>,
    /// `Sphere` in `Sphere(..)`, `Some` in `Some(..)`.
    pub name: Option<String>,
    /// What is inside.
    pub kind: Kind,
}

/// The shape of a value; only what finding paths needs.
#[derive(Debug, Clone)]
pub enum Kind {
    /// A number, identifier, string or character.
    Atom,
    /// `(a: .., b: ..)`, named or not.
    Struct(Vec<Field>),
    /// `[..]`, `(..)` without field names, `()`.
    Seq(Vec<Node>),
    /// `{ key: value, .. }`.
    Map(Vec<(Node, Node)>),
}

/// `name: value` inside a struct.
#[derive(Debug, Clone)]
pub struct Field {
    /// The name without any `r#`.
    pub name: String,
    /// From the field's name to the end of its value.
    pub span: Range<usize>,
    /// The value after the colon.
    pub value: Node,
}

/// Where a path leads in the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Found {
    /// The text to underline: a field with its value, a list element, a map key.
    pub span: Range<usize>,
    /// The steps that were written in the file; fewer than the path's when a
    /// field is left out (it has its default) and the span is its parent.
    pub matched: usize,
}

/// The tree of a RON file, `None` if it is not RON this reader follows.
pub fn read(source: &str) -> Option<Node> {
    let mut reader = Reader { text: source, pos: 0, depth: 0 };
    reader.trivia();
    while reader.rest().starts_with("#!") {
        reader.pos += reader.rest().find(']')? + 1;
        reader.trivia();
    }
    reader.value()
}

impl Node {
    /// Follows `path` as far as the file has it.
    pub fn find(&self, path: &ValuePath) -> Found {
        let mut node = self;
        let mut found = Found { span: self.span.clone(), matched: 0 };
        for step in &path.0 {
            let Some((span, next)) = node.step(*step) else { break };
            found = Found { span, matched: found.matched + 1 };
            node = next;
        }
        found
    }

    fn step(&self, step: Step) -> Option<(Range<usize>, &Node)> {
        match (&self.kind, step) {
            (Kind::Struct(fields), Step::Field(name)) => {
                fields.iter().find(|f| f.name == name).map(|f| (f.span.clone(), &f.value))
            }
            // `texture: Some(Checker(..))` reads like `texture: Checker(..)`.
            (Kind::Seq(items), Step::Field(_)) if self.name.as_deref() == Some("Some") && items.len() == 1 => {
                items[0].step(step)
            }
            (Kind::Seq(items), Step::Index(i)) => items.get(i).map(|n| (n.span.clone(), n)),
            (Kind::Map(entries), Step::Index(i)) => entries.get(i).map(|(k, v)| (k.span.clone(), v)),
            _ => None,
        }
    }
}

/// Deeper nesting than any scene needs; guards the stack on hostile input.
const MAX_DEPTH: usize = 256;

struct Reader<'a> {
    text: &'a str,
    pos: usize,
    depth: usize,
}

impl<'a> Reader<'a> {
    fn rest(&self) -> &'a str {
        &self.text[self.pos..]
    }

    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }

    fn eat(&mut self, c: char) -> bool {
        let hit = self.peek() == Some(c);
        if hit {
            self.pos += c.len_utf8();
        }
        hit
    }

    /// Skips whitespace and comments (block comments nest in RON).
    fn trivia(&mut self) {
        loop {
            let rest = self.rest();
            let trimmed = rest.trim_start();
            self.pos += rest.len() - trimmed.len();
            if trimmed.starts_with("//") {
                self.pos += trimmed.find('\n').unwrap_or(trimmed.len());
            } else if trimmed.starts_with("/*") {
                let mut depth = 0usize;
                let bytes = trimmed.as_bytes();
                let mut i = 0;
                while i < bytes.len() {
                    if bytes[i..].starts_with(b"/*") {
                        depth += 1;
                        i += 2;
                    } else if bytes[i..].starts_with(b"*/") {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
                self.pos += i;
            } else {
                return;
            }
        }
    }

    fn value(&mut self) -> Option<Node> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return None;
        }
        let node = self.value_inner();
        self.depth -= 1;
        node
    }

    fn value_inner(&mut self) -> Option<Node> {
        self.trivia();
        let start = self.pos;
        let kind = match self.peek()? {
            '(' => return self.parenthesised(start, None),
            '[' => {
                self.pos += 1;
                Kind::Seq(self.items(']')?)
            }
            '{' => {
                self.pos += 1;
                Kind::Map(self.entries()?)
            }
            '"' | '\'' => {
                self.quoted()?;
                Kind::Atom
            }
            'b' if self.rest()[1..].starts_with(['"', '\'']) => {
                self.pos += 1;
                self.quoted()?;
                Kind::Atom
            }
            _ if self.raw_string() => Kind::Atom,
            _ => {
                let word = self.word()?;
                let after_word = self.pos;
                self.trivia();
                if self.peek() == Some('(') && word.starts_with(|c: char| c.is_alphabetic() || c == '_') {
                    return self.parenthesised(start, Some(word.to_string()));
                }
                self.pos = after_word;
                Kind::Atom
            }
        };
        Some(Node { span: start..self.pos, name: None, kind })
    }

    /// `(..)` after an optional name: a struct if it starts with `ident:`.
    fn parenthesised(&mut self, start: usize, name: Option<String>) -> Option<Node> {
        if !self.eat('(') {
            return None;
        }
        let kind = if self.starts_field() { Kind::Struct(self.fields()?) } else { Kind::Seq(self.items(')')?) };
        Some(Node { span: start..self.pos, name, kind })
    }

    fn starts_field(&mut self) -> bool {
        let saved = self.pos;
        self.trivia();
        let field = self.identifier().is_some() && {
            self.trivia();
            self.rest().starts_with(':') && !self.rest().starts_with("::")
        };
        self.pos = saved;
        field
    }

    fn fields(&mut self) -> Option<Vec<Field>> {
        let mut fields = Vec::new();
        loop {
            self.trivia();
            if self.eat(')') {
                return Some(fields);
            }
            let start = self.pos;
            let name = self.identifier()?.trim_start_matches("r#").to_string();
            self.trivia();
            if !self.eat(':') {
                return None;
            }
            let value = self.value()?;
            fields.push(Field { name, span: start..value.span.end, value });
            if !self.separator(')')? {
                return Some(fields);
            }
        }
    }

    fn items(&mut self, close: char) -> Option<Vec<Node>> {
        let mut items = Vec::new();
        loop {
            self.trivia();
            if self.eat(close) {
                return Some(items);
            }
            items.push(self.value()?);
            if !self.separator(close)? {
                return Some(items);
            }
        }
    }

    fn entries(&mut self) -> Option<Vec<(Node, Node)>> {
        let mut entries = Vec::new();
        loop {
            self.trivia();
            if self.eat('}') {
                return Some(entries);
            }
            let key = self.value()?;
            self.trivia();
            if !self.eat(':') {
                return None;
            }
            entries.push((key, self.value()?));
            if !self.separator('}')? {
                return Some(entries);
            }
        }
    }

    /// After an element: `Some(true)` on a comma, `Some(false)` on the
    /// closing bracket (consumed), `None` on anything else.
    fn separator(&mut self, close: char) -> Option<bool> {
        self.trivia();
        if self.eat(',') {
            Some(true)
        } else if self.eat(close) {
            Some(false)
        } else {
            None
        }
    }

    fn identifier(&mut self) -> Option<&'a str> {
        let start = self.pos;
        if self.rest().starts_with("r#") {
            self.pos += 2;
        }
        let rest = self.rest();
        let mut chars = rest.char_indices();
        match chars.next() {
            Some((_, c)) if c.is_alphabetic() || c == '_' => {}
            _ => {
                self.pos = start;
                return None;
            }
        }
        let end = chars.find(|&(_, c)| !(c.is_alphanumeric() || c == '_')).map_or(rest.len(), |(i, _)| i);
        self.pos += end;
        Some(&self.text[start..self.pos])
    }

    /// A number, identifier or keyword: everything up to a delimiter.
    fn word(&mut self) -> Option<&'a str> {
        let start = self.pos;
        let rest = self.rest();
        let end = rest
            .char_indices()
            .find(|&(i, c)| {
                c.is_whitespace()
                    || "()[]{},:\"'".contains(c)
                    || rest[i..].starts_with("//")
                    || rest[i..].starts_with("/*")
            })
            .map_or(rest.len(), |(i, _)| i);
        if end == 0 {
            return None;
        }
        self.pos += end;
        Some(&self.text[start..self.pos])
    }

    /// `"..."` or `'.'`, escapes skipped.
    fn quoted(&mut self) -> Option<()> {
        let quote = self.peek()?;
        self.pos += 1;
        let mut chars = self.rest().char_indices();
        while let Some((i, c)) = chars.next() {
            if c == '\\' {
                chars.next();
            } else if c == quote {
                self.pos += i + 1;
                return Some(());
            }
        }
        None
    }

    /// `r"..."`, `r#"..."#`, `br"..."`: consumed if present.
    fn raw_string(&mut self) -> bool {
        let rest = self.rest();
        let after_prefix = rest.strip_prefix("br").or_else(|| rest.strip_prefix('r'));
        let Some(after) = after_prefix else { return false };
        let hashes = after.len() - after.trim_start_matches('#').len();
        if !after[hashes..].starts_with('"') {
            return false;
        }
        let body = &after[hashes + 1..];
        let closing = format!("\"{}", "#".repeat(hashes));
        match body.find(&closing) {
            Some(end) => {
                self.pos += (rest.len() - body.len()) + end + closing.len();
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r##"#![enable(implicit_some)]
// A comment with ( and "quotes".
Scene(
    camera: (eye: (0.0, 1.0, 5.0), /* nested /* block */ */ look_at: (0.0, 0.0, 0.0)),
    materials: { "white": (), r#"odd "name""#: (ior: Some(1.5)) },
    objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, NaN, -inf), radius: -1.0)])],
)"##;

    fn text(path: &ValuePath) -> &'static str {
        let found = read(SCENE).unwrap().find(path);
        &SCENE[found.span]
    }

    #[test]
    fn paths_lead_to_the_text_written() {
        use Step::*;
        let radius = ValuePath(vec![Field("objects"), Index(0), Field("shape"), Index(0), Field("radius")]);
        assert_eq!(text(&radius), "radius: -1.0");
        let y = ValuePath(vec![Field("objects"), Index(0), Field("shape"), Index(0), Field("center"), Index(1)]);
        assert_eq!(text(&y), "NaN");
        assert_eq!(text(&ValuePath::fields(&["camera", "look_at"])), "look_at: (0.0, 0.0, 0.0)");
        assert_eq!(text(&ValuePath(vec![Field("materials"), Index(1)])), "r#\"odd \"name\"\"#");
        assert_eq!(text(&ValuePath(vec![Field("materials"), Index(1), Field("ior")])), "ior: Some(1.5)");
    }

    #[test]
    fn a_field_left_out_stops_at_its_parent() {
        let found = read(SCENE).unwrap().find(&ValuePath::fields(&["camera", "up"]));
        assert_eq!(found.matched, 1);
        assert!(SCENE[found.span].starts_with("camera: (eye"));
    }

    #[test]
    fn broken_text_is_none_not_a_panic() {
        for text in ["", "(", "Scene(a: ", "[1, 2", "\"open", "r#\"open", "{ a: }", "/* open", "((((((("] {
            let _ = read(text);
        }
        assert!(read(&"[".repeat(10_000)).is_none());
    }
}
