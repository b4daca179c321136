//! The WGSL the compiled shaders and the generic shader share
//! (`library.wgsl`, template-free): the spans and their stable roots, the
//! textures with their phase, the light sample, Fresnel and the hit's
//! surface. Templates insert a definition as `{{ library.NAME }}`; the
//! generic shader as a `// library: NAME` line.

use std::collections::BTreeMap;
use std::sync::LazyLock;

/// The library's source.
pub const LIBRARY_WGSL: &str = include_str!("library.wgsl");

/// Each definition by name: `fn NAME(` or `struct NAME {` through the
/// first lone `}` after it, with the comment lines just above it.
static DEFINITIONS: LazyLock<BTreeMap<&'static str, String>> = LazyLock::new(|| {
    let lines: Vec<&str> = LIBRARY_WGSL.lines().collect();
    let mut definitions = BTreeMap::new();
    for (first, line) in lines.iter().enumerate() {
        let name = (line.strip_prefix("fn ").and_then(|r| r.split_once('(')))
            .or_else(|| line.strip_prefix("struct ").and_then(|r| r.split_once(" {")))
            .map(|(name, _)| name);
        let Some(name) = name else { continue };
        let last = first + lines[first..].iter().position(|l| *l == "}").expect("a definition ends with a lone }");
        let mut start = first;
        while start > 0 && lines[start - 1].starts_with("//") {
            start -= 1;
        }
        let previous = definitions.insert(name, lines[start..=last].join("\n"));
        assert!(previous.is_none(), "library.wgsl defines {name} twice");
    }
    definitions
});

/// The definition of `name`, if the library has one.
pub fn definition(name: &str) -> Option<&'static str> {
    DEFINITIONS.get(name).map(String::as_str)
}

/// Every definition by name: the templates' `library` global.
pub fn definitions() -> &'static BTreeMap<&'static str, String> {
    &DEFINITIONS
}
