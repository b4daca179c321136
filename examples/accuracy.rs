//! The accuracy table of docs/accuracy.md: every scene in scenes/ on the GPU
//! (f32) against the f64 CPU reference, with both renderers' times.
//! `cargo run --release --example accuracy -- [WIDTH HEIGHT] > docs/accuracy-table.md`

use quadray::{Aov, CompileOptions};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<u32> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (width, height) = (args.first().copied().unwrap_or(640), args.get(1).copied().unwrap_or(480));
    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    let mut scenes: Vec<_> = std::fs::read_dir("scenes")?.filter_map(|e| e.ok().map(|e| e.path())).collect();
    scenes.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    scenes.sort();
    println!(
        "Adapter: {}; {width}×{height}, the scenes' own samples and bounces; {} CPU threads.\n",
        gpu.describe(),
        rayon::current_num_threads()
    );
    println!(
        "| scene | id mismatch | RMSE (1/255) | max error (1/255) | pixels > 1/255 | NaN/Inf (GPU, CPU) | GPU render | CPU reference |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for path in scenes {
        let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path)?;
        let options = CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let color = quadray::compile_source(&source, &name, &options)?;
        let ids = quadray::compile_source(&source, &name, &CompileOptions { aov: Some(Aov::Id), ..options })?;
        // Once to create the pipeline, then timed.
        quadray::render(&gpu, &color, Default::default())?;
        let started = Instant::now();
        let gpu_color = quadray::render(&gpu, &color, Default::default())?;
        let gpu_time = started.elapsed();
        let gpu_ids: Vec<f32> =
            quadray::render(&gpu, &ids, Default::default())?.pixels.chunks(4).map(|p| p[0]).collect();
        let started = Instant::now();
        let cpu_color = quadray::reference::render(&color.ir, &Default::default());
        let cpu_time = started.elapsed();
        let cpu_ids = quadray::reference::render_aov(&color.ir, Aov::Id).data;
        let mismatch = quadray::metrics::id_mismatch(&gpu_ids, &cpu_ids);
        let c = quadray::metrics::compare_rgba8(&gpu_color.to_srgb8(), &cpu_color.to_srgb8())?;
        println!(
            "| {name} | {:.4}% | {:.3} | {:.0} | {:.3}% | {}, {} | {:.0} ms | {:.0} ms |",
            mismatch * 100.0,
            c.rmse * 255.0,
            c.max_abs,
            c.over_one_level * 100.0,
            gpu_color.non_finite(),
            cpu_color.non_finite(),
            gpu_time.as_secs_f64() * 1e3,
            cpu_time.as_secs_f64() * 1e3
        );
    }
    Ok(())
}
