use super::{Failure, SceneOverrides, compile_scene};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scene file (.ron).
    pub scene: PathBuf,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

pub fn run(args: CheckArgs) -> Result<(), Failure> {
    let compiled = compile_scene(&args.scene, &args.overrides, None)?;
    let ir = &compiled.ir;
    let quadrics: usize = ir.objects.iter().map(|o| o.quadrics.len()).sum();
    println!(
        "{}: ok ({} objects, {} quadrics, {} materials, {} lights; {} lines of WGSL, valid)",
        args.scene.display(),
        ir.objects.len(),
        quadrics,
        ir.materials.len(),
        ir.lights.len(),
        compiled.shader.wgsl.lines().count()
    );
    Ok(())
}
