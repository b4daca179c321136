use super::{Failure, SceneOverrides, check_output, compile_scene, compile_scene_with};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct CompileArgs {
    /// The scene file (.ron).
    pub scene: PathBuf,
    /// Where to write the output; its extension picks the kind: `.html` (or
    /// `.htm`) a self-contained WebGPU page, anything else WGSL. Stdout
    /// (WGSL) when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

pub fn run(args: CompileArgs) -> Result<(), Failure> {
    if let Some(out) = &args.output {
        check_output(out, &[&args.scene], args.overrides.templates.as_deref())?;
    }
    // Written only after validation, so a failed compile keeps the old file.
    let bytes = match &args.output {
        Some(out) if is_page(out) => page_data(&args.scene, &args.overrides).and_then(|data| page(&data))?.into_bytes(),
        _ => compile_scene(&args.scene, &args.overrides, None)?.shader.wgsl.into_bytes(),
    };
    match &args.output {
        Some(out) => quadray::image_io::write_atomic(out, &bytes)
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", out.display()))),
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(&bytes).map_err(|e| Failure::runtime(format!("stdout: {e}")))
        }
    }
}

/// Whether an output path names a page (by its extension, as naga's
/// command line picks its back end).
fn is_page(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"))
}

/// The page's data for a scene: compiled for colour and for the id view.
pub(super) fn page_data(scene: &Path, overrides: &SceneOverrides) -> Result<quadray::page::PageData, Failure> {
    let colour = compile_scene(scene, overrides, None)?;
    let id = compile_scene_with(scene, overrides, Some(quadray::Aov::Id), false, overrides.live.into())?;
    let name = scene.file_name().map_or_else(|| scene.display().to_string(), |n| n.to_string_lossy().into_owned());
    Ok(quadray::page::PageData::new(&name, &colour, &id))
}

/// The page's HTML.
pub(super) fn page(data: &quadray::page::PageData) -> Result<String, Failure> {
    quadray::page::build(data).map_err(Failure::runtime)
}
