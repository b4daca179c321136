//! Run time against error: a sweep of the settings that trade one for the
//! other, each timed on the GPU and compared with a converged f64 reference.
//!
//! One factor varies at a time from the scene's own settings (every variant
//! is a new pipeline, seconds each on lavapipe), so a sweep is a list of
//! [`Setting`]s, each run by [`measure`].

mod mixed;
mod partial;
mod reference_cache;

pub use mixed::{MIXED_KINDS, mixed_scene, mixed_scene_at};
pub use partial::PartialCsv;
pub use reference_cache::{
    ConvergedReference, REFERENCE_BOUNCES, REFERENCE_BOUND, REFERENCE_FINE, REFERENCE_STRATA, converged_reference,
};

use crate::abi::Aov;
use crate::codegen::{Frame, Numerics, Offset, Roots};
use crate::gpu::{Gpu, RenderSettings};
use crate::passes::{KernelChoice, PassOptions, TableChoice};
use crate::{CompileOptions, Error};
use std::collections::HashMap;
use std::time::Instant;

/// Which renderer a setting runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Renderer {
    /// The specialised shader.
    Compiled,
    /// The compiled shader with the passes off (`--no-specialize`).
    Unspecialized,
    /// The scene-independent shader reading storage buffers (`--generic`).
    Generic,
}

/// One point of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The factor varied and its value, e.g. `samples=4`.
    pub label: String,
    /// Which renderer runs it.
    pub renderer: Renderer,
    /// Replaces the scene's max_bounces.
    pub bounces: Option<u32>,
    /// Replaces the scene's samples.
    pub samples: Option<u32>,
    /// Refines adaptively past this threshold (§3.1).
    pub adaptive: Option<f64>,
    /// Point-sampled textures instead of the scene's filter (§5.1).
    pub point_textures: bool,
    /// Root solving, offsets and frame.
    pub numerics: Numerics,
    /// The kernel form (the cost model's choice in the base setting).
    pub kernel: KernelChoice,
    /// Replaces the scene's min_weight.
    pub min_weight: Option<f64>,
    /// Which repeated shapes share a routine and the table.
    pub table: TableChoice,
}

impl Setting {
    fn base(label: &str) -> Self {
        Self {
            label: label.into(),
            renderer: Renderer::Compiled,
            bounces: None,
            samples: None,
            adaptive: None,
            point_textures: false,
            numerics: Numerics::default(),
            kernel: KernelChoice::Auto,
            min_weight: None,
            table: TableChoice::Auto,
        }
    }
}

/// The min_weight values the full sweep measures beside the default.
pub const MIN_WEIGHTS: [f64; 4] = [0.0, 1e-4, 1e-2, 5e-2];

/// The settings measured for a scene: one factor at a time from the base.
/// `quick` keeps one value of each factor and only the all-naive numerics,
/// since each setting is a pipeline to build (seconds on lavapipe).
pub fn sweep(quick: bool) -> Vec<Setting> {
    let mut out = vec![Setting::base("base")];
    let bounces: &[u32] = if quick { &[2] } else { &[0, 1, 2, 3, 4, 5, 6, 7, 8] };
    for &b in bounces {
        out.push(Setting { bounces: Some(b), ..Setting::base(&format!("max_bounces={b}")) });
    }
    let samples: &[u32] = if quick { &[4] } else { &[4, 16, 64] };
    for &s in samples {
        out.push(Setting { samples: Some(s), ..Setting::base(&format!("samples={s}")) });
    }
    // The sampler: adaptive 16 samples at a colour threshold and on keys
    // alone, and the textures point sampled (docs/semantics.md §3.1, §5.1).
    let adaptive: &[(f64, u32)] = if quick { &[(0.1, 16)] } else { &[(0.05, 16), (0.1, 16), (1.0, 16), (0.1, 64)] };
    for &(t, s) in adaptive {
        let label = format!("adaptive={s} threshold={t}");
        out.push(Setting { samples: Some(s), adaptive: Some(t), ..Setting::base(&label) });
    }
    out.push(Setting { point_textures: true, ..Setting::base("texture_filter=Point") });
    if !quick {
        out.push(Setting {
            point_textures: true,
            samples: Some(16),
            ..Setting::base("texture_filter=Point samples=16")
        });
    }
    for (label, kernel) in [("kernel=unrolled", KernelChoice::Unrolled), ("kernel=looped", KernelChoice::Looped)] {
        out.push(Setting { kernel, ..Setting::base(label) });
    }
    if !quick {
        for table in [TableChoice::Always, TableChoice::Never] {
            out.push(Setting { table, ..Setting::base(&format!("table={}", table.name())) });
        }
        for w in MIN_WEIGHTS {
            out.push(Setting { min_weight: Some(w), ..Setting::base(&format!("min_weight={w}")) });
        }
    }
    out.push(Setting { renderer: Renderer::Unspecialized, ..Setting::base("--no-specialize") });
    out.push(Setting { renderer: Renderer::Generic, ..Setting::base("--generic") });
    let variants = [
        ("naive roots", Numerics { roots: Roots::Naive, ..Default::default() }),
        ("fixed offset", Numerics { offset: Offset::Fixed, ..Default::default() }),
        ("world frame", Numerics { frame: Frame::World, ..Default::default() }),
        ("+ Newton step", Numerics { newton: true, ..Default::default() }),
        ("all naive", Numerics::naive()),
    ];
    for (label, numerics) in variants {
        if quick && label != "all naive" {
            continue;
        }
        out.push(Setting { numerics, ..Setting::base(label) });
    }
    out
}

/// Sizes and repetitions of a bench run.
#[derive(Debug, Clone, Copy)]
pub struct BenchOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Measured frames per setting (after the warm-up frames).
    pub runs: usize,
    /// Frames rendered before measuring.
    pub warmup: usize,
}

/// One measured setting: a row of the table and the CSV.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    /// The scene file's name.
    pub scene: String,
    /// The setting's label.
    pub setting: String,
    /// Which renderer ran.
    pub renderer: Renderer,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel used.
    pub samples: u32,
    /// max_bounces used.
    pub max_bounces: u32,
    /// The kernel form the shader has: `unrolled` or `looped` (the cost
    /// model's choice under `--kernel auto`), or `generic`.
    pub kernel: String,
    /// The table decision: `none`, or how many objects the table holds.
    pub table: String,
    /// Whether the pipeline was built cold (`cold`: a shader this run had
    /// not built, in the bench's empty shader cache) or `warm` (the same
    /// shader as an earlier row, from the cache).
    pub pipeline: &'static str,
    /// Median GPU seconds per frame and the (min, max) spread.
    pub gpu_median_s: f64,
    /// Fastest measured frame, seconds.
    pub gpu_min_s: f64,
    /// Slowest measured frame, seconds.
    pub gpu_max_s: f64,
    /// How the frames were timed.
    pub time_source: crate::gpu::TimeSource,
    /// Scene → WGSL (parse, lower, passes, codegen), seconds.
    pub codegen_s: f64,
    /// naga parse and validation, seconds.
    pub validate_s: f64,
    /// Pipeline creation plus a 1×1 dispatch, seconds.
    pub pipeline_s: f64,
    /// Against the converged reference, on 8-bit sRGB.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, dB.
    pub psnr: f64,
    /// Mean FLIP against the converged reference (perceptual, 0..1).
    pub flip: f64,
    /// Share of pixels whose primary hit differs from the reference's;
    /// None where the renderer has no id AOV (the generic shader).
    pub id_mismatch: Option<f64>,
    /// NaN or infinite channel values in the float output.
    pub non_finite: usize,
}

/// A scene's primary-hit ids already rendered, by the id shader's WGSL:
/// settings whose id shader is the same text (every max_bounces from 1 up,
/// as the id AOV traces only the pixel centre's primary ray) reuse them
/// instead of building another pipeline. One per scene and image size.
#[derive(Default)]
pub struct IdCache(HashMap<String, Vec<f32>>);

/// The shaders this run has built a pipeline for (a hash of each WGSL), so
/// that a row whose shader repeats an earlier one's is marked warm.
#[derive(Default)]
pub struct Built(std::collections::HashSet<u64>);

impl Built {
    /// `cold` the first time a shader is seen, `warm` after.
    fn first(&mut self, wgsl: &str) -> &'static str {
        use std::hash::{Hash, Hasher};
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        wgsl.hash(&mut hasher);
        if self.0.insert(hasher.finish()) { "cold" } else { "warm" }
    }
}

/// Measures one setting of one scene.
pub fn measure(
    gpu: &Gpu,
    scene_name: &str,
    source: &str,
    setting: &Setting,
    options: BenchOptions,
    reference: &ConvergedReference,
    ids: &mut IdCache,
    built: &mut Built,
) -> Result<Row, Error> {
    let compile_options = CompileOptions {
        width: Some(options.width),
        height: Some(options.height),
        samples: setting.samples,
        adaptive: setting.adaptive,
        texture_filter: setting.point_textures.then_some(crate::scene::TextureFilter::Point),
        bounces: setting.bounces,
        min_weight: setting.min_weight,
        scene_name: scene_name.to_string(),
        passes: PassOptions {
            kernel: setting.kernel,
            table: if setting.renderer == Renderer::Unspecialized { TableChoice::Never } else { setting.table },
            ..if setting.renderer == Renderer::Unspecialized { PassOptions::none() } else { PassOptions::default() }
        },
        numerics: setting.numerics,
        ..Default::default()
    };
    let started = Instant::now();
    let compiled = crate::compile_source(source, scene_name, &compile_options)?;
    let compile_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let _ = crate::validate::validate(&compiled.shader.wgsl, scene_name);
    let validate_s = started.elapsed().as_secs_f64();
    let settings = RenderSettings::default();
    let (kernel, pipeline) = match setting.renderer {
        // Each variant of the generic shader is one static module.
        Renderer::Generic => {
            let variant = crate::generic::generic_module(&compiled.ir).map_or(0, |m| m as *const _ as usize);
            ("generic".to_string(), built.first(&format!("generic {variant}")))
        }
        _ => (compiled.spec.kernel.form.name().to_string(), built.first(&compiled.shader.wgsl)),
    };
    let table = match (&compiled.spec.table, setting.renderer) {
        (Some(t), Renderer::Compiled) => {
            format!("{} of {} objects", t.group.iter().flatten().count(), compiled.ir.objects.len())
        }
        _ => "none".to_string(),
    };
    let (timing, pixels) = match setting.renderer {
        Renderer::Generic => {
            let timed = time_generic(gpu, &compiled.ir, settings, options)?;
            (timed.timing, timed.pixels)
        }
        _ => {
            let (module, abi) = (&compiled.validated.module, &compiled.abi);
            let (timing, rendered) = crate::time_rendered(gpu, module, abi, settings, (options.warmup, options.runs))?;
            (timing, rendered.image.pixels)
        }
    };
    let image = crate::image_io::FloatImage { width: options.width, height: options.height, pixels };
    let display = compiled.ir.image.display;
    let (ours, theirs) = (image.shown(&display), reference.image.shown(&display));
    let comparison =
        crate::metrics::compare_rgba8(&ours, &theirs).map_err(|e| Error::Gpu(crate::gpu::GpuError::Pipeline(e)))?;
    let flip = crate::metrics::mean_flip(&theirs, &ours).map_err(|e| Error::Gpu(crate::gpu::GpuError::Pipeline(e)))?;
    // The primary hits of this setting's passes and numerics, through the
    // GPU's id AOV; the generic shader has none, so its mismatch is not measured.
    let id_mismatch = match setting.renderer {
        Renderer::Generic => None,
        _ => {
            let shader =
                crate::compile_source(source, scene_name, &CompileOptions { aov: Some(Aov::Id), ..compile_options })?;
            let wgsl = &shader.shader.wgsl;
            if !ids.0.contains_key(wgsl) {
                let image = crate::render(gpu, &shader, settings)?;
                ids.0.insert(wgsl.clone(), image.pixels.chunks_exact(4).map(|p| p[0]).collect());
            }
            Some(crate::metrics::id_mismatch(&ids.0[wgsl], &reference.ids))
        }
    };
    let (min, max) = timing.spread();
    Ok(Row {
        scene: scene_name.to_string(),
        setting: setting.label.clone(),
        renderer: setting.renderer,
        width: options.width,
        height: options.height,
        samples: compiled.ir.image.samples,
        max_bounces: compiled.ir.max_bounces,
        kernel,
        table,
        pipeline,
        gpu_median_s: timing.median(),
        gpu_min_s: min,
        gpu_max_s: max,
        time_source: timing.source,
        codegen_s: (compile_s - validate_s).max(0.0),
        validate_s,
        pipeline_s: timing.pipeline_seconds,
        rmse: comparison.rmse,
        psnr: comparison.psnr,
        flip,
        id_mismatch,
        non_finite: image.non_finite(),
    })
}

/// Times the generic shader on the scene, pipeline creation (with a 1×1
/// dispatch) included in `pipeline_seconds` as for compiled shaders.
pub fn time_generic(
    gpu: &Gpu,
    ir: &crate::ir::Module,
    settings: RenderSettings,
    options: BenchOptions,
) -> Result<crate::gpu::TimedRender, Error> {
    let started = Instant::now();
    let module = crate::generic::generic_module(ir).map_err(|e| {
        Error::Gpu(crate::gpu::GpuError::Pipeline(format!("the generic shader is invalid: {}", e.message)))
    })?;
    let pipeline = crate::gpu::GenericPipeline::new(gpu, module)?;
    let packed = crate::generic::pack(ir);
    let one_pixel = crate::gpu::GenericScene { width: 1, height: 1, ..packed.scene() };
    pipeline.render(gpu, &one_pixel, settings)?;
    let pipeline_seconds = started.elapsed().as_secs_f64();
    Ok(pipeline.time(gpu, &packed.scene(), settings, options.warmup, options.runs, pipeline_seconds)?)
}

/// The CSV header, in [`Row`] field order, each column's unit in its name:
/// seconds, RMSE in 8-bit levels (1/255, as bench.md), PSNR in dB, the id
/// mismatch as a fraction of pixels.
pub const CSV_HEADER: &str = "scene,setting,renderer,width,height,samples,max_bounces,kernel,table,pipeline,gpu_median_s,gpu_min_s,gpu_max_s,time_source,codegen_s,validate_s,pipeline_s,rmse_8bit_levels,psnr_db,flip_mean,id_mismatch_fraction,non_finite_values";

impl Row {
    /// The row as a CSV line (no newline).
    pub fn csv(&self) -> String {
        let renderer = match self.renderer {
            Renderer::Compiled => "compiled",
            Renderer::Unspecialized => "unspecialized",
            Renderer::Generic => "generic",
        };
        let source = match self.time_source {
            crate::gpu::TimeSource::Timestamps => "timestamps",
            crate::gpu::TimeSource::SubmitToCompletion => "submit_to_completion",
        };
        format!(
            "{},{},{renderer},{},{},{},{},{},{},{},{:.6e},{:.6e},{:.6e},{source},{:.6e},{:.6e},{:.6e},{:.6e},{:.3},{:.6e},{},{}",
            csv_field(&self.scene),
            csv_field(&self.setting),
            self.width,
            self.height,
            self.samples,
            self.max_bounces,
            self.kernel,
            csv_field(&self.table),
            self.pipeline,
            self.gpu_median_s,
            self.gpu_min_s,
            self.gpu_max_s,
            self.codegen_s,
            self.validate_s,
            self.pipeline_s,
            self.rmse * 255.0,
            self.psnr,
            self.flip,
            // Empty where not measured.
            self.id_mismatch.map_or(String::new(), |m| format!("{m:.6e}")),
            self.non_finite
        )
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}
