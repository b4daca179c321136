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
    Footprint, LightAt, Marks, ORIGIN_OFFSET, Shadow, Tracer, fresnel, light_at, offset_origin, outside_ior,
    outside_medium, square_box, surface_color, through,
};

use crate::adaptive::{Batch, Passes, Plan, Refined, Traced};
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
///     image: (samples: 1, width: 8, height: 8),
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
/// passes [`crate::adaptive::Plan`] picks, as on the GPU.
pub fn render_counted(module: &ir::Module, options: &ReferenceOptions) -> (FloatImage, Option<Refined>) {
    let (image, camera) = (&module.image, &module.camera);
    let samples = image.samples.max(1);
    let cone = Cone { start: image.cone_start(camera, samples), spread: image.cone_spread(camera, samples) };
    let sample = |px, py, i| Sample {
        offset: image.sample_offset(px, py, i),
        lens: image.lens_offset(px, py, i),
        light: image.light_jitter(px, py, i),
    };
    let Some(plan) = Plan::of(image) else {
        let pattern = |px, py, out: &mut Vec<Sample>| out.extend((0..samples).map(|i| sample(px, py, i)));
        return (render_offsets(module, options, cone, &pattern), None);
    };
    let FirstPass { colours: first, tested } = first_pass(module, options);
    let mut traced = Vec::new();
    while let Some(batch) = plan.next(tested.as_deref().unwrap_or(&first), &traced) {
        let values = trace_batch(module, cone, &sample, &batch);
        traced.push(Traced { batch, values });
    }
    let passes = Passes { first, traced };
    let refined = plan.refined(&passes);
    (FloatImage { width: image.width, height: image.height, pixels: plan.picture(passes) }, Some(refined))
}

/// The first pass of an adaptive picture (§3.1), as an adaptive shader's
/// writes it: linear RGBA, alpha 1 + each pixel's key.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstPass {
    /// Each pixel's centre.
    pub colours: Vec<f32>,
    /// Its flat picture (the primary hit's filtered texture at its mean),
    /// which the colour test reads where the scene has one
    /// ([`ir::Module::tests_flat_colour`]).
    pub tested: Option<Vec<f32>>,
}

/// The first pass of an adaptive picture: each pixel's centre with its
/// key, and where the scene filters its textures, its flat picture.
pub fn first_pass(module: &ir::Module, options: &ReferenceOptions) -> FirstPass {
    let (image, camera) = (&module.image, &module.camera);
    let one = Cone { start: image.cone_start(camera, 1), spread: image.cone_spread(camera, 1) };
    let centre = |_, _, out: &mut Vec<Sample>| out.push(Sample::CENTRE);
    let (first, marks) = render_keyed(module, options, one, &centre);
    let mut colours = first.pixels;
    for (pixel, marks) in colours.chunks_exact_mut(4).zip(&marks) {
        pixel[3] = 1.0 + marks.key as f32;
    }
    let flat = |(pixel, marks): (&[f32], &Marks)| {
        let added = marks.flat.to_array();
        [0, 1, 2].map(|c| (f64::from(pixel[c]) + added[c]) as f32).into_iter().chain([pixel[3]])
    };
    let tested = module.tests_flat_colour().then(|| colours.chunks_exact(4).zip(&marks).flat_map(flat).collect());
    FirstPass { colours, tested }
}

/// The samples of a batch (§3.1), as an adaptive shader's later pass
/// writes them: linear RGBA, alpha 1 + each sample's key.
fn trace_batch(
    module: &ir::Module,
    cone: Cone,
    sample: &(dyn Fn(u32, u32, u32) -> Sample + Sync),
    batch: &Batch,
) -> Vec<f32> {
    let width = module.image.width;
    let module = &module.centred_on_eye();
    let tracer = Tracer { module, origin: module.origin, spread: cone.spread, jitter: (0.5, 0.5) };
    let pixels: Vec<Vec<f32>> = batch
        .pixels
        .par_iter()
        .map(|&index| {
            let (px, py) = (index % width, index / width);
            let samples = batch.first..batch.first + batch.count;
            samples
                .flat_map(|i| {
                    let sample = sample(px, py, i);
                    let ray = primary_ray(&module.camera, &module.image, px, py, &sample);
                    let mut marks = Marks::default();
                    let c =
                        Tracer { jitter: sample.light, ..tracer }.trace(&ray, 0, DVec3::ONE, cone.start, &mut marks);
                    let key = marks.key & ((1 << ir::KEY_BITS) - 1);
                    [c.x as f32, c.y as f32, c.z as f32, 1.0 + key as f32]
                })
                .collect()
        })
        .collect();
    pixels.concat()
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
    render_offsets(module, options, Cone::POINT, &|px, py, out| converged_pattern(module, strata, 0, px, py, out))
}

/// [`render_converged`] to an error it estimates: `strata` × `strata`
/// (even) everywhere, then each pixel whose estimated error passes `bound`
/// 8-bit levels of its displayed colour on some channel again with `fine`
/// × `fine` strata of a stream of their own, which replace it. A pixel's
/// estimate is the standard error of the mean of its four interleaved
/// (strata/2)² jittered sub-patterns (the strata of one parity each way),
/// an overestimate for the stratified whole. Returns the picture and how
/// many pixels took the fine strata.
pub fn render_converged_refined(
    module: &ir::Module,
    strata: u32,
    fine: u32,
    bound: f64,
    options: &ReferenceOptions,
) -> (FloatImage, usize) {
    let k = (strata.max(2) / 2) * 2;
    let quarter = |group: u32| {
        let pattern = move |px, py, out: &mut Vec<Sample>| {
            let start = out.len();
            converged_pattern(module, k, 0, px, py, out);
            let mut s = 0;
            out.retain(|_| {
                let keep = s < start || ((s - start) as u32 % k % 2 + (s - start) as u32 / k % 2 * 2) == group;
                s += 1;
                keep
            });
        };
        render_offsets(module, options, Cone::POINT, &pattern)
    };
    let groups: Vec<FloatImage> = (0..4).map(quarter).collect();
    let display = &module.image.display;
    let level = |v: f32| crate::image_io::srgb_level(f64::from(display.map(v).clamp(0.0, 1.0)));
    let count = (module.image.width * module.image.height) as usize;
    let mut pixels = vec![0.0f32; count * 4];
    let mut refine = vec![false; count];
    for i in 0..count {
        let mut worst: f64 = 0.0;
        for c in 0..3 {
            let means: Vec<f64> = groups.iter().map(|g| f64::from(g.pixels[i * 4 + c])).collect();
            let mean = means.iter().sum::<f64>() / 4.0;
            let spread = (means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 3.0).sqrt() / 2.0;
            worst = worst
                .max(level((mean + spread) as f32) - level(mean as f32))
                .max(level(mean as f32) - level((mean - spread) as f32));
            pixels[i * 4 + c] = mean as f32;
        }
        pixels[i * 4 + 3] = 1.0;
        refine[i] = worst > bound;
    }
    let width = module.image.width as usize;
    let again = |px: u32, py: u32, out: &mut Vec<Sample>| {
        if refine[py as usize * width + px as usize] {
            converged_pattern(module, fine, 1, px, py, out);
        }
    };
    let finer = render_offsets(module, options, Cone::POINT, &again);
    for i in (0..count).filter(|&i| refine[i]) {
        pixels[i * 4..i * 4 + 3].copy_from_slice(&finer.pixels[i * 4..i * 4 + 3]);
    }
    let refined = refine.iter().filter(|&&r| r).count();
    (FloatImage { width: module.image.width, height: module.image.height, pixels }, refined)
}

/// The samples of [`render_converged`]'s pattern at pixel (px, py) with
/// `strata` × `strata` strata, from the SplitMix64 stream `stream` of the
/// pixel.
fn converged_pattern(module: &ir::Module, strata: u32, stream: u64, px: u32, py: u32, out: &mut Vec<Sample>) {
    let k = strata.max(1);
    let lens = module.camera.lens.is_some();
    let cells = module.lights.iter().any(|l| matches!(l, ir::Light::Cell { .. }));
    {
        // Pixel coordinates fill bits 0–13 and 32–45; the stream starts apart above them.
        let mut state = (u64::from(py) << 32 | u64::from(px)) ^ 0x5EED ^ (stream << 56);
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
    }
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

/// [`render_offsets`], and each pixel's marks (§3.1): its discontinuity
/// key over all its rays in order, kept to [`ir::KEY_BITS`], and what its
/// flat picture adds to it, averaged over its rays.
fn render_keyed(
    module: &ir::Module,
    options: &ReferenceOptions,
    cone: Cone,
    offsets: &(dyn Fn(u32, u32, &mut Vec<Sample>) + Sync),
) -> (FloatImage, Vec<Marks>) {
    let ir::Image { width, height, .. } = module.image;
    let mut pixels = vec![0.0f32; width as usize * height as usize * 4];
    let mut keys = vec![Marks::default(); width as usize * height as usize];
    if width == 0 || height == 0 {
        return (FloatImage { width, height, pixels }, keys);
    }
    let module = &module.centred_on_eye();
    let tracer = Tracer { module, origin: module.origin, spread: cone.spread, jitter: (0.5, 0.5) };
    let progress = Progress::new(options.progress, height);
    let rows = pixels.par_chunks_mut(width as usize * 4).zip(keys.par_chunks_mut(width as usize));
    rows.enumerate().for_each(|(py, (row, row_keys))| {
        let mut points = Vec::new();
        for (px, (out, marks)) in row.chunks_exact_mut(4).zip(row_keys).enumerate() {
            points.clear();
            offsets(px as u32, py as u32, &mut points);
            let mut sum = DVec3::ZERO;
            for sample in &points {
                let ray = primary_ray(&module.camera, &module.image, px as u32, py as u32, sample);
                let tracer = Tracer { jitter: sample.light, ..tracer };
                sum += tracer.trace(&ray, 0, DVec3::ONE, cone.start, marks);
            }
            marks.key &= (1 << ir::KEY_BITS) - 1;
            marks.flat /= points.len().max(1) as f64;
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
