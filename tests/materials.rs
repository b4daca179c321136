//! Metal, absorbing glass and light through glass (docs/semantics.md §4.2,
//! §4.3, §4.4) against closed forms worked out here, in every renderer and
//! both kernel forms: a metal floor under a white sky shows Schlick's
//! reflectance at each pixel's incidence, a slab of index-1 glass in front
//! of the sky lets through exp(−σ·L) over each ray's length L inside it,
//! and a pane or a ball of glass between a light and a floor lets its
//! Fresnel and Beer–Lambert share of the light through.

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
            image: (samples: 1, width: {W}, height: {H}),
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
            image: (samples: 1, width: {W}, height: {H}),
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
            image: (samples: 1, width: {W}, height: {H}),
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

/// Fresnel's unpolarised reflectance at cos θ = `c` going from index 1 into
/// `eta` > 1, written again from its textbook form.
fn fresnel_in(c: f64, eta: f64) -> f64 {
    let cos_t = (1.0 - (1.0 - c * c) / (eta * eta)).sqrt();
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (cos_t - eta * c) / (cos_t + eta * c);
    0.5 * (rs * rs + rp * rp)
}

/// The unit vector from p toward q, and its length.
fn toward(p: [f64; 3], q: [f64; 3]) -> ([f64; 3], f64) {
    let v = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (v.map(|x| x / len), len)
}

/// A white floor under a pane of absorbing glass (1 <= y <= 1.5, η 1.5)
/// and a point light above it, seen from under the pane with no bounces: a
/// floor point lit at cos θ = L_y gets L_y · (1 − F(θ))² · exp(−σ·0.5/cos θ)
/// (§4.4: a Fresnel share at each face, the chord's absorption), so the
/// light that once stopped at the glass reaches the floor, dimmer and
/// tinted farther out.
#[test]
fn light_through_a_glass_pane_keeps_its_fresnel_and_beer_lambert_share() {
    let (eye, look_at, light) = ([0.0, 0.8, 4.0], [0.0, 0.0, -2.0], [0.0, 3.0, 0.0]);
    let sigma = [0.2, 0.6, 1.2];
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 0.8, 4.0), look_at: (0.0, 0.0, -2.0), fov_y: 40.0),
            image: (samples: 1, width: {W}, height: {H}),
            max_bounces: 0,
            lights: [Point(position: (0.0, 3.0, 0.0), color: (1.0, 1.0, 1.0))],
            materials: {{
                "white": (),
                "glass": (diffuse: 0.0, ior: Some(1.5), absorption: ({}, {}, {})),
            }},
            objects: [
                (name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
                (name: "pane", material: "glass", shape: [Slab(normal: (0.0, 1.0, 0.0), min: 1.0, max: 1.5)]),
            ],
        )"#,
        sigma[0], sigma[1], sigma[2]
    );
    let mut floor = 0;
    for (renderer, image) in pictures(&source) {
        for py in 0..H {
            for px in 0..W {
                let d = ray(eye, look_at, px, py);
                if d[1] > -1e-3 {
                    continue; // the pane from below, or the horizon
                }
                let t = -eye[1] / d[1];
                let p = [eye[0] + t * d[0], 0.0, eye[2] + t * d[2]];
                let (l, _) = toward(p, light);
                let kept = (1.0 - fresnel_in(l[1], 1.5)).powi(2);
                let want = sigma.map(|s| l[1] * kept * (-s * 0.5 / l[1]).exp());
                floor += 1;
                expect(renderer, &image, (px, py), want, "the pane's transmittance");
            }
        }
        // The bottom row is lit at cos θ ≈ 0.77, row H/2 + 2 from nearly overhead.
        let (slanted, overhead) = (image.rgb(W / 2, H - 1), image.rgb(W / 2, H / 2 + 2));
        let blue = |c: [f32; 3]| c[2] / c[0];
        assert!(blue(slanted) < blue(overhead), "{renderer}: the slanted light crossed more glass");
    }
    assert!(floor > 400, "the floor covers {floor} pixel(s)");
}

/// A glass ball (η 1.5, absorbing) over a white floor, lit from above: a
/// floor point whose shadow ray crosses the ball gets N·L · (1 − F(θ))² ·
/// exp(−σ·chord), θ the chord's angle with the ball's normal, the same at
/// both ends (§4.4), so the shadow is lit in its middle and dark at its rim.
/// Checked where the eye sees the floor, not the ball, and away from the
/// shadow's rim (cos θ < 0.3), where F changes so fast that the shadow
/// ray's start offset against self-intersection (§8) moves it by 1e-3.
#[test]
fn a_glass_balls_shadow_is_lit_in_the_middle_and_dark_at_its_rim() {
    let (eye, look_at, light, centre, r) = ([0.0, 5.0, 5.0], [0.0, 0.0, 0.0], [0.5, 6.0, -1.0], [0.0, 1.0, -1.0], 0.8);
    let sigma = [0.1, 0.3, 0.6];
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 5.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
            image: (samples: 1, width: {W}, height: {H}),
            lights: [Point(position: (0.5, 6.0, -1.0), color: (1.0, 1.0, 1.0))],
            materials: {{
                "white": (),
                "glass": (diffuse: 0.0, ior: Some(1.5), absorption: ({}, {}, {})),
            }},
            objects: [
                (name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
                (name: "ball", material: "glass", shape: [Sphere(center: (0.0, 1.0, -1.0), radius: 0.8)]),
            ],
        )"#,
        sigma[0], sigma[1], sigma[2]
    );
    // The chord of the ball along p + t·u: (t₁, t₂), or None.
    let chord = |p: [f64; 3], u: [f64; 3]| {
        let m = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
        let b = m[0] * u[0] + m[1] * u[1] + m[2] * u[2];
        let disc = b * b - (m[0] * m[0] + m[1] * m[1] + m[2] * m[2] - r * r);
        (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt(), disc.sqrt() / r))
    };
    let (mut lit_through, mut rim) = (0, 0);
    for (renderer, image) in pictures(&source) {
        let mut middle = f64::INFINITY;
        for py in 0..H {
            for px in 0..W {
                let d = ray(eye, look_at, px, py);
                // Pixels near the ball's silhouette, or on it, are not the floor.
                if chord(eye, d).is_some_and(|(_, _, cos)| cos > -1.0) || d[1] > -1e-3 {
                    continue;
                }
                let t = -eye[1] / d[1];
                let p = [eye[0] + t * d[0], 0.0, eye[2] + t * d[2]];
                let (l, _) = toward(p, light);
                let want = match chord(p, l) {
                    None => [l[1]; 3],
                    // cos θ = √disc / r at both crossings of a chord.
                    Some((_, _, cos)) if cos < 0.3 => {
                        rim += 1;
                        continue;
                    }
                    Some((t1, t2, cos)) => {
                        lit_through += 1;
                        let kept = (1.0 - fresnel_in(cos, 1.5)).powi(2);
                        middle = middle.min(cos);
                        sigma.map(|s| l[1] * kept * (-s * (t2 - t1)).exp())
                    }
                };
                expect(renderer, &image, (px, py), want, "the ball's transmittance");
            }
        }
        assert!(middle < 0.9, "{renderer}: the shadow was checked out toward its rim");
    }
    assert!(lit_through > 40 && rim > 0, "{lit_through} pixel(s) lit through the ball, {rim} at its rim");
}
