//! The house rules, read off the source: the core crate's modules import
//! only modules below them in the stage order, the passes have no import
//! circle, and the core crate carries none of the command line's weight.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[path = "common/mod.rs"]
#[allow(dead_code)]
mod common;

/// The core crate's top-level modules, lowest first: each may use only the
/// ones before it. `error` gathers every stage's error and `pipeline` runs
/// the stages; the baselines and measurements sit on the whole compiler.
const LAYERS: &[&str] = &[
    "limits",
    "diagnostic",
    "display",
    "abi",
    "terms",
    "scene",
    "ir",
    "lower",
    "passes",
    "codegen",
    "validate",
    "translate",
    "image_io",
    "adaptive",
    "gpu",
    "reference",
    "error",
    "pipeline",
    "page",
    "generic",
    "inspect",
    "metrics",
    "bench",
    "stress",
];

/// The Rust files under `dir`, recursively, in name order.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// A file's code: comments dropped, and the unit tests at its end (after
/// `#[cfg(test)]`), which may reach anywhere.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines().map(|line| line.split("//").next().unwrap()).collect::<Vec<_>>().join("\n")
}

/// The first path segments after each `prefix` in `code`, including those
/// inside braces (`crate::{a, b::c}` gives a and b).
fn segments_after(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    for (at, _) in code.match_indices(prefix) {
        let rest = &code[at + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            let mut depth = 0;
            let mut start = 0;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        found.insert(ident(group[start..i].trim()));
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            found.insert(ident(group[start..].trim()));
        } else {
            found.insert(ident(rest));
        }
    }
    found.remove("");
    found
}

/// What lib.rs re-exports at the crate root, by the module it comes from
/// (`crate::Error` is error's, `crate::render` pipeline's).
fn root_exports(lib: &str) -> BTreeMap<String, String> {
    let mut exports = BTreeMap::new();
    for statement in lib.split(';') {
        let statement = statement.trim();
        let Some(rest) = statement.strip_prefix("pub use ") else { continue };
        let (module, names) = rest.split_once("::").unwrap();
        let names = names.trim_start_matches('{').trim_end_matches('}');
        for name in names.split(',') {
            exports.insert(name.trim().to_string(), module.to_string());
        }
    }
    exports
}

#[test]
fn core_modules_import_only_the_stages_below_them() {
    let src = common::root().join("src");
    let exports = root_exports(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for path in rust_files(&src) {
        let relative = path.strip_prefix(&src).unwrap();
        let module =
            relative.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if module == "lib" || path.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        seen.insert(module.clone());
        let Some(level) = LAYERS.iter().position(|l| *l == module) else {
            problems.push(format!("src/{module} is not in LAYERS: place it in the stage order"));
            continue;
        };
        for used in segments_after(&code(&path), "crate::") {
            let used = exports.get(&used).cloned().unwrap_or(used);
            if used == module {
                continue;
            }
            match LAYERS.iter().position(|l| *l == used) {
                Some(below) if below < level => {}
                Some(_) => problems.push(format!("{} uses crate::{used}, a stage above {module}", relative.display())),
                None => problems.push(format!("{} uses crate::{used}, which is not in LAYERS", relative.display())),
            }
        }
    }
    for layer in LAYERS {
        assert!(seen.contains(*layer), "LAYERS names {layer}, which src/ lacks");
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_passes_import_one_another_without_a_circle() {
    let dir = common::root().join("src/passes");
    let mut uses: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for path in rust_files(&dir) {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if name == "mod" || name == "tests" {
            continue;
        }
        let code = code(&path);
        let mut used = segments_after(&code, "super::");
        used.extend(segments_after(&code, "crate::passes::"));
        used.remove(&name);
        uses.insert(name, used);
    }
    let passes: BTreeSet<String> = uses.keys().cloned().collect();
    for used in uses.values_mut() {
        used.retain(|u| passes.contains(u));
    }
    assert!(uses.len() > 10, "{} pass files", uses.len());
    // Take away, again and again, the passes that use no remaining pass.
    let mut left = uses.clone();
    while !left.is_empty() {
        let leaves: Vec<String> = left.iter().filter(|(_, used)| used.is_empty()).map(|(p, _)| p.clone()).collect();
        assert!(!leaves.is_empty(), "the passes import in a circle: {left:?}");
        for leaf in &leaves {
            left.remove(leaf);
        }
        for used in left.values_mut() {
            used.retain(|u| !leaves.contains(u));
        }
    }
}

#[test]
fn the_core_crate_carries_none_of_the_command_lines_weight() {
    let manifest = std::fs::read_to_string(common::root().join("Cargo.toml")).unwrap();
    let dependencies = manifest.split("[dependencies]").nth(1).unwrap();
    let dependencies = dependencies.split("\n[").next().unwrap();
    let names: BTreeSet<&str> = (dependencies.lines())
        .filter_map(|line| line.split_once('=').map(|(name, _)| name.trim()))
        .filter(|name| !name.is_empty() && !name.starts_with('#'))
        .collect();
    assert!(names.contains("naga") && names.contains("wgpu"), "{names:?}");
    for heavy in ["clap", "tiny_http", "notify", "plotters", "ctrlc"] {
        assert!(!names.contains(heavy), "the core crate depends on {heavy}: it belongs to cli/");
    }
}

/// Decisions that once lived in codegen and now belong to the passes (the
/// texture phase, the inset, the case count, the table's layout and codes,
/// values collected behind a RefCell), and templates that compute: none may
/// come back. Codegen formats; templates lay out.
#[test]
fn codegen_formats_and_templates_only_lay_out() {
    let root = common::root();
    let decisions = [
        ("rem_euclid", "a texture's phase parity (passes::CaseColour)"),
        (".floor()", "a texture's phase (passes::CaseColour)"),
        ("TEXTURE_INSET", "the texture inset (passes::CaseColour)"),
        ("materials.len()", "a count of shading cases (passes::shading)"),
        ("const KIND_SHIFT", "the table's codes (passes::table_layout)"),
        ("fn kind_code", "the table's codes (passes::table_layout)"),
        ("fn table_rows", "the table's rows (passes::table_layout)"),
        ("RefCell", "values collected behind interior mutability"),
    ];
    let mut problems = Vec::new();
    for path in rust_files(&root.join("src/codegen")) {
        let code = code(&path);
        for (marker, what) in decisions {
            if code.contains(marker) {
                problems.push(format!("{} has {marker:?}: {what} is the passes' decision", path.display()));
            }
        }
    }
    for name in quadray::codegen::TEMPLATE_NAMES {
        let text = std::fs::read_to_string(root.join("templates").join(name)).unwrap();
        if text.contains("{% set") {
            problems.push(format!("templates/{name} computes a value with {{% set %}}: Rust computes"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
