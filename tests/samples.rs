//! The sample pattern (docs/semantics.md §3) against an implementation of
//! its definition written here, in every renderer: a wall whose left half is
//! cut away at x = 0 splits the middle column of an image of odd width
//! exactly at its pixels' centre line, so each of its pixels is lit by the
//! share of its samples whose x offset is below one half. The compiled
//! shader, the generic shader and the f64 reference must all give exactly
//! that share, row by row (each row hashes to other offsets).

mod common;

use quadray::CompileOptions;

/// The definition of §3, written again from the text.
fn offsets(px: u32, py: u32, n: u32) -> Vec<(f64, f64)> {
    fn pcg(v: u32) -> u32 {
        let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
        let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
        (word >> 22) ^ word
    }
    if n == 1 {
        return vec![(0.5, 0.5)];
    }
    let h = pcg(px ^ pcg(py));
    let (sx, sy) = (h, pcg(h));
    let step = |seed: u32, a: u32, i: u32| f64::from(seed.wrapping_add(i.wrapping_mul(a)) >> 8) / 16777216.0;
    (0..n).map(|i| (step(sx, 3242174889, i), step(sy, 2447445414, i))).collect()
}

const W: u32 = 5;
const H: u32 = 9;

/// The wall z <= 0, cut to x <= 0, seen face-on from z = 5.
fn scene(samples: u32) -> String {
    common::cut_wall(0.0, &format!("width: {W}, height: {H}, samples: {samples}"))
}

#[test]
fn every_renderer_takes_the_documented_samples() {
    let Some(gpu) = common::gpu() else { return };
    let mut problems = Vec::new();
    for n in [1, 2, 3, 7, 16, 61] {
        let source = scene(n);
        let compiled = quadray::compile_source(&source, "samples.ron", &CompileOptions::default())
            .unwrap_or_else(|e| panic!("{}", e.report()));
        let pictures = [
            ("compiled", quadray::render(gpu, &compiled, Default::default()).unwrap()),
            ("generic", quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap()),
            ("reference", quadray::reference::render(&compiled.ir, &Default::default())),
        ];
        for py in 0..H {
            let middle = W / 2;
            // x <= 0 is inside the cut (§2): an offset of exactly one half is lit.
            let lit = offsets(middle, py, n).iter().filter(|(x, _)| *x <= 0.5).count();
            let expected = lit as f32 / n as f32;
            for (renderer, image) in &pictures {
                for px in 0..W {
                    let want = match px.cmp(&middle) {
                        std::cmp::Ordering::Less => 1.0,
                        std::cmp::Ordering::Equal => expected,
                        std::cmp::Ordering::Greater => 0.0,
                    };
                    let got = image.rgb(px, py)[0];
                    if (got - want).abs() > 1e-6 {
                        problems.push(format!("{n} samples, {renderer}, pixel ({px}, {py}): {got}, not {want}"));
                    }
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The pattern's points spread over the pixel for any count, not only
/// squares: for N <= 256 points each half of the pixel, in x and in y,
/// holds N/2 of them within 3 points (independent uniform points would be
/// off by about √N/2, 8 at 256), and no two points coincide.
#[test]
fn the_offsets_cover_the_pixel_evenly_for_any_count() {
    let image = quadray::ir::Image {
        width: 64,
        height: 64,
        samples: 0,
        texture_filter: quadray::ir::TextureFilter::Point,
        adaptive: None,
        display: Default::default(),
    };
    for n in [2u32, 3, 5, 7, 12, 16, 33, 64, 100, 256] {
        let image = quadray::ir::Image { samples: n, ..image };
        for (px, py) in [(0, 0), (17, 3), (63, 41)] {
            let ours: Vec<(f64, f64)> = (0..n).map(|i| image.sample_offset(px, py, i)).collect();
            assert_eq!(ours, offsets(px, py, n), "the definition and quadray's pattern differ");
            for axis in 0..2 {
                let low = ours.iter().filter(|p| if axis == 0 { p.0 } else { p.1 } < 0.5).count() as f64;
                assert!((low - f64::from(n) / 2.0).abs() <= 3.0, "{n} samples at ({px}, {py}): {low} in one half");
            }
            for (i, a) in ours.iter().enumerate() {
                assert!((0.0..1.0).contains(&a.0) && (0.0..1.0).contains(&a.1));
                assert!(!ours[..i].contains(a), "{n} samples at ({px}, {py}): a repeated point");
            }
        }
    }
}

/// The bench's converged reference (jittered strata) is exact on the cut
/// wall for an even strata count: each column of strata lies wholly on
/// one side of the pixel's centre line, so the middle column is half lit.
#[test]
fn the_converged_reference_splits_the_cut_wall_exactly() {
    let compiled = quadray::compile_source(&scene(1), "samples.ron", &CompileOptions::default()).unwrap();
    for strata in [2, 4, 16] {
        let image = quadray::reference::render_converged(&compiled.ir, strata, &Default::default());
        for py in 0..H {
            assert_eq!(image.rgb(W / 2, py)[0], 0.5, "{strata}×{strata} strata, row {py}");
            assert_eq!((image.rgb(0, py)[0], image.rgb(W - 1, py)[0]), (1.0, 0.0));
        }
    }
}

/// The refined converged reference (the bench's) retraces exactly the
/// pixels whose sub-patterns disagree: with the wall's edge three quarters
/// into the middle column (the cut on the eye's side, so that its face is
/// out of sight), 4 × 4 strata give its parity groups means 1 and 1/2, so
/// that column alone takes 16 × 16 strata, of which 12 columns are lit:
/// 3/4 exactly. With the edge on the column's centre line every group holds
/// 1/2 and nothing is retraced.
#[test]
fn the_refined_reference_retraces_the_pixels_its_estimate_doubts() {
    let pixel = 2.0 * 5.0 * 25f64.to_radians().tan() / f64::from(H);
    for (cut, want, retraced) in [(0.25 * pixel, 0.75, H as usize), (0.0, 0.5, 0)] {
        let source = common::cut_wall(cut, &format!("width: {W}, height: {H}, samples: 1"));
        let compiled = quadray::compile_source(&source, "wall.ron", &CompileOptions::default()).unwrap();
        let (image, refined) =
            quadray::reference::render_converged_refined(&compiled.ir, 4, 16, 0.1, &Default::default());
        assert_eq!(refined, retraced, "cut {cut}");
        for py in 0..H {
            assert_eq!(image.rgb(W / 2, py)[0], want, "cut {cut}, row {py}");
            assert_eq!((image.rgb(0, py)[0], image.rgb(W - 1, py)[0]), (1.0, 0.0));
        }
    }
}
