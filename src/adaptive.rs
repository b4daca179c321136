//! Adaptive anti-aliasing (docs/semantics.md §3.1): which pixels of a first
//! pass, one sample at each centre, are refined, with how many of the
//! scene's samples, and how their samples make the picture. The GPU path
//! (`pipeline`, the generic shader) and the reference all decide here; the
//! page follows the same rules in host.js.
//!
//! A pass after the first traces a [`Batch`]: a list of pixels and a run of
//! their samples. The second pass traces the first [`first_run`] of the N
//! samples of every pixel the first pass marks; where those are fewer than
//! N and disagree, a third traces the rest.

use crate::image_io::srgb8;
use crate::ir::Display;

/// Pixels a pass after the first traces, and which of their samples:
/// samples `first .. first + count` of each, in the order of §3.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Batch {
    /// Image indices (y·width + x), ascending.
    pub pixels: Vec<u32>,
    /// The index of the first sample traced.
    pub first: u32,
    /// Samples traced a pixel.
    pub count: u32,
}

impl Batch {
    /// The words of an adaptive shader's refine list for this batch
    /// ([`crate::abi::ADAPTIVE`]): n, first, count, then the n pixels.
    pub fn words(&self) -> Vec<u32> {
        [self.pixels.len() as u32, self.first, self.count].into_iter().chain(self.pixels.iter().copied()).collect()
    }

    /// The refine list of a first pass: no pixel listed.
    pub const FIRST_PASS: [u32; 3] = [0, 0, 0];

    /// One invocation a sample.
    pub fn invocations(&self) -> u32 {
        self.pixels.len() as u32 * self.count
    }
}

/// A traced batch: its samples' linear RGBA, `count` a pixel in list
/// order, each with alpha 1 + its key (0 if its tree was cut).
#[derive(Debug, Clone)]
pub struct Traced {
    /// What was traced.
    pub batch: Batch,
    /// The samples' values, 4 floats each.
    pub values: Vec<f32>,
}

/// All the passes of an adaptive picture.
#[derive(Debug, Clone)]
pub struct Passes {
    /// The first pass's pixels: linear RGBA, alpha 1 + the pixel's key
    /// (0 if cut).
    pub first: Vec<f32>,
    /// The later passes, in order.
    pub traced: Vec<Traced>,
}

/// How many pixels an adaptive picture refined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Refined {
    /// Pixels the second pass traced.
    pub pixels: usize,
    /// Of those, the pixels that took all the samples (the third pass).
    pub all: usize,
}

/// The samples the second pass gives a refined pixel out of `samples`:
/// a quarter of them (rounded down) from 32 samples up, else all of them
/// (§3.1). Measured on showcase.ron at 320×240 (`examples/adaptive.rs`):
/// at 64 samples, 16 first then the rest where they disagree took 18 %
/// less time than 64 at once for 0.05/255 more error; at 16 samples, 8
/// first saved no time (+0.1/255) and 4 first saved 15 % for +0.8/255: a
/// few samples miss the slivers of edges and highlights they should see.
pub fn first_run(samples: u32) -> u32 {
    if samples >= 32 { samples / 4 } else { samples }
}

/// An adaptive picture's rules: its size, samples, threshold and display.
#[derive(Debug, Clone, Copy)]
pub struct Plan<'a> {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples of a pixel refined in full.
    pub samples: u32,
    /// The colour threshold in [0, 1] (1: keys alone).
    pub threshold: f64,
    /// How the picture is shown: the levels the threshold compares.
    pub display: &'a Display,
}

impl<'a> Plan<'a> {
    /// The plan of an adaptive image; None when `image` is not adaptive.
    pub fn of(image: &'a crate::ir::Image) -> Option<Self> {
        let threshold = image.adaptive?;
        Some(Plan {
            width: image.width,
            height: image.height,
            samples: image.samples,
            threshold,
            display: &image.display,
        })
    }

    /// The batch the next pass traces, from the first pass's pixels as
    /// the colour test reads them (linear RGBA, alpha 1 + key: the flat
    /// picture where the scene has one, [`crate::ir::Module::tests_flat_colour`],
    /// else the picture) and the passes traced since; None when the
    /// picture is done.
    pub fn next(&self, first: &[f32], traced: &[Traced]) -> Option<Batch> {
        let run = first_run(self.samples);
        let batch = match traced {
            [] => {
                let keys: Vec<u32> = first.chunks_exact(4).map(key).collect();
                let mask = refine_mask(self.width, self.height, first, &keys, self.threshold, self.display);
                Batch { pixels: (0..mask.len() as u32).filter(|&i| mask[i as usize]).collect(), first: 0, count: run }
            }
            [second] if run < self.samples => {
                let run = run as usize;
                let pixels = second.batch.pixels.iter().zip(second.values.chunks_exact(4 * run));
                let rest = pixels.filter(|&(&i, values)| self.disagree(key(&first[4 * i as usize..][..4]), values));
                Batch { pixels: rest.map(|(&i, _)| i).collect(), first: run as u32, count: self.samples - run as u32 }
            }
            _ => return None,
        };
        (!batch.pixels.is_empty()).then_some(batch)
    }

    /// Whether a pixel with centre key `centre` and second-pass `samples`
    /// takes the rest of its samples: their keys and the centre's are not
    /// all one, or their 8-bit levels span more than threshold·255 on
    /// some channel.
    fn disagree(&self, centre: u32, samples: &[f32]) -> bool {
        let limit = self.threshold * 255.0;
        let levels: Vec<[i32; 3]> = samples.chunks_exact(4).map(|p| self.levels(p)).collect();
        samples.chunks_exact(4).any(|p| key(p) != centre)
            || (0..3).any(|c| {
                let (lo, hi) = levels.iter().fold((i32::MAX, i32::MIN), |(lo, hi), l| (lo.min(l[c]), hi.max(l[c])));
                f64::from(hi - lo) > limit
            })
    }

    fn levels(&self, p: &[f32]) -> [i32; 3] {
        levels(self.display, p)
    }

    /// How many pixels the later passes of `passes` traced.
    pub fn refined(&self, passes: &Passes) -> Refined {
        let count = |k: usize| passes.traced.get(k).map_or(0, |t| t.batch.pixels.len());
        let all = if first_run(self.samples) == self.samples { count(0) } else { count(1) };
        Refined { pixels: count(0), all }
    }

    /// The picture: the first pass, each refined pixel replaced by the
    /// average of the samples traced for it, summed in order in f32 and
    /// multiplied by 1/n in f32 (n the samples it took) as the fixed-sample
    /// shader averages; alpha 1, or 0 where some pass was cut.
    pub fn picture(&self, passes: Passes) -> Vec<f32> {
        let Passes { mut first, traced } = passes;
        for pixel in first.chunks_exact_mut(4) {
            pixel[3] = if pixel[3] == 0.0 { 0.0 } else { 1.0 };
        }
        let Some(second) = traced.first() else { return first };
        let third = traced.get(1);
        let mut rest = third.map(|t| t.batch.pixels.iter().zip(t.values.chunks_exact(4 * t.batch.count as usize)));
        let mut next_rest = rest.as_mut().and_then(|r| r.next());
        let run = second.batch.count as usize;
        for (&i, values) in second.batch.pixels.iter().zip(second.values.chunks_exact(4 * run)) {
            let mut sum = [0.0f32; 3];
            let mut cut = false;
            let mut n = run;
            let mut add = |samples: &[f32]| {
                for sample in samples.chunks_exact(4) {
                    cut |= sample[3] == 0.0;
                    for c in 0..3 {
                        sum[c] += sample[c];
                    }
                }
            };
            add(values);
            if let Some((&j, more)) = next_rest.filter(|(j, _)| **j == i) {
                debug_assert_eq!(j, i);
                add(more);
                n += more.len() / 4;
                next_rest = rest.as_mut().and_then(|r| r.next());
            }
            let inv = (1.0 / n as f64) as f32;
            let at = i as usize * 4;
            first[at..at + 3].copy_from_slice(&sum.map(|v| v * inv));
            if cut {
                first[at + 3] = 0.0;
            }
        }
        first
    }
}

/// A linear RGBA value's 8-bit sRGB levels as `display` shows it.
fn levels(display: &Display, p: &[f32]) -> [i32; 3] {
    [0, 1, 2].map(|c| i32::from(srgb8(display.map(p[c]))))
}

/// The key in a value's alpha (1 + key; 0 if cut).
fn key(p: &[f32]) -> u32 {
    (p[3] - 1.0).max(0.0) as u32
}

/// Which pixels an adaptive render refines, from the first pass's linear
/// RGBA `colours` as the colour test reads them (its flat picture where it
/// has one, §3.1) and discontinuity `keys` (ir::key_step), row-major: those
/// whose key differs from a 4-neighbour's, or whose 8-bit sRGB colour, as
/// `display` shows it, bends by more than `threshold` (in [0, 1] units of
/// 8-bit levels) on some channel along its row or its column: the second
/// difference |c(x−1) − 2c(x) + c(x+1)|. A pixel on the image's border
/// takes its inward neighbour's (on an axis two pixels long, their
/// difference).
///
/// A centre sample is its pixel's box average wherever the colour is
/// linear across the pixel, and misses it by about a 24th of the second
/// difference where it bends: a gradient is left alone, and a step, a line
/// or a highlight's rim (a second difference the size of the step) is
/// refined on both its sides.
pub fn refine_mask(
    width: u32,
    height: u32,
    colours: &[f32],
    keys: &[u32],
    threshold: f64,
    display: &Display,
) -> Vec<bool> {
    let (w, h) = (width as usize, height as usize);
    let levels: Vec<[i32; 3]> = colours.chunks_exact(4).map(|p| levels(display, p)).collect();
    let limit = threshold * 255.0;
    // Whether the colour bends past the limit at coordinate t of an axis n
    // pixels long whose pixel s is image index start + s·stride.
    let bends = |t: usize, n: usize, start: usize, stride: usize| {
        let m = if n >= 3 { t.clamp(1, n - 2) } else { t };
        let at = |s: usize| start + s * stride;
        let (a, b, c) = (at(m.saturating_sub(1)), at(m), at((m + 1).min(n - 1)));
        (0..3).any(|k| f64::from((levels[a][k] - 2 * levels[b][k] + levels[c][k]).abs()) > limit)
    };
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let differs = |j: usize| keys[j] != keys[i];
            (x > 0 && differs(i - 1))
                || (x + 1 < w && differs(i + 1))
                || (y > 0 && differs(i - w))
                || (y + 1 < h && differs(i + w))
                || bends(x, w, y * w, 1)
                || bends(y, h, x, w)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(rgb: f32, key: u32) -> [f32; 4] {
        [rgb, rgb, rgb, 1.0 + key as f32]
    }

    fn samples(values: &[[f32; 4]]) -> Vec<f32> {
        values.concat()
    }

    /// The linear value whose 8-bit sRGB level is `level` (§9's decode).
    fn linear(level: u8) -> [f32; 4] {
        let v = f64::from(level) / 255.0;
        let l = if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) };
        assert_eq!(srgb8(l as f32), level);
        [l as f32, l as f32, l as f32, 1.0]
    }

    fn row(levels: &[u8], threshold: f64) -> Vec<bool> {
        let colours = samples(&levels.iter().map(|&l| linear(l)).collect::<Vec<_>>());
        refine_mask(levels.len() as u32, 1, &colours, &vec![0; levels.len()], threshold, &Display::default())
    }

    /// At 0.1 (25.5 levels): a gradient of 40 levels a pixel is left alone,
    /// border pixels included; a step of 30 is refined on both its sides;
    /// a bend of 20 is not, and is at 0.05.
    #[test]
    fn the_colour_test_refines_where_the_colour_bends() {
        assert_eq!(row(&[0, 40, 80, 120, 160, 200, 240], 0.1), [false; 7]);
        assert_eq!(row(&[100, 100, 100, 130, 130, 130, 130], 0.1), [false, false, true, true, false, false, false]);
        assert_eq!(row(&[100, 130, 130, 130], 0.1), [true, true, false, false], "at the border");
        assert_eq!(row(&[0, 40, 100, 160, 220], 0.1), [false; 5], "a bend of 20");
        assert_eq!(
            row(&[0, 40, 100, 160, 220], 0.05),
            [true, true, false, false, false],
            "the bend at 1, and 0 takes it"
        );
        assert_eq!(row(&[100, 130], 0.1), [true, true], "two pixels: their difference");
    }

    /// A 3×1 picture at 32 samples whose middle pixel differs: the second
    /// pass takes all three (each differs from a neighbour) with 8 samples,
    /// the third only the pixels whose samples disagree, with the other 24.
    #[test]
    fn the_third_pass_takes_the_pixels_whose_samples_disagree() {
        let display = Display::default();
        let plan = Plan { width: 3, height: 1, samples: 32, threshold: 0.05, display: &display };
        let first = samples(&[value(0.0, 1), value(1.0, 2), value(0.0, 1)]);
        let second = plan.next(&first, &[]).unwrap();
        assert_eq!(second, Batch { pixels: vec![0, 1, 2], first: 0, count: 8 });
        // Pixel 0's samples agree; one of pixel 1's meets another key; pixel 2's colours span 0.5.
        let mut one = vec![value(1.0, 2); 8];
        one[3] = value(1.0, 3);
        let mut two = vec![value(0.0, 1); 8];
        two[5] = value(0.5, 1);
        let values = samples(&[vec![value(0.0, 1); 8], one, two].concat());
        let traced = vec![Traced { batch: second, values }];
        let third = plan.next(&first, &traced).unwrap();
        assert_eq!(third, Batch { pixels: vec![1, 2], first: 8, count: 24 });
        let mut rest = vec![value(1.0, 2); 48];
        rest[47] = value(0.0, 1);
        let traced = vec![traced[0].clone(), Traced { batch: third, values: samples(&rest) }];
        assert_eq!(plan.next(&first, &traced), None);
        let passes = Passes { first, traced };
        assert_eq!(plan.refined(&passes), Refined { pixels: 3, all: 2 });
        let picture = plan.picture(passes);
        // Pixel 0 kept its first 8 samples' average.
        assert_eq!(picture[0], 0.0);
        // Pixel 1: all 32 samples are 1.
        assert_eq!(picture[4], 1.0);
        // Pixel 2: 0.5 and 23 ones (its 48th value is pixel 2's last), over 32.
        assert_eq!(picture[8], 23.5 / 32.0);
        assert!(picture.chunks_exact(4).all(|p| p[3] == 1.0));
    }

    /// Below 32 samples a refined pixel takes them all at once.
    #[test]
    fn fewer_samples_are_traced_at_once() {
        assert_eq!([1, 4, 16, 31, 32, 64, 255, 256].map(first_run), [1, 4, 16, 31, 8, 16, 63, 64]);
        let display = Display::default();
        let plan = Plan { width: 2, height: 1, samples: 16, threshold: 0.05, display: &display };
        let first = samples(&[value(0.0, 1), value(1.0, 2)]);
        let second = plan.next(&first, &[]).unwrap();
        assert_eq!(second, Batch { pixels: vec![0, 1], first: 0, count: 16 });
        let values = samples(&[vec![value(0.0, 1); 16], vec![value(1.0, 3); 16]].concat());
        let passes = Passes { first: first.clone(), traced: vec![Traced { batch: second, values }] };
        assert_eq!(plan.next(&passes.first, &passes.traced), None);
        assert_eq!(plan.refined(&passes), Refined { pixels: 2, all: 2 });
    }

    /// A cut sample marks its pixel cut.
    #[test]
    fn a_cut_sample_cuts_its_pixel() {
        let display = Display::default();
        let plan = Plan { width: 2, height: 1, samples: 4, threshold: 0.05, display: &display };
        let first = samples(&[value(0.0, 1), value(1.0, 2)]);
        let batch = plan.next(&first, &[]).unwrap();
        let mut values = vec![value(0.5, 1); 8];
        values[6][3] = 0.0;
        let picture = plan.picture(Passes { first, traced: vec![Traced { batch, values: samples(&values) }] });
        assert_eq!([picture[3], picture[7]], [1.0, 0.0]);
    }
}
