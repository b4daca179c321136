use super::{Failure, SceneOverrides, check_output, compile_scene, read_input};
use quadray::gpu::{AdapterChoice, Gpu, RenderSettings};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// A scene (.ron), or a shader `compile` wrote (.wgsl), perhaps edited.
    pub input: PathBuf,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub overrides: SceneOverrides,
    /// Use the adapter whose name contains this (see also WGPU_ADAPTER_NAME, WGPU_BACKEND).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Side of the square tiles dispatched one at a time.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub tile: u32,
}

pub fn run(args: RenderArgs) -> Result<(), Failure> {
    check_output(&args.output)?;
    let is_shader = args.input.extension().is_some_and(|e| e.eq_ignore_ascii_case("wgsl"));
    let started = Instant::now();
    let (module, abi) = if is_shader {
        if !args.overrides.is_empty() || args.overrides.templates.is_some() {
            return Err(Failure::bad_input(
                "--width, --height, --samples, --bounces and --templates apply to scenes; a shader carries its own \
                 (edit its QR_* constants instead)",
            ));
        }
        let source = read_input(&args.input)?;
        let (validated, abi) = quadray::load_shader(&source, &args.input.display().to_string())?;
        (validated.module, abi)
    } else {
        let compiled = compile_scene(&args.input, &args.overrides)?;
        (compiled.validated.module, compiled.abi)
    };
    let compiled_in = started.elapsed();
    let gpu = Gpu::new(&AdapterChoice { name: args.adapter.clone() }).map_err(Failure::runtime)?;
    let started = Instant::now();
    let image = quadray::render_module(&gpu, &module, &abi, RenderSettings { tile: args.tile })?;
    let rendered_in = started.elapsed();
    let bad = image.non_finite();
    if bad > 0 {
        eprintln!("warning: {bad} non-finite channel values in the rendered image (written as 0)");
    }
    quadray::image_io::write_png(&args.output, &image)
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", args.output.display())))?;
    eprintln!(
        "{}: {}×{}, {} sample(s) on {} (compile {:.2?}, render {:.2?})",
        args.output.display(),
        abi.width,
        abi.height,
        abi.samples,
        gpu.describe(),
        compiled_in,
        rendered_in
    );
    Ok(())
}
