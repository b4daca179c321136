//! The minijinja templates: built in, or a user's directory over them.

use std::path::Path;

/// Every template, in the order its sections appear in a shader.
pub const NAMES: [&str; 11] = [
    "prelude.wgsl",
    "values_rows.wgsl",
    "quadric.wgsl",
    "object.wgsl",
    "table_rows.wgsl",
    "table.wgsl",
    "scene.wgsl",
    "shading.wgsl",
    "trace.wgsl",
    "trace_looped.wgsl",
    "entry.wgsl",
];

const BUILTIN: [&str; 11] = [
    include_str!("../../templates/prelude.wgsl"),
    include_str!("../../templates/values_rows.wgsl"),
    include_str!("../../templates/quadric.wgsl"),
    include_str!("../../templates/object.wgsl"),
    include_str!("../../templates/table_rows.wgsl"),
    include_str!("../../templates/table.wgsl"),
    include_str!("../../templates/scene.wgsl"),
    include_str!("../../templates/shading.wgsl"),
    include_str!("../../templates/trace.wgsl"),
    include_str!("../../templates/trace_looped.wgsl"),
    include_str!("../../templates/entry.wgsl"),
];

/// The template sources a compilation uses.
#[derive(Debug, Clone)]
pub struct Templates {
    sources: Vec<(&'static str, String)>,
    /// True when any template came from a user's directory: a shader that
    /// fails validation is then the user's error, not the compiler's.
    pub user: bool,
}

impl Default for Templates {
    fn default() -> Self {
        Self::builtin()
    }
}

impl Templates {
    /// The templates embedded in the binary.
    pub fn builtin() -> Self {
        let sources = NAMES.iter().zip(BUILTIN).map(|(n, s)| (*n, s.to_string())).collect();
        Self { sources, user: false }
    }

    /// Templates from `dir`; a name the directory lacks keeps the built-in one.
    pub fn from_dir(dir: &Path) -> Result<Self, String> {
        if !dir.is_dir() {
            return Err(format!("template directory {} does not exist", dir.display()));
        }
        let mut templates = Self::builtin();
        templates.user = true;
        for (name, source) in &mut templates.sources {
            let path = dir.join(name);
            if path.exists() {
                *source = std::fs::read_to_string(&path)
                    .map_err(|e| format!("cannot read template {}: {e}", path.display()))?;
            }
        }
        Ok(templates)
    }

    /// The source of template `name`, if it is one of [`NAMES`].
    pub fn source(&self, name: &str) -> Option<&str> {
        self.sources.iter().find(|(n, _)| *n == name).map(|(_, s)| s.as_str())
    }

    pub(super) fn environment(&self) -> Result<minijinja::Environment<'static>, minijinja::Error> {
        let mut env = minijinja::Environment::new();
        env.set_undefined_behavior(minijinja::UndefinedBehavior::Strict);
        env.set_trim_blocks(true);
        env.set_lstrip_blocks(true);
        env.set_keep_trailing_newline(true);
        env.add_global("library", minijinja::Value::from_serialize(super::library::definitions()));
        for (name, source) in &self.sources {
            env.add_template_owned(*name, source.clone())?;
        }
        Ok(env)
    }
}
