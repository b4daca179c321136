//! The interface every quadray shader exposes, read from a naga module
//! (never by searching the text), so hand-edited shaders render too.

use naga::{Expression, Literal, Module, ShaderStage};

/// The constant names and bindings the renderer relies on.
pub const WIDTH: &str = "QR_WIDTH";
pub const HEIGHT: &str = "QR_HEIGHT";
pub const SAMPLES: &str = "QR_SAMPLES";
/// Optional: what the output holds (0 or absent: colour; see [`crate::Aov::code`]).
pub const AOV: &str = "QR_AOV";
pub const TILE_BINDING: (u32, u32) = (0, 0);
pub const OUTPUT_BINDING: (u32, u32) = (0, 1);

/// What a shader says about the image it renders.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Abi {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub entry_point: String,
    pub workgroup: [u32; 3],
    /// None: the output is colour.
    pub aov: Option<crate::Aov>,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AbiError {
    #[error("the shader lacks the constant `{0}: u32` that the renderer reads")]
    MissingConstant(&'static str),
    #[error("the constant `{0}` has a value the renderer does not accept (sizes: 1..=16384; QR_AOV: 0..=4)")]
    BadConstant(&'static str),
    #[error("the shader has no compute entry point")]
    NoEntryPoint,
    #[error("the shader has {0} compute entry points; the renderer needs exactly one")]
    SeveralEntryPoints(usize),
    #[error("the shader lacks the {0} binding at group {1}, binding {2}")]
    MissingBinding(&'static str, u32, u32),
}

/// Reads the ABI of a validated module.
pub fn read(module: &Module) -> Result<Abi, AbiError> {
    let find = |name: &'static str| module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name));
    let constant = |name: &'static str| -> Result<u32, AbiError> {
        let (_, c) = find(name).ok_or(AbiError::MissingConstant(name))?;
        match module.global_expressions[c.init] {
            Expression::Literal(Literal::U32(v)) if (1..=16384 * 16384).contains(&v) => Ok(v),
            _ => Err(AbiError::BadConstant(name)),
        }
    };
    let aov = match find(AOV).map(|(_, c)| &module.global_expressions[c.init]) {
        None | Some(Expression::Literal(Literal::U32(0))) => None,
        Some(Expression::Literal(Literal::U32(code))) => {
            Some(crate::Aov::from_code(*code).ok_or(AbiError::BadConstant(AOV))?)
        }
        Some(_) => return Err(AbiError::BadConstant(AOV)),
    };
    let width = constant(WIDTH)?;
    let height = constant(HEIGHT)?;
    let samples = constant(SAMPLES)?;
    if width > 16384 {
        return Err(AbiError::BadConstant(WIDTH));
    }
    if height > 16384 {
        return Err(AbiError::BadConstant(HEIGHT));
    }
    let computes: Vec<_> = module.entry_points.iter().filter(|e| e.stage == ShaderStage::Compute).collect();
    let entry = match computes.as_slice() {
        [] => return Err(AbiError::NoEntryPoint),
        [one] => *one,
        many => return Err(AbiError::SeveralEntryPoints(many.len())),
    };
    for (what, (group, binding)) in [("tile uniform", TILE_BINDING), ("output texture", OUTPUT_BINDING)] {
        let found = module.global_variables.iter().any(|(_, g)| {
            g.binding.as_ref().is_some_and(|b| b.group == group && b.binding == binding)
        });
        if !found {
            return Err(AbiError::MissingBinding(what, group, binding));
        }
    }
    Ok(Abi { width, height, samples, entry_point: entry.name.clone(), workgroup: entry.workgroup_size, aov })
}
