//! Image comparison. Colours are compared as the 8-bit sRGB PNG values
//! every renderer writes (docs/semantics.md §9), so a difference below one
//! level is no difference anyone can see or store.

use image::RgbaImage;

/// How far apart two images of the same size are, over the RGB channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Root mean square difference, in [0, 1] units (levels / 255).
    pub rmse: f64,
    /// 20·log10(1 / rmse) in dB; infinite for identical images.
    pub psnr: f64,
    /// Largest difference of any channel, in levels (1/255 units).
    pub max_abs: f64,
    /// Share of pixels where some channel differs by more than one level.
    pub over_one_level: f64,
}

/// Compares two 8-bit images; an error when their sizes differ.
pub fn compare_rgba8(a: &RgbaImage, b: &RgbaImage) -> Result<Comparison, String> {
    if a.dimensions() != b.dimensions() {
        return Err(format!("images differ in size: {}×{} vs {}×{}", a.width(), a.height(), b.width(), b.height()));
    }
    let (mut sum_sq, mut max_abs, mut over) = (0.0f64, 0u8, 0usize);
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        let mut pixel_max = 0u8;
        for c in 0..3 {
            let diff = pa.0[c].abs_diff(pb.0[c]);
            sum_sq += (f64::from(diff) / 255.0).powi(2);
            pixel_max = pixel_max.max(diff);
        }
        max_abs = max_abs.max(pixel_max);
        over += usize::from(pixel_max > 1);
    }
    let pixels = a.width() as usize * a.height() as usize;
    if pixels == 0 {
        return Ok(Comparison { rmse: 0.0, psnr: f64::INFINITY, max_abs: 0.0, over_one_level: 0.0 });
    }
    let rmse = (sum_sq / (3 * pixels) as f64).sqrt();
    let psnr = if rmse == 0.0 { f64::INFINITY } else { 20.0 * (1.0 / rmse).log10() };
    Ok(Comparison { rmse, psnr, max_abs: f64::from(max_abs), over_one_level: over as f64 / pixels as f64 })
}

/// Share of entries that differ (for ID AOVs, where any difference is a
/// different object). Entries past the shorter slice count as different.
pub fn id_mismatch(a: &[f32], b: &[f32]) -> f64 {
    let len = a.len().max(b.len());
    if len == 0 {
        return 0.0;
    }
    let same = a.iter().zip(b).filter(|(x, y)| x == y).count();
    (len - same) as f64 / len as f64
}

/// |a − b| per RGB channel, amplified ×8 (clamped) so one-level differences
/// are visible; alpha 255. Covers the region both images share.
pub fn difference_image(a: &RgbaImage, b: &RgbaImage) -> RgbaImage {
    let (w, h) = (a.width().min(b.width()), a.height().min(b.height()));
    RgbaImage::from_fn(w, h, |x, y| {
        let (pa, pb) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
        let amp = |c: usize| pa[c].abs_diff(pb[c]).saturating_mul(8);
        image::Rgba([amp(0), amp(1), amp(2), 255])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, rgb: [u8; 3]) -> RgbaImage {
        RgbaImage::from_pixel(w, h, image::Rgba([rgb[0], rgb[1], rgb[2], 255]))
    }

    #[test]
    fn identical_images_have_zero_error_and_infinite_psnr() {
        let a = solid(4, 3, [10, 200, 30]);
        let c = compare_rgba8(&a, &a.clone()).unwrap();
        assert_eq!(c, Comparison { rmse: 0.0, psnr: f64::INFINITY, max_abs: 0.0, over_one_level: 0.0 });
    }

    #[test]
    fn one_channel_of_one_pixel_off_by_51_levels() {
        // 2 pixels × 3 channels; one channel differs by 51/255 = 0.2.
        let a = solid(2, 1, [100, 100, 100]);
        let mut b = a.clone();
        b.put_pixel(1, 0, image::Rgba([151, 100, 100, 0])); // alpha is ignored
        let c = compare_rgba8(&a, &b).unwrap();
        let rmse = (0.04f64 / 6.0).sqrt();
        assert!((c.rmse - rmse).abs() < 1e-12, "{}", c.rmse);
        assert!((c.psnr - 20.0 * (1.0 / rmse).log10()).abs() < 1e-9);
        assert_eq!(c.max_abs, 51.0);
        assert_eq!(c.over_one_level, 0.5);
    }

    #[test]
    fn one_level_differences_are_not_over_one_level() {
        let c = compare_rgba8(&solid(2, 2, [5, 5, 5]), &solid(2, 2, [6, 4, 5])).unwrap();
        assert_eq!((c.max_abs, c.over_one_level), (1.0, 0.0));
    }

    #[test]
    fn size_mismatch_is_an_error() {
        assert!(compare_rgba8(&solid(2, 2, [0; 3]), &solid(2, 3, [0; 3])).is_err());
    }

    #[test]
    fn id_mismatch_counts_differing_entries() {
        assert_eq!(id_mismatch(&[1.0, 2.0, 0.0, 3.0], &[1.0, 2.0, 1.0, 3.0]), 0.25);
        assert_eq!(id_mismatch(&[], &[]), 0.0);
        assert_eq!(id_mismatch(&[1.0], &[1.0, 2.0]), 0.5);
    }

    #[test]
    fn difference_image_amplifies_by_eight_and_clamps() {
        let d = difference_image(&solid(1, 1, [10, 10, 10]), &solid(1, 1, [13, 10, 250]));
        assert_eq!(d.get_pixel(0, 0).0, [24, 0, 255, 255]);
    }
}

/// Mean FLIP (NVIDIA's perceptual error, LDR: 0 identical, 1 as different
/// as can be) of `test` against `reference`, at the default viewing
/// conditions (67 pixels per degree); an error when their sizes differ.
pub fn mean_flip(reference: &RgbaImage, test: &RgbaImage) -> Result<f64, String> {
    if reference.dimensions() != test.dimensions() {
        return Err("images differ in size".into());
    }
    let (w, h) = reference.dimensions();
    if w == 0 || h == 0 {
        return Ok(0.0);
    }
    let rgb = |img: &RgbaImage| img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect::<Vec<u8>>();
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    Ok(f64::from(nv_flip::FlipPool::from_image(&error).mean()))
}

#[cfg(test)]
mod flip_tests {
    #[test]
    fn flip_is_zero_for_the_same_image_and_grows_with_the_difference() {
        let grey = |v: u8| image::RgbaImage::from_pixel(32, 32, image::Rgba([v, v, v, 255]));
        assert_eq!(super::mean_flip(&grey(100), &grey(100)).unwrap(), 0.0);
        let near = super::mean_flip(&grey(100), &grey(110)).unwrap();
        let far = super::mean_flip(&grey(100), &grey(200)).unwrap();
        assert!(0.0 < near && near < far && far <= 1.0, "{near} {far}");
        assert!(super::mean_flip(&grey(1), &image::RgbaImage::new(4, 4)).is_err());
    }
}
