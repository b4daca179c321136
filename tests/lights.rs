//! Spot lights (docs/semantics.md §4.1) against the closed form worked out
//! here: a spot straight above a white floor lights it with N·L times the
//! cone's factor, 1 inside the hotspot, a smoothstep in cos α to the cone's
//! edge and nothing beyond, in every renderer and both kernel forms; the
//! shadow AOV says the light reaches only inside the cone. An area light
//! (§4.5) shines from the points its cells and each sample's jitter give.

mod common;

use quadray::passes::{KernelChoice, PassOptions};
use quadray::{Aov, CompileOptions};

const W: u32 = 64;
const H: u32 = 48;
const EYE: [f64; 3] = [0.0, 6.0, 6.0];

fn scene(hotspot: f64) -> String {
    format!(
        r#"Scene(
            camera: (eye: (0.0, 6.0, 6.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
            image: (samples: 1, width: {W}, height: {H}),
            max_bounces: 1,
            lights: [Spot(position: (0.0, 4.0, 0.0), direction: (0.0, -1.0, 0.0), cone: 30.0, hotspot: {hotspot})],
            materials: {{ "white": () }},
            objects: [(name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)])],
        )"#
    )
}

/// The floor point each pixel centre sees, and cos α there = N·L = l_y.
fn cos_at(px: u32, py: u32) -> Option<f64> {
    let d =
        common::Camera::new(EYE, [0.0; 3], [0.0, 1.0, 0.0], 40.0, W, H).ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
    if d[1] >= 0.0 {
        return None;
    }
    let t = -EYE[1] / d[1];
    let p = [EYE[0] + t * d[0], 0.0, EYE[2] + t * d[2]];
    let l = [-p[0], 4.0, -p[2]];
    Some(l[1] / (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt())
}

/// §4.1's factor, from the text.
fn factor(c: f64, cone: f64, hotspot: f64) -> f64 {
    let (c0, c1) = (cone.to_radians().cos(), hotspot.to_radians().cos());
    if c >= c1 {
        1.0
    } else if c <= c0 {
        0.0
    } else {
        let t = (c - c0) / (c1 - c0);
        t * t * (3.0 - 2.0 * t)
    }
}

#[test]
fn a_spot_lights_its_cone_with_the_documented_falloff() {
    let gpu = common::gpu();
    let mut soft = 0;
    for hotspot in [20.0, 30.0] {
        let source = scene(hotspot);
        let compile = |kernel, aov| {
            let options =
                CompileOptions { passes: PassOptions { kernel, ..Default::default() }, aov, ..Default::default() };
            quadray::compile_source(&source, "spot.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
        };
        let unrolled = compile(KernelChoice::Unrolled, None);
        let mut pictures = vec![("reference", quadray::reference::render(&unrolled.ir, &Default::default()))];
        if let Some(gpu) = gpu {
            let looped = compile(KernelChoice::Looped, None);
            pictures.push(("unrolled", quadray::render(gpu, &unrolled, Default::default()).unwrap()));
            pictures.push(("looped", quadray::render(gpu, &looped, Default::default()).unwrap()));
            pictures
                .push(("generic", quadray::generic::render_generic(gpu, &unrolled.ir, Default::default()).unwrap()));
        }
        let reference_shadow = quadray::reference::render_aov(&unrolled.ir, quadray::reference::Aov::Shadow);
        let gpu_shadow = gpu.map(|gpu| {
            quadray::render(gpu, &compile(KernelChoice::Auto, Some(Aov::Shadow)), Default::default()).unwrap()
        });
        let edge = 30f64.to_radians().cos();
        for py in 0..H {
            for px in 0..W {
                let Some(c) = cos_at(px, py) else { continue };
                if (c - edge).abs() < 1e-4 {
                    continue; // the cone's edge: f32 may fall either side
                }
                let want = c * factor(c, 30.0, hotspot);
                soft += usize::from(want > 0.0 && factor(c, 30.0, hotspot) < 1.0);
                for (renderer, image) in &pictures {
                    let got = f64::from(image.rgb(px, py)[0]);
                    assert!(
                        (got - want).abs() < 2e-4,
                        "hotspot {hotspot}, {renderer}: pixel ({px}, {py}) is {got}, the spot gives {want}"
                    );
                }
                let reaches = if c > edge { 1.0 } else { 0.0 };
                let i = (py * W + px) as usize;
                assert_eq!(reference_shadow.data[i], reaches, "reference shadow AOV at ({px}, {py})");
                if let Some(shadow) = &gpu_shadow {
                    assert_eq!(shadow.rgb(px, py)[0], reaches, "GPU shadow AOV at ({px}, {py})");
                }
            }
        }
    }
    assert!(soft > 50, "the falloff covers {soft} pixels");
}

fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// §3's pixel offsets and §4.5's light jitters of pixel (px, py), from the
/// text (one sample: the centres).
fn offsets_and_jitters(px: u32, py: u32, n: u32) -> Vec<((f64, f64), (f64, f64))> {
    if n == 1 {
        return vec![((0.5, 0.5), (0.5, 0.5))];
    }
    let h = pcg(px ^ pcg(py));
    let h2 = pcg(pcg(h));
    let h3 = pcg(pcg(h2));
    let step = |seed: u32, a: u32, i: u32| f64::from(seed.wrapping_add(i.wrapping_mul(a)) >> 8) / 16777216.0;
    (0..n)
        .map(|i| {
            let offset = (step(h, 3242174889, i), step(pcg(h), 2447445414, i));
            let jitter = (step(h3, 3679390609, i), step(pcg(h3), 3152041523, i));
            (offset, jitter)
        })
        .collect()
}

/// An area light of 2 × 3 cells over a white floor, nothing in between:
/// each pixel is the average over its samples of Σ over the cells of
/// color/6 · N·L toward the cell's point for the sample's jitter, at the
/// floor point the sample's ray meets (§4.5 and §3 written again here), in
/// every renderer and both kernel forms, at 1 and 5 samples.
#[test]
fn an_area_light_shines_from_the_documented_points() {
    let gpu = common::gpu();
    let (corner, e1, e2, (m, n)) = ([-1.0, 3.0, -1.0], [2.0, 0.0, 0.0], [0.0, 0.5, 1.5], (2u32, 3u32));
    let camera = common::Camera::new(EYE, [0.0; 3], [0.0, 1.0, 0.0], 40.0, W, H);
    for samples in [1, 5] {
        let source = format!(
            r#"Scene(
                camera: (eye: (0.0, 6.0, 6.0), look_at: (0.0, 0.0, 0.0), fov_y: 40.0),
                image: (width: {W}, height: {H}, samples: {samples}, texture_filter: Point),
                lights: [Area(corner: (-1.0, 3.0, -1.0), edges: ((2.0, 0.0, 0.0), (0.0, 0.5, 1.5)), grid: (2, 3),
                              color: (0.6, 1.2, 1.8))],
                materials: {{ "white": () }},
                objects: [(name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)])],
            )"#
        );
        let compile = |kernel| {
            let options = CompileOptions { passes: PassOptions { kernel, ..Default::default() }, ..Default::default() };
            quadray::compile_source(&source, "area.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()))
        };
        let unrolled = compile(KernelChoice::Unrolled);
        let mut pictures = vec![("reference", quadray::reference::render(&unrolled.ir, &Default::default()))];
        if let Some(gpu) = gpu {
            let looped = compile(KernelChoice::Looped);
            pictures.push(("unrolled", quadray::render(gpu, &unrolled, Default::default()).unwrap()));
            pictures.push(("looped", quadray::render(gpu, &looped, Default::default()).unwrap()));
            pictures
                .push(("generic", quadray::generic::render_generic(gpu, &unrolled.ir, Default::default()).unwrap()));
        }
        let mut checked = 0;
        for py in 0..H {
            for px in 0..W {
                let mut sum = 0.0;
                let mut floor = true;
                for ((sx, sy), (jx, jy)) in offsets_and_jitters(px, py, samples) {
                    let d = camera.ray(f64::from(px) + sx, f64::from(py) + sy);
                    floor &= d[1] < -1e-3;
                    let t = -EYE[1] / d[1];
                    let p = [EYE[0] + t * d[0], 0.0, EYE[2] + t * d[2]];
                    for k in 0..m * n {
                        let (a, b) = (f64::from(k % m) + jx, f64::from(k / m) + jy);
                        let at: Vec<f64> =
                            (0..3).map(|c| corner[c] + a / f64::from(m) * e1[c] + b / f64::from(n) * e2[c]).collect();
                        let l = [at[0] - p[0], at[1] - p[1], at[2] - p[2]];
                        sum += l[1] / (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt() / f64::from(m * n);
                    }
                }
                if !floor {
                    continue; // a sample above the horizon sees the background
                }
                checked += 1;
                let want = sum / f64::from(samples);
                for (renderer, image) in &pictures {
                    let got = image.rgb(px, py);
                    for (c, scale) in [0.6, 1.2, 1.8].into_iter().enumerate() {
                        let close = (f64::from(got[c]) - scale * want).abs() < 2e-4 * scale;
                        assert!(
                            close,
                            "{samples} sample(s), {renderer}: ({px}, {py}) channel {c} is {}, §4.5 gives {}",
                            got[c],
                            scale * want
                        );
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked} floor pixels");
    }
}
