//! The tables of docs/performance.md: GPU time per frame of the compiled
//! shader against `--no-specialize` and the generic shader, every scene, in
//! one process on one adapter (scaling with the number of objects:
//! cli/examples/scaling.rs).
//! `cargo run --release --example performance > table.md`

use quadray::CompileOptions;
use quadray::bench::{BenchOptions, time_generic};
use quadray::gpu::{Gpu, RenderSettings, time_render};
use quadray::passes::PassOptions;

const RUNS: usize = 10;
const WARMUP: usize = 2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let gpu = Gpu::new(&Default::default())?;
    println!(
        "Adapter: {}; median of {RUNS} frames after {WARMUP} warm-up frames, timestamp queries: {}.\n",
        gpu.describe(),
        gpu.has_timestamps()
    );
    println!(
        "| scene | size | compiled ms | --no-specialize ms | --generic ms | no-specialize / compiled | generic / compiled |"
    );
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
        let general =
            quadray::compile_source(&source, &name, &CompileOptions { passes: PassOptions::none(), ..options })?;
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

    Ok(())
}
