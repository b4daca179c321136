//! Argument parsing and one file per subcommand.

mod bench;
mod check;
mod compile;
mod diff;
mod inspect;
mod render;
mod stress;
mod watch;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(name = "quadray", version, about = "Compile quadric scenes to specialised WGSL and render them")]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Write the scene's specialised WGSL (to stdout without -o).
    Compile(compile::CompileArgs),
    /// Render a scene (.ron) or a compiled shader (.wgsl) to PNG.
    Render(render::RenderArgs),
    /// Parse, compile and validate a scene; exit 0 or report the error.
    Check(check::CheckArgs),
    /// Show what was compiled, or write the shader in another language.
    Inspect(inspect::InspectArgs),
    /// Compare two images: RMSE, PSNR, max difference, id mismatch. Exit 3 past a threshold.
    Diff(diff::DiffArgs),
    /// Run time against error: sweep the settings, time each on the GPU,
    /// compare each with a converged reference; table, CSV and plot.
    Bench(bench::BenchArgs),
    /// Serve the scene's WebGPU page on 127.0.0.1; every save of the scene
    /// recompiles it and the open pages render the new shader.
    Watch(watch::WatchArgs),
    /// The stress suite: each scene of scenes/stress/ with the robust and the
    /// naive numerics against the f64 reference (id mismatch, RMSE, NaN, acne).
    Stress(stress::StressArgs),
}

/// Scene settings a flag may override.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SceneOverrides {
    /// Image width in pixels.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_side)]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_side)]
    pub height: Option<u32>,
    /// Samples per pixel, 1..=256 (the pixel centre for 1).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_samples)]
    pub samples: Option<u32>,
    /// Adaptive anti-aliasing: one sample per pixel, then `samples` where a
    /// pixel differs from a neighbour in what its rays met or its colour
    /// (its primary hit's filtered texture at its mean) bends (second
    /// difference) by more than T (a share of 8-bit levels, 0..=1;
    /// docs/semantics.md §3.1).
    #[arg(long, value_name = "T")]
    pub adaptive: Option<f64>,
    /// How textures are sampled: box-filtered over each sample's ray cone,
    /// or at the hit point (docs/semantics.md §5.1).
    #[arg(long, value_enum)]
    pub texture_filter: Option<TextureFilterArg>,
    /// Brighten the 8-bit picture by this many stops (negative: darken),
    /// before its tone map (docs/semantics.md §9.1).
    #[arg(long, value_name = "STOPS", allow_negative_numbers = true)]
    pub exposure: Option<f64>,
    /// The curve from exposed linear radiance to the 8-bit picture; an
    /// OpenEXR output stays linear (docs/semantics.md §9.1).
    #[arg(long, value_enum)]
    pub tone_map: Option<ToneMapArg>,
    /// Deepest reflected or refracted ray (max_bounces).
    #[arg(long)]
    pub bounces: Option<u32>,
    /// A directory of templates to use instead of the built-in ones.
    #[arg(long, value_name = "DIR")]
    pub templates: Option<PathBuf>,
    /// Turn the specialisation passes off: the general routine for every
    /// quadric, no bounding boxes, every feature present.
    #[arg(long)]
    pub no_specialize: bool,
    /// Solve roots with the textbook (−b ± √disc) / 2a instead of the stable form.
    #[arg(long)]
    pub naive_roots: bool,
    /// Offset secondary rays by a fixed 1e-3 instead of an amount scaled to the hit point.
    #[arg(long)]
    pub fixed_offset: bool,
    /// Trace in world coordinates instead of the camera-centred frame.
    #[arg(long)]
    pub world_frame: bool,
    /// Refine hits on quadrics without a sphere, slab or plane routine by one
    /// Newton step (measured in docs/accuracy.md; off by default).
    #[arg(long)]
    pub newton: bool,
    /// The kernel's shape: one function per depth (unrolled), one loop over
    /// a ray stack (looped), or the cost model's choice (auto).
    #[arg(long, value_enum, default_value_t = KernelArg::Auto)]
    pub kernel: KernelArg,
    /// Objects of one repeated shape share one routine, their constants in
    /// a table found through a bounding hierarchy: where the compile saved
    /// pays for the walk (auto), every object that can (always), or none
    /// (never).
    #[arg(long, value_enum, default_value_t = TableArg::Auto)]
    pub table: TableArg,
    /// Reflected and refracted rays whose path weight falls below this are
    /// not traced (the scene's min_weight; 0 traces the whole tree).
    #[arg(long, value_name = "W")]
    pub min_weight: Option<f64>,
    /// Which values the shader reads from its qr_values rows instead of
    /// baking them (docs/semantics.md §10): none (still), those an edit
    /// most often changes (draft), or the camera and every position
    /// measured from the eye (camera), so that another eye renders with
    /// the same pipeline.
    #[arg(long, value_enum, value_name = "JOB", default_value_t = LiveArg::Still)]
    pub live: LiveArg,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LiveArg {
    #[default]
    Still,
    Draft,
    Camera,
}

impl From<LiveArg> for quadray::passes::Job {
    fn from(l: LiveArg) -> Self {
        match l {
            LiveArg::Still => Self::Still,
            LiveArg::Draft => Self::Draft,
            LiveArg::Camera => Self::Camera,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum KernelArg {
    #[default]
    Auto,
    Unrolled,
    Looped,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TextureFilterArg {
    Box,
    Point,
}

impl From<TextureFilterArg> for quadray::scene::TextureFilter {
    fn from(t: TextureFilterArg) -> Self {
        match t {
            TextureFilterArg::Box => Self::Box,
            TextureFilterArg::Point => Self::Point,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ToneMapArg {
    None,
    Reinhard,
    Aces,
}

impl From<ToneMapArg> for quadray::scene::ToneMap {
    fn from(t: ToneMapArg) -> Self {
        match t {
            ToneMapArg::None => Self::None,
            ToneMapArg::Reinhard => Self::Reinhard,
            ToneMapArg::Aces => Self::Aces,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum TableArg {
    #[default]
    Auto,
    Always,
    Never,
}

impl From<TableArg> for quadray::passes::TableChoice {
    fn from(t: TableArg) -> Self {
        match t {
            TableArg::Auto => Self::Auto,
            TableArg::Always => Self::Always,
            TableArg::Never => Self::Never,
        }
    }
}

impl From<KernelArg> for quadray::passes::KernelChoice {
    fn from(k: KernelArg) -> Self {
        match k {
            KernelArg::Auto => Self::Auto,
            KernelArg::Unrolled => Self::Unrolled,
            KernelArg::Looped => Self::Looped,
        }
    }
}

impl SceneOverrides {
    fn numerics(&self) -> quadray::codegen::Numerics {
        use quadray::codegen::{Frame, Numerics, Offset, Roots};
        Numerics {
            roots: if self.naive_roots { Roots::Naive } else { Roots::Stable },
            offset: if self.fixed_offset { Offset::Fixed } else { Offset::Scaled },
            frame: if self.world_frame { Frame::World } else { Frame::Camera },
            newton: self.newton,
        }
    }

    fn is_empty(&self) -> bool {
        self.width.is_none()
            && self.height.is_none()
            && self.samples.is_none()
            && self.adaptive.is_none()
            && self.texture_filter.is_none()
            && self.exposure.is_none()
            && self.tone_map.is_none()
            && self.bounces.is_none()
            && !self.no_specialize
            && !self.naive_roots
            && !self.fixed_offset
            && !self.world_frame
            && !self.newton
            && self.kernel == KernelArg::Auto
            && self.table == TableArg::Auto
            && self.min_weight.is_none()
    }
}

/// A failed command: what to print and the exit code.
pub struct Failure {
    pub code: u8,
    pub report: String,
}

impl Failure {
    pub fn bad_input(message: impl std::fmt::Display) -> Self {
        Self { code: 2, report: format!("error: {message}\n") }
    }
    pub fn runtime(message: impl std::fmt::Display) -> Self {
        Self { code: 1, report: format!("error: {message}\n") }
    }
}

impl From<quadray::Error> for Failure {
    fn from(e: quadray::Error) -> Self {
        Self { code: if e.is_bad_input() { 2 } else { 1 }, report: e.report() }
    }
}

pub fn run(args: Args) -> Result<(), Failure> {
    match args.command {
        Command::Compile(a) => compile::run(a),
        Command::Render(a) => render::run(a),
        Command::Check(a) => check::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Diff(a) => diff::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Stress(a) => stress::run(a),
        Command::Watch(a) => watch::run(a),
    }
}

/// The adapter, its backend and type, and the driver: the line every
/// measured table starts with, so results from two machines are not confused.
fn adapter_line(gpu: &quadray::gpu::Gpu) -> String {
    let info = &gpu.info;
    format!(
        "adapter: {} ({:?}, {:?}), driver: {} {}",
        info.name, info.backend, info.device_type, info.driver, info.driver_info
    )
}

/// The progress bar of the long-running commands: `len` steps, a message each.
/// An empty Mesa shader cache of this process's own, removed when dropped:
/// every pipeline built while it is set is built cold, as after an edit.
/// Made before the first adapter is created (the driver reads the variable
/// when it loads); other drivers' caches are not controlled.
struct ColdShaderCache(std::path::PathBuf);

impl ColdShaderCache {
    fn new(dir: std::path::PathBuf) -> Result<Self, Failure> {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| Failure::runtime(format!("{}: {e}", dir.display())))?;
        // Safety: set before the driver loads, while no other thread reads
        // the environment.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DIR", &dir) };
        Ok(Self(dir))
    }
}

impl Drop for ColdShaderCache {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn progress_bar(len: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Reads a scene or shader file the user named.
fn read_input(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path).map_err(|e| Failure::bad_input(format!("cannot read {}: {e}", path.display())))
}

/// Refuses an output path whose folder does not exist, before any work.
/// Refuses, before any work, an output that cannot be written or that would
/// destroy something the user has: the folder must exist and take a new
/// file, the name must not be a folder, and it must be none of `inputs`
/// (by path, through a link, or as a hard link: the same device and inode)
/// and not inside the `templates` folder.
fn check_output(path: &Path, inputs: &[&Path], templates: Option<&Path>) -> Result<(), Failure> {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        return Err(Failure::bad_input(format!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            parent.display()
        )));
    }
    if path.is_dir() {
        return Err(Failure::bad_input(format!("cannot write {}: it is a folder", path.display())));
    }
    for input in inputs {
        if same_file(path, input) {
            return Err(Failure::bad_input(format!(
                "cannot write {}: it is the input {}, which the output would replace; name another file",
                path.display(),
                input.display()
            )));
        }
    }
    if let Some(dir) = templates
        && let (Ok(dir), Ok(folder)) = (dir.canonicalize(), parent.canonicalize())
        && folder.starts_with(&dir)
    {
        return Err(Failure::bad_input(format!(
            "cannot write {}: it is inside the templates folder {}; name a file elsewhere",
            path.display(),
            dir.display()
        )));
    }
    // The file is replaced through a temporary one beside it (its link's
    // target's, for a link), so that folder must take a new file; a device
    // or FIFO is written directly, and `-` is standard output.
    let folder = match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() => return Ok(()),
        Ok(_) => path.canonicalize().ok().and_then(|p| p.parent().map(Path::to_path_buf)),
        Err(_) if path == Path::new("-") => return Ok(()),
        Err(_) => Some(parent.to_path_buf()),
    };
    let Some(folder) = folder else { return Ok(()) };
    let probe = folder.join(format!(".quadray-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(Failure::bad_input(format!("cannot write {}: {e}", path.display()))),
    }
}

/// Whether two paths name one file: the same device and inode where the
/// platform has them, else the same canonical path.
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        a.canonicalize().ok().is_some_and(|a| b.canonicalize().ok() == Some(a))
    }
}

/// Whether an input names a shader file (.wgsl) rather than a scene.
fn is_shader(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("wgsl"))
}

/// `--width` and `--height`: the range the scene's own fields take, named
/// for the flag (the scene's field is not what was wrong).
fn parse_side(text: &str) -> Result<u32, String> {
    let max = quadray::lower::MAX_IMAGE_SIDE;
    match text.parse::<i64>() {
        Ok(v) if (1..=i64::from(max)).contains(&v) => Ok(v as u32),
        _ => Err(format!("{text} is not a whole number of pixels in 1..={max}")),
    }
}

/// `--samples`: a count in the range the scene's `samples` takes.
fn parse_samples(text: &str) -> Result<u32, String> {
    let max = quadray::lower::MAX_SAMPLES;
    match text.parse::<i64>() {
        Ok(v) if (1..=i64::from(max)).contains(&v) => Ok(v as u32),
        _ => Err(format!("{text} is outside 1..={max}")),
    }
}

/// Parses and compiles a scene file with the flags' overrides.
fn compile_scene(
    path: &Path,
    overrides: &SceneOverrides,
    aov: Option<quadray::Aov>,
) -> Result<quadray::Compiled, Failure> {
    compile_scene_with(path, overrides, aov, true, overrides.live.into())
}

/// [`compile_scene`], printing the scene's warnings only when asked (a
/// second compile of the same scene, for another AOV, does not), for `job`
/// (the values it keeps live: `watch`'s draft, say).
fn compile_scene_with(
    path: &Path,
    overrides: &SceneOverrides,
    aov: Option<quadray::Aov>,
    print_warnings: bool,
    job: quadray::passes::Job,
) -> Result<quadray::Compiled, Failure> {
    let source = read_input(path)?;
    let templates = match &overrides.templates {
        Some(dir) => quadray::codegen::Templates::from_dir(dir).map_err(Failure::bad_input)?,
        None => quadray::codegen::Templates::builtin(),
    };
    let options = quadray::CompileOptions {
        width: overrides.width,
        height: overrides.height,
        samples: overrides.samples,
        adaptive: overrides.adaptive,
        texture_filter: overrides.texture_filter.map(Into::into),
        exposure: overrides.exposure,
        tone_map: overrides.tone_map.map(Into::into),
        bounces: overrides.bounces,
        min_weight: overrides.min_weight,
        templates,
        scene_name: path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned()),
        aov,
        passes: {
            let base = if overrides.no_specialize {
                quadray::passes::PassOptions::none()
            } else {
                quadray::passes::PassOptions::default()
            };
            quadray::passes::PassOptions {
                kernel: overrides.kernel.into(),
                // --no-specialize tabulates nothing unless asked to.
                table: if overrides.table == TableArg::Auto { base.table } else { overrides.table.into() },
                job,
                ..base
            }
        },
        numerics: overrides.numerics(),
    };
    let compiled = quadray::compile_source(&source, &path.display().to_string(), &options)?;
    for w in compiled.warnings.iter().filter(|_| print_warnings) {
        eprint!("{}", w.render(&source, &path.display().to_string()));
    }
    Ok(compiled)
}
