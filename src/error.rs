//! The library's error: one variant per stage, each knowing whether the
//! user's input is to blame.

use crate::{abi, codegen, diagnostic, gpu, lower, scene, validate};

#[derive(Debug, thiserror::Error)]
/// Why compiling or rendering failed; [`Error::is_bad_input`] tells whose fault it is.
pub enum Error {
    /// A scene file that is not RON, or not a scene.
    #[error(transparent)]
    Parse(#[from] scene::ParseError),
    /// A scene value lowering refused.
    #[error("{error}")]
    Lower {
        /// What and where, as a path into the scene.
        error: lower::LowerError,
        /// The error pointed into the file, when the scene came from source
        /// text (`compile_source`; see `Error::locate`), and the value was
        /// written there rather than set by an option.
        diagnostic: Option<diagnostic::Diagnostic>,
    },
    #[error(transparent)]
    /// A template failed to render.
    Codegen(#[from] codegen::CodegenError),
    /// Generated WGSL that naga rejected.
    #[error("the generated shader is invalid: {}", .error.message)]
    Generated {
        /// naga's diagnostic.
        error: validate::ValidateError,
        /// The offending generated line, the template that wrote it and
        /// the scene object it was about.
        line: Option<(usize, String)>,
        /// The template that wrote the line.
        template: Option<&'static str>,
        /// The scene object the line is about.
        subject: Option<String>,
        /// Whether the templates were the user's (`--templates`).
        user_templates: bool,
    },
    /// A shader file given to `render` that naga rejected.
    #[error("{}", .0.message)]
    ShaderFile(validate::ValidateError),
    #[error("{error}")]
    /// A shader without the interface the renderer needs.
    Abi {
        /// What is missing or wrong.
        error: abi::AbiError,
        /// Whether the shader came from the user.
        user: bool,
    },
    #[error(transparent)]
    /// The device failed.
    Gpu(#[from] gpu::GpuError),
    /// The kernel form asked for cannot render this scene right.
    #[error("{0}")]
    Kernel(String),
    /// Pixels whose ray tree reached the looped kernel's ray budget: the
    /// picture would be wrong there, so none is written.
    #[error(
        "{pixels} pixel(s) needed more rays than this driver runs in one invocation (lavapipe ends an \
         invocation's loops after 65,535 iterations in all), so the picture would be wrong there; raise \
         min_weight (--min-weight) or lower max_bounces or samples"
    )]
    RaysCut {
        /// How many pixels were cut.
        pixels: usize,
    },
}

impl From<lower::LowerError> for Error {
    fn from(error: lower::LowerError) -> Self {
        Error::Lower { error, diagnostic: None }
    }
}

impl Error {
    /// Points a lowering error into `source`, the text of the file `path`,
    /// unless the value is at one of the `overridden` paths (set by an
    /// option, not the file).
    pub(crate) fn locate(self, source: &str, path: &str, overridden: &[scene::ValuePath]) -> Self {
        match self {
            Error::Lower { error, diagnostic: None } => {
                let from_option = overridden.contains(&error.at.path);
                let diagnostic = (!from_option).then(|| lower::locate(source, path, &error));
                Error::Lower { error, diagnostic }
            }
            other => other,
        }
    }

    pub(crate) fn generated(error: validate::ValidateError, shader: &codegen::Shader, user_templates: bool) -> Self {
        let line = error.line.and_then(|n| shader.wgsl.lines().nth(n - 1).map(|text| (n, text.to_string())));
        let section = error.line.and_then(|n| shader.section_at(n));
        Error::Generated {
            template: section.map(|s| s.template),
            subject: section.and_then(|s| s.subject.clone()),
            line,
            error,
            user_templates,
        }
    }

    /// Whether the input (scene, shader file, user templates) is at fault,
    /// rather than the compiler or the machine.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Error::Parse(_) | Error::Lower { .. } | Error::ShaderFile(_) => true,
            Error::Codegen(codegen::CodegenError::Template { user, .. }) => *user,
            Error::Generated { user_templates, .. } => *user_templates,
            Error::Abi { user, .. } => *user,
            Error::Kernel(_) => true,
            Error::Gpu(_) | Error::RaysCut { .. } => false,
        }
    }

    /// The full message for a terminal: diagnostics with the file's lines.
    pub fn report(&self) -> String {
        match self {
            Error::Parse(e) => e.0.rendered.clone(),
            Error::Lower { diagnostic: Some(d), .. } => d.rendered.clone(),
            Error::ShaderFile(e) => e.rendered.clone(),
            Error::Generated { error, line, template, subject, user_templates } => {
                let mut out = String::new();
                if *user_templates {
                    out.push_str("error: a shader generated with your templates (--templates) is invalid\n");
                } else {
                    out.push_str(
                        "error: internal compiler error: quadray generated invalid WGSL (please report this)\n",
                    );
                }
                if let Some((n, text)) = line {
                    out.push_str(&format!("  generated line {n}: {}\n", text.trim()));
                }
                if let Some(t) = template {
                    out.push_str(&format!("  written by template: {t}\n"));
                }
                if let Some(s) = subject {
                    out.push_str(&format!("  scene object: \"{}\"\n", codegen::literal::comment_text(s)));
                }
                out.push_str(&error.rendered);
                out
            }
            other => format!("error: {other}\n"),
        }
    }
}
