//! Time to picture at equal error against POV-Ray 3.7, both on this
//! machine's CPU: quadray on lavapipe, POV-Ray with its own threads.
//!
//! Each renderer is measured against its own converged picture, since the
//! shading models differ (tests/common/povray.rs `shaded_source` says how):
//! - POV-Ray's: the scene at twice the size with `+A0.0 +AM1 +R4` (every
//!   pixel 4 × 4 rays, so 64 per final pixel), averaged 2 × 2 in linear light;
//! - quadray's: the compiled shader at four times the size, 16 samples a
//!   pixel, textures point sampled, averaged 4 × 4 (256 samples per final
//!   pixel; 256 samples at the size itself pass lavapipe's loop budget, and
//!   the bench's f64 reference takes minutes at 1000 spheres).
//!
//! Then the whole process is timed (median of 3) for POV-Ray without
//! anti-aliasing and with `+A0.3 +AM2 +R3` (its adaptive anti-aliasing), and
//! for `quadray render` at the scene's one sample and at fixed and adaptive
//! samples, Mesa's shader cache cold (an empty directory) and warm. Errors
//! are RMSE in 8-bit sRGB levels.
//!
//! `cargo build --release && cargo run --release -p quadray-cli --example povray_equal_error [-- SCENES...]`
//! (default: the anchors' spheres_100 and spheres_1000 at 640×480)

mod support;

#[path = "../../tests/common/mod.rs"]
#[allow(dead_code)]
mod common;

use common::povray;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const RUNS: usize = 3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scenes: Vec<String> = if args.is_empty() {
        ["100", "1000"].map(|n| format!("../shared/anchors/scenes/spheres_{n}.ron")).to_vec()
    } else {
        args
    };
    let quadray = support::quadray_binary()?;
    let scratch = std::env::temp_dir().join(format!("quadray-pov-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    println!("| scene | renderer | setting | RMSE /255 against its converged picture | cold s | warm s |");
    println!("|---|---|---|---|---|---|");
    for path in &scenes {
        let name = Path::new(path).file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(path)?;
        let scene = quadray::scene::parse(&source, path).map_err(|e| format!("{e:?}"))?;
        let (w, h) = (scene.image.width, scene.image.height);

        // POV-Ray.
        let pov = povray::shaded_source(&scene);
        let dir = scratch.join(&name);
        let (big, _) = povray::render_linear(&dir, "converged", &pov, 2 * w, 2 * h, &["+A0.0", "+AM1", "+R4"]);
        let converged = srgb8(&box_down(&big, w, h), w, h);
        for (label, flags) in [("no anti-aliasing", vec!["-A"]), ("+A0.3 +AM2 +R3", vec!["+A0.3", "+AM2", "+R3"])] {
            let mut times = Vec::new();
            let mut picture = Vec::new();
            for _ in 0..RUNS {
                let (p, s) = povray::render_linear(&dir, "timed", &pov, w, h, &flags);
                times.push(s);
                picture = p;
            }
            let rmse = rmse(&srgb8(&picture, w, h), &converged);
            println!("| {name} | POV-Ray 3.7 | {label} | {:.2} | {:.2} | |", rmse * 255.0, support::median(times));
        }

        // quadray.
        let options = quadray::CompileOptions {
            width: Some(4 * w),
            height: Some(4 * h),
            samples: Some(16),
            texture_filter: Some(quadray::scene::TextureFilter::Point),
            ..Default::default()
        };
        let compiled = quadray::compile_source(&source, path, &options).map_err(|e| e.report())?;
        let big = quadray::render(&gpu, &compiled, Default::default())?;
        let big: Vec<[f64; 3]> = big.pixels.chunks_exact(4).map(|p| [0, 1, 2].map(|c| f64::from(p[c]))).collect();
        let reference = srgb8(&box_down(&box_down(&big, 2 * w, 2 * h), w, h), w, h);
        let settings: [(&str, &[&str]); 7] = [
            ("1 sample (the scene's)", &[]),
            ("4 samples", &["--samples", "4"]),
            ("8 samples", &["--samples", "8"]),
            ("adaptive 8, threshold 0.1", &["--samples", "8", "--adaptive", "0.1"]),
            ("16 samples", &["--samples", "16"]),
            ("adaptive 16, threshold 0.1", &["--samples", "16", "--adaptive", "0.1"]),
            ("adaptive 16, threshold 0.05", &["--samples", "16", "--adaptive", "0.05"]),
        ];
        for (label, flags) in settings {
            let out = dir.join("quadray.png");
            let run = |cache: &Path| -> Result<f64, Box<dyn std::error::Error>> {
                let started = Instant::now();
                let status = Command::new(&quadray)
                    .arg("render")
                    .arg(path)
                    .args(flags)
                    .arg("-o")
                    .arg(&out)
                    .env("MESA_SHADER_CACHE_DIR", cache)
                    .output()?;
                let seconds = started.elapsed().as_secs_f64();
                if !status.status.success() {
                    return Err(String::from_utf8_lossy(&status.stderr).into_owned().into());
                }
                Ok(seconds)
            };
            let (mut cold, mut warm) = (Vec::new(), Vec::new());
            for i in 0..RUNS {
                let cache = fresh(&scratch, &format!("{name}-{i}"));
                cold.push(run(&cache)?);
                warm.push(run(&cache)?);
            }
            let picture: Vec<[u8; 3]> = image::open(&out)?.to_rgb8().pixels().map(|p| p.0).collect();
            println!(
                "| {name} | quadray | {label} | {:.2} | {:.2} | {:.2} |",
                rmse(&picture, &reference) * 255.0,
                support::median(cold),
                support::median(warm)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}

/// An empty shader cache directory.
fn fresh(scratch: &Path, name: &str) -> PathBuf {
    let dir = scratch.join("cache").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 2w × 2h linear picture averaged 2 × 2 into w × h.
fn box_down(big: &[[f64; 3]], w: u32, h: u32) -> Vec<[f64; 3]> {
    let (w, h) = (w as usize, h as usize);
    let at = |x: usize, y: usize| big[y * 2 * w + x];
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let q = [at(2 * x, 2 * y), at(2 * x + 1, 2 * y), at(2 * x, 2 * y + 1), at(2 * x + 1, 2 * y + 1)];
            std::array::from_fn(|c| q.iter().map(|p| p[c]).sum::<f64>() / 4.0)
        })
        .collect()
}

/// Linear light (clamped to [0, 1]) in 8-bit sRGB.
fn srgb8(linear: &[[f64; 3]], _w: u32, _h: u32) -> Vec<[u8; 3]> {
    linear.iter().map(|p| p.map(|v| quadray::image_io::srgb8(v as f32))).collect()
}

/// RMSE over every channel, in [0, 1] units of 8-bit levels.
fn rmse(a: &[[u8; 3]], b: &[[u8; 3]]) -> f64 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |c| (f64::from(p[c]) - f64::from(q[c])) / 255.0))
        .map(|d| d * d)
        .sum();
    (sum / (3 * a.len()) as f64).sqrt()
}
