//! Adaptive anti-aliasing (docs/semantics.md §3.1): exactly the pixels
//! beside a known edge are refined, on the GPU and in the reference; the
//! adaptive picture is the fixed-sample picture there and the one-sample
//! picture elsewhere.

mod common;

use quadray::CompileOptions;
use quadray::image_io::FloatImage;
use quadray::passes::{KernelChoice, PassOptions};

const W: u32 = 9;
const H: u32 = 7;

/// The cut wall at W×H with the given image fields.
fn wall(c: f64, image: &str) -> String {
    common::cut_wall(c, &format!("width: {W}, height: {H}, {image}"))
}

fn compile(source: &str) -> quadray::Compiled {
    quadray::compile_source(source, "wall.ron", &CompileOptions::default()).unwrap_or_else(|e| panic!("{}", e.report()))
}

/// The wall's edge half a pixel right of the middle column's centre: the
/// middle column (4) is lit at its centre, column 5 is not, so those two
/// columns, every row, and nothing else differ from a neighbour.
#[test]
fn exactly_the_pixels_beside_the_edge_are_refined() {
    // One pixel at the wall spans 2·5·tan 25° / H.
    let pixel = 2.0 * 5.0 * 25f64.to_radians().tan() / f64::from(H);
    let adaptive = compile(&wall(0.5 * pixel, "samples: 16, adaptive: true"));
    let (reference, refined) = quadray::reference::render_counted(&adaptive.ir, &Default::default());
    assert_eq!(refined, Some(2 * H as usize), "the reference refines columns 4 and 5");
    for y in 0..H {
        for x in 0..W {
            let want = if x <= 4 { 1.0 } else { 0.0 };
            assert_eq!(reference.rgb(x, y)[0], want, "reference ({x}, {y})");
        }
    }
    let Some(gpu) = common::gpu() else { return };
    let rendered = quadray::render_counted(gpu, &adaptive.validated.module, &adaptive.abi, Default::default()).unwrap();
    assert_eq!(rendered.refined, Some(2 * H as usize), "the GPU refines columns 4 and 5");
    assert_eq!(rendered.image.pixels, reference.pixels);
}

fn max_difference(a: &FloatImage, b: &FloatImage, keep: impl Fn(usize) -> bool) -> f32 {
    let pixels = a.pixels.chunks_exact(4).zip(b.pixels.chunks_exact(4)).enumerate();
    pixels
        .filter(|(i, _)| keep(*i))
        .flat_map(|(_, (p, q))| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f32::max)
}

/// On the showcase (its glass, mirror cone, shadows and far floor), the
/// adaptive picture is the 16-sample one where it refined and the
/// one-sample one elsewhere, in every renderer that refines.
#[test]
fn refined_pixels_are_the_fixed_picture_and_the_rest_the_one_sample_picture() {
    let source = std::fs::read_to_string(common::root().join("scenes/showcase.ron")).unwrap();
    let size = |image: &str| source.replace("image: (width: 640, height: 480, samples: 1)", image);
    let adaptive = compile(&size("image: (width: 80, height: 60, samples: 16, adaptive: true)"));
    let fixed = compile(&size("image: (width: 80, height: 60, samples: 16)"));
    let one = compile(&size("image: (width: 80, height: 60, samples: 1)"));
    let (picture, refined) = quadray::reference::render_counted(&adaptive.ir, &Default::default());
    let fixed_picture = quadray::reference::render(&fixed.ir, &Default::default());
    let one_picture = quadray::reference::render(&one.ir, &Default::default());
    let refined = refined.unwrap();
    assert!(refined > 100 && refined < 80 * 60, "{refined} pixels refined");
    // Refined: the 16-sample value; kept: the centre's.
    let is_refined: Vec<bool> =
        (0..80 * 60).map(|i| picture.pixels[i * 4..i * 4 + 3] != one_picture.pixels[i * 4..i * 4 + 3]).collect();
    assert_eq!(max_difference(&picture, &fixed_picture, |i| is_refined[i]), 0.0);
    assert_eq!(max_difference(&picture, &one_picture, |i| !is_refined[i]), 0.0);
    let Some(gpu) = common::gpu() else { return };
    // Both kernel forms key their trees (the unrolled recursion, the loop).
    for kernel in [KernelChoice::Unrolled, KernelChoice::Looped] {
        let options = CompileOptions { passes: PassOptions { kernel, ..Default::default() }, ..Default::default() };
        let form = |image: &str| {
            quadray::compile_source(&size(image), "showcase.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
        };
        let adaptive = form("image: (width: 80, height: 60, samples: 16, adaptive: true)");
        let (module, abi) = (&adaptive.validated.module, &adaptive.abi);
        let rendered = quadray::render_counted(gpu, module, abi, Default::default()).unwrap();
        let gpu_fixed = quadray::render(gpu, &form("image: (width: 80, height: 60, samples: 16)"), Default::default());
        let gpu_one = quadray::render(gpu, &form("image: (width: 80, height: 60, samples: 1)"), Default::default());
        let (gpu_fixed, gpu_one) = (gpu_fixed.unwrap(), gpu_one.unwrap());
        let gpu_refined = rendered.refined.unwrap();
        // The GPU decides from its own f32 first pass: the same pixels but for a few.
        assert!(gpu_refined.abs_diff(refined) * 100 <= refined, "{kernel:?}: GPU {gpu_refined}, reference {refined}");
        let mut mixed = 0;
        for i in 0..80 * 60 {
            let p = &rendered.image.pixels[i * 4..i * 4 + 3];
            let near = |q: &[f32]| p.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-5);
            if !near(&gpu_fixed.pixels[i * 4..i * 4 + 3]) && !near(&gpu_one.pixels[i * 4..i * 4 + 3]) {
                mixed += 1;
            }
        }
        assert_eq!(mixed, 0, "{kernel:?}: pixels that are neither the 16-sample nor the one-sample value");
    }
}
