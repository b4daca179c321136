//! Adaptive anti-aliasing against fixed sample counts (docs/semantics.md
//! §3.1), on the GPU: each picture's RMSE in 8-bit sRGB levels against a
//! converged f64 reference (K×K jittered strata, point-sampled textures),
//! its frame time (median of 7 after one, device time by timestamps; an
//! adaptive frame is all its passes' device time and the marks between them
//! on the CPU) and the share of pixels refined (and of those that took all
//! the samples, from 32 up).
//!
//! `cargo run --release --example adaptive -- [--no-64] [WIDTH HEIGHT K] [SCENES...]`
//! (default 320 240 16 showcase.ron glass.ron mirrors.ron textured.ron crowd.ron)

use quadray::image_io::FloatImage;

fn rmse(a: &FloatImage, b: &FloatImage) -> f64 {
    quadray::metrics::compare_rgba8(&a.to_srgb8(), &b.to_srgb8()).unwrap().rmse * 255.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // `--no-64`: leave out fixed 64 and adaptive 64 (the slowest pictures).
    let with_64 = !args.iter().any(|a| a == "--no-64");
    args.retain(|a| a != "--no-64");
    let numbers: Vec<u32> = args.iter().map_while(|a| a.parse().ok()).collect();
    let (width, height, k) = match numbers[..] {
        [w, h, k, ..] => (w, h, k),
        _ => (320, 240, 16),
    };
    let mut scenes: Vec<String> = args[numbers.len()..].to_vec();
    if scenes.is_empty() {
        scenes = ["showcase", "glass", "mirrors", "textured", "crowd"].map(|s| format!("{s}.ron")).to_vec();
    }
    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    println!("{width}×{height} on {}; against {k}×{k} jittered strata\n", gpu.describe());
    println!("| scene | picture | RMSE /255 | frame ms | refined |");
    println!("|---|---|---|---|---|");
    for name in scenes {
        let source = std::fs::read_to_string(std::path::Path::new("scenes").join(&name))?;
        let base = quadray::CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let truth = {
            let module = quadray::compile_source(&source, &name, &base).map_err(|e| e.report())?.ir;
            quadray::reference::render_converged(&module, k, &Default::default())
        };
        let mut settings: Vec<(String, u32, Option<f64>)> = [1, 4, 16, 64]
            .into_iter()
            .filter(|&n| with_64 || n < 64)
            .map(|n| (format!("fixed {n}"), n, None))
            .collect();
        for (n, t) in [(16, 0.01), (16, 0.02), (16, 0.05), (16, 0.1), (16, 0.2), (16, 1.0), (64, 0.05), (64, 0.1)] {
            if n == 64 && !with_64 {
                continue;
            }
            settings.push((format!("adaptive {n}, threshold {t}"), n, Some(t)));
        }
        for (label, samples, adaptive) in settings {
            let options = quadray::CompileOptions { samples: Some(samples), adaptive, ..base.clone() };
            let compiled = quadray::compile_source(&source, &name, &options).map_err(|e| e.report())?;
            let (module, abi) = (&compiled.validated.module, &compiled.abi);
            let frames = (1, 7);
            let (timing, rendered) = quadray::time_rendered(&gpu, module, abi, Default::default(), frames)?;
            let best = timing.median();
            let percent = |n: usize| 100.0 * n as f64 / f64::from(width * height);
            let share = match rendered.refined {
                Some(r) if r.all < r.pixels => format!("{:.1}% ({:.1}% all)", percent(r.pixels), percent(r.all)),
                Some(r) => format!("{:.1}%", percent(r.pixels)),
                None => String::new(),
            };
            println!("| {name} | {label} | {:.2} | {:.1} | {share} |", rmse(&rendered.image, &truth), best * 1e3);
        }
    }
    Ok(())
}
