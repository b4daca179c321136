//! The converged reference a bench measures error against: the f64 CPU
//! render at 12 bounces and 16 × 16 jittered strata per pixel, 64 × 64 where
//! its estimated error passes 0.1 levels (a pattern independent of the
//! renderers' own, `reference::render_converged_refined`), rays
//! whose weight falls below 1e-4 not traced. Cached on disk, keyed by the scene's text, the image size and
//! the quadray version, so it is computed once.

use crate::Error;
use crate::abi::Aov;
use crate::image_io::FloatImage;
use std::hash::{Hash, Hasher};
use std::path::Path;

/// Bounces of the converged reference.
pub const REFERENCE_BOUNCES: u32 = 12;
/// Strata per side of each pixel of the converged reference: 256 samples.
pub const REFERENCE_STRATA: u32 = 16;
/// Strata per side of a pixel whose estimated error passes
/// [`REFERENCE_BOUND`]: 4,096 samples, which replace its 256.
pub const REFERENCE_FINE: u32 = 64;
/// The estimated error, in 8-bit levels of a displayed channel, past which
/// a pixel of the converged reference takes [`REFERENCE_FINE`] strata
/// (`reference::render_converged_refined`).
pub const REFERENCE_BOUND: f64 = 0.1;
/// Rays whose weight falls below this are not traced.
pub const REFERENCE_MIN_WEIGHT: f64 = 1e-4;

/// The converged colour image and the primary-hit ids.
pub struct ConvergedReference {
    /// The converged colour image.
    pub image: FloatImage,
    /// Object id + 1 of each pixel centre's primary hit, 0 for a miss.
    pub ids: Vec<f32>,
}

/// Loads the converged reference from `cache_dir`, or renders and stores it.
pub fn converged_reference(
    source: &str,
    name: &str,
    width: u32,
    height: u32,
    cache_dir: &Path,
) -> Result<ConvergedReference, Error> {
    // DefaultHasher::new() has fixed keys: the same text hashes the same way
    // in every run of one build; the version in the key covers the rest.
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    let fine = (REFERENCE_FINE, REFERENCE_BOUND.to_bits());
    (source, width, height, env!("CARGO_PKG_VERSION"), REFERENCE_BOUNCES, REFERENCE_STRATA, fine, "jittered")
        .hash(&mut hasher);
    let path = cache_dir.join(format!("reference-{:016x}.f32", hasher.finish()));
    let count = (width * height) as usize;
    if let Ok(bytes) = std::fs::read(&path) {
        if bytes.len() == count * 5 * 4 {
            let floats: Vec<f32> =
                bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
            let (pixels, ids) = floats.split_at(count * 4);
            let image = FloatImage { width, height, pixels: pixels.to_vec() };
            return Ok(ConvergedReference { image, ids: ids.to_vec() });
        }
    }
    let mut scene = crate::scene::parse(source, name)?;
    scene.image.width = width;
    scene.image.height = height;
    scene.max_bounces = REFERENCE_BOUNCES;
    scene.min_weight = REFERENCE_MIN_WEIGHT;
    let ir = crate::lower::lower(&scene).map_err(|error| Error::Lower { error, diagnostic: None })?;
    let reference = crate::reference::ReferenceOptions { progress: false };
    let (image, _) =
        crate::reference::render_converged_refined(&ir, REFERENCE_STRATA, REFERENCE_FINE, REFERENCE_BOUND, &reference);
    let ids = crate::reference::render_aov(&ir, Aov::Id).data;
    let bytes: Vec<u8> = image.pixels.iter().chain(&ids).flat_map(|v| v.to_le_bytes()).collect();
    let _ = std::fs::create_dir_all(cache_dir);
    let _ = crate::image_io::write_atomic(&path, &bytes);
    Ok(ConvergedReference { image, ids })
}
