//! Renders every scene in scenes/ small and tiles them into one picture:
//! `cargo run --release --example contact_sheet -- docs/scenes.png [scenes]`
//! (the stress suite: `-- docs/stress.png scenes/stress`).
//! Scenes appear in file-name order, four to a row.

use quadray::image_io::{FloatImage, write_atomic};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "docs/scenes.png".into()));
    let dir = PathBuf::from(std::env::args().nth(2).unwrap_or_else(|| "scenes".into()));
    let scenes = quadray::scene::files(&dir)?;
    let (w, h, columns) = (320u32, 240u32, 4u32);
    let rows = (scenes.len() as u32).div_ceil(columns);
    let mut sheet = image::RgbaImage::new(w * columns, h * rows);
    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    for (i, path) in scenes.iter().enumerate() {
        let source = std::fs::read_to_string(path)?;
        let options = quadray::CompileOptions { width: Some(w), height: Some(h), ..Default::default() };
        let compiled = quadray::compile_source(&source, &path.display().to_string(), &options)?;
        let image: FloatImage = quadray::render(&gpu, &compiled, Default::default())?;
        let (x, y) = (i as u32 % columns * w, i as u32 / columns * h);
        image::imageops::replace(&mut sheet, &image.to_srgb8(), x as i64, y as i64);
        println!("{}", path.display());
    }
    let mut bytes = Vec::new();
    sheet.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)?;
    write_atomic(&out, &bytes)?;
    println!("wrote {}", out.display());
    Ok(())
}
