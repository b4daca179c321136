//! Box-filtered textures (docs/semantics.md §5.1): the filter is the average
//! of the square wave, worked out here by quadrature; a far checker at one
//! sample is near the picture many point samples converge to, and far
//! nearer than the point-sampled one; every renderer filters alike; a
//! texture in object space keeps its phase 1e5 from the origin.

mod common;

use quadray::CompileOptions;
use quadray::image_io::FloatImage;
use quadray::ir::TextureFilter;

/// The mean of (−1)^⌊y⌋ over [x − w/2, x + w/2], by the midpoint rule.
fn square_wave_mean(x: f64, w: f64) -> f64 {
    let n = 200_000;
    let sum: f64 = (0..n)
        .map(|i| x - 0.5 * w + w * (i as f64 + 0.5) / n as f64)
        .map(|y| if y.floor().rem_euclid(2.0) == 0.0 { 1.0 } else { -1.0 })
        .sum();
    sum / n as f64
}

#[test]
fn the_box_is_the_square_wave_averaged() {
    for x in [0.0, 0.25, 0.9, 1.0, 1.5, -0.3, -2.75, 17.125] {
        for w in [0.002, 0.3, 1.0, 1.7, 2.0, 5.5, 40.0] {
            let got = quadray::reference::square_box(x, w);
            let want = square_wave_mean(x, w);
            assert!((got - want).abs() < 1e-4, "x {x}, w {w}: {got}, not {want}");
        }
    }
    // Below a thousandth of a cell, the point value.
    assert_eq!(quadray::reference::square_box(0.9995, 0.0005), 1.0);
    assert_eq!(quadray::reference::square_box(-0.5, 0.0), -1.0);
}

/// A unit checker, white and black, ambient-only (its colours are exact),
/// seen low over the floor and turned 30° from its rows, so that footprints
/// lie diagonally across the cells toward the horizon; a grey sky.
fn floor(filter: &str, samples: u32) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0.3, 1.0, 0.2), look_at: (10.3, 0.0, -17.12), fov_y: 40.0),
    image: (width: 64, height: 48, samples: {samples}, texture_filter: {filter}),
    max_bounces: 0,
    ambient: (1.0, 1.0, 1.0),
    background: (0.5, 0.5, 0.5),
    materials: {{ "floor": (texture: Checker(a: (1.0, 1.0, 1.0), b: (0.0, 0.0, 0.0), size: 1.0), diffuse: 0.0) }},
    objects: [(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)])],
)"#
    )
}

fn module(filter: &str, samples: u32) -> quadray::Compiled {
    quadray::compile_source(&floor(filter, samples), "floor.ron", &CompileOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.report()))
}

/// RMSE of linear radiance.
fn rmse(a: &FloatImage, b: &FloatImage) -> f64 {
    let n = a.pixels.len() as f64;
    (a.pixels.iter().zip(&b.pixels).map(|(x, y)| f64::from(x - y).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn a_filtered_far_checker_is_near_its_converged_picture_at_one_sample() {
    let point = module("Point", 1);
    let filtered = module("Box", 1);
    assert_eq!(filtered.ir.image.texture_filter, TextureFilter::Box);
    // The truth: 48 × 48 jittered point samples a pixel.
    let truth = quadray::reference::render_converged(&point.ir, 48, &Default::default());
    let point_error = rmse(&quadray::reference::render(&point.ir, &Default::default()), &truth);
    let box_error = rmse(&quadray::reference::render(&filtered.ir, &Default::default()), &truth);
    // Measured: 0.190 against 0.0161, near the truth's own noise.
    assert!(point_error > 0.1, "the point-sampled floor should alias: RMSE {point_error:.4}");
    assert!(box_error * 4.0 < point_error, "filtered {box_error:.4} against point {point_error:.4}");
}

#[test]
fn every_renderer_filters_alike() {
    let Some(gpu) = common::gpu() else { return };
    for samples in [1, 4] {
        let compiled = module("Box", samples);
        let reference = quadray::reference::render(&compiled.ir, &Default::default());
        let pictures = [
            ("compiled", quadray::render(gpu, &compiled, Default::default()).unwrap()),
            ("generic", quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap()),
        ];
        for (renderer, image) in &pictures {
            let error = rmse(image, &reference);
            assert!(error < 2e-3, "{renderer} at {samples} samples is {error:.5} from the reference");
        }
        // The point-sampled picture is further away than the renderers' own
        // disagreement, so the test sees the filter.
        let point = module("Point", samples);
        let point_picture = quadray::render(gpu, &point, Default::default()).unwrap();
        assert!(rmse(&point_picture, &reference) > 0.02, "{samples} samples");
    }
}

/// A turned, unevenly scaled box with a checker in its own space (§5),
/// seen from a camera that moves with it: at (30000, −12000, 80000) the
/// picture is the one at the origin, in the reference and on the GPU, the
/// texture's phase split off in f64 (whole cells from the frame's origin
/// mapped into the object's space) rather than rounded away in f32.
#[test]
fn an_object_space_texture_keeps_its_phase_far_from_the_origin() {
    let scene = |[x, y, z]: [f64; 3]| {
        format!(
            r#"Scene(
                camera: (eye: ({}, {}, {}), look_at: ({x}, {}, {z}), fov_y: 40.0),
                image: (samples: 1, width: 96, height: 72),
                ambient: (1.0, 1.0, 1.0),
                materials: {{ "cubes": (texture: Checker(a: (1.0, 0.0, 0.0), b: (0.0, 0.0, 1.0), size: 0.3), diffuse: 0.0) }},
                objects: [(name: "box", material: "cubes", shape: [
                    Slab(normal: (1.0, 0.0, 0.0), min: -1.0, max: 1.0),
                    Slab(normal: (0.0, 1.0, 0.0), min: -1.0, max: 1.0),
                    Slab(normal: (0.0, 0.0, 1.0), min: -1.0, max: 1.0),
                ], transform: (translate: ({x}, {}, {z}), rotate: (25.0, 40.0, 10.0), scale: (0.9, 0.6, 0.7)))],
            )"#,
            x + 0.5,
            y + 2.5,
            z + 4.0,
            y + 0.2,
            y + 0.2,
        )
    };
    let near = scene([0.0; 3]);
    let far = scene([30000.0, -12000.0, 80000.0]);
    let compile = |s: &str| quadray::compile_source(s, "box.ron", &Default::default()).unwrap();
    let (near, far) = (compile(&near), compile(&far));
    let mut pictures = vec![(
        "reference",
        quadray::reference::render(&near.ir, &Default::default()),
        quadray::reference::render(&far.ir, &Default::default()),
    )];
    if let Some(gpu) = common::gpu() {
        let render = |c: &quadray::Compiled| quadray::render(gpu, c, Default::default()).unwrap();
        pictures.push(("gpu", render(&near), render(&far)));
    }
    for (renderer, a, b) in pictures {
        let (a, b) = (a.to_srgb8(), b.to_srgb8());
        let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 1)).count();
        let red = a.pixels().filter(|p| p[0] > 200).count();
        assert!(red > 300, "{renderer}: {red} pixels of the box's red cells");
        assert!(differing <= 3, "{renderer}: {differing} pixels differ between the origin and 1e5 away");
    }
}
