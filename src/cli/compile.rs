use super::{Failure, SceneOverrides, check_output, compile_scene};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CompileArgs {
    /// The scene file (.ron).
    pub scene: PathBuf,
    /// Where to write the WGSL; stdout when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

pub fn run(args: CompileArgs) -> Result<(), Failure> {
    if let Some(out) = &args.output {
        check_output(out)?;
    }
    // Written only after validation, so a failed compile keeps the old file.
    let compiled = compile_scene(&args.scene, &args.overrides, None)?;
    match &args.output {
        Some(out) => quadray::image_io::write_atomic(out, compiled.shader.wgsl.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", out.display()))),
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(compiled.shader.wgsl.as_bytes()).map_err(|e| Failure::runtime(format!("stdout: {e}")))
        }
    }
}
