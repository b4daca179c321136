//! WGSL -> a validated naga module. The module validated here is the one
//! wgpu runs (`ShaderSource::Naga`): the shader is parsed once.

use naga::valid::{Capabilities, ValidationFlags, Validator};

/// A naga module that passed validation, with its analysis.
#[derive(Debug)]
pub struct Validated {
    /// The parsed module, the one wgpu runs.
    pub module: naga::Module,
    /// naga's analysis of it, which its back ends need.
    pub info: naga::valid::ModuleInfo,
}

/// Why WGSL was rejected: naga's own diagnostic, rendered against the file.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{message}")]
pub struct ValidateError {
    /// naga's one-line message.
    pub message: String,
    /// naga's diagnostic, with the offending lines of the file (no colour).
    pub rendered: String,
    /// 1-based line of the first labelled span, when naga gives one.
    pub line: Option<usize>,
    /// Whether the shader parsed (so the failure is in validation).
    pub parsed: bool,
}

/// Parses and validates WGSL; `path` names the file in diagnostics.
///
/// ```
/// let error = quadray::validate::validate("fn f() -> f32 { return 1u; }", "bad.wgsl").unwrap_err();
/// assert!(error.parsed); // it parses; the return type is wrong
/// assert_eq!(error.line, Some(1));
/// assert!(quadray::validate::validate("fn f() -> f32 { return 1.0; }", "good.wgsl").is_ok());
/// ```
pub fn validate(source: &str, path: &str) -> Result<Validated, ValidateError> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| ValidateError {
        message: e.message().to_string(),
        rendered: e.emit_to_string_with_path(source, path),
        line: e.location(source).map(|l| l.line_number as usize),
        parsed: false,
    })?;
    let info = Validator::new(ValidationFlags::all(), Capabilities::default()).validate(&module).map_err(|e| {
        let line = e.location(source).map(|l| l.line_number as usize);
        ValidateError {
            message: e.as_inner().to_string(),
            rendered: e.emit_to_string_with_path(source, path),
            line,
            parsed: true,
        }
    })?;
    Ok(Validated { module, info })
}
