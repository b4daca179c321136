//! The stress suite measured: each scene of scenes/stress rendered on the GPU
//! with each numerics variant and compared with the f64 reference at the
//! same size, samples and bounces.
//!
//! The reference is rendered once per scene ([`Reference::new`]); each
//! variant then costs three pipelines (colour, id and shadow AOVs), which
//! [`measure`] builds and compares.

use crate::abi::Aov;
use crate::codegen::Numerics;
use crate::gpu::{Gpu, RenderSettings};
use crate::image_io::FloatImage;
use crate::{CompileOptions, Error};

/// A numerics variant of the stress table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    /// Its name in the table.
    pub label: &'static str,
    /// What the shader is compiled with.
    pub numerics: Numerics,
}

/// The variants compared: the robust default, with and without a Newton
/// step, against the textbook form.
pub fn variants() -> Vec<Variant> {
    vec![
        Variant { label: "robust", numerics: Numerics::default() },
        Variant { label: "robust + Newton", numerics: Numerics { newton: true, ..Numerics::default() } },
        Variant { label: "naive", numerics: Numerics::naive() },
    ]
}

/// A shadow AOV value this far below the reference's means a light was
/// wrongly blocked (one light of n changes the value by 1/n >= 1/8 here).
const SHADOW_TOLERANCE: f32 = 0.01;

/// The f64 reference images of one scene.
pub struct Reference {
    /// The lowered scene, at the measured size.
    pub ir: crate::ir::Module,
    /// Colour.
    pub image: FloatImage,
    /// Object id + 1 of each pixel centre's primary hit, 0 for a miss.
    pub ids: Vec<f32>,
    /// Share of lights reaching each primary hit.
    pub shadow: Vec<f32>,
}

impl Reference {
    /// Renders the reference of `source` at `width`×`height`.
    pub fn new(source: &str, name: &str, width: u32, height: u32) -> Result<Self, Error> {
        let options = CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let ir = crate::compile_source(source, name, &options)?.ir;
        let image = crate::reference::render(&ir, &Default::default());
        let ids = crate::reference::render_aov(&ir, Aov::Id).data;
        let shadow = crate::reference::render_aov(&ir, Aov::Shadow).data;
        Ok(Self { ir, image, ids, shadow })
    }
}

/// One scene under one variant: a row of the stress table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The scene file's name.
    pub scene: String,
    /// The variant's label.
    pub variant: &'static str,
    /// Share of pixels whose primary hit differs from the reference's.
    pub id_mismatch: f64,
    /// Colour RMSE on the 8-bit sRGB images, in levels (1/255).
    pub rmse: f64,
    /// Largest channel difference, in levels.
    pub max_error: f64,
    /// NaN or infinite values in the colour and AOV float outputs.
    pub non_finite: usize,
    /// Share of lit diffuse pixels (reference) that the GPU puts in shadow.
    pub acne: f64,
    /// Share of pixels the reference has in some shadow that the GPU lights.
    pub leaks: f64,
}

/// Renders `source` with `variant` on the GPU and compares it with `reference`.
pub fn measure(gpu: &Gpu, source: &str, name: &str, variant: Variant, reference: &Reference) -> Result<Row, Error> {
    let image = &reference.ir.image;
    let options = CompileOptions {
        width: Some(image.width),
        height: Some(image.height),
        numerics: variant.numerics,
        ..Default::default()
    };
    let render = |aov: Option<Aov>| -> Result<FloatImage, Error> {
        let compiled = crate::compile_source(source, name, &CompileOptions { aov, ..options.clone() })?;
        crate::render(gpu, &compiled, RenderSettings::default())
    };
    let color = render(None)?;
    let ids = first_channel(&render(Some(Aov::Id))?);
    let shadow_image = render(Some(Aov::Shadow))?;
    let shadow = first_channel(&shadow_image);
    let comparison = crate::metrics::compare_rgba8(&color.to_srgb8(), &reference.image.to_srgb8())
        .map_err(|e| Error::Gpu(crate::gpu::GpuError::Pipeline(e)))?;
    let non_finite = color.non_finite() + ids.iter().chain(&shadow).filter(|v| !v.is_finite()).count();
    let (acne, leaks) = shadow_errors(&reference.ir, &reference.ids, &ids, &reference.shadow, &shadow);
    Ok(Row {
        scene: name.to_string(),
        variant: variant.label,
        id_mismatch: crate::metrics::id_mismatch(&ids, &reference.ids),
        rmse: comparison.rmse * 255.0,
        max_error: comparison.max_abs,
        non_finite,
        acne,
        leaks,
    })
}

fn first_channel(image: &FloatImage) -> Vec<f32> {
    image.pixels.chunks_exact(4).map(|p| p[0]).collect()
}

/// Acne: among pixels where both renderers hit the same diffuse object and
/// the reference sees some light, the share where the GPU sees less. Leaks:
/// among pixels the reference has partly in shadow, the share the GPU lights
/// more. Shadow edges contribute a little to both; acne shows as an excess.
fn shadow_errors(
    ir: &crate::ir::Module,
    ref_ids: &[f32],
    gpu_ids: &[f32],
    ref_shadow: &[f32],
    gpu_shadow: &[f32],
) -> (f64, f64) {
    let diffuse = |id: f32| -> bool {
        let k = id as usize;
        k > 0 && ir.objects.get(k - 1).and_then(|o| ir.materials.get(o.material)).is_some_and(|m| m.diffuse > 0.0)
    };
    let (mut lit, mut acne, mut shaded, mut leaks) = (0usize, 0usize, 0usize, 0usize);
    for i in 0..ref_ids.len().min(gpu_ids.len()) {
        if ref_ids[i] != gpu_ids[i] || !diffuse(ref_ids[i]) {
            continue;
        }
        if ref_shadow[i] > 0.0 {
            lit += 1;
            acne += usize::from(gpu_shadow[i] < ref_shadow[i] - SHADOW_TOLERANCE);
        }
        if ref_shadow[i] < 1.0 {
            shaded += 1;
            leaks += usize::from(gpu_shadow[i] > ref_shadow[i] + SHADOW_TOLERANCE);
        }
    }
    let share = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
    (share(acne, lit), share(leaks, shaded))
}

/// The table header of [`markdown_row`].
pub const MARKDOWN_HEADER: &str = "| scene | numerics | id mismatch | RMSE (1/255) | max error (1/255) | NaN/Inf | acne | light leaks |\n|---|---|---|---|---|---|---|---|\n";

/// A row of the markdown table.
pub fn markdown_row(row: &Row) -> String {
    format!(
        "| {} | {} | {:.4}% | {:.3} | {:.0} | {} | {:.4}% | {:.4}% |\n",
        row.scene,
        row.variant,
        row.id_mismatch * 100.0,
        row.rmse,
        row.max_error,
        row.non_finite,
        row.acne * 100.0,
        row.leaks * 100.0
    )
}
