//! The sample pattern against the regular grid it replaced, on the f64
//! reference tracer (so only the pattern differs): RMSE in 8-bit sRGB levels
//! of each picture against a converged one (K×K jittered strata,
//! `reference::render_converged`, a pattern independent of both), over the whole picture and over the far floor (the
//! floor's pixels more than 10 units from the eye, where the checker's
//! frequency passes the samples'). Also the converged picture at (K/2)² strata
//! against it: how converged it is.
//!
//! `cargo run --release --example sample_patterns -- [WIDTH HEIGHT K] [SCENES...]`
//! (default 320 240 32 showcase.ron textured.ron)

use glam::DVec3;
use quadray::Aov;
use quadray::image_io::FloatImage;
use quadray::reference::{Tracer, primary_ray, render_aov, render_converged};
use rayon::prelude::*;

enum Pattern {
    Grid(u32),
    R2(u32),
}

fn picture(module: &quadray::ir::Module, pattern: &Pattern) -> FloatImage {
    let module = module.centred_on_eye();
    let tracer = Tracer { module: &module, origin: module.origin };
    let image = module.image;
    let (w, h) = (image.width, image.height);
    let offsets = |px: u32, py: u32| -> Vec<(f64, f64)> {
        match *pattern {
            Pattern::Grid(k) => (0..k * k)
                .map(|s| ((f64::from(s % k) + 0.5) / f64::from(k), (f64::from(s / k) + 0.5) / f64::from(k)))
                .collect(),
            Pattern::R2(n) => {
                let image = quadray::ir::Image { samples: n, ..image };
                (0..n).map(|i| image.sample_offset(px, py, i)).collect()
            }
        }
    };
    let mut pixels = vec![0.0f32; (w * h * 4) as usize];
    pixels.par_chunks_mut(w as usize * 4).enumerate().for_each(|(py, row)| {
        for (px, out) in row.chunks_exact_mut(4).enumerate() {
            let points = offsets(px as u32, py as u32);
            let mut sum = DVec3::ZERO;
            for &(sx, sy) in &points {
                let ray = primary_ray(&module.camera, &module.image, px as u32, py as u32, sx, sy);
                sum += tracer.trace(&ray, 0, 1.0);
            }
            let c = sum / points.len() as f64;
            out.copy_from_slice(&[c.x as f32, c.y as f32, c.z as f32, 1.0]);
        }
    });
    FloatImage { width: w, height: h, pixels }
}

/// RMSE in 8-bit sRGB levels over the pixels `mask` keeps.
fn rmse(a: &FloatImage, b: &FloatImage, mask: &[bool]) -> f64 {
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, (pa, pb)) in a.pixels().zip(b.pixels()).enumerate() {
        if mask[i] {
            for c in 0..3 {
                sum += (f64::from(pa[c]) - f64::from(pb[c])).powi(2);
            }
            n += 3;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let numbers: Vec<u32> = args.iter().take_while(|a| a.parse::<u32>().is_ok()).map(|a| a.parse().unwrap()).collect();
    let (width, height, reference) = match numbers[..] {
        [w, h, r, ..] => (w, h, r),
        _ => (320, 240, 32),
    };
    let mut scenes: Vec<String> = args[numbers.len()..].to_vec();
    if scenes.is_empty() {
        scenes = vec!["showcase.ron".into(), "textured.ron".into()];
    }
    println!("{width}×{height}, against {reference}×{reference} jittered strata on the f64 reference tracer\n");
    println!("| scene | picture | RMSE /255, whole | RMSE /255, far floor |");
    println!("|---|---|---|---|");
    for name in scenes {
        let source = std::fs::read_to_string(std::path::Path::new("scenes").join(&name))?;
        let options = quadray::CompileOptions { width: Some(width), height: Some(height), ..Default::default() };
        let module = quadray::compile_source(&source, &name, &options).map_err(|e| e.report())?.ir;
        let floor = module.objects.iter().position(|o| o.name == "floor").map(|k| k as f32 + 1.0);
        let (id, depth) = (render_aov(&module, Aov::Id), render_aov(&module, Aov::Depth));
        let far: Vec<bool> = id.data.iter().zip(&depth.data).map(|(&i, &d)| Some(i) == floor && d > 10.0).collect();
        let all = vec![true; far.len()];
        let converged = render_converged(&module, reference, &Default::default());
        let row = |label: String, image: &FloatImage| {
            println!(
                "| {name} | {label} | {:.2} | {:.2} |",
                rmse(image, &converged, &all),
                rmse(image, &converged, &far)
            );
        };
        let half = reference / 2;
        row(
            format!("{half}×{half} jittered (a quarter of the reference's samples)"),
            &render_converged(&module, half, &Default::default()),
        );
        row("1 sample (pixel centre)".into(), &picture(&module, &Pattern::R2(1)));
        for k in [2, 4, 8] {
            row(format!("grid {k}×{k}"), &picture(&module, &Pattern::Grid(k)));
            row(format!("R2, {} samples", k * k), &picture(&module, &Pattern::R2(k * k)));
        }
        println!("| {name} | far-floor pixels | {} of {} | |", far.iter().filter(|&&f| f).count(), far.len());
    }
    Ok(())
}
