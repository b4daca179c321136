//! Arbitrary output values through each pixel's centre: per-pixel facts of
//! the primary hit, compared exactly rather than as colours.

use super::intersect::intersect;
use super::primary_ray;
use super::shade::{LightAt, light_at};
use crate::ir;
use rayon::prelude::*;

/// Which value: the crate's [`crate::abi::Aov`], the same one the GPU renders,
/// so the two can be compared directly. Shadow is the share of lights that
/// light the hit (N·L > 0 and shadow ray unblocked, as in shading).
pub use crate::abi::Aov;

fn channels(aov: Aov) -> u32 {
    if aov == Aov::Normal { 3 } else { 1 }
}

/// `channels` f32 values per pixel, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct AovImage {
    /// Pixels per row.
    pub width: u32,
    /// Rows of pixels.
    pub height: u32,
    /// Values per pixel: 3 for the normal, else 1.
    pub channels: u32,
    /// width × height × channels values; 0 where the primary ray misses.
    pub data: Vec<f32>,
}

/// One AOV through every pixel centre, whatever the scene's sample count,
/// traced in the frame centred on the eye (as [`super::render`]).
pub fn render_aov(module: &ir::Module, aov: Aov) -> AovImage {
    let module = &module.centred_on_eye();
    let (width, height, channels) = (module.image.width, module.image.height, channels(aov));
    let row_len = width as usize * channels as usize;
    let mut data = vec![0.0f32; row_len * height as usize];
    if row_len > 0 {
        data.par_chunks_mut(row_len).enumerate().for_each(|(py, row)| {
            for (px, out) in row.chunks_exact_mut(channels as usize).enumerate() {
                pixel(module, aov, px as u32, py as u32, out);
            }
        });
    }
    AovImage { width, height, channels, data }
}

fn pixel(module: &ir::Module, aov: Aov, px: u32, py: u32, out: &mut [f32]) {
    let ray = primary_ray(&module.camera, &module.image, px, py, &super::Sample::CENTRE);
    let Some(hit) = intersect(module, &ray, 0.0) else {
        return; // zeros
    };
    match aov {
        Aov::Id => out[0] = (hit.object + 1) as f32,
        Aov::Depth => out[0] = hit.t as f32,
        Aov::Normal => {
            out.copy_from_slice(&[hit.normal.x as f32, hit.normal.y as f32, hit.normal.z as f32]);
        }
        Aov::Shadow => {
            let lights = &module.lights;
            out[0] = if lights.is_empty() {
                1.0
            } else {
                let p = ray.at(hit.t);
                let n = if hit.normal.dot(ray.dir) < 0.0 { hit.normal } else { -hit.normal };
                let reaches = |l: &&ir::Light| matches!(light_at(module, l, p, n, (0.5, 0.5)), LightAt::Reaches(..));
                let lit: f64 = lights.iter().filter(reaches).map(ir::Light::share).sum();
                (lit / lights.iter().map(ir::Light::share).sum::<f64>()) as f32
            };
        }
    }
}
