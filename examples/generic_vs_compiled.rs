//! Per-frame time of the compiled (scene-specialised) shader against the
//! generic baseline shader (`quadray::generic`), side by side in one process
//! on one adapter. Pipeline creation is timed apart; each renderer then gets
//! one warm-up frame and five timed frames, and the median is reported. A
//! frame's time is the GPU time of its tile dispatches (timestamp queries;
//! wall time from submit to completion where the adapter has none). A third
//! row is the compiled shader without the specialisation passes
//! (`--no-specialize`), the compiled form closest to the generic shader's math.
//!
//! `cargo run --release --example generic_vs_compiled -- [SCENE.ron] [WIDTH HEIGHT]`
//! (default: scenes/showcase.ron at 1280×960)

use quadray::CompileOptions;
use quadray::gpu::{GenericPipeline, GenericScene, RenderSettings, TimedRender};
use quadray::image_io::FloatImage;
use std::time::Instant;

const WARMUP: usize = 1;
const RUNS: usize = 5;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.iter().find(|a| a.ends_with(".ron")).cloned().unwrap_or_else(|| "scenes/showcase.ron".into());
    let sizes: Vec<u32> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let (width, height) = (sizes.first().copied().unwrap_or(1280), sizes.get(1).copied().unwrap_or(960));

    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    let source = std::fs::read_to_string(&scene)?;
    let name = std::path::Path::new(&scene).file_name().unwrap_or_default().to_string_lossy().into_owned();
    let options = CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
    let compiled = quadray::compile_source(&source, &name, &options).map_err(|e| e.report())?;
    let plain = quadray::compile_source(
        &source,
        &name,
        &CompileOptions { passes: quadray::passes::PassOptions::none(), ..options },
    )
    .map_err(|e| e.report())?;
    let settings = RenderSettings::default();
    println!("adapter: {}", gpu.describe());
    println!(
        "scene: {scene}, {width}×{height}, {} samples, {} bounces, tile {}, {WARMUP} warm-up + {RUNS} timed frames each",
        compiled.abi.samples,
        compiled.ir.max_bounces,
        settings.tile.map_or("the adapter's own".to_string(), |t| t.to_string())
    );

    let mut rows: Vec<(&str, TimedRender)> = Vec::new();
    for (label, c) in [("compiled", &compiled), ("compiled --no-specialize", &plain)] {
        rows.push((label, quadray::gpu::time_render(&gpu, &c.validated.module, &c.abi, settings, WARMUP, RUNS)?));
    }
    // The generic shader: pipeline creation plus a 1×1 dispatch, as time_render counts it.
    let module = quadray::generic::generic_module(&compiled.ir).map_err(|e| e.rendered.clone())?;
    let packed = quadray::generic::pack(&compiled.ir);
    let started = Instant::now();
    let generic = GenericPipeline::new(&gpu, module)?;
    generic.render(&gpu, &GenericScene { width: 1, height: 1, ..packed.scene() }, settings)?;
    let pipeline_seconds = started.elapsed().as_secs_f64();
    rows.push(("generic", generic.time(&gpu, &packed.scene(), settings, WARMUP, RUNS, pipeline_seconds)?));

    let image = |r: &TimedRender| FloatImage { width, height, pixels: r.pixels.clone() }.to_srgb8();
    let base = rows[0].1.timing.median();
    let reference = image(&rows[0].1);
    println!("time source: {:?}\n", rows[0].1.timing.source);
    println!(
        "| renderer | pipeline creation | per frame, median of {RUNS} | min .. max | / compiled | RMSE vs compiled (1/255) |"
    );
    println!("|---|---|---|---|---|---|");
    for (label, r) in &rows {
        let t = &r.timing;
        let (min, max) = t.spread();
        let c = quadray::metrics::compare_rgba8(&reference, &image(r))?;
        println!(
            "| {label} | {:.0} ms | {:.1} ms | {:.1} .. {:.1} ms | {:.2}× | {:.3} |",
            t.pipeline_seconds * 1e3,
            t.median() * 1e3,
            min * 1e3,
            max * 1e3,
            t.median() / base,
            c.rmse * 255.0
        );
    }
    Ok(())
}
