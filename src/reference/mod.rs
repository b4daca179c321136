//! The f64 CPU reference renderer: docs/semantics.md implemented directly
//! over [`ir::Module`], independently of the WGSL, so the shader's error can
//! be measured against it. Rows render in parallel (rayon); no ray allocates.

mod aov;
mod intersect;
mod shade;
#[cfg(test)]
mod tests;

pub use aov::{Aov, AovImage, render_aov};
pub use intersect::{Hit, Inside, Ray, contains_point, inside_along_ray, intersect, object_hit, occluded};
pub use shade::{
    Footprint, LightAt, ORIGIN_OFFSET, Tracer, fresnel, light_at, offset_origin, outside_ior, square_box, surface_color,
};

use crate::image_io::FloatImage;
use crate::ir;
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How to render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceOptions {
    /// Show a progress bar on stderr once a render has run for about a second.
    pub progress: bool,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        Self { progress: false }
    }
}

/// The colour image: linear RGBA f32 (alpha 1), row-major, top row first,
/// the unclamped average of its samples (§3), as the GPU's output buffer.
/// Rays are traced in the frame centred on the eye, as the shader traces
/// them, so that scenes far from the origin keep every digit.
///
/// ```
/// use quadray::reference::{ReferenceOptions, render};
/// let source = r#"Scene(
///     camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
///     image: (width: 8, height: 8),
///     ambient: (0.5, 0.5, 0.5),
///     background: (0.0, 0.0, 1.0),
///     materials: { "white": () },
///     objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
/// )"#;
/// let module = quadray::lower::lower(&quadray::scene::parse(source, "ball.ron").unwrap()).unwrap();
/// let image = render(&module, &ReferenceOptions::default());
/// assert_eq!(image.rgb(4, 4), [0.5, 0.5, 0.5]); // the ball: ambient only, no lights
/// assert_eq!(image.rgb(0, 0), [0.0, 0.0, 1.0]); // the background
/// ```
pub fn render(module: &ir::Module, options: &ReferenceOptions) -> FloatImage {
    render_counted(module, options).0
}

/// [`render`], and for an adaptive image (§3.1) how many pixels were
/// refined: a first pass traces each pixel's centre with its key, then the
/// pixels [`crate::adaptive::refine_mask`] picks take the image's samples.
pub fn render_counted(module: &ir::Module, options: &ReferenceOptions) -> (FloatImage, Option<usize>) {
    let image = module.image;
    let samples = image.samples.max(1);
    let spread = image.cone_spread(&module.camera, samples);
    let pattern = |px, py, out: &mut Vec<(f64, f64)>| out.extend((0..samples).map(|i| image.sample_offset(px, py, i)));
    let Some(threshold) = image.adaptive else {
        return (render_offsets(module, options, spread, &pattern), None);
    };
    let one = image.cone_spread(&module.camera, 1);
    let centre = |_, _, out: &mut Vec<(f64, f64)>| out.push((0.5, 0.5));
    let (mut first, keys) = render_keyed(module, options, one, &centre);
    let mask = crate::adaptive::refine_mask(image.width, image.height, &first.pixels, &keys, threshold, &image.display);
    let refined = mask.iter().filter(|&&m| m).count();
    let width = image.width as usize;
    let again = |px: u32, py: u32, out: &mut Vec<(f64, f64)>| {
        if mask[py as usize * width + px as usize] {
            pattern(px, py, out);
        }
    };
    let (second, _) = render_keyed(module, options, spread, &again);
    for (i, pixel) in first.pixels.chunks_exact_mut(4).enumerate() {
        if mask[i] {
            pixel.copy_from_slice(&second.pixels[i * 4..i * 4 + 4]);
        }
    }
    (first, Some(refined))
}

/// The colour image with `strata` × `strata` jittered samples per pixel,
/// whatever the scene's own samples: each stratum's point drawn from a
/// SplitMix64 stream seeded by the pixel. A pattern independent of the
/// renderers' own (§3), so that the picture it converges to can judge
/// theirs (the bench's converged reference). Textures are point sampled
/// whatever the scene's filter: the average of many point samples is the
/// pixel's true colour, which the filter approximates (§5).
pub fn render_converged(module: &ir::Module, strata: u32, options: &ReferenceOptions) -> FloatImage {
    let k = strata.max(1);
    render_offsets(module, options, 0.0, &|px, py, out| {
        let mut state = (u64::from(py) << 32 | u64::from(px)) ^ 0x5EED;
        let kf = f64::from(k);
        out.extend((0..k * k).map(|s| {
            let x = (f64::from(s % k) + splitmix(&mut state)) / kf;
            (x, (f64::from(s / k) + splitmix(&mut state)) / kf)
        }))
    })
}

/// A uniform number in [0, 1) from a SplitMix64 stream.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The colour image with each pixel the average of the rays through the
/// offsets in [0, 1)² that `offsets(px, py, out)` appends for it: the loop
/// [`render`] and [`render_converged`] share, open to patterns of one's own
/// (`examples/sample_patterns.rs` traces the old regular grid with it).
/// `spread` is each sample's cone spread ([`ir::Image::cone_spread`]).
pub fn render_offsets(
    module: &ir::Module,
    options: &ReferenceOptions,
    spread: f64,
    offsets: &(dyn Fn(u32, u32, &mut Vec<(f64, f64)>) + Sync),
) -> FloatImage {
    render_keyed(module, options, spread, offsets).0
}

/// [`render_offsets`], and each pixel's discontinuity key (§3.1) over all
/// its rays in order, kept to [`ir::KEY_BITS`].
fn render_keyed(
    module: &ir::Module,
    options: &ReferenceOptions,
    spread: f64,
    offsets: &(dyn Fn(u32, u32, &mut Vec<(f64, f64)>) + Sync),
) -> (FloatImage, Vec<u32>) {
    let ir::Image { width, height, .. } = module.image;
    let mut pixels = vec![0.0f32; width as usize * height as usize * 4];
    let mut keys = vec![0u32; width as usize * height as usize];
    if width == 0 || height == 0 {
        return (FloatImage { width, height, pixels }, keys);
    }
    let module = &module.centred_on_eye();
    let tracer = Tracer { module, origin: module.origin, spread };
    let progress = Progress::new(options.progress, height);
    let rows = pixels.par_chunks_mut(width as usize * 4).zip(keys.par_chunks_mut(width as usize));
    rows.enumerate().for_each(|(py, (row, row_keys))| {
        let mut points = Vec::new();
        for (px, (out, key)) in row.chunks_exact_mut(4).zip(row_keys).enumerate() {
            points.clear();
            offsets(px as u32, py as u32, &mut points);
            let mut sum = DVec3::ZERO;
            for &(sx, sy) in &points {
                let ray = primary_ray(&module.camera, &module.image, px as u32, py as u32, sx, sy);
                sum += tracer.trace(&ray, 0, 1.0, 0.0, key);
            }
            *key &= (1 << ir::KEY_BITS) - 1;
            let c = sum / points.len().max(1) as f64;
            out.copy_from_slice(&[c.x as f32, c.y as f32, c.z as f32, 1.0]);
        }
        progress.row_done();
    });
    progress.finish();
    (FloatImage { width, height, pixels }, keys)
}

/// The primary ray of sample offset (sx, sy) ∈ [0,1)² in pixel (px, py),
/// py = 0 the top row (§3).
pub fn primary_ray(camera: &ir::Camera, image: &ir::Image, px: u32, py: u32, sx: f64, sy: f64) -> Ray {
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let u = ((f64::from(px) + sx) / w * 2.0 - 1.0) * camera.tan_half_fov * (w / h);
    let v = (1.0 - (f64::from(py) + sy) / h * 2.0) * camera.tan_half_fov;
    let dir = (camera.forward + u * camera.right + v * camera.up).normalize_or(camera.forward);
    Ray { origin: camera.eye, dir }
}

/// A row counter that only draws once the render has run for a while, so
/// quick renders (tests, thumbnails) print nothing.
struct Progress {
    bar: Option<ProgressBar>,
    start: Instant,
    shown: AtomicBool,
}

/// Renders shorter than this show no bar.
const PROGRESS_DELAY: Duration = Duration::from_secs(1);

impl Progress {
    fn new(enabled: bool, rows: u32) -> Self {
        let bar = enabled.then(|| {
            let style = ProgressStyle::with_template("reference {bar:40} {pos}/{len} rows, {elapsed} ({eta} left)")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            ProgressBar::with_draw_target(Some(u64::from(rows)), ProgressDrawTarget::hidden()).with_style(style)
        });
        Self { bar, start: Instant::now(), shown: AtomicBool::new(false) }
    }

    fn row_done(&self) {
        let Some(bar) = &self.bar else { return };
        bar.inc(1);
        if self.start.elapsed() >= PROGRESS_DELAY && !self.shown.swap(true, Ordering::Relaxed) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
