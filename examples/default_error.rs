//! The default picture against the converged reference (issue 26's first
//! target): each catalogue scene with its `samples` taken out, so that it
//! gets the default sampler (docs/semantics.md §3: adaptive, 16 samples,
//! threshold 0.1; fixed 16 with a lens), beside its one-sample picture,
//! rendered on the GPU; RMSE in 8-bit levels and mean FLIP against the
//! bench's converged reference (`bench::converged_reference`, cached in
//! DIR), and each frame (median of 3 after one; an adaptive frame is all its
//! passes and the marks between them).
//!
//! `cargo run --release --example default_error -- [WIDTH HEIGHT] [--cache DIR] [SCENES...]`
//! (default 320 240, bench-out/cache, every scene of scenes/)

use quadray::image_io::FloatImage;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut cache = std::path::PathBuf::from("bench-out/cache");
    if let Some(i) = args.iter().position(|a| a == "--cache") {
        cache = args.get(i + 1).ok_or("--cache needs a directory")?.into();
        args.drain(i..i + 2);
    }
    let numbers: Vec<u32> = args.iter().map_while(|a| a.parse().ok()).collect();
    let (width, height) = match numbers[..] {
        [w, h, ..] => (w, h),
        _ => (320, 240),
    };
    let mut scenes: Vec<String> = args[numbers.len()..].to_vec();
    if scenes.is_empty() {
        let mut names: Vec<String> = std::fs::read_dir("scenes")?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .map(|p| p.display().to_string())
            .collect();
        names.sort();
        scenes = names;
    }
    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    println!("{width}×{height} on {}\n", gpu.describe());
    println!("| scene | picture | RMSE /255 | mean FLIP | frame ms | refined |");
    println!("|---|---|---|---|---|---|");
    for path in scenes {
        let source = std::fs::read_to_string(&path)?;
        let name = std::path::Path::new(&path).file_name().unwrap().to_string_lossy().into_owned();
        // The scene as a user who gives no sampler writes it.
        let default =
            source.replace(", samples: 1)", ")").replace(", samples: 32)", ")").replace(", samples: 16)", ")");
        let truth = quadray::bench::converged_reference(&source, &name, width, height, &cache)?;
        for (label, text, options) in [
            ("one sample", &source, quadray::CompileOptions { samples: Some(1), ..Default::default() }),
            ("default", &default, quadray::CompileOptions::default()),
        ] {
            let options = quadray::CompileOptions { width: Some(width), height: Some(height), ..options };
            let compiled = quadray::compile_source(text, &name, &options).map_err(|e| e.report())?;
            let (module, abi) = (&compiled.validated.module, &compiled.abi);
            let (timing, rendered) = quadray::time_rendered(&gpu, module, abi, Default::default(), (1, 3))?;
            let display = compiled.ir.image.display;
            let image = FloatImage { width, height, pixels: rendered.image.pixels };
            let (ours, theirs) = (image.shown(&display), truth.image.shown(&display));
            let rmse = quadray::metrics::compare_rgba8(&ours, &theirs)?.rmse * 255.0;
            let flip = quadray::metrics::mean_flip(&theirs, &ours)?;
            let sampler = match (compiled.ir.image.adaptive, compiled.ir.image.samples) {
                (Some(t), n) => format!("{label}: adaptive {n} at {t}"),
                (None, n) => format!("{label}: {n} fixed"),
            };
            let percent = |n: usize| 100.0 * n as f64 / f64::from(width * height);
            let refined = rendered.refined.map_or(String::new(), |r| format!("{:.1}%", percent(r.pixels)));
            println!("| {name} | {sampler} | {rmse:.2} | {flip:.4} | {:.1} | {refined} |", timing.median() * 1e3);
        }
    }
    Ok(())
}
