//! How the compiled shader scales with the number of objects: the anchors'
//! scenes of 30 to 1000 spheres on a floor (about half cut by a slab,
//! max_bounces 2, a third mirrors, one light), and scenes of as many
//! distinct objects (`quadray::bench::mixed_scene`: every shape kind, each
//! object with its own rotation and scale, two lights), at 640×480, one
//! process, Mesa's shader cache in a fresh directory. Prints the scaling
//! table of docs/performance.md.
//!
//! `cargo build --release && cargo run --release --example scaling [-- ANCHORS_DIR]`
//!
//! Per scene: objects and the routines they need (table groups and literal
//! objects), table rows, the WGSL's lines, scene → validated WGSL (parse,
//! lower, passes, codegen and naga, as `compile` does), of it naga's parse
//! and validation alone, the cost model's predicted cold pipeline beside
//! the measured one (the first pipeline in a fresh cache, with one 1×1
//! dispatch), the median frame of the compiled shader and of `--generic`
//! (5 frames after one warm-up; for `--generic` past 100 mixed objects, one
//! frame), and time to picture: the whole `quadray
//! render` process cold (an empty cache), warm (the same command again),
//! with `--device cpu` and with `--generic`.

mod support;

use quadray::CompileOptions;
use quadray::bench::{BenchOptions, time_generic};
use quadray::gpu::{Gpu, RenderSettings, time_render};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let anchors = std::env::args().nth(1).unwrap_or_else(|| "../shared/anchors".into());
    let cache = std::env::temp_dir().join(format!("quadray-scaling-{}", std::process::id()));
    std::fs::create_dir_all(&cache)?;
    // Set before the device exists, so that every first compile is cold.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DIR", &cache) };
    let quadray = support::quadray_binary()?;
    let gpu = Gpu::new(&Default::default())?;
    println!(
        "Adapter: {}; 640×480; pipeline: the first of the shader in a fresh MESA_SHADER_CACHE_DIR; time to picture: \
         whole `render` processes (cold: median of 3, each in an empty cache; warm: the same again; cpu and \
         generic: one run).\n",
        gpu.describe()
    );
    println!(
        "| scene | objects | routines | table rows | WGSL lines | scene → WGSL ms | of it naga ms | predicted pipeline s | pipeline s | frame ms | `--generic` frame ms | `render` cold s | warm s | `--device cpu` s | `--generic` s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut scenes = Vec::new();
    for n in [30, 100, 300, 1000] {
        let path = Path::new(&anchors).join(format!("scenes/spheres_{n}.ron"));
        scenes.push((format!("spheres_{n}"), std::fs::read_to_string(&path)?));
    }
    for n in [30, 100, 300, 400, 1000] {
        scenes.push((format!("mixed_{n}"), quadray::bench::mixed_scene(n, 1)));
    }
    for (name, source) in &scenes {
        let name = format!("{name}.ron");
        let file = cache.join(&name);
        std::fs::write(&file, source)?;
        // The median of 5 compiles: the first pays for page faults.
        let mut compiles = Vec::new();
        let mut compiled = None;
        for _ in 0..5 {
            let started = Instant::now();
            compiled =
                Some(quadray::compile_source(&source, &name, &CompileOptions::default()).map_err(|e| e.report())?);
            compiles.push(started.elapsed().as_secs_f64());
        }
        let compiled = compiled.expect("compiled five times");
        let text = compiled.shader.without_table_rows();
        let mut nagas = Vec::new();
        for _ in 0..5 {
            let started = Instant::now();
            quadray::validate::validate(&text, &name).map_err(|e| e.rendered)?;
            nagas.push(started.elapsed().as_secs_f64());
        }
        let settings = RenderSettings::default();
        let cold = time_render(&gpu, &compiled.validated.module, &compiled.abi, settings, 1, 5)?;
        // `--generic` loops over every object per ray: past 100 distinct
        // objects a frame takes tens of seconds, so one frame there.
        let slow = name.starts_with("mixed") && compiled.ir.objects.len() > 101;
        let bench =
            BenchOptions { width: 640, height: 480, runs: if slow { 1 } else { 5 }, warmup: usize::from(!slow) };
        let generic = time_generic(&gpu, &compiled.ir, settings, bench)?.timing.median();
        let routines = compiled.spec.table.as_ref().map_or(0, |t| t.groups.len())
            + (0..compiled.ir.objects.len())
                .filter(|&oi| compiled.spec.table.as_ref().is_none_or(|t| !t.holds(oi)))
                .count();
        let (mut cold_s, mut warm_s) = (Vec::new(), Vec::new());
        for run in 0..3 {
            let fresh = cache.join(format!("process-{name}-{run}"));
            cold_s.push(render(&quadray, &file, &fresh, &[])?);
            warm_s.push(render(&quadray, &file, &fresh, &[])?);
        }
        let fresh = cache.join(format!("process-{name}-cpu"));
        let cpu_s = render(&quadray, &file, &fresh, &["--device", "cpu"])?;
        let generic_s = render(&quadray, &file, &fresh, &["--generic"])?;
        println!(
            "| {name} | {} | {routines} | {} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {:.1} | {:.2} | {:.2} | {cpu_s:.2} | {generic_s:.2} |",
            compiled.ir.objects.len(),
            compiled.shader.table.len(),
            compiled.shader.wgsl.lines().count(),
            support::median(compiles) * 1e3,
            support::median(nagas) * 1e3,
            compiled.spec.kernel.emitted().pipeline_s,
            cold.timing.pipeline_seconds,
            cold.timing.median() * 1e3,
            generic * 1e3,
            support::median(cold_s),
            support::median(warm_s),
        );
    }
    let _ = std::fs::remove_dir_all(&cache);
    Ok(())
}

/// Seconds of one `quadray render` process with its own shader cache.
fn render(quadray: &Path, scene: &Path, cache: &Path, extra: &[&str]) -> Result<f64, Box<dyn std::error::Error>> {
    std::fs::create_dir_all(cache)?;
    let started = Instant::now();
    let out = Command::new(quadray)
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(cache.join("picture.png"))
        .args(extra)
        .env("MESA_SHADER_CACHE_DIR", cache)
        .output()?;
    let seconds = started.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(format!("render {} failed: {}", scene.display(), String::from_utf8_lossy(&out.stderr)).into());
    }
    Ok(seconds)
}
