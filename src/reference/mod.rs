//! The f64 CPU reference renderer: docs/semantics.md implemented directly
//! over [`ir::Module`], independently of the WGSL, so the shader's error can
//! be measured against it. Rows render in parallel (rayon); no ray allocates.

mod aov;
mod intersect;
mod shade;
#[cfg(test)]
mod tests;

pub use aov::{Aov, AovImage, render_aov};
pub use intersect::{Hit, Inside, Ray, contains_point, inside_along_ray, intersect, nearest, object_hit};
pub use shade::{
    Footprint, LightAt, ORIGIN_OFFSET, Shadow, Tracer, fresnel, light_at, offset_origin, outside_ior, outside_medium,
    square_box, surface_color, through,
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
    let (image, camera) = (module.image, &module.camera);
    let samples = image.samples.max(1);
    let cone = Cone { start: image.cone_start(camera, samples), spread: image.cone_spread(camera, samples) };
    let pattern = |px, py, out: &mut Vec<Sample>| {
        out.extend((0..samples).map(|i| Sample {
            offset: image.sample_offset(px, py, i),
            lens: image.lens_offset(px, py, i),
            light: image.light_jitter(px, py, i),
        }))
    };
    let Some(threshold) = image.adaptive else {
        return (render_offsets(module, options, cone, &pattern), None);
    };
    let one = Cone { start: image.cone_start(camera, 1), spread: image.cone_spread(camera, 1) };
    let centre = |_, _, out: &mut Vec<Sample>| out.push(Sample::CENTRE);
    let (mut first, keys) = render_keyed(module, options, one, &centre);
    let mask = crate::adaptive::refine_mask(image.width, image.height, &first.pixels, &keys, threshold, &image.display);
    let refined = mask.iter().filter(|&&m| m).count();
    let width = image.width as usize;
    let again = |px: u32, py: u32, out: &mut Vec<Sample>| {
        if mask[py as usize * width + px as usize] {
            pattern(px, py, out);
        }
    };
    let (second, _) = render_keyed(module, options, cone, &again);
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
/// pixel's true colour, which the filter approximates (§5). A lens's
/// points are jittered in k × k strata of their own, the strata shuffled
/// per pixel so that pixel and lens strata pair at random; an area light's
/// jitter likewise.
pub fn render_converged(module: &ir::Module, strata: u32, options: &ReferenceOptions) -> FloatImage {
    let k = strata.max(1);
    let lens = module.camera.lens.is_some();
    let cells = module.lights.iter().any(|l| matches!(l, ir::Light::Cell { .. }));
    render_offsets(module, options, Cone::POINT, &|px, py, out| {
        let mut state = (u64::from(py) << 32 | u64::from(px)) ^ 0x5EED;
        let kf = f64::from(k);
        let start = out.len();
        out.extend((0..k * k).map(|s| {
            let x = (f64::from(s % k) + splitmix(&mut state)) / kf;
            Sample { offset: (x, (f64::from(s / k) + splitmix(&mut state)) / kf), lens: (0.5, 0.5), light: (0.5, 0.5) }
        }));
        // Shuffled jittered strata of their own for the lens and the cells.
        let strata = |state: &mut u64| -> Vec<(f64, f64)> {
            let mut order: Vec<u32> = (0..k * k).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, (splitmix(state) * (i + 1) as f64) as usize);
            }
            order
                .iter()
                .map(|&s| ((f64::from(s % k) + splitmix(state)) / kf, (f64::from(s / k) + splitmix(state)) / kf))
                .collect()
        };
        if lens {
            for (sample, point) in out[start..].iter_mut().zip(strata(&mut state)) {
                sample.lens = point;
            }
        }
        if cells {
            for (sample, point) in out[start..].iter_mut().zip(strata(&mut state)) {
                sample.light = point;
            }
        }
    })
}

/// One sample of a pixel: its offset in the pixel and its point on the
/// lens, both in [0, 1)² (§3, §3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Where in the pixel, (0, 0) its top-left corner.
    pub offset: (f64, f64),
    /// Where on the lens's square, mapped to its disk by
    /// [`ir::concentric_disk`]; a pinhole or orthographic camera ignores it.
    pub lens: (f64, f64),
    /// Where in each area light's cells its shadow rays aim (§4.5).
    pub light: (f64, f64),
}

impl Sample {
    /// The pixel's centre through the lens's centre, toward the cells' centres.
    pub const CENTRE: Sample = Sample { offset: (0.5, 0.5), lens: (0.5, 0.5), light: (0.5, 0.5) };
}

/// A primary ray's cone (§5): its width where it starts and its spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Width at the ray's origin ([`ir::Image::cone_start`]).
    pub start: f64,
    /// Growth per unit of path length ([`ir::Image::cone_spread`]).
    pub spread: f64,
}

impl Cone {
    /// No cone: textures point sampled.
    pub const POINT: Cone = Cone { start: 0.0, spread: 0.0 };
}

/// A uniform number in [0, 1) from a SplitMix64 stream.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The colour image with each pixel the average of the rays of the
/// samples that `offsets(px, py, out)` appends for it: the loop [`render`]
/// and [`render_converged`] share, open to patterns of one's own
/// (`examples/sample_patterns.rs` traces the old regular grid with it).
/// `cone` is each sample's ray cone.
pub fn render_offsets(
    module: &ir::Module,
    options: &ReferenceOptions,
    cone: Cone,
    offsets: &(dyn Fn(u32, u32, &mut Vec<Sample>) + Sync),
) -> FloatImage {
    render_keyed(module, options, cone, offsets).0
}

/// [`render_offsets`], and each pixel's discontinuity key (§3.1) over all
/// its rays in order, kept to [`ir::KEY_BITS`].
fn render_keyed(
    module: &ir::Module,
    options: &ReferenceOptions,
    cone: Cone,
    offsets: &(dyn Fn(u32, u32, &mut Vec<Sample>) + Sync),
) -> (FloatImage, Vec<u32>) {
    let ir::Image { width, height, .. } = module.image;
    let mut pixels = vec![0.0f32; width as usize * height as usize * 4];
    let mut keys = vec![0u32; width as usize * height as usize];
    if width == 0 || height == 0 {
        return (FloatImage { width, height, pixels }, keys);
    }
    let module = &module.centred_on_eye();
    let tracer = Tracer { module, origin: module.origin, spread: cone.spread, jitter: (0.5, 0.5) };
    let progress = Progress::new(options.progress, height);
    let rows = pixels.par_chunks_mut(width as usize * 4).zip(keys.par_chunks_mut(width as usize));
    rows.enumerate().for_each(|(py, (row, row_keys))| {
        let mut points = Vec::new();
        for (px, (out, key)) in row.chunks_exact_mut(4).zip(row_keys).enumerate() {
            points.clear();
            offsets(px as u32, py as u32, &mut points);
            let mut sum = DVec3::ZERO;
            for sample in &points {
                let ray = primary_ray(&module.camera, &module.image, px as u32, py as u32, sample);
                let tracer = Tracer { jitter: sample.light, ..tracer };
                sum += tracer.trace(&ray, 0, DVec3::ONE, cone.start, key);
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

/// The primary ray of `sample` in pixel (px, py), py = 0 the top row (§3,
/// §3.2).
pub fn primary_ray(camera: &ir::Camera, image: &ir::Image, px: u32, py: u32, sample: &Sample) -> Ray {
    let view = image.view_point(px, py, sample.offset);
    let (origin, dir) = camera.ray(view, ir::concentric_disk(sample.lens));
    Ray { origin, dir }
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
