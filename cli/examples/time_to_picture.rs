//! Time to picture: the whole `quadray render` process as a user meets it,
//! with Mesa's shader cache cold (an empty cache directory: every edit is a
//! new shader) and warm (the same command again), against `--device cpu`
//! (the f64 reference). Prints the table of docs/performance.md.
//!
//! `cargo build --release && cargo run --release --example time_to_picture [-- [--no-cpu] SCENES...]`
//!
//! Each cell is the median of `RUNS` runs; the cold runs each get a fresh
//! cache directory.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const RUNS: usize = 3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // `--no-cpu`: leave out the `--device cpu` column (minutes for a large adaptive scene).
    let cpu_column = !args.iter().any(|a| a == "--no-cpu");
    args.retain(|a| a != "--no-cpu");
    let scenes: Vec<String> = if args.is_empty() {
        let anchors = ["30", "100", "300", "1000"].map(|n| format!("../shared/anchors/scenes/spheres_{n}.ron"));
        std::iter::once("scenes/showcase.ron".to_string()).chain(anchors).collect()
    } else {
        args
    };
    // target/release/examples/time_to_picture -> target/release/quadray
    let quadray = support::quadray_binary()?;
    let scratch = std::env::temp_dir().join(format!("quadray-ttp-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    println!(
        "Whole `quadray render` process at the scene's size, median of {RUNS} runs; cold: an empty MESA_SHADER_CACHE_DIR.\n"
    );
    println!("| scene | kernel | `render` cold s | warm s | `--device cpu` s |");
    println!("|---|---|---|---|---|");
    for scene in &scenes {
        let name = Path::new(scene).file_name().unwrap_or_default().to_string_lossy().into_owned();
        let kernel = kernel_of(&quadray, scene)?;
        let (mut cold, mut warm, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
        for run in 0..RUNS {
            let cache = scratch.join(format!("cache-{name}-{run}"));
            std::fs::create_dir_all(&cache)?;
            cold.push(render(&quadray, scene, &scratch, &cache, &[])?);
            warm.push(render(&quadray, scene, &scratch, &cache, &[])?);
            if cpu_column {
                cpu.push(render(&quadray, scene, &scratch, &cache, &["--device", "cpu"])?);
            }
        }
        let cpu = if cpu_column { format!("{:.2}", support::median(cpu)) } else { "-".to_string() };
        println!("| {name} | {kernel} | {:.2} | {:.2} | {cpu} |", support::median(cold), support::median(warm));
    }
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}

/// Seconds of one `render` process.
fn render(
    quadray: &Path,
    scene: &str,
    scratch: &Path,
    cache: &PathBuf,
    extra: &[&str],
) -> Result<f64, Box<dyn std::error::Error>> {
    let started = Instant::now();
    let out = Command::new(quadray)
        .args(["render", scene, "-o"])
        .arg(scratch.join("picture.png"))
        .args(extra)
        .env("MESA_SHADER_CACHE_DIR", cache)
        .output()?;
    let seconds = started.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(format!("render {scene} failed: {}", String::from_utf8_lossy(&out.stderr)).into());
    }
    Ok(seconds)
}

/// The kernel form `inspect` reports for the scene.
fn kernel_of(quadray: &Path, scene: &str) -> Result<String, Box<dyn std::error::Error>> {
    let out = Command::new(quadray).args(["inspect", scene, "--json"]).output()?;
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    Ok(report["kernel"]["form"].as_str().unwrap_or("?").to_string())
}
