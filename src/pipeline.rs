//! The compile pipeline: scene → IR → passes → WGSL → naga → ABI, and
//! rendering what it made. Each stage is its own module; this one only
//! runs them in order and carries the options they share.

use crate::codegen::{self, CodegenOptions, Templates};
use crate::{Aov, Error, abi, adaptive, gpu, image_io, ir, lower, passes, scene, validate};

/// What to compile, beyond the scene itself. Overrides replace the scene's values.
#[derive(Debug, Clone)]
pub struct CompileOptions {
    /// Replaces `image.width`.
    pub width: Option<u32>,
    /// Replaces `image.height`.
    pub height: Option<u32>,
    /// Replaces `image.samples`.
    pub samples: Option<u32>,
    /// Replaces `image.adaptive` and `image.threshold`: Some(t) refines
    /// adaptively past threshold t, None keeps the scene's.
    pub adaptive: Option<f64>,
    /// Replaces `image.texture_filter`.
    pub texture_filter: Option<scene::TextureFilter>,
    /// Replaces `image.exposure`.
    pub exposure: Option<f64>,
    /// Replaces `image.tone_map`.
    pub tone_map: Option<scene::ToneMap>,
    /// Replaces `max_bounces`.
    pub bounces: Option<u32>,
    /// Replaces `min_weight`.
    pub min_weight: Option<f64>,
    /// The templates the shader is laid out with.
    pub templates: Templates,
    /// The scene's file name, for the shader's header and diagnostics.
    pub scene_name: String,
    /// Render this AOV instead of colour.
    pub aov: Option<Aov>,
    /// Specialisation passes; `PassOptions::none()` is `--no-specialize`.
    pub passes: passes::PassOptions,
    /// Root solving, ray offsets and the tracing frame.
    pub numerics: codegen::Numerics,
}

impl Default for CompileOptions {
    fn default() -> Self {
        Self {
            width: None,
            height: None,
            samples: None,
            adaptive: None,
            texture_filter: None,
            exposure: None,
            tone_map: None,
            bounces: None,
            min_weight: None,
            templates: Templates::builtin(),
            scene_name: "scene".into(),
            aov: None,
            passes: passes::PassOptions::default(),
            numerics: codegen::Numerics::default(),
        }
    }
}

impl CompileOptions {
    /// The scene with this compile's overrides applied.
    pub fn apply(&self, scene: &scene::Scene) -> scene::Scene {
        let mut scene = scene.clone();
        for (_, value) in self.overrides() {
            match value {
                Override::Width(v) => scene.image.width = v,
                Override::Height(v) => scene.image.height = v,
                Override::Samples(v) => scene.image.samples = Some(v),
                Override::TextureFilter(v) => scene.image.texture_filter = v,
                Override::Exposure(v) => scene.image.exposure = v,
                Override::ToneMap(v) => scene.image.tone_map = v,
                Override::Threshold(v) => {
                    scene.image.adaptive = Some(true);
                    scene.image.threshold = v;
                }
                Override::Bounces(v) => scene.max_bounces = v,
                Override::MinWeight(v) => scene.min_weight = v,
            }
        }
        scene
    }

    /// The scene values (field paths from the root) that come from an
    /// override rather than the file.
    pub fn overridden_paths(&self) -> Vec<scene::ValuePath> {
        self.overrides().into_iter().map(|(fields, _)| scene::ValuePath::fields(fields)).collect()
    }

    /// The overrides set, each with the scene path it replaces: the one list
    /// both [`CompileOptions::apply`] and error locating read.
    fn overrides(&self) -> Vec<(&'static [&'static str], Override)> {
        let mut out: Vec<(&'static [&'static str], Override)> = Vec::new();
        if let Some(v) = self.width {
            out.push((&["image", "width"], Override::Width(v)));
        }
        if let Some(v) = self.height {
            out.push((&["image", "height"], Override::Height(v)));
        }
        if let Some(v) = self.samples {
            out.push((&["image", "samples"], Override::Samples(v)));
        }
        if let Some(v) = self.adaptive {
            out.push((&["image", "threshold"], Override::Threshold(v)));
        }
        if let Some(v) = self.texture_filter {
            out.push((&["image", "texture_filter"], Override::TextureFilter(v)));
        }
        if let Some(v) = self.exposure {
            out.push((&["image", "exposure"], Override::Exposure(v)));
        }
        if let Some(v) = self.tone_map {
            out.push((&["image", "tone_map"], Override::ToneMap(v)));
        }
        if let Some(v) = self.bounces {
            out.push((&["max_bounces"], Override::Bounces(v)));
        }
        if let Some(v) = self.min_weight {
            out.push((&["min_weight"], Override::MinWeight(v)));
        }
        out
    }
}

/// A scene value a compile option replaces.
#[derive(Debug, Clone, Copy)]
enum Override {
    Width(u32),
    Height(u32),
    Samples(u32),
    Threshold(f64),
    TextureFilter(scene::TextureFilter),
    Exposure(f64),
    ToneMap(scene::ToneMap),
    Bounces(u32),
    MinWeight(f64),
}

/// A compiled scene: every stage's output.
#[derive(Debug)]
pub struct Compiled {
    /// The lowered scene, in world space (what the reference renders).
    pub ir: ir::Module,
    /// What the specialisation passes decided (in the tracing frame).
    pub spec: passes::Specialization,
    /// The generated WGSL and where each line came from.
    pub shader: codegen::Shader,
    /// The naga module the GPU runs.
    pub validated: validate::Validated,
    /// The shader's interface, read back from the module.
    pub abi: abi::Abi,
    /// Remarks about the scene that did not stop compilation.
    pub warnings: Vec<lower::Warning>,
}

/// Parses RON source and compiles it.
pub fn compile_source(source: &str, path: &str, options: &CompileOptions) -> Result<Compiled, Error> {
    let scene = scene::parse(source, path)?;
    compile(&scene, options).map_err(|e| e.locate(source, path, &options.overridden_paths()))
}

/// Compiles a scene to validated WGSL.
pub fn compile(scene: &scene::Scene, options: &CompileOptions) -> Result<Compiled, Error> {
    finish(generate(scene, options)?, options)
}

/// A compile up to its text: what [`compile`] has before naga reads it.
struct Generated {
    ir: ir::Module,
    spec: passes::Specialization,
    shader: codegen::Shader,
    warnings: Vec<lower::Warning>,
}

fn generate(scene: &scene::Scene, options: &CompileOptions) -> Result<Generated, Error> {
    let scene = options.apply(scene);
    let mut warnings = lower::warnings(&scene);
    let ir = lower::lower(&scene)?;
    if passes::sees_nothing(&ir) {
        warnings.push(lower::empty_view_warning());
    }
    // The shader traces in its own frame; the IR kept stays in world space.
    let traced = match options.numerics.frame {
        codegen::Frame::Camera => ir.centred_on_eye(),
        codegen::Frame::World => ir.clone(),
    };
    let codegen_options = CodegenOptions {
        templates: options.templates.clone(),
        scene_name: options.scene_name.clone(),
        aov: options.aov,
        numerics: options.numerics,
        ..Default::default()
    };
    let spec = passes::run(&traced, passes::PassOptions { aov: options.aov, ..options.passes }, options.numerics);
    if let Some(why) = spec.kernel.refusal().or_else(|| spec.table.as_ref().and_then(passes::Table::refusal)) {
        return Err(Error::Kernel(why));
    }
    let shader = codegen::generate(&traced, &spec, &codegen_options)?;
    Ok(Generated { ir, spec, shader, warnings })
}

/// Validates a generated shader and reads its ABI.
fn finish(generated: Generated, options: &CompileOptions) -> Result<Compiled, Error> {
    let Generated { ir, spec, shader, warnings } = generated;
    // The built-in templates' QR_TABLE and QR_VALUES rows go to their
    // buffers as codegen computed them, without naga reading them again
    // (tests/table.rs checks that the text spells the same values); a
    // user's templates are validated whole.
    let builtin = !options.templates.user && !(shader.table.is_empty() && shader.values.is_empty());
    let text = if builtin { shader.without_table_rows() } else { std::borrow::Cow::Borrowed(shader.wgsl.as_str()) };
    let validated = validate::validate(&text, "generated.wgsl")
        .map_err(|error| Error::generated(error, &shader, options.templates.user))?;
    let abi = if builtin {
        abi::read_with_rows(&validated.module, bits(&shader.table), bits(&shader.values))
    } else {
        abi::read(&validated.module)
    }
    .map_err(|error| Error::Abi { error, user: options.templates.user })?;
    Ok(Compiled { ir, spec, shader, validated, abi, warnings })
}

/// Another frame of a compiled shader's job: the scene as that frame has it
/// (another eye, say), compiled by the same options.
#[derive(Debug)]
pub enum Frame {
    /// Its code is the compiled shader's: only its rows differ, formed in
    /// f64 by the same lowering and passes, so it runs on the compiled
    /// shader's pipeline with this ABI (the compiled one's, with the
    /// frame's rows).
    Rows {
        /// The compiled shader's ABI with this frame's table and values.
        abi: abi::Abi,
        /// The frame's scene, lowered (what the reference renders).
        ir: ir::Module,
    },
    /// Its code differs (a decision of the passes changed, or a baked value
    /// did): a shader of its own.
    Compiled(Box<Compiled>),
}

impl Compiled {
    /// The shader's code: its text without the rows of QR_TABLE and
    /// QR_VALUES. Two shaders with the same code share a pipeline.
    pub fn code(&self) -> std::borrow::Cow<'_, str> {
        self.shader.without_table_rows()
    }

    /// `scene` compiled by `options` as another frame of this shader: its
    /// rows alone when its code is this shader's (the values that differ
    /// are live), else a compile of its own. `options` should be the ones
    /// this shader was compiled with.
    pub fn frame(&self, scene: &scene::Scene, options: &CompileOptions) -> Result<Frame, Error> {
        let generated = generate(scene, options)?;
        if !options.templates.user && generated.shader.without_table_rows() == self.code() {
            let abi = abi::Abi {
                table: (!generated.shader.table.is_empty()).then(|| bits(&generated.shader.table)),
                values: (!generated.shader.values.is_empty()).then(|| bits(&generated.shader.values)),
                ..self.abi.clone()
            };
            return Ok(Frame::Rows { abi, ir: generated.ir });
        }
        Ok(Frame::Compiled(Box::new(finish(generated, options)?)))
    }
}

/// Rows of vec4f as f32 bits, four a row.
fn bits(rows: &[[f32; 4]]) -> Vec<u32> {
    rows.iter().flatten().map(|x| x.to_bits()).collect()
}

/// A shader file (as `compile` wrote it, perhaps edited): validated, ABI read.
pub fn load_shader(source: &str, path: &str) -> Result<(validate::Validated, abi::Abi), Error> {
    let validated = validate::validate(source, path).map_err(Error::ShaderFile)?;
    let abi = abi::read(&validated.module).map_err(|error| Error::Abi { error, user: true })?;
    Ok((validated, abi))
}

/// Renders a compiled scene on the GPU.
pub fn render(
    gpu: &gpu::Gpu,
    compiled: &Compiled,
    settings: gpu::RenderSettings,
) -> Result<image_io::FloatImage, Error> {
    render_module(gpu, &compiled.validated.module, &compiled.abi, settings)
}

/// Renders any validated quadray shader on the GPU.
pub fn render_module(
    gpu: &gpu::Gpu,
    module: &naga::Module,
    abi: &abi::Abi,
    settings: gpu::RenderSettings,
) -> Result<image_io::FloatImage, Error> {
    render_counted(gpu, module, abi, settings).map(|r| r.image)
}

/// A picture and, for an adaptive shader, how many pixels were refined.
pub struct Rendered {
    /// The picture.
    pub image: image_io::FloatImage,
    /// Pixels traced again with the shader's samples (§3.1); None when the
    /// shader is not adaptive.
    pub refined: Option<adaptive::Refined>,
}

/// Renders any validated quadray shader on the GPU; an adaptive one
/// ([`abi::ADAPTIVE`]) in its passes, each decided from those before by
/// [`adaptive::Plan::next`].
pub fn render_counted(
    gpu: &gpu::Gpu,
    module: &naga::Module,
    abi: &abi::Abi,
    settings: gpu::RenderSettings,
) -> Result<Rendered, Error> {
    render_on(gpu, &gpu::Pipeline::new(gpu, module, abi)?, abi, settings)
}

/// [`render_counted`] on a pipeline already built for the same code (a
/// frame's [`Frame::Rows`] on its first frame's pipeline), with `abi`'s rows.
pub fn render_on(
    gpu: &gpu::Gpu,
    pipeline: &gpu::Pipeline,
    abi: &abi::Abi,
    settings: gpu::RenderSettings,
) -> Result<Rendered, Error> {
    let Some(plan) = plan(abi) else {
        let pixels = gpu::render_on(gpu, pipeline, abi, settings)?;
        refuse_cut_trees(&pixels)?;
        let image = image_io::FloatImage { width: abi.width, height: abi.height, pixels };
        return Ok(Rendered { image, refined: None });
    };
    let passes = gpu::render_adaptive_on(gpu, pipeline, abi, settings, &mut |first, traced| plan.next(first, traced))?;
    adaptive_rendered(&plan, passes)
}

/// The plan of an adaptive shader's passes (§3.1); None when `abi` is not
/// adaptive.
pub fn plan(abi: &abi::Abi) -> Option<adaptive::Plan<'_>> {
    let threshold = f64::from(abi.adaptive?);
    Some(adaptive::Plan {
        width: abi.width,
        height: abi.height,
        samples: abi.samples,
        threshold,
        display: &abi.display,
    })
}

/// The picture an adaptive shader's `passes` make under `plan`, and how
/// many pixels they refined: for the compiled and the generic shader
/// alike. An error if some pass was cut.
pub fn adaptive_rendered(plan: &adaptive::Plan<'_>, passes: adaptive::Passes) -> Result<Rendered, Error> {
    let refined = plan.refined(&passes);
    let pixels = plan.picture(passes);
    refuse_cut_trees(&pixels)?;
    let image = image_io::FloatImage { width: plan.width, height: plan.height, pixels };
    Ok(Rendered { image, refined: Some(refined) })
}

/// Times any validated quadray shader ([`gpu::time_render`], or for an
/// adaptive one [`gpu::time_render_adaptive`]): the timing and the last
/// frame's picture. An error if it was cut.
pub fn time_rendered(
    gpu: &gpu::Gpu,
    module: &naga::Module,
    abi: &abi::Abi,
    settings: gpu::RenderSettings,
    (warmup, runs): (usize, usize),
) -> Result<(gpu::Timing, Rendered), Error> {
    let Some(plan) = plan(abi) else {
        let timed = gpu::time_render(gpu, module, abi, settings, warmup, runs)?;
        refuse_cut_trees(&timed.pixels)?;
        let image = image_io::FloatImage { width: abi.width, height: abi.height, pixels: timed.pixels };
        return Ok((timed.timing, Rendered { image, refined: None }));
    };
    let mut next = |first: &[f32], traced: &[adaptive::Traced]| plan.next(first, traced);
    let (timing, passes) = gpu::time_render_adaptive(gpu, module, abi, settings, (warmup, runs), &mut next)?;
    Ok((timing, adaptive_rendered(&plan, passes)?))
}

/// An error when some pixel says its rays were cut (alpha 0: a ray tree
/// past the looped kernel's budget, or walks of the table past theirs):
/// its value would be wrong.
pub fn refuse_cut_trees(pixels: &[f32]) -> Result<(), Error> {
    let cut = pixels.chunks_exact(4).filter(|p| p[3] == 0.0).count();
    if cut > 0 {
        return Err(Error::RaysCut { pixels: cut });
    }
    Ok(())
}
