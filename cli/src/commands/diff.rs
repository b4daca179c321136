use super::{Failure, check_output};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct DiffArgs {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Compare object-id AOVs (16-bit grey PNG or float .exr): the share of
    /// pixels whose id differs; -o shows them white.
    #[arg(long)]
    pub id: bool,
    /// Write an amplified difference image here.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Exit 3 when the RMSE (in [0, 1] units of 8-bit sRGB) is above this.
    #[arg(long)]
    pub max_rmse: Option<f64>,
    /// Exit 3 when the share of differing ids (0..1) is above this (with --id).
    #[arg(long)]
    pub max_id_mismatch: Option<f64>,
}

/// The kinds of image `diff` reads, for messages.
const ACCEPTED: &str = "PNG (colour, or 16-bit grey ids from --aov id) or OpenEXR (.exr)";

fn open(path: &Path) -> Result<image::DynamicImage, Failure> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("png" | "exr")) {
        return Err(Failure::bad_input(format!("cannot compare {}: diff reads {ACCEPTED}", path.display())));
    }
    image::open(path).map_err(|e| Failure::bad_input(format!("cannot read image {}: {e}", path.display())))
}

/// Whether an image can hold object ids: one grey channel of 16 bits (as
/// `--aov id` writes a PNG), or floats (its .exr).
fn holds_ids(img: &image::DynamicImage) -> bool {
    use image::ColorType::*;
    matches!(img.color(), L16 | Rgb32F | Rgba32F)
}

/// Ids per pixel: the grey value, or the red channel of a float image.
fn ids(img: &image::DynamicImage) -> Vec<f32> {
    match img.color() {
        image::ColorType::L16 => img.to_luma16().pixels().map(|p| f32::from(p.0[0])).collect(),
        _ => img.to_rgb32f().pixels().map(|p| p.0[0]).collect(),
    }
}

pub fn run(args: DiffArgs) -> Result<(), Failure> {
    if args.max_id_mismatch.is_some() && !args.id {
        return Err(Failure::bad_input("--max-id-mismatch applies to --id comparisons: add --id"));
    }
    if let Some(out) = &args.output {
        check_output(out, &[&args.a, &args.b], None)?;
    }
    let (a, b) = (open(&args.a)?, open(&args.b)?);
    if (a.width(), a.height()) != (b.width(), b.height()) {
        return Err(Failure::bad_input(format!(
            "the images differ in size: {}×{} and {}×{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    let mut over = false;
    let pixels = a.width() * a.height();
    if args.id {
        for (path, img) in [(&args.a, &a), (&args.b, &b)] {
            if !holds_ids(img) {
                return Err(Failure::bad_input(format!(
                    "--id compares object-id images (16-bit grey PNG or float .exr, as --aov id writes them); {} is \
                     {:?}: compare it without --id",
                    path.display(),
                    img.color()
                )));
            }
        }
        let (ia, ib) = (ids(&a), ids(&b));
        let mismatch = quadray::metrics::id_mismatch(&ia, &ib);
        println!("id mismatch: {:.4}% of {pixels} pixels", mismatch * 100.0);
        over |= args.max_id_mismatch.is_some_and(|max| mismatch > max);
        if let Some(out) = &args.output {
            // White where the ids differ, black where they agree.
            let shown: Vec<u8> = ia.iter().zip(&ib).map(|(x, y)| if x == y { 0 } else { 255 }).collect();
            let image = image::GrayImage::from_raw(a.width(), a.height(), shown).expect("one value per pixel");
            write_png(out, &image.into())?;
        }
    } else if a.color() == image::ColorType::L16 && b.color() == image::ColorType::L16 {
        // At their own depth: ids 0..6 are one 8-bit level apart from nothing.
        let (ga, gb) = (a.to_luma16(), b.to_luma16());
        let (mut sum_sq, mut max, mut differ) = (0.0f64, 0u16, 0usize);
        for (pa, pb) in ga.pixels().zip(gb.pixels()) {
            let d = pa.0[0].abs_diff(pb.0[0]);
            sum_sq += (f64::from(d) / 65535.0).powi(2);
            max = max.max(d);
            differ += usize::from(d > 0);
        }
        let rmse = (sum_sq / f64::from(pixels.max(1))).sqrt();
        println!(
            "16-bit grey: RMSE {rmse:.6} (of the 16-bit range), max difference {max}/65535, {:.4}% of pixels differ",
            differ as f64 / f64::from(pixels.max(1)) * 100.0
        );
        eprintln!("note: both images are 16-bit grey, as --aov id writes: --id compares them as object ids");
        over |= args.max_rmse.is_some_and(|m| rmse > m);
        if let Some(out) = &args.output {
            let shown: Vec<u8> =
                ga.pixels().zip(gb.pixels()).map(|(x, y)| if x.0[0] == y.0[0] { 0 } else { 255 }).collect();
            write_png(out, &image::GrayImage::from_raw(a.width(), a.height(), shown).expect("sized").into())?;
        }
    } else {
        let (a8, b8) = (a.to_rgba8(), b.to_rgba8());
        let c = quadray::metrics::compare_rgba8(&a8, &b8).map_err(Failure::bad_input)?;
        println!(
            "RMSE {:.6} ({:.3}/255), PSNR {:.2} dB, max difference {:.0}/255, {:.4}% of pixels differ by more than 1/255",
            c.rmse,
            c.rmse * 255.0,
            c.psnr,
            c.max_abs,
            c.over_one_level * 100.0
        );
        over |= args.max_rmse.is_some_and(|max| c.rmse > max);
        if let Some(out) = &args.output {
            write_png(out, &quadray::metrics::difference_image(&a8, &b8).into())?;
        }
    }
    if over {
        return Err(Failure { code: 3, report: "difference above the threshold\n".into() });
    }
    Ok(())
}

fn write_png(out: &Path, image: &image::DynamicImage) -> Result<(), Failure> {
    let mut bytes = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).map_err(Failure::runtime)?;
    quadray::image_io::write_atomic(out, &bytes)
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", out.display())))
}
