//! The sample pattern against the regular grid it replaced, on the f64
//! reference tracer (so only the pattern differs): RMSE in 8-bit sRGB levels
//! of each picture against a converged one (K×K jittered strata,
//! `reference::render_converged`, a pattern independent of both), over the whole picture and over the far floor (the
//! floor's pixels more than 10 units from the eye, where the checker's
//! frequency passes the samples'), with textures point sampled and
//! box-filtered over each sample's ray cone (docs/semantics.md §5). Also the
//! converged picture at (K/2)² strata against it: how converged it is.
//!
//! `cargo run --release --example sample_patterns -- [WIDTH HEIGHT K] [SCENES...]`
//! (default 320 240 32 showcase.ron textured.ron)

use quadray::Aov;
use quadray::image_io::FloatImage;
use quadray::ir::TextureFilter;
use quadray::reference::{Cone, Sample, render, render_aov, render_converged, render_offsets};

enum Pattern {
    /// k × k regular points, textures point sampled.
    Grid(u32),
    /// n samples of the R2 sequence, textures point sampled or box-filtered.
    R2(u32, TextureFilter),
}

fn picture(module: &quadray::ir::Module, pattern: &Pattern) -> FloatImage {
    match *pattern {
        Pattern::Grid(k) => {
            let kf = f64::from(k);
            let grid = |_, _, out: &mut Vec<Sample>| {
                out.extend((0..k * k).map(|s| Sample {
                    offset: ((f64::from(s % k) + 0.5) / kf, (f64::from(s / k) + 0.5) / kf),
                    ..Sample::CENTRE
                }))
            };
            render_offsets(module, &Default::default(), Cone::POINT, &grid)
        }
        Pattern::R2(n, texture_filter) => {
            let image = quadray::ir::Image { samples: n, texture_filter, ..module.image };
            let module = quadray::ir::Module { image, ..module.clone() };
            render(&module, &Default::default())
        }
    }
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
        row("1 sample (pixel centre), point".into(), &picture(&module, &Pattern::R2(1, TextureFilter::Point)));
        row("1 sample (pixel centre), box-filtered".into(), &picture(&module, &Pattern::R2(1, TextureFilter::Box)));
        for k in [2, 4, 8] {
            row(format!("grid {k}×{k}, point"), &picture(&module, &Pattern::Grid(k)));
            row(format!("R2, {} samples, point", k * k), &picture(&module, &Pattern::R2(k * k, TextureFilter::Point)));
            row(
                format!("R2, {} samples, box-filtered", k * k),
                &picture(&module, &Pattern::R2(k * k, TextureFilter::Box)),
            );
        }
        println!("| {name} | far-floor pixels | {} of {} | |", far.iter().filter(|&&f| f).count(), far.len());
    }
    Ok(())
}
