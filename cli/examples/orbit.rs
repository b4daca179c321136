//! An orbit of the camera, three ways, side by side in one run: one baked
//! `quadray render` process a frame (what a user without live values
//! runs); one process that compiles the scene once with the camera live
//! (`--live camera`) and draws every frame on that pipeline with the
//! frame's own rows (`Compiled::frame`, `render_on`), writing each PNG;
//! and, where `povray` is installed, POV-Ray 3.7's own animation loop
//! (`+KFI0 +KFF<N-1>`, the camera turned by `clock`) over the same scene
//! as tests/common/povray.rs writes it (only what the anchors' sphere
//! scenes use), at the same size, no anti-aliasing, two threads.
//! Frame k turns the eye by 360·k/N degrees about the axis through
//! look_at along the camera's up.
//!
//! cargo build --release && cargo run --release -p quadray-cli --example orbit -- SCENE [FRAMES] [ROUNDS]
//!
//! Set MESA_SHADER_CACHE_DIR to an empty directory for cold numbers.

mod support;

#[path = "../../tests/common/mod.rs"]
#[allow(dead_code)]
mod common;

use quadray::passes::{Job, PassOptions};
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = args.first().ok_or("usage: orbit SCENE [FRAMES] [ROUNDS]")?;
    let frames: usize = args.get(1).map_or(Ok(12), |s| s.parse()).map_err(|e| format!("FRAMES: {e}"))?;
    let rounds: usize = args.get(2).map_or(Ok(3), |s| s.parse()).map_err(|e| format!("ROUNDS: {e}"))?;
    let source = std::fs::read_to_string(scene_path).map_err(|e| format!("{scene_path}: {e}"))?;
    let scene = quadray::scene::parse(&source, scene_path).map_err(|e| e.to_string())?;
    let dir = std::env::temp_dir().join(format!("quadray-orbit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let eyes: Vec<(f64, f64, f64)> =
        (0..frames).map(|k| turned_eye(&scene, 360.0 * k as f64 / frames as f64)).collect();
    let files: Vec<_> = (eyes.iter().enumerate())
        .map(|(k, &eye)| {
            let path = dir.join(format!("frame_{k:04}.ron"));
            std::fs::write(&path, with_eye(&source, eye)?).map_err(|e| e.to_string())?;
            Ok(path)
        })
        .collect::<Result<_, String>>()?;
    let quadray = support::quadray_binary()?;
    // POV-Ray's writer covers what the anchors' sphere scenes use and panics on the rest.
    let pov = common::povray::available().then(|| std::panic::catch_unwind(|| animated_pov(&scene)).ok()).flatten();
    let (mut baked, mut live, mut povray) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let started = Instant::now();
        for (k, file) in files.iter().enumerate() {
            let out = dir.join(format!("baked_{k:04}.png"));
            let status = std::process::Command::new(&quadray)
                .args(["render", &file.display().to_string(), "-o", &out.display().to_string()])
                .stderr(std::process::Stdio::null())
                .status()
                .map_err(|e| e.to_string())?;
            if !status.success() {
                return Err(format!("render {} failed", file.display()));
            }
        }
        baked.push(started.elapsed().as_secs_f64());
        let started = Instant::now();
        let (compiles, drawn) = live_orbit(&scene, &eyes, &dir)?;
        live.push(started.elapsed().as_secs_f64());
        eprintln!("round {round}: baked {:.2} s, live {:.2} s ({compiles} compile(s))", baked[round], live[round]);
        if let Some(pov) = &pov {
            povray.push(run_povray(&dir, pov, &scene, frames)?);
            eprintln!("round {round}: POV-Ray {:.2} s", povray[round]);
        }
        // Both ways draw the same frames.
        for k in 0..frames {
            let a = image::open(dir.join(format!("baked_{k:04}.png"))).map_err(|e| e.to_string())?.to_rgba8();
            let rmse = quadray::metrics::compare_rgba8(&a, &drawn[k])?.rmse;
            if rmse > 1.0 / 255.0 {
                eprintln!("  frame {k}: live against baked RMSE {:.3}/255", rmse * 255.0);
            }
        }
    }
    let (b, l) = (support::median(baked), support::median(live));
    let p = (!povray.is_empty()).then(|| support::median(povray));
    println!(
        "| scene | frames | one baked `render` process a frame | one process, camera live | POV-Ray 3.7 animation | \
         baked / live | POV-Ray / live |"
    );
    println!("|---|---|---|---|---|---|---|");
    let (pt, pr) = p.map_or(("–".into(), "–".into()), |p| (format!("{p:.2} s"), format!("{:.2}×", p / l)));
    println!("| {} | {frames} | {b:.2} s | {l:.2} s | {pt} | {:.2}× | {pr} |", file_name(scene_path), b / l);
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}

/// Every frame drawn on one pipeline: the GPU opened, the scene compiled
/// with the camera live, then per frame its rows, a render and a PNG.
/// The compiles it made (1 when every frame kept the code) and the frames.
fn live_orbit(
    scene: &quadray::scene::Scene,
    eyes: &[(f64, f64, f64)],
    dir: &Path,
) -> Result<(usize, Vec<image::RgbaImage>), String> {
    let gpu = quadray::gpu::Gpu::new(&Default::default()).map_err(|e| e.to_string())?;
    let options = quadray::CompileOptions {
        passes: PassOptions { job: Job::Camera, ..Default::default() },
        ..Default::default()
    };
    let first = quadray::compile(scene, &options).map_err(|e| e.to_string())?;
    let pipeline = quadray::gpu::Pipeline::new(&gpu, &first.validated.module, &first.abi).map_err(|e| e.to_string())?;
    let mut compiles = 1;
    let mut drawn = Vec::new();
    for (k, &eye) in eyes.iter().enumerate() {
        let mut moved = scene.clone();
        moved.camera.eye = eye;
        let image = match first.frame(&moved, &options).map_err(|e| e.to_string())? {
            quadray::Frame::Rows { abi, .. } => quadray::render_on(&gpu, &pipeline, &abi, Default::default()),
            quadray::Frame::Compiled(own) => {
                compiles += 1;
                quadray::render_counted(&gpu, &own.validated.module, &own.abi, Default::default())
            }
        }
        .map_err(|e| e.to_string())?
        .image;
        let shown = image.shown(&first.abi.display);
        quadray::image_io::write_png(&dir.join(format!("live_{k:04}.png")), &image, &first.abi.display)
            .map_err(|e| e.to_string())?;
        drawn.push(shown);
    }
    Ok((compiles, drawn))
}

/// The scene in POV-Ray's language with its camera turned by 360·clock
/// degrees about the axis through look_at along up (`vaxis_rotate` of the
/// camera's location about look_at and of its direction, right and up).
fn animated_pov(scene: &quadray::scene::Scene) -> String {
    let source = common::povray::shaded_source(scene);
    let (c, v) = (&scene.camera, |t: (f64, f64, f64)| format!("<{}, {}, {}>", t.0, t.1, t.2));
    let turn = |x: &str| format!("vaxis_rotate({x}, {}, clock * 360)", v(c.up));
    let at = source.find("camera {").expect("a camera");
    let end = at + source[at..].find("\n}\n").expect("the camera's end");
    let camera: Vec<String> = (source[at..end].lines())
        .map(|line| match line.trim_start().split_once(' ') {
            Some(("location", x)) => {
                format!("  location {} + {}", turn(&format!("{x} - {}", v(c.look_at))), v(c.look_at))
            }
            Some((key @ ("direction" | "right" | "up"), x)) => format!("  {key} {}", turn(x)),
            _ => line.to_string(),
        })
        .collect();
    format!("{}{}{}", &source[..at], camera.join("\n"), &source[end..])
}

/// One POV-Ray process rendering every frame: its wall time.
fn run_povray(dir: &Path, pov: &str, scene: &quadray::scene::Scene, frames: usize) -> Result<f64, String> {
    std::fs::write(dir.join("orbit.pov"), pov).map_err(|e| e.to_string())?;
    let (w, h) = (scene.image.width, scene.image.height);
    let last = frames.saturating_sub(1);
    let started = Instant::now();
    let output = std::process::Command::new("povray")
        .current_dir(dir)
        .args(["+Iorbit.pov", "+Oorbit.png", &format!("+W{w}"), &format!("+H{h}"), "-D", "-P", "-V", "+WT2"])
        .args(["+KFI0".into(), format!("+KFF{last}"), "+KI0".into(), format!("+KF{}", last as f64 / frames as f64)])
        .output()
        .map_err(|e| e.to_string())?;
    if !output.status.success() {
        return Err(format!("povray failed:\n{}", String::from_utf8_lossy(&output.stderr)));
    }
    Ok(started.elapsed().as_secs_f64())
}

/// The eye turned by `degrees` about the axis through look_at along up.
fn turned_eye(scene: &quadray::scene::Scene, degrees: f64) -> (f64, f64, f64) {
    let c = &scene.camera;
    let v = |t: (f64, f64, f64)| glam::DVec3::new(t.0, t.1, t.2);
    let rotation = glam::DQuat::from_axis_angle(v(c.up).normalize(), degrees.to_radians());
    let eye = v(c.look_at) + rotation * (v(c.eye) - v(c.look_at));
    (eye.x, eye.y, eye.z)
}

/// The scene's text with its camera's `eye: (...)` replaced.
fn with_eye(source: &str, eye: (f64, f64, f64)) -> Result<String, String> {
    let at = source.find("eye:").ok_or("the scene writes no `eye:`")?;
    let end = at + source[at..].find(')').ok_or("unclosed eye")? + 1;
    Ok(format!("{}eye: ({:?}, {:?}, {:?}){}", &source[..at], eye.0, eye.1, eye.2, &source[end..]))
}

fn file_name(path: &str) -> String {
    Path::new(path).file_name().map_or_else(|| path.to_string(), |n| n.to_string_lossy().into_owned())
}
