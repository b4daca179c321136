//! The tables of docs/performance.md: GPU time per frame of the compiled
//! shader against `--no-specialize` and the generic shader, every scene, in
//! one process on one adapter; then pipeline creation as scenes grow.
//! `cargo run --release --example performance > table.md`

use quadray::CompileOptions;
use quadray::bench::{BenchOptions, time_generic};
use quadray::gpu::{Gpu, RenderSettings, time_render};
use quadray::passes::PassOptions;

const RUNS: usize = 10;
const WARMUP: usize = 2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let gpu = Gpu::new(&Default::default())?;
    println!("Adapter: {}; median of {RUNS} frames after {WARMUP} warm-up frames, timestamp queries: {}.\n", gpu.describe(), gpu.has_timestamps());
    println!("| scene | size | compiled ms | --no-specialize ms | --generic ms | no-specialize / compiled | generic / compiled |");
    println!("|---|---|---|---|---|---|---|");
    let mut scenes: Vec<_> = std::fs::read_dir("scenes")?.filter_map(|e| e.ok().map(|e| e.path())).collect();
    scenes.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    scenes.sort();
    let mut jobs: Vec<(std::path::PathBuf, u32, u32)> = scenes.iter().map(|p| (p.clone(), 640, 480)).collect();
    jobs.insert(0, ("scenes/showcase.ron".into(), 1280, 960));
    for (path, width, height) in jobs {
        let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path)?;
        let options = CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let compiled = quadray::compile_source(&source, &name, &options)?;
        let general = quadray::compile_source(&source, &name, &CompileOptions { passes: PassOptions::none(), ..options })?;
        let settings = RenderSettings::default();
        let time = |c: &quadray::Compiled| -> Result<f64, quadray::Error> {
            Ok(time_render(&gpu, &c.validated.module, &c.abi, settings, WARMUP, RUNS)?.timing.median())
        };
        let (fast, slow) = (time(&compiled)?, time(&general)?);
        let bench = BenchOptions { width, height, runs: RUNS, warmup: WARMUP };
        let generic = time_generic(&gpu, &compiled.ir, settings, bench)?.timing.median();
        println!(
            "| {name} | {width}×{height} | {:.1} | {:.1} | {:.1} | {:.2}× | {:.2}× |",
            fast * 1e3,
            slow * 1e3,
            generic * 1e3,
            slow / fast,
            generic / fast
        );
    }

    println!("\nPipeline creation (create the pipeline, then one 1×1 dispatch: drivers may compile lazily) for scenes of N spheres on a floor, max_bounces 2, one light, a third of the spheres mirrors:\n");
    println!("| objects | WGSL lines | scene → WGSL ms | naga ms | pipeline s | generic pipeline s | compiled frame ms (320×240) | generic frame ms |");
    println!("|---|---|---|---|---|---|---|---|");
    for n in [30, 100, 300] {
        let source = spheres(n);
        let options = CompileOptions { width: Some(320), height: Some(240), ..Default::default() };
        let started = std::time::Instant::now();
        let compiled = quadray::compile_source(&source, "spheres.ron", &options)?;
        let total = started.elapsed().as_secs_f64();
        let started = std::time::Instant::now();
        let _ = quadray::validate::validate(&compiled.shader.wgsl, "spheres.wgsl");
        let naga = started.elapsed().as_secs_f64();
        let timed = time_render(&gpu, &compiled.validated.module, &compiled.abi, RenderSettings::default(), 1, 3)?;
        let bench = BenchOptions { width: 320, height: 240, runs: 3, warmup: 1 };
        let generic = time_generic(&gpu, &compiled.ir, RenderSettings::default(), bench)?;
        println!(
            "| {n} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {:.1} |",
            compiled.shader.wgsl.lines().count(),
            (total - naga) * 1e3,
            naga * 1e3,
            timed.timing.pipeline_seconds,
            generic.timing.pipeline_seconds,
            timed.timing.median() * 1e3,
            generic.timing.median() * 1e3
        );
    }
    Ok(())
}

/// A deterministic scene of `n` spheres (a small LCG places them).
fn spheres(n: usize) -> String {
    let mut state: u64 = 12345;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) as f64 / (1u64 << 31) as f64
    };
    let objects: Vec<String> = (0..n)
        .map(|i| {
            let (x, y, z) = (next() * 20.0 - 10.0, 0.3 + next() * 2.5, -next() * 20.0);
            format!("(name: \"s{i}\", material: \"m{}\", shape: [Sphere(center: ({x:.3}, {y:.3}, {z:.3}), radius: 0.3)])", i % 3)
        })
        .collect();
    format!(
        "Scene(camera: (eye: (0.0, 3.0, 8.0), look_at: (0.0, 1.0, -8.0)), max_bounces: 2, ambient: (0.1, 0.1, 0.1),
        lights: [Point(position: (5.0, 10.0, 5.0))],
        materials: {{ \"m0\": (color: (0.8, 0.2, 0.2)), \"m1\": (color: (0.2, 0.8, 0.2), specular: 0.5), \"m2\": (color: (0.9, 0.9, 0.9), mirror: 0.8) }},
        objects: [(name: \"floor\", material: \"m0\", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]), {}])",
        objects.join(", ")
    )
}
