//! Calibration of the kernel cost model (docs/performance.md, "The kernel
//! cost model"): for each scene and bounce depth, both kernel forms with the
//! model's estimate beside the size naga measures after inlining, the cold
//! pipeline creation and the frame time, in one process on one adapter.
//!
//! `cargo run --release --example kernel_cost [-- --sizes-only] [SCENES...]`
//!
//! Mesa's disk cache is turned off for the run, so every pipeline is a cold
//! compile, as after an edit.

use quadray::CompileOptions;
use quadray::gpu::{Gpu, RenderSettings, time_render};
use quadray::passes::{KernelChoice, PassOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let sizes_only = args.iter().any(|a| a == "--sizes-only");
    args.retain(|a| a != "--sizes-only");
    let scenes: Vec<String> = if args.is_empty() {
        let mut s: Vec<String> = std::fs::read_dir("scenes")?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .map(|p| p.display().to_string())
            .collect();
        s.sort();
        s
    } else {
        args
    };
    // Safety: set before any thread exists, before the driver loads.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gpu = if sizes_only { None } else { Some(Gpu::new(&Default::default())?) };
    if let Some(gpu) = &gpu {
        println!(
            "Adapter: {}; Mesa's shader cache off (every pipeline cold); frame: median of 3 after 1 warm-up, 640×480.\n",
            gpu.describe()
        );
    }
    println!(
        "| scene | bounces | form | estimated size | measured size | est. nesting | measured nesting | est. pipeline s | pipeline s | frame ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for path in &scenes {
        let name = std::path::Path::new(path).file_name().unwrap_or_default().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(path)?;
        for bounces in [None, Some(2), Some(8)] {
            for kernel in [KernelChoice::Unrolled, KernelChoice::Looped] {
                let options = CompileOptions {
                    width: Some(640),
                    height: Some(480),
                    bounces,
                    passes: PassOptions { kernel, ..Default::default() },
                    ..Default::default()
                };
                let compiled = quadray::compile_source(&source, &name, &options)?;
                let k = &compiled.spec.kernel;
                if k.levels == 1 && (kernel == KernelChoice::Looped || bounces.is_some()) {
                    continue; // one level: the forms are the same, and so are all depths
                }
                let estimate = if kernel == KernelChoice::Unrolled { k.unrolled } else { k.looped };
                let measured = quadray::validate::inlined(&compiled.validated.module, &compiled.abi.entry_point)
                    .unwrap_or_default();
                let (pipeline, frame) = match &gpu {
                    Some(gpu) => {
                        let timed = time_render(
                            gpu,
                            &compiled.validated.module,
                            &compiled.abi,
                            RenderSettings::default(),
                            1,
                            3,
                        )?;
                        (format!("{:.3}", timed.timing.pipeline_seconds), format!("{:.1}", timed.timing.median() * 1e3))
                    }
                    None => ("".into(), "".into()),
                };
                println!(
                    "| {name} | {} | {} | {} | {} | {} | {} | {:.3} | {pipeline} | {frame} |",
                    compiled.ir.max_bounces,
                    k.form.name(),
                    estimate.size,
                    measured.expressions,
                    estimate.nesting,
                    measured.nesting,
                    estimate.pipeline_s,
                );
            }
        }
    }
    Ok(())
}
