//! The f64 reference on showcase.ron at 640×480: how long it takes on this
//! machine, and how far it is from the GPU picture in docs/showcase.png
//! (writes target/reference-showcase.png and target/reference-diff.png).
//!
//! `cargo run --release --example reference_showcase`

use quadray::reference::{ReferenceOptions, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(root.join("scenes/showcase.ron"))?;
    let options = quadray::CompileOptions { width: Some(640), height: Some(480), ..Default::default() };
    let module = quadray::compile_source(&source, "showcase.ron", &options).map_err(|e| e.report())?.ir;
    let start = std::time::Instant::now();
    let image = render(&module, &ReferenceOptions::default());
    println!("showcase 640×480 reference render: {:.2?} on {} threads", start.elapsed(), available_threads());
    let ours = image.to_srgb8();
    let gpu = image::open(root.join("docs/showcase.png"))?.to_rgba8();
    let c = quadray::metrics::compare_rgba8(&ours, &gpu)?;
    println!("against docs/showcase.png: RMSE {:.3}/255, max {}/255", c.rmse * 255.0, c.max_abs);
    std::fs::create_dir_all(root.join("target"))?;
    ours.save(root.join("target/reference-showcase.png"))?;
    quadray::metrics::difference_image(&ours, &gpu).save(root.join("target/reference-diff.png"))?;
    Ok(())
}

fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}
