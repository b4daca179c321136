//! Adaptive anti-aliasing (docs/semantics.md §3.1): which pixels of a first
//! pass, one sample at each centre, are refined with the scene's samples.
//! The GPU path (`pipeline`) and the reference both decide here.

use crate::image_io::srgb8;
use crate::ir::Display;

/// Which pixels an adaptive render refines, from the first pass's linear
/// RGBA `colours` and discontinuity `keys` (ir::key_step), row-major: those
/// whose key differs from a 4-neighbour's, or whose 8-bit sRGB colour, as
/// `display` shows it, differs from one's by more than `threshold` (in
/// [0, 1] units of 8-bit levels) on some channel.
pub fn refine_mask(
    width: u32,
    height: u32,
    colours: &[f32],
    keys: &[u32],
    threshold: f64,
    display: &Display,
) -> Vec<bool> {
    let (w, h) = (width as usize, height as usize);
    let levels: Vec<[i32; 3]> =
        colours.chunks_exact(4).map(|p| [0, 1, 2].map(|c| i32::from(srgb8(display.map(p[c]))))).collect();
    let limit = threshold * 255.0;
    let differs = |a: usize, b: usize| {
        keys[a] != keys[b] || (0..3).any(|c| f64::from((levels[a][c] - levels[b][c]).abs()) > limit)
    };
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (x > 0 && differs(i, i - 1))
                || (x + 1 < w && differs(i, i + 1))
                || (y > 0 && differs(i, i - w))
                || (y + 1 < h && differs(i, i + w))
        })
        .collect()
}
