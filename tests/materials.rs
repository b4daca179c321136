//! Metal and absorbing glass (docs/semantics.md §4.2, §4.3) against closed
//! forms worked out here, in every renderer and both kernel forms: a metal
//! floor under a white sky shows Schlick's reflectance at each pixel's
//! incidence, and a slab of index-1 glass in front of the sky lets through
//! exp(−σ·L) over each ray's length L inside it.

mod common;

use quadray::CompileOptions;
use quadray::passes::{KernelChoice, PassOptions};

const W: u32 = 48;
const H: u32 = 36;

/// Every renderer's picture: the reference, the compiled shader in both
/// kernel forms and the generic shader (the last three with a GPU).
fn pictures(source: &str) -> Vec<(&'static str, quadray::image_io::FloatImage)> {
    let compile = |kernel| {
        let options = CompileOptions { passes: PassOptions { kernel, ..Default::default() }, ..Default::default() };
        quadray::compile_source(source, "materials.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
    };
    let unrolled = compile(KernelChoice::Unrolled);
    let mut out = vec![("reference", quadray::reference::render(&unrolled.ir, &Default::default()))];
    if let Some(gpu) = common::gpu() {
        let looped = compile(KernelChoice::Looped);
        out.push(("unrolled", quadray::render(gpu, &unrolled, Default::default()).unwrap()));
        out.push(("looped", quadray::render(gpu, &looped, Default::default()).unwrap()));
        out.push(("generic", quadray::generic::render_generic(gpu, &unrolled.ir, Default::default()).unwrap()));
    }
    out
}

/// Pixel `at` of a renderer's picture is `want` within 2e-4 in every channel.
fn expect(renderer: &str, image: &quadray::image_io::FloatImage, at: (u32, u32), want: [f64; 3], law: &str) {
    let got = image.rgb(at.0, at.1);
    for c in 0..3 {
        let close = (f64::from(got[c]) - want[c]).abs() < 2e-4;
        assert!(close, "{renderer}: pixel {at:?} channel {c}: {}, {law} gives {}", got[c], want[c]);
    }
}

/// The pixel centre's unit direction of a camera at `eye` looking at
/// `look_at` (up +y, fov_y 40°), as §3 defines it.
fn ray(eye: [f64; 3], look_at: [f64; 3], px: u32, py: u32) -> [f64; 3] {
    common::Camera::new(eye, look_at, [0.0, 1.0, 0.0], 40.0, W, H).ray(f64::from(px) + 0.5, f64::from(py) + 0.5)
}

/// A black, non-diffuse metal floor, no lights, under a white sky: a floor
/// pixel is the sky through the metal, F0 + (1 − F0)(1 − cos θ)⁵ with
/// cos θ = −d_y, channel by channel.
#[test]
fn a_metal_floor_reflects_schlicks_tint_of_the_sky() {
    let f0 = [0.9, 0.6, 0.3];
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 2.0, 4.0), look_at: (0.0, 0.0, -2.0), fov_y: 40.0),
            image: (width: {W}, height: {H}),
            max_bounces: 1,
            background: (1.0, 1.0, 1.0),
            materials: {{ "gold": (color: (0.0, 0.0, 0.0), diffuse: 0.0, metal: ({}, {}, {})) }},
            objects: [(name: "floor", material: "gold", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)])],
        )"#,
        f0[0], f0[1], f0[2]
    );
    let mut floor = 0;
    for (renderer, image) in pictures(&source) {
        for py in 0..H {
            for px in 0..W {
                let d = ray([0.0, 2.0, 4.0], [0.0, 0.0, -2.0], px, py);
                let want = if d[1] < -1e-3 {
                    let m = 1.0 - (-d[1]);
                    f0.map(|f| f + (1.0 - f) * m.powi(5))
                } else if d[1] > 1e-3 {
                    [1.0; 3]
                } else {
                    continue; // the horizon
                };
                floor += usize::from(d[1] < 0.0);
                expect(renderer, &image, (px, py), want, "Schlick");
            }
        }
    }
    assert!(floor > 500, "the floor covers most of the view");
}

/// A slab 0 >= z >= −0.8 of glass with ior 1 (no bending, no reflection)
/// and absorption σ, black itself, in front of a white sky: each pixel keeps
/// exp(−σ·0.8/|d_z|), its ray's length inside. The thick part of the view
/// (the slanted rays at the edges) is darker than the middle.
#[test]
fn a_glass_slab_lets_through_its_beer_lambert_share() {
    let sigma = [0.5, 1.0, 2.0];
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 0.0, 3.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
            image: (width: {W}, height: {H}),
            max_bounces: 3,
            background: (1.0, 1.0, 1.0),
            materials: {{ "tinted": (color: (0.0, 0.0, 0.0), diffuse: 0.0, ior: Some(1.0), absorption: ({}, {}, {})) }},
            objects: [(name: "slab", material: "tinted", shape: [Slab(normal: (0.0, 0.0, 1.0), min: -0.8, max: 0.0)])],
        )"#,
        sigma[0], sigma[1], sigma[2]
    );
    for (renderer, image) in pictures(&source) {
        for py in 0..H {
            for px in 0..W {
                let d = ray([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], px, py);
                let length = 0.8 / d[2].abs();
                let want = sigma.map(|s| (-s * length).exp());
                expect(renderer, &image, (px, py), want, "Beer-Lambert");
            }
        }
        let (middle, corner) = (image.rgb(W / 2, H / 2)[2], image.rgb(0, 0)[2]);
        assert!(corner < middle, "{renderer}: the slanted ray crosses more glass");
    }
}

/// An opaque white ball (ambient 1) inside a slab −2 <= z <= 2 of absorbing
/// index-1 glass: a ray reaching the ball crossed the glass from its front
/// face, so the ball shows exp(−σ·(t_ball − t_front)) — the medium around
/// the object entered (§4.3) — and a ray missing it the slab's full
/// exp(−σ·4/|d_z|).
#[test]
fn an_object_inside_glass_is_seen_through_the_glass_around_it() {
    let sigma = [0.1, 0.3, 0.6];
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
            image: (width: {W}, height: {H}),
            max_bounces: 3,
            ambient: (1.0, 1.0, 1.0),
            background: (1.0, 1.0, 1.0),
            materials: {{
                "tinted": (color: (0.0, 0.0, 0.0), diffuse: 0.0, ior: Some(1.0), absorption: ({}, {}, {})),
                "white": (diffuse: 0.0),
            }},
            objects: [
                (name: "block", material: "tinted", shape: [Slab(normal: (0.0, 0.0, 1.0), min: -2.0, max: 2.0)]),
                (name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 0.5)]),
            ],
        )"#,
        sigma[0], sigma[1], sigma[2]
    );
    let mut ball = 0;
    for (renderer, image) in pictures(&source) {
        for py in 0..H {
            for px in 0..W {
                let d = ray([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], px, py);
                // |e + t·d|² = 0.25 with e = (0, 0, 5): t² + 10·d_z·t + 24.75 = 0.
                let (b, c) = (5.0 * d[2], 24.75);
                let disc = b * b - c;
                let front = 3.0 / d[2].abs();
                let length = match disc {
                    disc if disc > 1e-6 => (-b - disc.sqrt()) - front,
                    disc if disc < -1e-6 => 4.0 / d[2].abs(),
                    _ => continue, // the ball's rim
                };
                ball += usize::from(disc > 0.0);
                let want = sigma.map(|s| (-s * length).exp());
                expect(renderer, &image, (px, py), want, "Beer-Lambert");
            }
        }
    }
    assert!(ball > 20, "the ball covers {ball} pixel(s)");
}
