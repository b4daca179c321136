//! Spot lights (docs/semantics.md §4.1) against the closed form worked out
//! here: a spot straight above a white floor lights it with N·L times the
//! cone's factor, 1 inside the hotspot, a smoothstep in cos α to the cone's
//! edge and nothing beyond, in every renderer and both kernel forms; the
//! shadow AOV says the light reaches only inside the cone.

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
            image: (width: {W}, height: {H}),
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
