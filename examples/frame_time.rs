//! Frame time of shader files, side by side in one process: each `.wgsl`
//! (as `compile` wrote it, perhaps edited) rendered `runs` times after one
//! warm-up, alternating between the files, median GPU time per frame.
//!
//! `cargo run --release --example frame_time -- A.wgsl B.wgsl ... [--runs N] [--tile N]`
//! (`--tile`: by default the adapter's own, as `render`'s.)

use quadray::gpu::{Gpu, RenderSettings, time_render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |flag: &str, default: usize| -> usize {
        match args.iter().position(|a| a == flag) {
            Some(i) if i + 1 < args.len() => {
                let v = args[i + 1].parse().unwrap_or(default);
                args.drain(i..i + 2);
                v
            }
            _ => default,
        }
    };
    let runs = take("--runs", 5);
    // 0: the adapter's own tile (the whole picture on a CPU device).
    let tile = Some(take("--tile", 0) as u32).filter(|&t| t > 0);
    let gpu = Gpu::new(&Default::default())?;
    println!(
        "Adapter: {}; median of {runs} rounds, one frame per shader per round, after one warm-up.\n",
        gpu.describe()
    );
    let shaders: Vec<_> = args
        .iter()
        .map(|path| {
            let source = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
            quadray::load_shader(&source, path).map_err(|e| e.report())
        })
        .collect::<Result<_, String>>()?;
    let mut frames: Vec<Vec<f64>> = vec![Vec::new(); shaders.len()];
    for round in 0..=runs {
        for (i, (validated, abi)) in shaders.iter().enumerate() {
            let timed = time_render(&gpu, &validated.module, abi, RenderSettings { tile }, 0, 1)?;
            if round > 0 {
                frames[i].push(timed.timing.median());
            }
        }
    }
    println!("| shader | frame ms (median) | min–max ms |");
    println!("|---|---|---|");
    for (path, mut f) in args.iter().zip(frames) {
        f.sort_by(f64::total_cmp);
        println!("| {path} | {:.2} | {:.2}–{:.2} |", f[f.len() / 2] * 1e3, f[0] * 1e3, f[f.len() - 1] * 1e3);
    }
    Ok(())
}
