//! Adaptive anti-aliasing (docs/semantics.md §3.1): exactly the pixels
//! beside a known edge are refined, on the GPU and in the reference; the
//! adaptive picture is the fixed-sample picture, its first quarter, or the
//! one-sample picture.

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
    let adaptive = compile(&wall(0.5 * pixel, "samples: 32, adaptive: true"));
    let (reference, refined) = quadray::reference::render_counted(&adaptive.ir, &Default::default());
    // Their samples agree (each column lies on one side): no pixel takes all 32.
    let two_columns = Some(quadray::adaptive::Refined { pixels: 2 * H as usize, all: 0 });
    assert_eq!(refined, two_columns, "the reference refines columns 4 and 5");
    for y in 0..H {
        for x in 0..W {
            let want = if x <= 4 { 1.0 } else { 0.0 };
            assert_eq!(reference.rgb(x, y)[0], want, "reference ({x}, {y})");
        }
    }
    let Some(gpu) = common::gpu() else { return };
    let rendered = quadray::render_counted(gpu, &adaptive.validated.module, &adaptive.abi, Default::default()).unwrap();
    assert_eq!(rendered.refined, two_columns, "the GPU refines columns 4 and 5");
    assert_eq!(rendered.image.pixels, reference.pixels);
}

/// Whether pixel `i` of `a` is within `tolerance` of `b`'s on every channel.
fn near(a: &FloatImage, b: &FloatImage, i: usize, tolerance: f32) -> bool {
    (0..3).all(|c| (a.pixels[i * 4 + c] - b.pixels[i * 4 + c]).abs() <= tolerance)
}

/// The first `run` of a picture's `samples` samples at each pixel, each
/// with the cone of `samples` (§3.1's second pass), in the reference.
fn first_samples(module: &quadray::ir::Module, run: u32, samples: u32) -> FloatImage {
    let (image, camera) = (&module.image, &module.camera);
    let cone = quadray::reference::Cone {
        start: image.cone_start(camera, samples),
        spread: image.cone_spread(camera, samples),
    };
    let pattern = |px, py, out: &mut Vec<quadray::reference::Sample>| {
        out.extend((0..run).map(|i| quadray::reference::Sample {
            offset: image.sample_offset(px, py, i),
            lens: image.lens_offset(px, py, i),
            light: image.light_jitter(px, py, i),
        }))
    };
    quadray::reference::render_offsets(module, &Default::default(), cone, &pattern)
}

/// On the showcase (its glass, mirror cone, shadows and far floor), each
/// pixel of the adaptive picture at 32 samples is the 32-sample value, the
/// value of the first 8 of them (the second pass, where they agree) or the
/// one-sample value, in every renderer that refines.
#[test]
fn adaptive_pixels_are_the_fixed_picture_its_first_quarter_or_the_centre() {
    let source = std::fs::read_to_string(common::root().join("scenes/showcase.ron")).unwrap();
    let size = |image: &str| source.replace("image: (width: 640, height: 480, samples: 1)", image);
    let adaptive = compile(&size("image: (width: 80, height: 60, samples: 32, adaptive: true)"));
    let fixed = compile(&size("image: (width: 80, height: 60, samples: 32)"));
    let one = compile(&size("image: (width: 80, height: 60, samples: 1)"));
    let (picture, refined) = quadray::reference::render_counted(&adaptive.ir, &Default::default());
    let fixed_picture = quadray::reference::render(&fixed.ir, &Default::default());
    let one_picture = quadray::reference::render(&one.ir, &Default::default());
    let quarter_picture = first_samples(&adaptive.ir, 8, 32);
    let refined = refined.unwrap();
    assert!(refined.pixels > 100 && refined.pixels < 80 * 60, "{refined:?}");
    assert!(refined.all > 20 && refined.all < refined.pixels, "{refined:?}");
    // The reference averages its rays' f32 values in f32 when adaptive, in f64 when fixed.
    let (mut at_all, mut at_quarter) = (0, 0);
    for i in 0..80 * 60 {
        if near(&picture, &one_picture, i, 0.0) {
            continue;
        }
        if near(&picture, &fixed_picture, i, 2e-6) {
            at_all += 1;
        } else if near(&picture, &quarter_picture, i, 2e-6) {
            at_quarter += 1;
        } else {
            panic!("reference pixel {i}: {:?} is none of the three values", &picture.pixels[i * 4..i * 4 + 3]);
        }
    }
    // A refined pixel's value may equal its centre's (a flat pixel beside an
    // edge), and a flat pixel's 8 samples their 32's.
    assert!(at_all + at_quarter <= refined.pixels, "{at_all}, {at_quarter}, {refined:?}");
    assert!(at_quarter * 2 >= refined.pixels - refined.all, "{at_quarter} of {refined:?}");
    let Some(gpu) = common::gpu() else { return };
    // Point-sampled textures, so that the first 8 of 32 samples are the 8-sample picture.
    let point = Some(quadray::scene::TextureFilter::Point);
    // Both kernel forms key their trees (the unrolled recursion, the loop).
    for kernel in [KernelChoice::Unrolled, KernelChoice::Looped] {
        let options = CompileOptions {
            texture_filter: point,
            passes: PassOptions { kernel, ..Default::default() },
            ..Default::default()
        };
        let form = |image: &str| {
            quadray::compile_source(&size(image), "showcase.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
        };
        let adaptive = form("image: (width: 80, height: 60, samples: 32, adaptive: true)");
        let (module, abi) = (&adaptive.validated.module, &adaptive.abi);
        let rendered = quadray::render_counted(gpu, module, abi, Default::default()).unwrap();
        let render = |image: &str| quadray::render(gpu, &form(image), Default::default()).unwrap();
        let gpu_fixed = render("image: (width: 80, height: 60, samples: 32)");
        let gpu_quarter = render("image: (width: 80, height: 60, samples: 8)");
        let gpu_one = render("image: (width: 80, height: 60, samples: 1)");
        let gpu_refined = rendered.refined.unwrap();
        // The GPU decides from its own f32 passes: the same pixels as the reference but for a few.
        let refined = quadray::reference::render_counted(&adaptive.ir, &Default::default()).1.unwrap();
        let close = |a: usize, b: usize| a.abs_diff(b) * 50 <= b;
        assert!(
            close(gpu_refined.pixels, refined.pixels) && close(gpu_refined.all, refined.all),
            "{kernel:?}: GPU {gpu_refined:?}, reference {refined:?}"
        );
        let mixed = (0..80 * 60)
            .filter(|&i| {
                let p = &rendered.image;
                !near(p, &gpu_fixed, i, 1e-5) && !near(p, &gpu_quarter, i, 1e-5) && !near(p, &gpu_one, i, 1e-5)
            })
            .count();
        assert_eq!(mixed, 0, "{kernel:?}: pixels that are neither the 32-, the 8- nor the one-sample value");
    }
}
