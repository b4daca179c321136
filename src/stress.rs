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

/// Renders `source` with `variant` on the GPU and compares it with
/// `reference`: the table's row, and the picture of where it goes wrong.
pub fn measure(
    gpu: &Gpu,
    source: &str,
    name: &str,
    variant: Variant,
    reference: &Reference,
) -> Result<(Row, image::RgbImage), Error> {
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
    let shown = &image.display;
    let comparison = crate::metrics::compare_rgba8(&color.shown(shown), &reference.image.shown(shown))
        .map_err(|e| Error::Gpu(crate::gpu::GpuError::Pipeline(e)))?;
    let non_finite = color.non_finite() + ids.iter().chain(&shadow).filter(|v| !v.is_finite()).count();
    let marks = shadow_marks(&reference.ir, &reference.ids, &ids, &reference.shadow, &shadow);
    let (acne, leaks) = shadow_shares(&marks);
    let picture = picture(&color, &reference.image, &ids, &reference.ids, &marks);
    let row = Row {
        scene: name.to_string(),
        variant: variant.label,
        id_mismatch: crate::metrics::id_mismatch(&ids, &reference.ids),
        rmse: comparison.rmse * 255.0,
        max_error: comparison.max_abs,
        non_finite,
        acne,
        leaks,
    };
    Ok((row, picture))
}

/// One pixel's shadow test against the reference's (see [`shadow_shares`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ShadowMark {
    /// Not counted: the hits differ, or the object is not diffuse.
    Skipped,
    /// Counted, and the GPU agrees within the tolerance.
    Agrees {
        /// The reference sees some light.
        lit: bool,
        /// The reference sees some shadow.
        shaded: bool,
    },
    /// The reference sees light the GPU does not (acne).
    Acne {
        /// The reference sees some shadow too.
        shaded: bool,
    },
    /// The reference has the pixel in some shadow the GPU lights (a leak).
    Leak {
        /// The reference sees some light too.
        lit: bool,
    },
}

/// Panels of [`picture`], each the scene's size: the GPU's image, its error
/// against the reference, and its shadow errors.
const PANELS: u32 = 3;

/// Where a variant goes wrong, as three panels side by side: the GPU's
/// colour picture; its error, max over channels of the 8-bit difference
/// from the reference, ×16 in yellow (black where exact), magenta where the
/// primary hit is a different object; and the shadow test, the reference
/// dimmed to grey with acne in red and light leaks in blue.
fn picture(
    color: &FloatImage,
    reference: &FloatImage,
    ids: &[f32],
    ref_ids: &[f32],
    marks: &[ShadowMark],
) -> image::RgbImage {
    let (w, h) = (color.width, color.height);
    let (ours, theirs) = (color.to_srgb8(), reference.to_srgb8());
    let mut out = image::RgbImage::new(w * PANELS, h);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (a, b) = (ours.get_pixel(x, y).0, theirs.get_pixel(x, y).0);
            out.put_pixel(x, y, image::Rgb([a[0], a[1], a[2]]));
            let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
            let heat = (u32::from(d) * 16).min(255) as u8;
            let error = if ids.get(i) != ref_ids.get(i) { [255, 0, 255] } else { [heat, heat, heat / 4] };
            out.put_pixel(w + x, y, image::Rgb(error));
            let grey = ((u32::from(b[0]) + u32::from(b[1]) + u32::from(b[2])) / 3 * 2 / 5) as u8;
            let shadow = match marks.get(i) {
                Some(ShadowMark::Acne { .. }) => [255, 40, 40],
                Some(ShadowMark::Leak { .. }) => [60, 120, 255],
                _ => [grey, grey, grey],
            };
            out.put_pixel(2 * w + x, y, image::Rgb(shadow));
        }
    }
    out
}

fn first_channel(image: &FloatImage) -> Vec<f32> {
    image.pixels.chunks_exact(4).map(|p| p[0]).collect()
}

/// Each pixel's shadow test: where both renderers hit the same diffuse
/// object, whether the reference sees some light (lit) or some shadow
/// (shaded), and whether the GPU sees less light (acne) or more (a leak)
/// by more than [`SHADOW_TOLERANCE`].
fn shadow_marks(
    ir: &crate::ir::Module,
    ref_ids: &[f32],
    gpu_ids: &[f32],
    ref_shadow: &[f32],
    gpu_shadow: &[f32],
) -> Vec<ShadowMark> {
    let diffuse = |id: f32| -> bool {
        let k = id as usize;
        k > 0 && ir.objects.get(k - 1).and_then(|o| ir.materials.get(o.material)).is_some_and(|m| m.terms.diffuse > 0.0)
    };
    (0..ref_ids.len().min(gpu_ids.len()))
        .map(|i| {
            if ref_ids[i] != gpu_ids[i] || !diffuse(ref_ids[i]) {
                return ShadowMark::Skipped;
            }
            let (lit, shaded) = (ref_shadow[i] > 0.0, ref_shadow[i] < 1.0);
            if lit && gpu_shadow[i] < ref_shadow[i] - SHADOW_TOLERANCE {
                ShadowMark::Acne { shaded }
            } else if shaded && gpu_shadow[i] > ref_shadow[i] + SHADOW_TOLERANCE {
                ShadowMark::Leak { lit }
            } else {
                ShadowMark::Agrees { lit, shaded }
            }
        })
        .collect()
}

/// Acne: among pixels where both renderers hit the same diffuse object and
/// the reference sees some light, the share where the GPU sees less. Leaks:
/// among pixels the reference has partly in shadow, the share the GPU lights
/// more. Shadow edges contribute a little to both; acne shows as an excess.
fn shadow_shares(marks: &[ShadowMark]) -> (f64, f64) {
    let (mut lit, mut acne, mut shaded, mut leaks) = (0usize, 0usize, 0usize, 0usize);
    for mark in marks {
        let (is_lit, is_shaded) = match *mark {
            ShadowMark::Skipped => continue,
            ShadowMark::Agrees { lit, shaded } => (lit, shaded),
            ShadowMark::Acne { shaded } => {
                acne += 1;
                (true, shaded)
            }
            ShadowMark::Leak { lit } => {
                leaks += 1;
                (lit, true)
            }
        };
        lit += usize::from(is_lit);
        shaded += usize::from(is_shaded);
    }
    let share = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
    (share(acne, lit), share(leaks, shaded))
}

/// The table header of [`markdown_row`].
pub const MARKDOWN_HEADER: &str = "| scene | numerics | id mismatch | RMSE (1/255) | max error (1/255) | NaN/Inf | acne | light leaks | picture |\n|---|---|---|---|---|---|---|---|---|\n";

/// A row of the markdown table, linking the row's picture at `picture`.
pub fn markdown_row(row: &Row, picture: &str) -> String {
    format!(
        "| {} | {} | {:.4}% | {:.3} | {:.0} | {} | {:.4}% | {:.4}% | [picture]({picture}) |\n",
        row.scene,
        row.variant,
        row.id_mismatch * 100.0,
        row.rmse,
        row.max_error,
        row.non_finite,
        row.acne * 100.0,
        row.leaks * 100.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_picture_marks_errors_where_they_are() {
        // 2×1: pixel 0 agrees, pixel 1 hits another object, is 2 levels off
        // and has acne.
        let grey = |v: f32| [v, v, v, 1.0];
        let reference = FloatImage { width: 2, height: 1, pixels: [grey(0.5), grey(0.5)].concat() };
        let mut color = reference.clone();
        color.pixels[4..7].copy_from_slice(&[0.51, 0.51, 0.51]);
        let marks = [ShadowMark::Agrees { lit: true, shaded: false }, ShadowMark::Acne { shaded: false }];
        let p = picture(&color, &reference, &[1.0, 2.0], &[1.0, 1.0], &marks);
        assert_eq!(p.dimensions(), (6, 1));
        assert_eq!(p.get_pixel(2, 0).0, [0, 0, 0], "an exact pixel is black");
        assert_eq!(p.get_pixel(3, 0).0, [255, 0, 255], "another object hit is magenta");
        assert_eq!(p.get_pixel(5, 0).0, [255, 40, 40], "acne is red");
        assert_eq!(shadow_shares(&marks), (0.5, 0.0));
        // The error panel scales the 8-bit difference by 16.
        let p = picture(&color, &reference, &[1.0, 1.0], &[1.0, 1.0], &marks);
        let d = u32::from(color.to_srgb8().get_pixel(1, 0).0[0].abs_diff(reference.to_srgb8().get_pixel(1, 0).0[0]));
        assert!(d > 0);
        assert_eq!(u32::from(p.get_pixel(3, 0).0[0]), (d * 16).min(255));
    }
}
