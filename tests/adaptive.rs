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

/// A checkered floor and a striped ball, lit and shadowed, beside a chrome
/// ball that reflects them; `image` the image's fields, `checker` and
/// `stripes` the two textured materials' colour fields.
fn textured(image: &str, checker: &str, stripes: &str) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0.0, 2.0, 6.0), look_at: (0.0, 0.7, 0.0), fov_y: 50.0),
    image: (width: 40, height: 30, {image}),
    ambient: (0.1, 0.1, 0.1),
    lights: [Point(position: (3.0, 6.0, 4.0), color: (0.9, 0.9, 0.9))],
    materials: {{
        "floor": ({checker}, diffuse: 0.8, specular: 0.3, shininess: 20.0),
        "striped": ({stripes}, diffuse: 0.9),
        "chrome": (color: (0.9, 0.9, 0.9), diffuse: 0.1, specular: 0.8, shininess: 100.0, mirror: 0.7),
    }},
    objects: [
        (name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
        (name: "chrome", material: "chrome", shape: [Sphere(center: (-0.8, 1.0, 0.0), radius: 1.0)]),
        (name: "striped", material: "striped", shape: [Sphere(center: (1.4, 0.6, 1.0), radius: 0.6)]),
    ],
)"#
    )
}

/// The flat picture the colour test reads (docs/semantics.md §3.1) has
/// each primary hit's filtered texture at its mean: where the primary ray
/// meets the floor or the striped ball, it is the one-sample picture of
/// the scene with each texture replaced by its mean colour (worked out by
/// hand below); on the chrome ball, whose reflection keeps its textures,
/// it is the picture itself. In the reference, both compiled kernel forms
/// and the generic shader.
#[test]
fn the_flat_picture_has_each_primary_hits_texture_at_its_mean() {
    let checker = "texture: Checker(a: (0.9, 0.8, 0.7), b: (0.1, 0.2, 0.3), size: 0.5)";
    let stripes = "texture: Stripes(a: (0.8, 0.3, 0.1), b: (0.2, 0.5, 0.7), width: 0.2, axis: Y)";
    // Half of each texture's two colours.
    let (checker_mean, stripes_mean) = ("color: (0.5, 0.5, 0.5)", "color: (0.5, 0.4, 0.4)");
    let adaptive_source = textured("samples: 16, adaptive: true", checker, stripes);
    let means_source = textured("samples: 1", checker_mean, stripes_mean);
    let (adaptive, means) = (compile(&adaptive_source), compile(&means_source));
    // Object 2, the chrome ball, by the primary hit's id.
    let ids = quadray::reference::render_aov(&adaptive.ir, quadray::Aov::Id).data;
    let chrome: Vec<bool> = ids.iter().map(|&id| id == 2.0).collect();
    assert!(chrome.iter().filter(|&&c| c).count() > 50, "the chrome ball fills part of the view");
    // The largest difference of a channel from the expected picture.
    let worst = |tested: &[f32], colours: &[f32], means: &[f32]| {
        let pixels = tested.chunks_exact(4).zip(colours.chunks_exact(4)).zip(means.chunks_exact(4)).zip(&chrome);
        let apart = |(((t, c), m), &on_chrome): (((&[f32], &[f32]), &[f32]), &bool)| {
            let want = if on_chrome { c } else { m };
            (0..3).map(|k| (t[k] - want[k]).abs()).fold(0.0, f32::max)
        };
        pixels.map(apart).fold(0.0, f32::max)
    };

    // Above 16 samples the colour test reads the colour (ir::FLAT_MAX_SAMPLES).
    let many = compile(&textured("samples: 64, adaptive: true", checker, stripes));
    assert!(!many.abi.flat, "at 64 samples the shader writes a flat picture");
    assert_eq!(quadray::reference::first_pass(&many.ir, &Default::default()).tested, None);
    let first = quadray::reference::first_pass(&adaptive.ir, &Default::default());
    let tested = first.tested.expect("the scene filters its textures: the colour test reads a flat picture");
    let want = quadray::reference::render(&means.ir, &Default::default()).pixels;
    assert!(worst(&tested, &first.colours, &want) <= 1e-6, "reference: {}", worst(&tested, &first.colours, &want));
    // The textures show, directly and in the mirror: the picture is not the means'.
    let unlike = |a: &[f32], b: &[f32], on: bool| {
        (a.chunks_exact(4).zip(b.chunks_exact(4)).zip(&chrome))
            .any(|((p, q), &c)| c == on && (0..3).any(|k| (p[k] - q[k]).abs() > 0.05))
    };
    assert!(unlike(&first.colours, &want, false) && unlike(&first.colours, &want, true), "the textures vary");

    let Some(gpu) = common::gpu() else { return };
    let settings = Default::default();
    let seen = std::cell::RefCell::new(Vec::new());
    let mut next = |tested: &[f32], _: &[quadray::adaptive::Traced]| {
        *seen.borrow_mut() = tested.to_vec();
        None
    };
    for kernel in [KernelChoice::Unrolled, KernelChoice::Looped] {
        let options = CompileOptions { passes: PassOptions { kernel, ..Default::default() }, ..Default::default() };
        let form = |source: &str| {
            quadray::compile_source(source, "textured.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
        };
        let (adaptive, means) = (form(&adaptive_source), form(&means_source));
        assert!(adaptive.abi.flat, "{kernel:?}: the shader writes no flat picture");
        let want = quadray::render(gpu, &means, settings).unwrap().pixels;
        let (module, abi) = (&adaptive.validated.module, &adaptive.abi);
        let passes = quadray::gpu::render_adaptive(gpu, module, abi, settings, &mut next).unwrap();
        let error = worst(&seen.borrow(), &passes.first, &want);
        assert!(error <= 2e-5, "{kernel:?}: {error}");
    }
    let module = quadray::generic::generic_module(&adaptive.ir).unwrap();
    let pipeline = quadray::gpu::GenericPipeline::new(gpu, module).unwrap();
    let packed = quadray::generic::pack(&adaptive.ir);
    let passes = pipeline.render_adaptive(gpu, &packed.scene(), settings, &mut next).unwrap();
    let want = quadray::render(gpu, &means, settings).unwrap().pixels;
    let error = worst(&seen.borrow(), &passes.first, &want);
    assert!(error <= 2e-5, "generic: {error}");
}

/// A checkered wall filling the view, lit evenly: one object, no shadow,
/// so every key is one, and its flat picture is one colour. With the
/// texture filtered, no pixel is refined; point sampled, the colour test
/// reads the cells' steps and refines the pixels beside them, the same
/// ones on the GPU and in the reference.
#[test]
fn a_filtered_textures_steps_are_not_refined() {
    let source = |filter: &str| {
        format!(
            r#"Scene(
    camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
    image: (width: 32, height: 24, samples: 16, adaptive: true, texture_filter: {filter}),
    ambient: (0.2, 0.2, 0.2),
    lights: [Directional(direction: (0.0, 0.0, -1.0), color: (0.8, 0.8, 0.8))],
    materials: {{ "wall": (texture: Checker(a: (0.9, 0.9, 0.9), b: (0.1, 0.1, 0.1), size: 0.3), diffuse: 0.9) }},
    objects: [(name: "wall", material: "wall", shape: [Plane(normal: (0.0, 0.0, 1.0), offset: 0.0)])],
)"#
        )
    };
    let (filtered, point) = (compile(&source("Box")), compile(&source("Point")));
    let refined = |c: &quadray::Compiled| quadray::reference::render_counted(&c.ir, &Default::default()).1.unwrap();
    assert_eq!(refined(&filtered).pixels, 0, "the reference refines the filtered wall");
    let stepped = refined(&point);
    // The wall spans 3.64 units, 12 cells across and 9 down: most pixels lie beside a step.
    assert!(stepped.pixels > 32 * 24 / 4, "the reference refines {} pixels of the point-sampled wall", stepped.pixels);
    let Some(gpu) = common::gpu() else { return };
    let counted = |c: &quadray::Compiled| {
        quadray::render_counted(gpu, &c.validated.module, &c.abi, Default::default()).unwrap().refined.unwrap()
    };
    assert_eq!(counted(&filtered).pixels, 0, "the GPU refines the filtered wall");
    assert_eq!(counted(&point), stepped, "the GPU and the reference refine the point-sampled wall alike");
}
