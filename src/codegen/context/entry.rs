//! entry.wgsl: the primary rays, the samples and the entry point.

use super::super::CodegenOptions;
use super::super::literal::{f32_literal, vec3_literal};
use super::Live;
use crate::ir;
use crate::passes::{KernelForm, Rays, Specialization};
use minijinja::Value;
use serde::Serialize;

/// What entry.wgsl receives.
#[derive(Serialize)]
struct EntryCtx {
    /// The primary direction's scale per pixel (the plain form).
    x_scale: String,
    y_scale: String,
    /// Each component about its zero line (passes::primary), or None for
    /// the plain form a draft keeps.
    components: Option<[String; 3]>,
    forward: String,
    right: String,
    up: String,
    eye: String,
    /// "pinhole", "orthographic" or "lens" (§3.2).
    camera: &'static str,
    /// `eye + ` for the rays that start off the eye; empty in the eye's frame.
    eye_plus: String,
    /// A lens's disk axes (right and up times its radius), and the plane in
    /// focus's forward, right and up (the view's, times its distance).
    lens_radius: String,
    focal_distance: String,
    lens_right: String,
    lens_up: String,
    focal_forward: String,
    focal_right: String,
    focal_up: String,
    /// The trace function of the kernel form.
    trace: &'static str,
    alpha: &'static str,
    samples: u32,
    inv_samples: String,
    /// The spread of each sample's ray cone, when textures are filtered,
    /// and its width where it starts (an orthographic camera's; "0.0").
    cone: Option<String>,
    cone_start: String,
    cone_start_adaptive: String,
    /// Adaptive (§3.1): the first pass's one-sample cone spread, the key's mask.
    adaptive: bool,
    /// The first pass writes the flat picture after each colour (QR_FLAT).
    flat: bool,
    cone_one: Option<String>,
    key_mask: String,
    refine_row: u32,
    cuts: bool,
    workgroup: [u32; 2],
    aov: Option<&'static str>,
    objects: bool,
    lights: usize,
    lights_f32: String,
    /// Some light is a spot, which may not shine at a point (§4.1).
    spots: bool,
    /// Shadow rays cross glass (§4.4): the shadow AOV asks `shadow_through`.
    glass: bool,
    /// Each sample sets its jitter in the area lights' cells (§4.5).
    cells: bool,
    /// The shadow AOV's share of each light (a cell a share of its area
    /// light), where some light is a cell, and the scene's lights.
    light_shares: Option<String>,
    scene_lights: String,
}

pub(super) fn entry(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    live: &mut Live,
) -> (&'static str, Option<String>, Value) {
    let cam = &module.camera;
    let (w, h) = (module.image.width as f64, module.image.height as f64);
    let samples = module.image.samples;
    let looped = spec.kernel.form == KernelForm::Looped;
    let (right, up) = (cam.right * (cam.half_height * w / h), cam.up * cam.half_height);
    let rays = spec.rays;
    let lens = cam.lens.filter(|_| rays == Rays::Lens);
    let (radius, focus) = lens.map_or((0.0, 1.0), |l| (l.radius, l.focal_distance));
    // Baked, not live: a draft's orthographic height keeps its old cones.
    let start = |n: u32| match module.image.cone_start(cam, n) {
        0.0 => "0.0".to_string(),
        v => f32_literal(v),
    };
    let ctx = EntryCtx {
        x_scale: f32_literal(2.0 / w),
        y_scale: f32_literal(2.0 / h),
        // A draft's camera is live: it keeps the form of forward, right and up.
        components: (!live.on).then(|| spec.primary.components.map(|c| component_expr(&c))),
        forward: live.vec3(cam.forward),
        right: live.vec3(right),
        up: live.vec3(up),
        eye: vec3_literal(cam.eye),
        eye_plus: if cam.eye == glam::DVec3::ZERO { String::new() } else { format!("{} + ", vec3_literal(cam.eye)) },
        camera: match rays {
            Rays::Orthographic => "orthographic",
            Rays::Lens => "lens",
            Rays::Pinhole => "pinhole",
        },
        lens_radius: f32_literal(radius),
        focal_distance: f32_literal(focus),
        lens_right: vec3_literal(cam.right * radius),
        lens_up: vec3_literal(cam.up * radius),
        focal_forward: vec3_literal(cam.forward * focus),
        focal_right: vec3_literal(right * focus),
        focal_up: vec3_literal(up * focus),
        trace: if looped { "trace" } else { "trace_0" },
        alpha: if spec.kernel.marks_cuts { "select(1.0, 0.0, qr_cut)" } else { "1.0" },
        samples,
        inv_samples: f32_literal(1.0 / f64::from(samples)),
        cone: (spec.features.filtered_textures && options.aov.is_none())
            .then(|| live.scalar(module.image.cone_spread(cam, samples))),
        cone_start: start(samples),
        cone_start_adaptive: match module.image.cone_start(cam, 1) {
            0.0 => "0.0".to_string(),
            _ => format!("select({}, {}, refine)", start(1), start(samples)),
        },
        adaptive: spec.kernel.adaptive.is_some(),
        flat: spec.kernel.flat,
        cone_one: (spec.features.filtered_textures && spec.kernel.adaptive.is_some())
            .then(|| live.scalar(module.image.cone_spread(cam, 1))),
        key_mask: format!("0x{:X}", (1u32 << ir::KEY_BITS) - 1),
        refine_row: crate::abi::REFINE_ROW,
        cuts: spec.kernel.marks_cuts,
        workgroup: options.workgroup,
        aov: options.aov.map(|a| a.name()),
        objects: !module.objects.is_empty(),
        lights: module.lights.len(),
        lights_f32: f32_literal(module.lights.len() as f64),
        spots: spec.features.spots,
        glass: spec.glass_shadows(),
        cells: spec.features.area_lights && samples > 1 && options.aov.is_none(),
        light_shares: (spec.features.area_lights && options.aov.is_some())
            .then(|| module.lights.iter().map(|l| f32_literal(l.share())).collect::<Vec<_>>().join(", ")),
        scene_lights: f32_literal(module.lights.iter().map(ir::Light::share).sum::<f64>().round()),
    };
    ("entry.wgsl", None, Value::from_serialize(&ctx))
}

/// One component of the primary direction, about its zero line
/// (passes::primary): `px` and `s` are the template's pixel and offset.
fn component_expr(c: &crate::passes::Component) -> String {
    // `base - v` written with the sign folded in.
    let minus = |base: String, v: f64| match v {
        0.0 => base,
        v if v < 0.0 => format!("({base} + {})", f32_literal(-v)),
        v => format!("({base} - {})", f32_literal(v)),
    };
    let difference = |axis: &str, (whole, fraction): (f64, f64)| {
        format!("({} + {})", minus(format!("f32(px.{axis})"), whole), minus(format!("s.{axis}"), fraction))
    };
    let mut text = String::new();
    for (coefficient, axis, at) in [(c.alpha, "x", c.x0), (c.beta, "y", c.y0)] {
        if coefficient != 0.0 {
            let sign = if text.is_empty() { "" } else { " + " };
            text += &format!("{sign}{} * {}", f32_literal(coefficient), difference(axis, at));
        }
    }
    match (text.is_empty(), c.value) {
        (true, v) => f32_literal(v),
        (false, 0.0) => text,
        (false, v) if v < 0.0 => format!("{text} - {}", f32_literal(-v)),
        (false, v) => format!("{text} + {}", f32_literal(v)),
    }
}
