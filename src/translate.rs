//! A validated module in other shading languages, through naga's back ends.

use crate::validate::Validated;

/// A target of `inspect --emit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Language {
    /// WGSL as naga writes it back, with explicit types.
    Wgsl,
    /// SPIR-V binary.
    Spv,
    /// Desktop GLSL 4.50, compute stage.
    Glsl,
    /// Metal Shading Language.
    Msl,
    /// HLSL.
    Hlsl,
}

/// naga's back end could not write the module in the language.
#[derive(Debug, thiserror::Error)]
#[error("naga cannot write {language:?}: {message}")]
pub struct TranslateError {
    /// The language asked for.
    pub language: Language,
    /// naga's error message.
    pub message: String,
}

/// Translates `validated`; SPIR-V comes back as little-endian bytes.
/// GLSL is written for the module's first entry point.
pub fn translate(validated: &Validated, language: Language) -> Result<Vec<u8>, TranslateError> {
    let fail = |message: String| TranslateError { language, message };
    let (module, info) = (&validated.module, &validated.info);
    let entry_point = module.entry_points.first().map(|e| e.name.clone()).unwrap_or_default();
    Ok(match language {
        Language::Wgsl => naga::back::wgsl::write_string(module, info, naga::back::wgsl::WriterFlags::EXPLICIT_TYPES)
            .map_err(|e| fail(e.to_string()))?
            .into_bytes(),
        Language::Spv => {
            let options = naga::back::spv::Options::default();
            let words = naga::back::spv::write_vec(module, info, &options, None).map_err(|e| fail(e.to_string()))?;
            words.iter().flat_map(|w| w.to_le_bytes()).collect()
        }
        Language::Glsl => {
            let options =
                naga::back::glsl::Options { version: naga::back::glsl::Version::Desktop(450), ..Default::default() };
            let pipeline = naga::back::glsl::PipelineOptions {
                shader_stage: naga::ShaderStage::Compute,
                entry_point,
                multiview: None,
            };
            let mut out = String::new();
            let mut writer = naga::back::glsl::Writer::new(
                &mut out,
                module,
                info,
                &options,
                &pipeline,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .map_err(|e| fail(e.to_string()))?;
            writer.write().map_err(|e| fail(e.to_string()))?;
            out.into_bytes()
        }
        Language::Msl => {
            let options = naga::back::msl::Options::default();
            let pipeline = naga::back::msl::PipelineOptions::default();
            naga::back::msl::write_string(module, info, &options, &pipeline)
                .map_err(|e| fail(e.to_string()))?
                .0
                .into_bytes()
        }
        Language::Hlsl => {
            let options = naga::back::hlsl::Options::default();
            let pipeline = naga::back::hlsl::PipelineOptions::default();
            let mut out = String::new();
            naga::back::hlsl::Writer::new(&mut out, &options, &pipeline)
                .write(module, info, None)
                .map_err(|e| fail(e.to_string()))?;
            out.into_bytes()
        }
    })
}
