use super::{Failure, SceneOverrides, check_output, compile_scene, read_input};
use quadray::Aov;
use quadray::gpu::{AdapterChoice, Gpu, RenderSettings};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// A scene (.ron), or a shader `compile` wrote (.wgsl), perhaps edited.
    pub input: PathBuf,
    /// The image to write, its kind by its extension: .png (colour as 8-bit
    /// sRGB, ids as 16-bit grey, shadow as 8-bit grey) or .exr (32-bit float:
    /// colour as linear unclamped radiance, AOVs as values; depth and normal
    /// only as .exr).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub overrides: SceneOverrides,
    /// gpu: a GPU adapter (lavapipe included), failing without one; cpu: the
    /// f64 reference renderer; auto: the GPU, else the CPU with a notice.
    #[arg(long, value_enum, default_value_t = Device::Auto)]
    pub device: Device,
    /// Write this quantity of the primary ray instead of the colour image.
    #[arg(long, value_enum)]
    pub aov: Option<AovArg>,
    /// Use the adapter whose name contains this (see also WGPU_ADAPTER_NAME, WGPU_BACKEND).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Side of the square tiles dispatched one at a time (default: 256 on a
    /// GPU, the whole picture on a CPU device, which has no watchdog).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub tile: Option<u32>,
    /// Render with the generic, scene-independent shader that reads the
    /// scene from uniform buffers, or storage buffers for scenes too large
    /// for them (the baseline the compiled shader beats). Not with --device cpu.
    #[arg(long, conflicts_with = "aov")]
    pub generic: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Device {
    Auto,
    Gpu,
    Cpu,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum AovArg {
    Id,
    Depth,
    Normal,
    Shadow,
}

impl From<AovArg> for Aov {
    fn from(a: AovArg) -> Self {
        match a {
            AovArg::Id => Aov::Id,
            AovArg::Depth => Aov::Depth,
            AovArg::Normal => Aov::Normal,
            AovArg::Shadow => Aov::Shadow,
        }
    }
}

/// What a render produced, before it is written.
enum Rendered {
    /// The linear picture and how it is shown in 8 bits.
    Color(quadray::image_io::FloatImage, quadray::ir::Display),
    Aov {
        aov: Aov,
        width: u32,
        height: u32,
        values: Vec<f32>,
        channels: usize,
    },
}

pub fn run(args: RenderArgs) -> Result<(), Failure> {
    if args.generic && args.device == Device::Cpu {
        return Err(Failure::bad_input(
            "--generic is a GPU shader and --device cpu the f64 reference renderer: give one of them",
        ));
    }
    if args.aov.is_some() && args.overrides.samples.is_some() {
        return Err(Failure::bad_input(
            "--samples does not apply to --aov: an AOV traces one primary ray through each pixel centre",
        ));
    }
    check_output(&args.output, &[&args.input], args.overrides.templates.as_deref())?;
    let aov = args.aov.map(Aov::from);
    let is_shader = super::is_shader(&args.input);
    if !is_shader {
        // A shader's AOV is in its ABI: checked once that is read.
        quadray::image_io::format_for(&args.output, aov).map_err(Failure::bad_input)?;
    }
    let started = Instant::now();
    let (rendered, summary) = if is_shader {
        render_shader_file(&args)?
    } else {
        let compiled = compile_scene(&args.input, &args.overrides, aov)?;
        let compiled_in = started.elapsed();
        let fallback = generic_fallback(&args, &compiled, aov);
        match open_gpu(&args)? {
            Some(gpu) if args.generic || fallback => {
                if fallback {
                    let first = &compiled.spec.kernel.first_picture;
                    eprintln!(
                        "quadray: rendering with the generic shader, predicted faster to the first picture: {:.2} s \
                         with its pipeline cached, {:.2} s cold, against {:.2} s and a frame for this scene's shader, \
                         its pipeline cold (`--kernel looped` keeps the compiled shader; `quadray inspect` explains)",
                        first.generic_s,
                        first.generic_s + quadray::passes::cost::GENERIC_PIPELINE_S,
                        first.compiled_s
                    );
                }
                let rendered =
                    quadray::generic::render_generic_counted(&gpu, &compiled.ir, RenderSettings { tile: args.tile })?;
                let image = rendered.image;
                let summary = report(
                    &args.output,
                    &compiled.abi,
                    rendered.refined,
                    &format!("{} (generic shader)", gpu.describe()),
                    compiled_in,
                    started.elapsed() - compiled_in,
                );
                (gpu_output(image, None, &compiled.abi), summary)
            }
            Some(gpu) => {
                let (module, abi) = (&compiled.validated.module, &compiled.abi);
                let rendered = quadray::render_counted(&gpu, module, abi, RenderSettings { tile: args.tile })?;
                let device = gpu.describe();
                let summary =
                    report(&args.output, abi, rendered.refined, &device, compiled_in, started.elapsed() - compiled_in);
                (gpu_output(rendered.image, aov, abi), summary)
            }
            None => render_on_cpu(&args, &compiled, aov),
        }
    };
    // The summary says the picture is there: only once it is.
    write(&args.output, rendered)?;
    eprintln!("{summary}");
    Ok(())
}

/// Whether the cost model's choice of the generic shader holds: only where
/// no flag asked for something of the compiled shader's own (its numerics,
/// templates, passes, table, or an AOV).
fn generic_fallback(args: &RenderArgs, compiled: &quadray::Compiled, aov: Option<Aov>) -> bool {
    let o = &args.overrides;
    let own = o.templates.is_some()
        || o.no_specialize
        || o.naive_roots
        || o.fixed_offset
        || o.world_frame
        || o.newton
        || o.table != super::TableArg::Auto;
    compiled.spec.kernel.first_picture.generic && !own && aov.is_none() && args.device != Device::Cpu
}

/// The GPU, or None when the CPU reference should render instead.
fn open_gpu(args: &RenderArgs) -> Result<Option<Gpu>, Failure> {
    if args.device == Device::Cpu {
        return Ok(None);
    }
    match Gpu::new(&AdapterChoice { name: args.adapter.clone() }) {
        Ok(gpu) => Ok(Some(gpu)),
        Err(e) if args.device == Device::Auto => {
            eprintln!("note: {e}; rendering with the CPU reference renderer instead");
            Ok(None)
        }
        Err(e) => Err(Failure::runtime(e)),
    }
}

fn render_shader_file(args: &RenderArgs) -> Result<(Rendered, String), Failure> {
    if !args.overrides.is_empty() || args.overrides.templates.is_some() || args.aov.is_some() || args.generic {
        return Err(Failure::bad_input(
            "--width, --height, --samples, --bounces, --templates, --aov and --generic apply to scenes; a shader \
             carries its own settings (edit its QR_* constants instead)",
        ));
    }
    if args.device == Device::Cpu {
        return Err(Failure::bad_input("a shader file renders on a GPU adapter only; --device cpu needs a scene"));
    }
    let started = Instant::now();
    let source = read_input(&args.input)?;
    let (validated, abi) = quadray::load_shader(&source, &args.input.display().to_string())?;
    quadray::image_io::format_for(&args.output, abi.aov).map_err(Failure::bad_input)?;
    let gpu = Gpu::new(&AdapterChoice { name: args.adapter.clone() }).map_err(Failure::runtime)?;
    let compiled_in = started.elapsed();
    let rendered = quadray::render_counted(&gpu, &validated.module, &abi, RenderSettings { tile: args.tile })?;
    let summary =
        report(&args.output, &abi, rendered.refined, &gpu.describe(), compiled_in, started.elapsed() - compiled_in);
    Ok((gpu_output(rendered.image, abi.aov, &abi), summary))
}

/// The f64 reference renders the lowered IR, the same whatever shader was compiled.
fn render_on_cpu(args: &RenderArgs, compiled: &quadray::Compiled, aov: Option<Aov>) -> (Rendered, String) {
    let started = Instant::now();
    let ir = &compiled.ir;
    let mut refined = None;
    let rendered = match aov {
        None => {
            let options = quadray::reference::ReferenceOptions { progress: true, ..Default::default() };
            let (image, count) = quadray::reference::render_counted(ir, &options);
            refined = count;
            Rendered::Color(image, ir.image.display)
        }
        Some(aov) => {
            let image = quadray::reference::render_aov(ir, aov);
            let channels = image.channels as usize;
            Rendered::Aov { aov, width: image.width, height: image.height, values: image.data, channels }
        }
    };
    let summary = format!(
        "{}: {}×{}, {} on the CPU reference renderer ({:.2?})",
        args.output.display(),
        ir.image.width,
        ir.image.height,
        rays(aov, ir.image.samples, refined, ir.image.width * ir.image.height),
        started.elapsed()
    );
    (rendered, summary)
}

fn gpu_output(image: quadray::image_io::FloatImage, aov: Option<Aov>, abi: &quadray::abi::Abi) -> Rendered {
    match aov {
        None => Rendered::Color(image, abi.display),
        Some(aov) => {
            let channels = if aov == Aov::Normal { 3 } else { 1 };
            let values = image.pixels.chunks_exact(4).flat_map(|p| p[..channels].to_vec()).collect();
            Rendered::Aov { aov, width: image.width, height: image.height, values, channels }
        }
    }
}

fn report(
    output: &Path,
    abi: &quadray::abi::Abi,
    refined: Option<quadray::adaptive::Refined>,
    device: &str,
    compile: std::time::Duration,
    render: std::time::Duration,
) -> String {
    format!(
        "{}: {}×{}, {} on {device} (compile {compile:.2?}, render {render:.2?})",
        output.display(),
        abi.width,
        abi.height,
        rays(abi.aov, abi.samples, refined, abi.width * abi.height),
    )
}

/// What one pixel traced, for the summary line: an AOV traces one primary
/// ray; an adaptive render says how many of its `pixels` it refined, and
/// how many of those took all the samples (§3.1).
fn rays(aov: Option<Aov>, samples: u32, refined: Option<quadray::adaptive::Refined>, pixels: u32) -> String {
    let share = |n: usize| format!("{n} ({:.1}%)", 100.0 * n as f64 / f64::from(pixels.max(1)));
    match (aov, refined) {
        (Some(_), _) => "one primary ray per pixel".to_string(),
        (None, Some(r)) => match quadray::adaptive::first_run(samples) {
            run if run == samples => format!("adaptive: 1 sample, {samples} at {} refined pixels", share(r.pixels)),
            run => format!(
                "adaptive: 1 sample, {run} at {} refined pixels, all {samples} at {} of them",
                share(r.pixels),
                share(r.all)
            ),
        },
        (None, None) => format!("{samples} sample(s)"),
    }
}

/// Writes the picture in the format its extension names (checked before
/// the render by [`quadray::image_io::format_for`]).
fn write(path: &Path, rendered: Rendered) -> Result<(), Failure> {
    use quadray::image_io::{Format, format_for};
    let format = |aov| format_for(path, aov).map_err(Failure::bad_input);
    let result = match rendered {
        Rendered::Color(image, display) => {
            let bad = image.non_finite();
            if bad > 0 {
                eprintln!("warning: {bad} non-finite channel values in the rendered image (written as 0)");
            }
            match format(None)? {
                Format::Png => quadray::image_io::write_png(path, &image, &display),
                Format::Exr => quadray::image_io::write_exr(path, &image),
            }
        }
        Rendered::Aov { aov, width, height, values, channels } => {
            quadray::image_io::write_aov(path, format(Some(aov))?, aov, width, height, &values, channels)
        }
    };
    result.map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))
}
