//! Differences, unions and merges (docs/semantics.md §2.3) against closed
//! forms worked out here: the depth and the outward normal of each pixel's
//! primary hit, in the f64 reference and on the GPU. A plate with a through
//! hole and a blind one shows the surfaces a difference takes from its cuts
//! (their normals pointing out of the plate, into the holes); from inside
//! one of two overlapping balls, a union shows the other ball's surface
//! inside it, and a merge shows only the far side of the pair.

mod common;

use quadray::{Aov, CompileOptions};

const W: u32 = 48;
const H: u32 = 36;
type V = [f64; 3];

fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn at(o: V, d: V, t: f64) -> V {
    std::array::from_fn(|i| o[i] + t * d[i])
}

/// The depth and normal AOVs of every renderer at hand: the reference's
/// and, with a GPU, the compiled shader's.
fn aovs(source: &str) -> Vec<(&'static str, Vec<f32>, Vec<f32>)> {
    let compile = |aov| {
        let options = CompileOptions { aov: Some(aov), ..Default::default() };
        quadray::compile_source(source, "csg.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
    };
    let (depth, normal) = (compile(Aov::Depth), compile(Aov::Normal));
    let reference = |c: &quadray::Compiled, aov| quadray::reference::render_aov(&c.ir, aov).data;
    let mut out = vec![("reference", reference(&depth, Aov::Depth), reference(&normal, Aov::Normal))];
    if let Some(gpu) = common::gpu() {
        let first = |c: &quadray::Compiled, k: usize| -> Vec<f32> {
            let image = quadray::render(gpu, c, Default::default()).unwrap();
            image.pixels.chunks(4).flat_map(|p| p[..k].to_vec()).collect()
        };
        out.push(("gpu", first(&depth, 1), first(&normal, 3)));
    }
    out
}

/// The expected hit of each pixel, None where a pixel is too close to an
/// edge to call; checks every renderer's depth within 1e-5 relative and
/// normal within 1e-4. Returns how many pixels were judged per renderer.
fn check(source: &str, eye: V, look_at: V, expect: impl Fn(V) -> Option<(f64, V)>) -> usize {
    let cam = common::Camera::new(eye, look_at, [0.0, 1.0, 0.0], 40.0, W, H);
    let mut judged = 0;
    for (renderer, depth, normal) in aovs(source) {
        judged = 0;
        for py in 0..H {
            for px in 0..W {
                let d = cam.ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
                let Some((t, n)) = expect(d) else { continue };
                let i = (py * W + px) as usize;
                judged += 1;
                let got = f64::from(depth[i]);
                assert!((got - t).abs() <= 1e-5 * t, "{renderer}: pixel ({px}, {py}) depth {got}, expected {t}");
                for k in 0..3 {
                    let got = f64::from(normal[3 * i + k]);
                    assert!(
                        (got - n[k]).abs() <= 1e-4,
                        "{renderer}: pixel ({px}, {py}) normal {k} {got}, expected {}",
                        n[k]
                    );
                }
            }
        }
    }
    judged
}

/// Roots of |o + t·d − c|² = r² (|d| = 1), or None for a miss.
fn sphere_roots(o: V, d: V, c: V, r: f64) -> Option<(f64, f64)> {
    let oc: V = std::array::from_fn(|i| o[i] - c[i]);
    let b = dot(oc, d);
    let disc = b * b - (dot(oc, oc) - r * r);
    (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
}

/// Roots of the distance from the z axis through (cx, cy) being r.
fn tube_roots(o: V, d: V, cx: f64, cy: f64, r: f64) -> Option<(f64, f64)> {
    let (ox, oy) = (o[0] - cx, o[1] - cy);
    let a = d[0] * d[0] + d[1] * d[1];
    let b = ox * d[0] + oy * d[1];
    let disc = b * b - a * (ox * ox + oy * oy - r * r);
    (disc > 0.0 && a > 0.0).then(|| ((-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a))
}

/// A plate (|z| <= 0.2, |x|, |y| <= 3) less a through hole (radius 0.5 about
/// the z axis) and a blind hole 0.2 deep from the front (radius 0.4 about
/// x = 1.2: a cut of a cylinder and the slab 0 <= z <= 1), a wall at z = −3
/// behind it. Each pixel's hit: the front face, a hole's wall (the normal
/// toward the hole's axis), the blind hole's floor at z = 0, or the wall.
#[test]
fn a_difference_shows_the_surfaces_of_its_cuts_facing_out_of_it() {
    let source = r#"Scene(
        camera: (eye: (0.3, 0.2, 5.0), look_at: (0.3, 0.2, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0),
        image: (samples: 1, width: 48, height: 36),
        materials: { "m": () },
        objects: [
            (name: "plate", material: "m", shape: [
                Slab(normal: (0.0, 0.0, 1.0), min: -0.2, max: 0.2),
                Slab(normal: (1.0, 0.0, 0.0), min: -3.0, max: 3.0),
                Slab(normal: (0.0, 1.0, 0.0), min: -3.0, max: 3.0),
            ], minus: [
                [Cylinder(axis: Z, center: (0.0, 0.0, 0.0), radius: 0.5)],
                [Cylinder(axis: Z, center: (1.2, 0.0, 0.0), radius: 0.4), Slab(normal: (0.0, 0.0, 1.0), min: 0.0, max: 1.0)],
            ]),
            (name: "wall", material: "m", shape: [Plane(normal: (0.0, 0.0, 1.0), offset: -3.0)]),
        ],
    )"#;
    let eye = [0.3, 0.2, 5.0];
    // A margin (in z, and in radius) within which a pixel is too close to an edge to call.
    let close = |a: f64, b: f64| (a - b).abs() < 2e-3;
    let judged = check(source, eye, [0.3, 0.2, 0.0], |d| {
        let front = (eye[2] - 0.2) / -d[2];
        let p = at(eye, d, front);
        let radius = |p: V, cx: f64| ((p[0] - cx).powi(2) + p[1].powi(2)).sqrt();
        // Into a hole whose wall is the cylinder's far root from outside it
        // (the blind hole, the eye outside its cylinder) or the root the
        // eye's ray leaves it by (the through hole, the eye inside it).
        for (cx, r, floor) in [(0.0, 0.5, None), (1.2, 0.4, Some(0.0))] {
            if close(radius(p, cx), r) {
                return None;
            }
            if radius(p, cx) < r {
                let (_, out) = tube_roots(eye, d, cx, 0.0, r)?;
                let bottom = floor.unwrap_or(-0.2);
                let z_out = at(eye, d, out)[2];
                if close(z_out, bottom) {
                    return None;
                }
                if z_out > bottom {
                    let q = at(eye, d, out);
                    let n = [-(q[0] - cx) / r, -q[1] / r, 0.0];
                    return Some((out, n));
                }
                return Some(match floor {
                    Some(z) => ((eye[2] - z) / -d[2], [0.0, 0.0, 1.0]),
                    None => ((eye[2] + 3.0) / -d[2], [0.0, 0.0, 1.0]),
                });
            }
        }
        Some((front, [0.0, 0.0, 1.0]))
    });
    assert!(judged > 1500, "{judged} pixels judged");
}

/// Two balls of radius 1, at the origin and at (1.2, 0, 0), the eye at the
/// first's centre looking along +x. A union keeps the second ball's surface
/// inside the first (its near side, where the ray enters it first); a merge
/// keeps only the pair's outside (where the ray leaves the last of them).
#[test]
fn a_union_keeps_the_surfaces_inside_it_and_a_merge_does_not() {
    let scene = |kind: &str| {
        format!(
            r#"Scene(
            camera: (eye: (0.0, 0.0, 0.0), look_at: (1.0, 0.0, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0),
            image: (samples: 1, width: 48, height: 36),
            materials: {{ "m": () }},
            objects: [(name: "pair", material: "m", {kind}: [
                (shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)]),
                (shape: [Sphere(center: (1.2, 0.0, 0.0), radius: 1.0)]),
            ])],
        )"#
        )
    };
    let (eye, a, b) = ([0.0; 3], [0.0; 3], [1.2, 0.0, 0.0]);
    let normal = |t: f64, d: V, c: V| -> V { std::array::from_fn(|i| at(eye, d, t)[i] - c[i]) };
    for merged in [false, true] {
        let judged = check(&scene(if merged { "merge" } else { "union" }), eye, [1.0, 0.0, 0.0], |d| {
            let (_, a_out) = sphere_roots(eye, d, a, 1.0)?;
            let Some((b_in, b_out)) = sphere_roots(eye, d, b, 1.0) else {
                return Some((a_out, normal(a_out, d, a)));
            };
            if (b_in - a_out).abs() < 1e-3 {
                return None;
            }
            if b_in > a_out {
                return Some((a_out, normal(a_out, d, a)));
            }
            if !merged {
                return Some((b_in, normal(b_in, d, b)));
            }
            if (b_out - a_out).abs() < 1e-3 {
                return None;
            }
            Some(if b_out > a_out { (b_out, normal(b_out, d, b)) } else { (a_out, normal(a_out, d, a)) })
        });
        assert!(judged > 1500, "{judged} pixels judged");
    }
}
