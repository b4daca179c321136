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
}

/// Parses and validates WGSL; `path` names the file in diagnostics.
///
/// ```
/// let error = quadray::validate::validate("fn f() -> f32 { return 1u; }", "bad.wgsl").unwrap_err();
/// assert!(error.rendered.contains("bad.wgsl")); // the return type is wrong
/// assert_eq!(error.line, Some(1));
/// assert!(quadray::validate::validate("fn f() -> f32 { return 1.0; }", "good.wgsl").is_ok());
/// ```
pub fn validate(source: &str, path: &str) -> Result<Validated, ValidateError> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| ValidateError {
        message: e.message().to_string(),
        rendered: e.emit_to_string_with_path(source, path),
        line: e.location(source).map(|l| l.line_number as usize),
    })?;
    let info = Validator::new(ValidationFlags::all(), Capabilities::default()).validate(&module).map_err(|e| {
        let line = e.location(source).map(|l| l.line_number as usize);
        ValidateError { message: e.as_inner().to_string(), rendered: e.emit_to_string_with_path(source, path), line }
    })?;
    Ok(Validated { module, info })
}

/// What a driver compiles once it has inlined every call: the entry point's
/// expressions plus, at each call site, the callee's inlined size, and the
/// deepest nesting of ifs, switches and loops. The kernel cost model
/// (`passes::Kernel`) estimates these before the shader exists; this
/// measures them on the module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct Inlined {
    /// naga expressions after inlining.
    pub expressions: usize,
    /// Deepest nesting of control flow after inlining.
    pub nesting: u32,
}

/// [`Inlined`] of the entry point `entry`; None when there is no such entry.
///
/// ```
/// let v = quadray::validate::validate(
///     "fn f(x: f32) -> f32 { if x > 0.0 { return x; } return -x; }
///      @compute @workgroup_size(1) fn main() { let a = f(1.0); let b = f(2.0); }",
///     "two_calls.wgsl",
/// ).unwrap();
/// let one = v.module.functions.iter().next().unwrap().1.expressions.len();
/// let size = quadray::validate::inlined(&v.module, "main").unwrap();
/// assert!(size.expressions >= 2 * one); // both call sites count
/// assert_eq!(size.nesting, 1);
/// ```
pub fn inlined(module: &naga::Module, entry: &str) -> Option<Inlined> {
    let entry = module.entry_points.iter().find(|e| e.name == entry)?;
    let mut memo = std::collections::HashMap::new();
    Some(function_inlined(module, &entry.function, &mut memo))
}

fn function_inlined(
    module: &naga::Module,
    function: &naga::Function,
    memo: &mut std::collections::HashMap<naga::Handle<naga::Function>, Inlined>,
) -> Inlined {
    let mut total = Inlined { expressions: function.expressions.len(), nesting: 0 };
    block_inlined(module, &function.body, 0, &mut total, memo);
    total
}

fn block_inlined(
    module: &naga::Module,
    block: &naga::Block,
    depth: u32,
    total: &mut Inlined,
    memo: &mut std::collections::HashMap<naga::Handle<naga::Function>, Inlined>,
) {
    use naga::Statement as S;
    for statement in block.iter() {
        match statement {
            S::Block(b) => block_inlined(module, b, depth, total, memo),
            S::If { accept, reject, .. } => {
                total.nesting = total.nesting.max(depth + 1);
                block_inlined(module, accept, depth + 1, total, memo);
                block_inlined(module, reject, depth + 1, total, memo);
            }
            S::Switch { cases, .. } => {
                total.nesting = total.nesting.max(depth + 1);
                for case in cases {
                    block_inlined(module, &case.body, depth + 1, total, memo);
                }
            }
            S::Loop { body, continuing, .. } => {
                total.nesting = total.nesting.max(depth + 1);
                block_inlined(module, body, depth + 1, total, memo);
                block_inlined(module, continuing, depth + 1, total, memo);
            }
            S::Call { function, .. } => {
                let callee = match memo.get(function) {
                    Some(known) => *known,
                    None => {
                        let known = function_inlined(module, &module.functions[*function], memo);
                        memo.insert(*function, known);
                        known
                    }
                };
                total.expressions += callee.expressions;
                total.nesting = total.nesting.max(depth + callee.nesting);
            }
            _ => {}
        }
    }
}
