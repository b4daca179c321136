//! IR -> WGSL. Rust decides what the shader contains and formats every
//! number ([`literal`]); the templates in templates/ only lay it out.
//! Each template renders one section, so every generated line can be
//! traced back to its template and scene object.

mod context;
mod library;
pub mod literal;
mod templates;

pub use crate::passes::{Frame, Numerics, Offset, Roots};
pub use library::{LIBRARY_WGSL, definition as library_definition, definitions as library_definitions};
pub use templates::{NAMES as TEMPLATE_NAMES, Templates};

use crate::ir;
use crate::passes::Specialization;
use std::ops::Range;

/// Settings of the code generator.
#[derive(Debug, Clone)]
pub struct CodegenOptions {
    /// The templates to render.
    pub templates: Templates,
    /// Name of the scene file, for the header comment.
    pub scene_name: String,
    /// The numerical methods.
    pub numerics: Numerics,
    /// Workgroup size in x and y (z is 1).
    pub workgroup: [u32; 2],
    /// Emit a shader that writes this AOV instead of colour.
    pub aov: Option<crate::abi::Aov>,
}

impl Default for CodegenOptions {
    fn default() -> Self {
        Self {
            templates: Templates::builtin(),
            scene_name: "a scene".into(),
            numerics: Numerics::default(),
            workgroup: [8, 8],
            aov: None,
        }
    }
}

/// Generated WGSL with a map from its lines to where they came from.
#[derive(Debug, Clone)]
pub struct Shader {
    /// The WGSL source.
    pub wgsl: String,
    /// Its sections in order; together they cover every line.
    pub sections: Vec<Section>,
    /// The rows of its QR_TABLE, exactly the values the text spells (empty
    /// without a table).
    pub table: Vec<[f32; 4]>,
    /// The rows of the `qr_values` uniform (group 0, binding 3): the values
    /// the binding pass made live ([`crate::passes::binding`]), exactly as
    /// the text's QR_VALUES spells them; empty when every value is baked.
    pub values: Vec<[f32; 4]>,
    /// The kind of value each row of [`Shader::values`] holds.
    pub value_kinds: Vec<crate::passes::ValueKind>,
}

/// A run of generated lines rendered by one template.
#[derive(Debug, Clone)]
pub struct Section {
    /// 1-based, end exclusive.
    pub lines: Range<usize>,
    /// The template that rendered it, one of [`TEMPLATE_NAMES`].
    pub template: &'static str,
    /// The scene object or material the section is about, if any.
    pub subject: Option<String>,
}

impl Shader {
    /// The text with the lines of QR_TABLE's and QR_VALUES's rows blank (so
    /// every other line keeps its number), for a caller that takes the rows
    /// from [`Shader::table`] and [`Shader::values`] instead of parsing
    /// them again: naga spends most of a large scene's compile reading such
    /// numbers. It is the shader's code without its data: two shaders with
    /// the same code run on one pipeline, each with its own rows.
    pub fn without_table_rows(&self) -> std::borrow::Cow<'_, str> {
        let rows: Vec<&Section> =
            self.sections.iter().filter(|s| matches!(s.template, "table_rows.wgsl" | "values_rows.wgsl")).collect();
        if rows.is_empty() {
            return std::borrow::Cow::Borrowed(&self.wgsl);
        }
        let mut out = String::with_capacity(self.wgsl.len() / 2);
        for (i, line) in self.wgsl.split_inclusive('\n').enumerate() {
            if rows.iter().any(|r| r.lines.contains(&(i + 1))) {
                out.push('\n');
            } else {
                out.push_str(line);
            }
        }
        std::borrow::Cow::Owned(out)
    }

    /// The section holding 1-based line `line`.
    pub fn section_at(&self, line: usize) -> Option<&Section> {
        self.sections.iter().find(|s| s.lines.contains(&line))
    }
}

/// Why code generation failed.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// A template failed to load or to render.
    #[error("template {template}: {source}")]
    Template {
        /// The template's name (`templates` when the error names none).
        template: &'static str,
        /// minijinja's error.
        #[source]
        source: minijinja::Error,
        /// Whether the template is the user's (from --templates).
        user: bool,
    },
}

/// Generates the scene's WGSL, following the passes' decisions.
///
/// ```
/// use quadray::codegen::{CodegenOptions, generate};
/// let source = r#"Scene(
///     camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
///     materials: { "white": () },
///     objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
/// )"#;
/// let module = quadray::lower::lower(&quadray::scene::parse(source, "ball.ron").unwrap()).unwrap();
/// let spec = quadray::passes::run(&module, Default::default(), Default::default());
/// let shader = generate(&module, &spec, &CodegenOptions::default()).unwrap();
/// assert!(shader.wgsl.contains("const QR_WIDTH: u32 = 640u;"));
/// // Every line belongs to the section of the template that wrote it.
/// assert_eq!(shader.section_at(1).unwrap().template, "prelude.wgsl");
/// ```
pub fn generate(module: &ir::Module, spec: &Specialization, options: &CodegenOptions) -> Result<Shader, CodegenError> {
    let env = options.templates.environment().map_err(|source| CodegenError::Template {
        template: source_name(&source),
        source,
        user: options.templates.user,
    })?;
    let rows = crate::passes::table_rows(module, spec);
    let (plan, values, value_kinds) = context::plan(module, spec, options, &rows);
    let mut out =
        Writer { wgsl: String::new(), lines: 1, sections: Vec::new(), env: &env, user: options.templates.user };
    for (template, subject, ctx) in plan {
        out.render(template, subject, ctx)?;
    }
    let table = rows.into_iter().map(|r| r.values).collect();
    Ok(Shader { wgsl: out.wgsl, sections: out.sections, table, values, value_kinds })
}

fn source_name(err: &minijinja::Error) -> &'static str {
    let name = err.name().unwrap_or("");
    TEMPLATE_NAMES.iter().copied().find(|n| *n == name).unwrap_or("templates")
}

struct Writer<'e> {
    wgsl: String,
    /// 1-based number of the line being written.
    lines: usize,
    sections: Vec<Section>,
    env: &'e minijinja::Environment<'static>,
    user: bool,
}

impl Writer<'_> {
    fn render(
        &mut self,
        template: &'static str,
        subject: Option<String>,
        ctx: minijinja::Value,
    ) -> Result<(), CodegenError> {
        let error = |source| CodegenError::Template { template, source, user: self.user };
        let text = self.env.get_template(template).and_then(|t| t.render(ctx)).map_err(error)?;
        let first = self.lines;
        self.wgsl.push_str(&text);
        if !text.ends_with('\n') {
            self.wgsl.push('\n');
        }
        self.lines += text.trim_end_matches('\n').matches('\n').count() + 1;
        self.sections.push(Section { lines: first..self.lines, template, subject });
        Ok(())
    }
}
