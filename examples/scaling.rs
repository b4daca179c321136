//! How the compiled shader scales with the number of objects: the anchors'
//! scenes of 30 to 1000 spheres on a floor (about half cut by a slab,
//! max_bounces 2, a third mirrors, one light), at 640×480, one process,
//! Mesa's shader cache in a fresh directory. Prints the scaling table of
//! docs/performance.md.
//!
//! `cargo run --release --example scaling [-- ANCHORS_DIR]`
//!
//! Per scene: the WGSL's lines (and how many of them are QR_TABLE's rows),
//! scene → validated WGSL (parse, lower, passes, codegen and naga, as
//! `compile` does), of it naga's parse and validation alone, pipeline
//! creation with one 1×1 dispatch the first time (cold: Mesa has not seen
//! the shader) and again (warm: Mesa's cache), and the median frame of the
//! compiled shader and of `--generic`, 5 frames after one warm-up each.

use quadray::CompileOptions;
use quadray::bench::{BenchOptions, time_generic};
use quadray::gpu::{Gpu, RenderSettings, time_render};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let anchors = std::env::args().nth(1).unwrap_or_else(|| "../shared/anchors".into());
    let cache = std::env::temp_dir().join(format!("quadray-scaling-{}", std::process::id()));
    std::fs::create_dir_all(&cache)?;
    // Set before the device exists, so that every first compile is cold.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DIR", &cache) };
    let gpu = Gpu::new(&Default::default())?;
    println!(
        "Adapter: {}; 640×480; cold: the first pipeline of the shader in a fresh MESA_SHADER_CACHE_DIR, warm: the same again.\n",
        gpu.describe()
    );
    println!(
        "| scene | objects | tabulated | WGSL lines (table rows) | scene → WGSL ms | of it naga ms | pipeline cold s | warm s | compiled frame ms | `--generic` frame ms | generic / compiled |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for n in [30, 100, 300, 1000] {
        let path = std::path::Path::new(&anchors).join(format!("scenes/spheres_{n}.ron"));
        let source = std::fs::read_to_string(&path)?;
        let name = format!("spheres_{n}.ron");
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
        let warm = time_render(&gpu, &compiled.validated.module, &compiled.abi, settings, 0, 1)?;
        let bench = BenchOptions { width: 640, height: 480, runs: 5, warmup: 1 };
        let generic = time_generic(&gpu, &compiled.ir, settings, bench)?.timing.median();
        let tabulated = compiled.spec.table.as_ref().map_or(0, |t| t.groups.iter().map(|g| g.members.len()).sum());
        println!(
            "| {name} | {} | {tabulated} | {} ({}) | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1}× |",
            compiled.ir.objects.len(),
            compiled.shader.wgsl.lines().count(),
            compiled.shader.table.len(),
            median(compiles) * 1e3,
            median(nagas) * 1e3,
            cold.timing.pipeline_seconds,
            warm.timing.pipeline_seconds,
            cold.timing.median() * 1e3,
            generic * 1e3,
            generic / cold.timing.median()
        );
    }
    let _ = std::fs::remove_dir_all(&cache);
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
