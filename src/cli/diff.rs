use super::{Failure, check_output};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct DiffArgs {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Compare object-id AOVs (16-bit PNG): the share of pixels whose id differs.
    #[arg(long)]
    pub id: bool,
    /// Write an amplified difference image here.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Exit 3 when the RMSE (in [0, 1] units of 8-bit sRGB) is above this.
    #[arg(long)]
    pub max_rmse: Option<f64>,
    /// Exit 3 when the share of differing ids (0..1) is above this.
    #[arg(long)]
    pub max_id_mismatch: Option<f64>,
}

fn open(path: &Path) -> Result<image::DynamicImage, Failure> {
    image::open(path).map_err(|e| Failure::bad_input(format!("cannot read image {}: {e}", path.display())))
}

pub fn run(args: DiffArgs) -> Result<(), Failure> {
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
    if args.id {
        let ids = |img: &image::DynamicImage| -> Vec<f32> { img.to_luma16().pixels().map(|p| p.0[0] as f32).collect() };
        let mismatch = quadray::metrics::id_mismatch(&ids(&a), &ids(&b));
        println!("id mismatch: {:.4}% of {} pixels", mismatch * 100.0, a.width() * a.height());
        over |= args.max_id_mismatch.is_some_and(|max| mismatch > max);
    }
    let (a8, b8) = (a.to_rgba8(), b.to_rgba8());
    let c = quadray::metrics::compare_rgba8(&a8, &b8).map_err(Failure::bad_input)?;
    if !args.id {
        println!(
            "RMSE {:.6} ({:.3}/255), PSNR {:.2} dB, max difference {:.0}/255, {:.4}% of pixels differ by more than 1/255",
            c.rmse,
            c.rmse * 255.0,
            c.psnr,
            c.max_abs,
            c.over_one_level * 100.0
        );
    }
    over |= args.max_rmse.is_some_and(|max| c.rmse > max);
    if let Some(out) = &args.output {
        let diff = quadray::metrics::difference_image(&a8, &b8);
        let mut bytes = Vec::new();
        diff.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).map_err(Failure::runtime)?;
        quadray::image_io::write_atomic(out, &bytes)
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", out.display())))?;
    }
    if over {
        return Err(Failure { code: 3, report: "difference above the threshold\n".into() });
    }
    Ok(())
}
