use super::{Failure, SceneOverrides, check_output, compile_scene, compile_scene_with};
use quadray::translate::{Language, translate};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    /// The scene file (.ron), or a shader `compile` wrote (.wgsl).
    pub scene: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Also create the pipeline on the GPU, cold (an empty Mesa shader
    /// cache), and report its time beside the cost model's prediction.
    #[arg(long)]
    pub measure: bool,
    /// With --measure: the adapter whose name contains NAME.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Write the shader in this language instead of the report (ir: the
    /// compiler's IR, printed; wgsl: the generated source, comments kept).
    #[arg(long, value_enum)]
    pub emit: Option<Emit>,
    /// Where to write; stdout when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Emit {
    Wgsl,
    Spv,
    Glsl,
    Msl,
    Hlsl,
    Ir,
}

pub fn run(args: InspectArgs) -> Result<(), Failure> {
    if args.json && args.emit.is_some() {
        return Err(Failure::bad_input("--json formats the report and --emit writes the shader instead: give one"));
    }
    if args.measure && args.emit.is_some() {
        return Err(Failure::bad_input("--measure times the shader for the report: it cannot go with --emit"));
    }
    if let Some(out) = &args.output {
        check_output(out, &[&args.scene], args.overrides.templates.as_deref())?;
    }
    if super::is_shader(&args.scene) {
        return inspect_shader(&args);
    }
    let compiled = compile_scene(&args.scene, &args.overrides, None)?;
    let report = || -> Result<quadray::inspect::Report, Failure> {
        let general = SceneOverrides { no_specialize: true, ..args.overrides.clone() };
        let unspecialized =
            // The same scene again: its warnings were printed once already.
            (!args.overrides.no_specialize)
                .then(|| compile_scene_with(&args.scene, &general, None, false, general.live.into()))
                .transpose()?;
        let mut report = quadray::inspect::report(&compiled, unspecialized.as_ref(), &args.scene.display().to_string());
        if args.measure {
            report.measured_pipeline_s = Some(measure_pipeline(&compiled, args.adapter.clone())?);
        }
        Ok(report)
    };
    let bytes = match args.emit {
        None if args.json => {
            let report = report()?;
            let mut text = serde_json::to_string_pretty(&report).map_err(Failure::runtime)?;
            text.push('\n');
            text.into_bytes()
        }
        None => report()?.to_string().into_bytes(),
        Some(Emit::Ir) => format!("{:#?}\n", compiled.ir).into_bytes(),
        Some(Emit::Wgsl) => compiled.shader.wgsl.clone().into_bytes(),
        Some(emit) => through_naga(&compiled.validated, emit)?,
    };
    write_out(&args, &bytes)
}

/// The shader in another language, through naga's back ends.
fn through_naga(validated: &quadray::validate::Validated, emit: Emit) -> Result<Vec<u8>, Failure> {
    let language = match emit {
        Emit::Spv => Language::Spv,
        Emit::Glsl => Language::Glsl,
        Emit::Msl => Language::Msl,
        _ => Language::Hlsl,
    };
    // naga failing to translate a shader it validated is a compiler-side failure.
    translate(validated, language).map_err(Failure::runtime)
}

/// The report or shader to `-o`, or to standard output (not SPIR-V to a
/// terminal).
fn write_out(args: &InspectArgs, bytes: &[u8]) -> Result<(), Failure> {
    if matches!(args.emit, Some(Emit::Spv)) && args.output.is_none() {
        use std::io::IsTerminal;
        if std::io::stdout().is_terminal() {
            return Err(Failure::bad_input("SPIR-V is binary: give -o FILE or redirect stdout"));
        }
    }
    match &args.output {
        Some(out) => quadray::image_io::write_atomic(out, bytes)
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", out.display()))),
        None => {
            use std::io::Write;
            std::io::stdout().lock().write_all(bytes).map_err(|e| Failure::runtime(format!("stdout: {e}")))
        }
    }
}

/// Seconds of one cold pipeline creation (with a 1×1 dispatch), in a
/// shader cache of its own that is removed afterwards.
fn measure_pipeline(compiled: &quadray::Compiled, adapter: Option<String>) -> Result<f64, Failure> {
    let _cache =
        super::ColdShaderCache::new(std::env::temp_dir().join(format!("quadray-measure-{}", std::process::id())))?;
    let gpu = quadray::gpu::Gpu::new(&quadray::gpu::AdapterChoice { name: adapter }).map_err(Failure::runtime)?;
    let settings = quadray::gpu::RenderSettings::default();
    let timed = quadray::gpu::time_render(&gpu, &compiled.validated.module, &compiled.abi, settings, 0, 1)
        .map_err(Failure::runtime)?;
    Ok(timed.timing.pipeline_seconds)
}

/// `inspect SHADER.wgsl`: what its ABI says and its size, or the shader
/// through naga's back ends.
fn inspect_shader(args: &InspectArgs) -> Result<(), Failure> {
    if !args.overrides.is_empty() || args.overrides.templates.is_some() || args.measure {
        return Err(Failure::bad_input(
            "the scene flags and --measure apply to scenes; a shader carries its own settings",
        ));
    }
    let source = super::read_input(&args.scene)?;
    let path = args.scene.display().to_string();
    let (validated, abi) = quadray::load_shader(&source, &path)?;
    let bytes = match args.emit {
        None => {
            let report = quadray::inspect::ShaderReport::new(&path, &source, &validated, &abi);
            if args.json {
                let mut text = serde_json::to_string_pretty(&report).map_err(Failure::runtime)?;
                text.push('\n');
                text.into_bytes()
            } else {
                report.to_string().into_bytes()
            }
        }
        Some(Emit::Ir) => return Err(Failure::bad_input("--emit ir prints a scene's IR; a shader file has none")),
        Some(Emit::Wgsl) => source.into_bytes(),
        Some(emit) => through_naga(&validated, emit)?,
    };
    write_out(args, &bytes)
}
