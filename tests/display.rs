//! Exposure and tone maps (docs/semantics.md §9.1): a flat wall of known
//! radiance shows, in every renderer, the 8-bit level the stated formulas
//! give, worked out here; the linear picture (OpenEXR) is untouched; the
//! shader file carries the display; a scene without one keeps its shader.

mod common;

use quadray::CompileOptions;

/// A wall filling the view, ambient-lit only: its radiance is ambient ×
/// colour = (2, 4, 1) exactly at every pixel.
fn wall(image: &str) -> String {
    format!(
        r#"Scene(
            camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
            image: (width: 8, height: 6, {image}),
            ambient: (4.0, 4.0, 4.0),
            materials: {{ "flat": (color: (0.5, 1.0, 0.25), diffuse: 0.0) }},
            objects: [(name: "wall", material: "flat", shape: [Plane(normal: (0.0, 0.0, 1.0), offset: 0.0)])],
        )"#
    )
}

const RADIANCE: [f64; 3] = [2.0, 4.0, 1.0];

/// The sRGB 8-bit code of a displayed value in [0, 1] (IEC 61966-2-1).
fn srgb(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let e = if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    (e * 255.0).round() as u8
}

/// The level each channel of the wall shows with `stops` and a curve.
fn expected(stops: f64, curve: fn(f64) -> f64) -> [u8; 3] {
    RADIANCE.map(|l| srgb(curve(l * 2f64.powf(stops))))
}

fn cases() -> Vec<(&'static str, [u8; 3])> {
    vec![
        ("exposure: -2.0", expected(-2.0, |x| x)),
        ("exposure: -1.0, tone_map: Reinhard", expected(-1.0, |x| x / (1.0 + x))),
        ("tone_map: Aces", expected(0.0, |x| (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).min(1.0))),
        ("exposure: -3.5, tone_map: Aces", expected(-3.5, |x| x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14))),
    ]
}

fn every_pixel_is(image: &image::RgbaImage, want: [u8; 3], what: &str) {
    for (x, y, p) in image.enumerate_pixels() {
        assert_eq!([p[0], p[1], p[2]], want, "{what}: pixel ({x}, {y})");
    }
}

#[test]
fn the_wall_shows_the_levels_the_formulas_give() {
    // The cases are distinct pictures: none of them is the clamped (255, 255, 255).
    assert!(cases().iter().all(|(_, want)| *want != [255; 3]));
    for (image, want) in cases() {
        let compiled = quadray::compile_source(&wall(image), "wall.ron", &CompileOptions::default()).unwrap();
        let display = compiled.abi.display;
        assert_eq!(display, compiled.ir.image.display, "{image}: the shader carries the scene's display");
        let reference = quadray::reference::render(&compiled.ir, &Default::default());
        assert_eq!(reference.rgb(3, 3), RADIANCE.map(|v| v as f32), "{image}: the picture stays linear");
        every_pixel_is(&reference.shown(&display), want, &format!("{image}, reference"));
        let Some(gpu) = common::gpu() else { continue };
        let image_gpu = quadray::render(gpu, &compiled, Default::default()).unwrap();
        every_pixel_is(&image_gpu.shown(&display), want, &format!("{image}, compiled shader"));
        let generic = quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap();
        every_pixel_is(&generic.shown(&display), want, &format!("{image}, generic shader"));
        // The shader file alone shows it the same way.
        let (_, abi) = quadray::load_shader(&compiled.shader.wgsl, "wall.wgsl").unwrap();
        assert_eq!(abi.display, display, "{image}: read back from the shader's text");
    }
}

#[test]
fn a_scene_without_a_display_has_no_display_constants() {
    let plain = quadray::compile_source(&wall("samples: 1"), "wall.ron", &CompileOptions::default()).unwrap();
    assert!(plain.abi.display.is_identity());
    assert!(!plain.shader.wgsl.contains("QR_EXPOSURE") && !plain.shader.wgsl.contains("QR_TONE_MAP"));
    // The display changes nothing but those two constants.
    let shown = quadray::compile_source(
        &wall("samples: 1, exposure: 1.5, tone_map: Reinhard"),
        "wall.ron",
        &Default::default(),
    )
    .unwrap();
    let extra: Vec<&str> = shown.shader.wgsl.lines().filter(|l| !plain.shader.wgsl.lines().any(|m| m == *l)).collect();
    assert!(
        extra
            .iter()
            .all(|l| l.starts_with("//") || l.starts_with("const QR_EXPOSURE") || l.starts_with("const QR_TONE_MAP")),
        "{extra:#?}"
    );
    assert_eq!(extra.iter().filter(|l| l.starts_with("const")).count(), 2, "{extra:#?}");
}

/// Past the clamp, the adaptive mask sees what is shown: two bright
/// neighbours both clamp to 255 as they are, and differ once tone mapped.
#[test]
fn the_adaptive_mask_compares_displayed_levels() {
    let colours = [10.0f32, 10.0, 10.0, 1.0, 20.0, 20.0, 20.0, 1.0];
    let keys = [0u32, 0];
    let plain = quadray::adaptive::refine_mask(2, 1, &colours, &keys, 0.05, &Default::default());
    assert_eq!(plain, [false, false], "both clamp to white");
    let reinhard = quadray::ir::Display { exposure: 0.0, tone_map: quadray::ir::ToneMap::Reinhard };
    // 10/11 and 20/21 are 245 and 250 in sRGB: 5 levels apart, past 0.01·255.
    assert_eq!((srgb(10.0 / 11.0), srgb(20.0 / 21.0)), (245, 250));
    let mapped = quadray::adaptive::refine_mask(2, 1, &colours, &keys, 0.01, &reinhard);
    assert_eq!(quadray::adaptive::refine_mask(2, 1, &colours, &keys, 0.02, &reinhard), [false, false]);
    assert_eq!(mapped, [true, true]);
}
