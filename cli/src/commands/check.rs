use super::{Failure, SceneOverrides, compile_scene};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scene file (.ron), or a shader `compile` wrote (.wgsl).
    pub scene: PathBuf,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

pub fn run(args: CheckArgs) -> Result<(), Failure> {
    if super::is_shader(&args.scene) {
        if !args.overrides.is_empty() || args.overrides.templates.is_some() {
            return Err(Failure::bad_input("the scene flags apply to scenes; a shader carries its own settings"));
        }
        let source = super::read_input(&args.scene)?;
        let (validated, abi) = quadray::load_shader(&source, &args.scene.display().to_string())?;
        let report = quadray::inspect::ShaderReport::new(&args.scene.display().to_string(), &source, &validated, &abi);
        let [w, h, n] = report.image;
        println!(
            "{}: ok (a shader: {w}×{h}, {n} sample(s), output {}, entry point {}, {}; valid)",
            args.scene.display(),
            report.output,
            report.entry_point,
            if report.table_rows == 0 {
                "no table".to_string()
            } else {
                format!("a table of {} rows", report.table_rows)
            }
        );
        return Ok(());
    }
    let compiled = compile_scene(&args.scene, &args.overrides, None)?;
    let ir = &compiled.ir;
    let quadrics: usize = ir.objects.iter().map(|o| o.quadrics.len()).sum();
    // The lowered module keeps only the materials objects use; the count a
    // user reads is the scene's own, with how many of them are used.
    let source = super::read_input(&args.scene)?;
    let declared = quadray::scene::parse(&source, &args.scene.display().to_string())
        .map_or(ir.materials.len(), |scene| scene.materials.len());
    let materials = if declared == ir.materials.len() {
        plural(declared, "material")
    } else {
        format!("{} ({} used)", plural(declared, "material"), ir.materials.len())
    };
    println!(
        "{}: ok ({}, {}, {materials}, {}; {} lines of WGSL, valid)",
        args.scene.display(),
        plural(ir.objects.len(), "object"),
        plural(quadrics, "quadric"),
        plural(ir.lights.len(), "light"),
        compiled.shader.wgsl.lines().count()
    );
    Ok(())
}

/// "1 object", "3 objects".
fn plural(n: usize, noun: &str) -> String {
    if n == 1 { format!("{n} {noun}") } else { format!("{n} {noun}s") }
}
