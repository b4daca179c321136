//! GPU pictures against closed forms worked out here with the camera model
//! of tests/common (docs/semantics.md §3), not with quadray's lowering or its
//! reference: the silhouettes of an ellipsoid, a cylinder and a cone, the
//! depth and normal AOVs of a sphere, and a Lambert sphere under a
//! directional light. Pixels within a small margin of a silhouette, where
//! f32 may fall either side, are not judged; every other pixel must agree.

mod common;

use common::Camera;
use quadray::{Aov, CompileOptions};

const W: u32 = 96;
const H: u32 = 72;
const EYE: [f64; 3] = [0.7, 1.9, 6.0];
const LOOK_AT: [f64; 3] = [0.0, 0.2, 0.0];

type V = [f64; 3];

fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn camera() -> Camera {
    Camera::new(EYE, LOOK_AT, [0.0, 1.0, 0.0], 40.0, W, H)
}

fn scene(objects: &str, lights: &str) -> String {
    let [ex, ey, ez] = EYE;
    let [lx, ly, lz] = LOOK_AT;
    format!(
        "Scene(camera: (eye: ({ex:?}, {ey:?}, {ez:?}), look_at: ({lx:?}, {ly:?}, {lz:?}), fov_y: 40.0),
            image: (samples: 1, width: {W}, height: {H}), max_bounces: 0,
            lights: [{lights}],
            materials: {{ \"white\": (specular: 0.0) }},
            objects: [{objects}])"
    )
}

/// The GPU's AOV image: 4 floats per pixel.
fn aov(source: &str, aov: Aov) -> Vec<[f32; 4]> {
    let gpu = common::gpu().expect("a GPU adapter");
    let options = CompileOptions { aov: Some(aov), ..Default::default() };
    let compiled =
        quadray::compile_source(source, "analytic.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()));
    let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
    image.pixels.chunks(4).map(|p| [p[0], p[1], p[2], p[3]]).collect()
}

/// Per pixel centre: Some(true) hit, Some(false) miss, None too close to call.
fn judge_silhouette(name: &str, source: &str, hits: impl Fn(V, V) -> Option<bool>) {
    if common::gpu().is_none() {
        return;
    }
    let ids = aov(source, Aov::Id);
    let cam = camera();
    let (mut judged, mut wrong, mut inside) = (0, Vec::new(), 0);
    for py in 0..H {
        for px in 0..W {
            let d = cam.ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
            let Some(expected) = hits(EYE, d) else { continue };
            judged += 1;
            inside += usize::from(expected);
            let got = ids[(py * W + px) as usize][0] == 1.0;
            if got != expected {
                wrong.push((px, py, expected));
            }
        }
    }
    eprintln!("{name}: {judged} pixels judged, {inside} inside, {} wrong", wrong.len());
    assert!(inside > 200 && judged > (W * H) as usize * 9 / 10, "{name}: {inside} inside of {judged} judged");
    assert!(wrong.is_empty(), "{name}: {} pixels wrong, first {:?}", wrong.len(), &wrong[..wrong.len().min(5)]);
}

/// Relative margin around a silhouette.
const MARGIN: f64 = 1e-3;

/// An ellipsoid with radii (1.2, 0.8, 0.5) at (0, 0.3, 0): scaled by 1/r it
/// is the unit sphere, which the scaled ray line hits iff its distance from
/// the centre is below 1.
#[test]
fn ellipsoid_silhouette() {
    let (c, r) = ([0.0, 0.3, 0.0], [1.2, 0.8, 0.5]);
    let source = scene(
        r#"(name: "e", material: "white", shape: [Ellipsoid(center: (0.0, 0.3, 0.0), radii: (1.2, 0.8, 0.5))])"#,
        "",
    );
    judge_silhouette("ellipsoid", &source, |eye, d| {
        let o: V = std::array::from_fn(|i| (eye[i] - c[i]) / r[i]);
        let s: V = std::array::from_fn(|i| d[i] / r[i]);
        // Squared distance of the line o + t·s from the origin.
        let t = -dot(o, s) / dot(s, s);
        let closest: V = std::array::from_fn(|i| o[i] + t * s[i]);
        let dist2 = dot(closest, closest);
        if t <= 0.0 {
            return Some(false); // the eye is outside, the sphere behind it
        }
        ((dist2 - 1.0).abs() > MARGIN).then_some(dist2 < 1.0)
    });
}

/// An infinite cylinder of radius 0.6 along x through (0, 0.4, −1): the ray
/// hits it iff its line passes the axis closer than 0.6 in the yz plane.
#[test]
fn cylinder_silhouette() {
    let source = scene(
        r#"(name: "c", material: "white", shape: [Cylinder(axis: X, center: (0.0, 0.4, -1.0), radius: 0.6)])"#,
        "",
    );
    judge_silhouette("cylinder", &source, |eye, d| {
        let (oy, oz) = (eye[1] - 0.4, eye[2] + 1.0);
        let (dy, dz) = (d[1], d[2]);
        // The yz projection's distance from the axis at its closest.
        let t = -(oy * dy + oz * dz) / (dy * dy + dz * dz);
        let (y, z) = (oy + t * dy, oz + t * dz);
        let dist2 = (y * y + z * z) / 0.36;
        ((dist2 - 1.0).abs() > MARGIN && t > 0.0).then_some(dist2 < 1.0)
    });
}

/// A cone of half-angle 30° along y, apex at (0, 2, 0), cut by the slab
/// 0 <= y <= 2: a point is inside iff its distance from the axis is at
/// most tan 30° times its depth below the apex. The ray's inside is solved
/// along it by hand: x² + z² − k²(y − 2)² as a quadratic in t.
#[test]
fn cone_silhouette() {
    let source = scene(
        r#"(name: "k", material: "white", shape: [
            Cone(axis: Y, apex: (0.0, 2.0, 0.0), half_angle: 30.0),
            Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: 2.0),
        ])"#,
        "",
    );
    let k2 = 30f64.to_radians().tan().powi(2);
    judge_silhouette("cone", &source, |eye, d| {
        let o = sub(eye, [0.0, 2.0, 0.0]);
        let a = d[0] * d[0] + d[2] * d[2] - k2 * d[1] * d[1];
        let b = o[0] * d[0] + o[2] * d[2] - k2 * o[1] * d[1];
        let c = o[0] * o[0] + o[2] * o[2] - k2 * o[1] * o[1];
        let disc = b * b - a * c;
        if disc.abs() <= MARGIN * (b * b + (a * c).abs()) {
            return None;
        }
        if disc < 0.0 {
            return Some(false); // the eye is outside: the line never enters
        }
        let (t1, t2) = ((-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a);
        let (lo, hi) = (t1.min(t2), t1.max(t2));
        // Inside the double cone: between the roots when a > 0, else the
        // two half-lines outside them; each piece in one nappe.
        let pieces = if a > 0.0 { vec![(lo, hi)] } else { vec![(f64::NEG_INFINITY, lo), (hi, f64::INFINITY)] };
        // The slab along the ray, and t > 0.
        let (ya, yb) = ((0.0 - eye[1]) / d[1], (2.0 - eye[1]) / d[1]);
        let slab = (ya.min(yb).max(0.0), ya.max(yb));
        // Overlap lengths; a margin around 0 is too close to call.
        let mut hit = false;
        for (p, q) in pieces {
            let overlap = q.min(slab.1) - p.max(slab.0);
            if overlap.abs() <= MARGIN * slab.1.abs().max(1.0) {
                return None;
            }
            hit |= overlap > 0.0;
        }
        Some(hit)
    });
}

/// A unit sphere at (0, 0.2, 0): the depth AOV is the near root of
/// |eye + t·d − c|² = 1 and the normal AOV (p − c).
#[test]
fn sphere_depth_and_normal() {
    if common::gpu().is_none() {
        return;
    }
    let source = scene(r#"(name: "s", material: "white", shape: [Sphere(center: (0.0, 0.2, 0.0), radius: 1.0)])"#, "");
    let (depth, normal) = (aov(&source, Aov::Depth), aov(&source, Aov::Normal));
    let cam = camera();
    let c = [0.0, 0.2, 0.0];
    let o = sub(EYE, c);
    let (mut judged, mut worst_t, mut worst_n) = (0, 0.0f64, 0.0f64);
    for py in 0..H {
        for px in 0..W {
            let d = cam.ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
            let b = dot(o, d);
            let disc = b * b - (dot(o, o) - 1.0);
            if disc < 1e-2 {
                continue; // a miss, or a grazing ray
            }
            let t = -b - disc.sqrt();
            let n: V = std::array::from_fn(|i| o[i] + t * d[i]);
            let i = (py * W + px) as usize;
            judged += 1;
            worst_t = worst_t.max((f64::from(depth[i][0]) - t).abs() / t);
            for k in 0..3 {
                worst_n = worst_n.max((f64::from(normal[i][k]) - n[k]).abs());
            }
        }
    }
    eprintln!("sphere: {judged} pixels, depth relative error {worst_t:.2e}, normal error {worst_n:.2e}");
    assert!(judged > 500);
    assert!(worst_t < 1e-5, "depth relative error {worst_t:e}");
    assert!(worst_n < 1e-4, "normal error {worst_n:e}");
}

/// The same sphere, white, diffuse 1, no ambient, under a directional light
/// of colour 1 shining along (−1, −2, −1.5): each lit pixel is max(0, N·L)
/// with L toward the light (§4), every channel.
#[test]
fn lambert_sphere_under_a_directional_light() {
    let Some(gpu) = common::gpu() else { return };
    let source = scene(
        r#"(name: "s", material: "white", shape: [Sphere(center: (0.0, 0.2, 0.0), radius: 1.0)])"#,
        "Directional(direction: (-1.0, -2.0, -1.5), color: (1.0, 1.0, 1.0))",
    );
    let compiled = quadray::compile_source(&source, "lambert.ron", &Default::default()).unwrap();
    let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
    let norm = (1.0f64 + 4.0 + 2.25).sqrt();
    let l = [1.0 / norm, 2.0 / norm, 1.5 / norm];
    let cam = camera();
    let o = sub(EYE, [0.0, 0.2, 0.0]);
    let (mut lit, mut worst) = (0, 0.0f64);
    for py in 0..H {
        for px in 0..W {
            let d = cam.ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
            let b = dot(o, d);
            let disc = b * b - (dot(o, o) - 1.0);
            let i = (py * W + px) as usize * 4;
            let rgb = &image.pixels[i..i + 3];
            if disc < -1e-2 {
                worst = worst.max(rgb.iter().map(|v| f64::from(v.abs())).fold(0.0, f64::max)); // background 0
                continue;
            }
            if disc < 1e-2 {
                continue;
            }
            let t = -b - disc.sqrt();
            let n: V = std::array::from_fn(|k| o[k] + t * d[k]);
            let expected = dot(n, l).max(0.0);
            lit += usize::from(expected > 0.05);
            for v in rgb {
                worst = worst.max((f64::from(*v) - expected).abs());
            }
        }
    }
    eprintln!("Lambert sphere: {lit} lit pixels, largest error {worst:.2e}");
    assert!(lit > 300, "{lit} lit pixels");
    assert!(worst < 1e-4, "largest error {worst:e}");
}
