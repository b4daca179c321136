//! Orthographic cameras and depth of field (docs/semantics.md §3.2) against
//! their definitions written again here: an orthographic ball is a disk of
//! its radius on every renderer; every renderer takes the documented lens
//! points (a cut wall's lit share, sample by sample); and a defocused edge
//! is blurred by the circle of confusion's closed form.

mod common;

use quadray::CompileOptions;

fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// §3's pixel offsets and §3.2's lens points of pixel (px, py), from the text.
fn samples(px: u32, py: u32, n: u32) -> Vec<((f64, f64), (f64, f64))> {
    let h = pcg(px ^ pcg(py));
    let (h1, h2) = (pcg(h), pcg(pcg(h)));
    let step = |seed: u32, a: u32, i: u32| f64::from(seed.wrapping_add(i.wrapping_mul(a)) >> 8) / 16777216.0;
    (0..n)
        .map(|i| {
            let offset = (step(h, 3242174889, i), step(h1, 2447445414, i));
            let lens = (step(h2, 2700274806, i), step(pcg(h2), 2313257605, i));
            (offset, lens)
        })
        .collect()
}

/// Shirley and Chiu's concentric map, from §3.2.
fn disk((x, y): (f64, f64)) -> (f64, f64) {
    let (a, b) = (2.0 * x - 1.0, 2.0 * y - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let q = std::f64::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() { (a, q * b / a) } else { (b, 2.0 * q - q * a / b) };
    (r * phi.cos(), r * phi.sin())
}

fn compile(source: &str) -> quadray::Compiled {
    quadray::compile_source(source, "camera.ron", &CompileOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.report()))
}

/// Every renderer's colour picture (the generic shader only with a GPU).
fn pictures(compiled: &quadray::Compiled) -> Vec<(&'static str, quadray::image_io::FloatImage)> {
    let mut out = vec![("reference", quadray::reference::render(&compiled.ir, &Default::default()))];
    if let Some(gpu) = common::gpu() {
        out.push(("compiled", quadray::render(gpu, compiled, Default::default()).unwrap()));
        out.push(("generic", quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap()));
    }
    out
}

/// A white ball of radius 1 (ambient only, on black) seen orthographically,
/// the view 3 × 3 world units over 30 × 30 pixels: a pixel is white exactly
/// where its centre lies within 1 of the view's centre.
#[test]
fn an_orthographic_ball_is_a_disk_of_its_radius() {
    let source = r#"Scene(
        camera: (eye: (0.3, -0.2, 7.0), look_at: (0.3, -0.2, 0.0), projection: Orthographic(height: 3.0)),
        image: (samples: 1, width: 30, height: 30),
        ambient: (1.0, 1.0, 1.0),
        materials: { "white": (diffuse: 0.0) },
        objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
    )"#;
    let compiled = compile(source);
    let mut white = 0;
    for (renderer, image) in pictures(&compiled) {
        for py in 0..30 {
            for px in 0..30 {
                // The pixel centre's point of the view plane, in world x and y.
                let x = 0.3 + ((f64::from(px) + 0.5) / 30.0 * 2.0 - 1.0) * 1.5;
                let y = -0.2 + (1.0 - (f64::from(py) + 0.5) / 30.0 * 2.0) * 1.5;
                let r = (x * x + y * y).sqrt();
                if (r - 1.0).abs() < 1e-5 {
                    continue;
                }
                let want = if r < 1.0 { 1.0 } else { 0.0 };
                white += usize::from(want == 1.0);
                assert_eq!(image.rgb(px, py)[0], want, "{renderer}: pixel ({px}, {py}), {r} from the axis");
            }
        }
    }
    assert!(white > 200, "the disk covers about π/9 of the view");
}

const W: u32 = 5;
const H: u32 = 9;

/// common::cut_wall seen through a lens of radius 0.5 in focus at 2.5, the
/// wall made a slab 1e-4 thick: a lens ray comes from the side, and behind a
/// thick wall's face it would see the cut's face.
fn defocused_wall(image: &str) -> String {
    let source = common::cut_wall(0.0, image)
        .replace("fov_y: 50.0)", "fov_y: 50.0, aperture: 1.0, focal_distance: 2.5)")
        .replace(
            "Plane(normal: (0.0, 0.0, 1.0), offset: 0.0),",
            "Plane(normal: (0.0, 0.0, 1.0), offset: 0.0),\n        Plane(normal: (0.0, 0.0, -1.0), offset: 1e-4),",
        );
    assert!(source.contains("1e-4") && source.contains("aperture"), "cut_wall changed: {source}");
    source
}

/// The cut wall (lit for x <= 0) seen through a lens of radius 0.5 in focus
/// at 2.5, half the wall's depth 5: sample i's ray meets the wall at
/// 5·u − 0.5·dx, u its pinhole point on the view at unit distance and dx
/// the x of its lens point on the unit disk (§3.2). Each pixel is lit by
/// the share of its samples on the lit side, exactly, in every renderer.
#[test]
fn every_renderer_takes_the_documented_lens_points() {
    let tan = 25f64.to_radians().tan();
    let mut checked = 0;
    for n in [2, 7, 16, 61] {
        let image = format!("width: {W}, height: {H}, samples: {n}");
        let compiled = compile(&defocused_wall(&image));
        for (renderer, picture) in pictures(&compiled) {
            for py in 0..H {
                for px in 0..W {
                    let xs: Vec<f64> = samples(px, py, n)
                        .into_iter()
                        .map(|((sx, _), lens)| {
                            let u =
                                ((f64::from(px) + sx) / f64::from(W) * 2.0 - 1.0) * tan * f64::from(W) / f64::from(H);
                            5.0 * u - 0.5 * disk(lens).0
                        })
                        .collect();
                    if xs.iter().any(|x| x.abs() < 1e-3) {
                        continue; // too near the edge for f32, or the slab's side
                    }
                    let want = xs.iter().filter(|&&x| x <= 0.0).count() as f32 / n as f32;
                    let got = picture.rgb(px, py)[0];
                    assert!(
                        (got - want).abs() < 1e-6,
                        "{n} samples, {renderer}, pixel ({px}, {py}): {got}, not {want}"
                    );
                    checked += usize::from(want > 0.0 && want < 1.0);
                }
            }
        }
    }
    assert!(checked > 40, "only {checked} pixels were partly lit");
}

/// The share of a disk of radius 1 centred t from a line that lies past it.
fn disk_share(t: f64) -> f64 {
    if t <= -1.0 {
        1.0
    } else if t >= 1.0 {
        0.0
    } else {
        (t.acos() - t * (1.0 - t * t).sqrt()) / std::f64::consts::PI
    }
}

/// With the wall at twice the focal distance, every pinhole point is spread
/// over a disk of the lens's radius c = 0.5 on the wall (§3.2: r·|1 − z/f|):
/// across the edge, a pixel converges to the lit share of that disk,
/// averaged over the pixel. 256 samples come within 0.02 of it everywhere,
/// and the blur is wide: a pixel half a radius in is about 80 % lit.
#[test]
fn a_defocused_edge_is_blurred_by_the_circle_of_confusion() {
    let (w, h) = (64u32, 32u32);
    let source = defocused_wall(&format!("width: {w}, height: {h}, samples: 256"));
    let compiled = compile(&source);
    let image = quadray::reference::render(&compiled.ir, &Default::default());
    let tan = 25f64.to_radians().tan();
    let wall_x = |x: f64| 5.0 * (x / f64::from(w) * 2.0 - 1.0) * tan * f64::from(w) / f64::from(h);
    let mut blurred = 0;
    for px in 0..w {
        // The closed form averaged over the pixel's width (midpoint rule).
        let want =
            (0..64).map(|k| disk_share(wall_x(f64::from(px) + (f64::from(k) + 0.5) / 64.0) / 0.5)).sum::<f64>() / 64.0;
        let got = f64::from(image.rgb(px, h / 2)[0]);
        assert!((got - want).abs() < 0.02, "pixel {px}: {got:.4}, the circle of confusion gives {want:.4}");
        blurred += usize::from(want > 0.05 && want < 0.95);
    }
    assert!(blurred >= 6, "the edge spans {blurred} pixels");
    assert!((disk_share(-0.5) - 0.8045).abs() < 1e-4);
}
