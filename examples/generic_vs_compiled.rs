//! Per-frame time of the compiled (scene-specialised) shader against the
//! generic baseline shader (`quadray::generic`), side by side in one process
//! on one adapter. Pipelines are created first and not timed; each renderer
//! gets one warm-up render, then five timed renders, interleaved, and the
//! median is reported. A third row is the compiled shader without the
//! specialisation passes (`--no-specialize`).
//!
//! `cargo run --release --example generic_vs_compiled -- [SCENE.ron] [WIDTH HEIGHT]`
//! (default: scenes/showcase.ron at 1280×960)

use quadray::CompileOptions;
use quadray::gpu::{GenericPipeline, PreparedShader, RenderSettings};
use std::time::{Duration, Instant};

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
    println!("scene: {scene}, {width}×{height}, {} samples, {} bounces, tile {}", compiled.abi.samples, compiled.ir.max_bounces, settings.tile);

    // Pipelines (not timed in the per-frame figures).
    let started = Instant::now();
    let specialised = PreparedShader::new(&gpu, &compiled.validated.module, &compiled.abi)?;
    let specialised_setup = started.elapsed();
    let started = Instant::now();
    let unspecialised = PreparedShader::new(&gpu, &plain.validated.module, &plain.abi)?;
    let unspecialised_setup = started.elapsed();
    let started = Instant::now();
    let generic = GenericPipeline::new(&gpu, quadray::generic::generic_module().map_err(|e| e.rendered.clone())?)?;
    let generic_setup = started.elapsed();
    let packed = quadray::generic::pack(&compiled.ir);

    type Render<'a> = Box<dyn Fn() -> Result<Vec<f32>, quadray::gpu::GpuError> + 'a>;
    let renderers: [(&str, Duration, Render); 3] = [
        ("compiled", specialised_setup, Box::new(|| specialised.render(&gpu, settings))),
        ("compiled --no-specialize", unspecialised_setup, Box::new(|| unspecialised.render(&gpu, settings))),
        ("generic", generic_setup, Box::new(|| generic.render(&gpu, &packed.scene(), settings))),
    ];
    let mut images = Vec::new();
    for (_, _, render) in &renderers {
        images.push(render()?); // warm-up
    }
    let mut times = vec![Vec::with_capacity(RUNS); renderers.len()];
    for _ in 0..RUNS {
        for (i, (_, _, render)) in renderers.iter().enumerate() {
            let started = Instant::now();
            render()?;
            times[i].push(started.elapsed());
        }
    }
    let medians: Vec<Duration> = times
        .iter_mut()
        .map(|t| {
            t.sort();
            t[RUNS / 2]
        })
        .collect();
    let to_image = |pixels: &Vec<f32>| quadray::image_io::FloatImage { width, height, pixels: pixels.clone() };
    let reference = to_image(&images[0]).to_srgb8();
    println!("\n| renderer | pipeline creation | per frame (median of {RUNS}) | min .. max | vs compiled | RMSE vs compiled (1/255) |");
    println!("|---|---|---|---|---|---|");
    for (i, (label, setup, _)) in renderers.iter().enumerate() {
        let c = quadray::metrics::compare_rgba8(&reference, &to_image(&images[i]).to_srgb8())?;
        println!(
            "| {label} | {:.0} ms | {:.1} ms | {:.1} .. {:.1} ms | {:.2}× | {:.3} |",
            setup.as_secs_f64() * 1e3,
            medians[i].as_secs_f64() * 1e3,
            times[i][0].as_secs_f64() * 1e3,
            times[i][RUNS - 1].as_secs_f64() * 1e3,
            medians[i].as_secs_f64() / medians[0].as_secs_f64(),
            c.rmse * 255.0
        );
    }
    Ok(())
}
