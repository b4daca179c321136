//! Float images to files. Every renderer's output is turned into 8-bit
//! sRGB here, the same way, and every file is written atomically.

use std::io::Write;
use std::path::Path;

/// A linear RGBA f32 image, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatImage {
    /// Pixels per row.
    pub width: u32,
    /// Rows of pixels.
    pub height: u32,
    /// width × height × 4 values: R, G, B, A per pixel.
    pub pixels: Vec<f32>,
}

impl FloatImage {
    /// The RGB of pixel (x, y): column x, row y from the top.
    pub fn rgb(&self, x: u32, y: u32) -> [f32; 3] {
        let i = ((y * self.width + x) * 4) as usize;
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }

    /// How many channel values are NaN or infinite.
    pub fn non_finite(&self) -> usize {
        self.pixels.iter().filter(|v| !v.is_finite()).count()
    }

    /// Clamped to [0, 1] and sRGB-encoded to 8 bits per channel, as it is
    /// (no exposure, no tone map).
    pub fn to_srgb8(&self) -> image::RgbaImage {
        self.shown(&crate::ir::Display::default())
    }

    /// Shown as `display` says (§9.1): exposed, tone mapped, clamped to
    /// [0, 1] and sRGB-encoded to 8 bits per channel.
    pub fn shown(&self, display: &crate::ir::Display) -> image::RgbaImage {
        let level = |v: f32| srgb8(display.map(v));
        let bytes = self.pixels.chunks_exact(4).flat_map(|p| [level(p[0]), level(p[1]), level(p[2]), 255]).collect();
        image::RgbaImage::from_raw(self.width, self.height, bytes).unwrap_or_default()
    }
}

/// Linear [0, 1] (clamped; NaN as 0) to an 8-bit sRGB code (§9).
///
/// ```
/// use quadray::image_io::srgb8;
/// assert_eq!((srgb8(0.0), srgb8(0.5), srgb8(1.0)), (0, 188, 255));
/// assert_eq!((srgb8(-1.0), srgb8(2.0), srgb8(f32::NAN)), (0, 255, 0));
/// ```
pub fn srgb8(linear: f32) -> u8 {
    let v = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    // The code of v is the number of thresholds at or below it. A table by
    // the top bits of v gives the code at the start of v's bucket, and the
    // thresholds inside the bucket (rarely more than one) finish it: a few
    // ns a channel instead of a powf (17 ms a 640×480 frame).
    let (thresholds, buckets) = srgb8_tables();
    let mut code = buckets[(v.to_bits() >> BUCKET_SHIFT) as usize] as usize;
    while code < 255 && thresholds[code] <= v {
        code += 1;
    }
    code as u8
}

/// For k = 1..=255, the smallest linear value [`srgb8`] maps to k or more:
/// the code of v is the number of these at or below it. The browser page
/// converts with the same table, so its pixels are the PNG's.
pub fn srgb8_thresholds() -> &'static [f32; 255] {
    &srgb8_tables().0
}

/// f32 bit patterns per bucket: 2^15 of them, so [0, 1] takes 32,513 buckets.
const BUCKET_SHIFT: u32 = 15;

/// §9's encode of a linear value in [0, 1], in 8-bit levels before rounding.
pub fn srgb_level(v: f64) -> f64 {
    255.0 * if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// §9's formula, evaluated directly.
fn srgb8_formula(v: f32) -> u8 {
    srgb_level(f64::from(v)).round() as u8
}

/// For k = 1..=255, the smallest f32 in [0, 1] the formula maps to k or
/// more. The formula is monotone in v, and positive f32 order as their bit
/// patterns do, so each is a bisection over bit patterns; the table is
/// therefore exact, not an approximation of the formula. Beside it, the
/// code of the first f32 of each bucket.
fn srgb8_tables() -> &'static ([f32; 255], Vec<u8>) {
    static TABLE: std::sync::OnceLock<([f32; 255], Vec<u8>)> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [0.0f32; 255];
        for (i, slot) in table.iter_mut().enumerate() {
            let k = i as u8 + 1;
            let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if srgb8_formula(f32::from_bits(mid)) >= k { hi = mid } else { lo = mid + 1 }
            }
            *slot = f32::from_bits(lo);
        }
        let buckets = (0..=(1.0f32.to_bits() >> BUCKET_SHIFT))
            .map(|b| table.partition_point(|t| *t <= f32::from_bits(b << BUCKET_SHIFT)) as u8)
            .collect();
        (table, buckets)
    })
}

#[cfg(test)]
mod srgb_tests {
    #[test]
    fn the_table_gives_the_formulas_code_for_every_input() {
        // Every 97th f32 in [0, 1], and each threshold and its neighbours.
        let one = 1.0f32.to_bits();
        let mut bits: Vec<u32> = (0..=one).step_by(97).collect();
        for t in &super::srgb8_tables().0 {
            bits.extend([t.to_bits() - 1, t.to_bits(), t.to_bits() + 1]);
        }
        for b in bits.into_iter().filter(|b| *b <= one) {
            let v = f32::from_bits(b);
            assert_eq!(super::srgb8(v), super::srgb8_formula(v), "{v:e}");
        }
    }
}

/// Writes `bytes` to what `path` names, so that a failed or interrupted
/// write never leaves a truncated file or replaces a good one:
///
/// - a regular file (or a new one) is written to a temporary file beside
///   it and renamed into place;
/// - a symbolic link is followed, and its target replaced that way (the
///   link stays a link);
/// - anything else (a FIFO, a character device, `/dev/stdout`) is written
///   directly, as replacing it would break it; `-` is standard output.
///
/// Write errors come back as they are (ENOSPC from `/dev/full`, say).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)?;
        return out.flush();
    }
    match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() && !meta.is_dir() => {
            let mut file = std::fs::OpenOptions::new().write(true).open(path)?;
            file.write_all(bytes)?;
            file.flush()
        }
        Ok(_) => replace(&std::fs::canonicalize(path)?, bytes),
        Err(_) => replace(&link_target(path), bytes),
    }
}

/// Where a path that does not exist yet will be: the target of a dangling
/// symbolic link (followed to its end), else the path itself.
fn link_target(path: &Path) -> std::path::PathBuf {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::read_link(&current) {
            Ok(next) => {
                current = match current.parent() {
                    Some(parent) if next.is_relative() => parent.join(next),
                    _ => next,
                }
            }
            Err(_) => break,
        }
    }
    current
}

/// Writes a temporary file beside `path` and renames it into place.
fn replace(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let temp = temp_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

fn temp_path(path: &Path) -> std::path::PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// The kinds of file a picture is written as, chosen by the output's
/// extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG: colour as 8-bit sRGB, ids as 16-bit grey, shadow as 8-bit grey.
    Png,
    /// OpenEXR, 32-bit float: colour as linear, unclamped radiance (the
    /// HDR picture, no tone mapping); AOVs as their values.
    Exr,
}

/// What `--aov` (or colour, `None`) can be written as, for messages.
pub fn accepted(aov: Option<crate::abi::Aov>) -> &'static str {
    use crate::abi::Aov;
    match aov {
        None => ".png (8-bit sRGB) or .exr (linear float radiance, unclamped)",
        Some(Aov::Id) => ".png (16-bit grey ids) or .exr (float ids)",
        Some(Aov::Shadow) => ".png (8-bit grey) or .exr (float shares)",
        Some(Aov::Depth | Aov::Normal) => ".exr (32-bit float; PNG cannot hold them)",
    }
}

/// The format for `path` and what is written: by its extension (any case);
/// a path without one (`-`, a device) gets the first format the picture
/// takes. Anything else is refused with the formats accepted.
pub fn format_for(path: &Path, aov: Option<crate::abi::Aov>) -> Result<Format, String> {
    use crate::abi::Aov;
    let float_only = matches!(aov, Some(Aov::Depth | Aov::Normal));
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        None => Ok(if float_only { Format::Exr } else { Format::Png }),
        Some("exr") => Ok(Format::Exr),
        Some("png") if !float_only => Ok(Format::Png),
        Some(other) => Err(format!(
            "{} cannot be written as .{other}: {} takes {}",
            path.display(),
            aov.map_or("a colour picture".to_string(), |a| format!("--aov {}", a.name())),
            accepted(aov)
        )),
    }
}

/// The picture as linear float RGB OpenEXR (non-finite values as 0),
/// written atomically.
pub fn write_exr(path: &Path, image: &FloatImage) -> std::io::Result<()> {
    let rgb: Vec<f32> = image
        .pixels
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]].map(|v| if v.is_finite() { v } else { 0.0 }))
        .collect();
    let mut bytes = Vec::new();
    image::Rgb32FImage::from_raw(image.width, image.height, rgb)
        .ok_or_else(|| std::io::Error::other("image buffer does not match its size"))?
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::OpenExr)
        .map_err(std::io::Error::other)?;
    write_atomic(path, &bytes)
}

/// Encodes the image as 8-bit sRGB PNG, shown as `display` says, and
/// writes it atomically.
pub fn write_png(path: &Path, image: &FloatImage, display: &crate::ir::Display) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    image
        .shown(display)
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(std::io::Error::other)?;
    write_atomic(path, &bytes)
}

/// An AOV as a file: as PNG, id as 16-bit grey and shadow as 8-bit grey;
/// as OpenEXR, every AOV as 32-bit float (a one-value AOV repeated in R, G
/// and B). Depth and normal are OpenEXR only ([`format_for`] refuses PNG).
/// `values` holds `channels` floats per pixel.
pub fn write_aov(
    path: &Path,
    format: Format,
    aov: crate::abi::Aov,
    width: u32,
    height: u32,
    values: &[f32],
    channels: usize,
) -> std::io::Result<()> {
    let pixel = |i: usize| &values[i * channels..i * channels + channels];
    let count = (width * height) as usize;
    let mut bytes = Vec::new();
    let mut cursor = std::io::Cursor::new(&mut bytes);
    let as_exr = format == Format::Exr || matches!(aov, crate::abi::Aov::Depth | crate::abi::Aov::Normal);
    let result = match aov {
        _ if as_exr => {
            let rgb: Vec<f32> = (0..count)
                .flat_map(|i| {
                    let p = pixel(i);
                    if channels >= 3 { [p[0], p[1], p[2]] } else { [p[0]; 3] }
                })
                .collect();
            image::Rgb32FImage::from_raw(width, height, rgb)
                .map(|img| img.write_to(&mut cursor, image::ImageFormat::OpenExr))
        }
        crate::abi::Aov::Id => {
            let ids: Vec<u16> = (0..count).map(|i| pixel(i)[0].clamp(0.0, u16::MAX as f32).round() as u16).collect();
            image::ImageBuffer::<image::Luma<u16>, _>::from_raw(width, height, ids)
                .map(|img| img.write_to(&mut cursor, image::ImageFormat::Png))
        }
        crate::abi::Aov::Shadow => {
            let shares: Vec<u8> = (0..count).map(|i| (pixel(i)[0].clamp(0.0, 1.0) * 255.0).round() as u8).collect();
            image::GrayImage::from_raw(width, height, shares)
                .map(|img| img.write_to(&mut cursor, image::ImageFormat::Png))
        }
        crate::abi::Aov::Depth | crate::abi::Aov::Normal => unreachable!("written as OpenEXR above"),
    };
    match result {
        Some(Ok(())) => write_atomic(path, &bytes),
        Some(Err(e)) => Err(std::io::Error::other(e)),
        None => Err(std::io::Error::other("AOV buffer does not match the image size")),
    }
}
