//! The converged reference's own error (issue 26 item 1): the bench's
//! reference, `reference::render_converged_refined` at 16 × 16 strata,
//! retracing the pixels whose estimated error passes the bound with 64 × 64,
//! against the same at four times the samples (32 × 32, then 128 × 128 past
//! a quarter of the bound); and the plain 16 × 16 strata against it too.
//! RMSE in 8-bit sRGB levels, f64 reference tracer, wall times on this
//! machine.
//!
//! `cargo run --release --example reference_error -- [WIDTH HEIGHT] [SCENES...]`
//! (default 160 120 showcase.ron glass.ron textured.ron)

use quadray::bench::{REFERENCE_BOUND, REFERENCE_FINE, REFERENCE_STRATA};
use quadray::image_io::FloatImage;
use quadray::reference::{render_converged, render_converged_refined};
use std::time::Instant;

fn rmse(a: &FloatImage, b: &FloatImage) -> f64 {
    quadray::metrics::compare_rgba8(&a.to_srgb8(), &b.to_srgb8()).unwrap().rmse * 255.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let numbers: Vec<u32> = args.iter().map_while(|a| a.parse().ok()).collect();
    let (width, height) = match numbers[..] {
        [w, h, ..] => (w, h),
        _ => (160, 120),
    };
    let mut scenes: Vec<String> = args[numbers.len()..].to_vec();
    if scenes.is_empty() {
        scenes = ["showcase", "glass", "textured"].map(|s| format!("{s}.ron")).to_vec();
    }
    let (k, fine, bound) = (REFERENCE_STRATA, REFERENCE_FINE, REFERENCE_BOUND);
    println!("{width}×{height}; the reference: {k}×{k} strata, {fine}×{fine} past {bound} levels\n");
    println!("| scene | picture | pixels refined | s | RMSE /255 against 4× the samples |");
    println!("|---|---|---|---|---|");
    for name in scenes {
        let source = std::fs::read_to_string(std::path::Path::new("scenes").join(&name))?;
        let options = quadray::CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let module = quadray::compile_source(&source, &name, &options).map_err(|e| e.report())?.ir;
        let quiet = Default::default();
        let timed = |f: &dyn Fn() -> (FloatImage, usize)| {
            let started = Instant::now();
            let (image, refined) = f();
            (image, refined, started.elapsed().as_secs_f64())
        };
        let (truth, truth_refined, truth_s) =
            timed(&|| render_converged_refined(&module, 2 * k, 2 * fine, bound / 4.0, &quiet));
        let (ours, refined, s) = timed(&|| render_converged_refined(&module, k, fine, bound, &quiet));
        let (plain, _, plain_s) = timed(&|| (render_converged(&module, k, &quiet), 0));
        let pixels = f64::from(width * height);
        let share = |n: usize| format!("{:.1}%", 100.0 * n as f64 / pixels);
        println!("| {name} | {k}×{k} strata (before) | | {plain_s:.1} | {:.3} |", rmse(&plain, &truth));
        println!(
            "| {name} | {k}×{k}, {fine}×{fine} past {bound} (the reference) | {} | {s:.1} | {:.3} |",
            share(refined),
            rmse(&ours, &truth)
        );
        println!(
            "| {name} | {}×{}, {}×{} past {} (4× the samples) | {} | {truth_s:.1} | |",
            2 * k,
            2 * k,
            2 * fine,
            2 * fine,
            bound / 4.0,
            share(truth_refined)
        );
    }
    Ok(())
}
