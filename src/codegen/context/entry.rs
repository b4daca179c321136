//! entry.wgsl: the primary rays, the samples and the entry point.

use super::super::CodegenOptions;
use super::super::literal::{f32_literal, vec3_literal};
use super::Live;
use crate::ir;
use crate::passes::{KernelForm, Rays, Specialization, ValueKind};
use minijinja::Value;
use serde::Serialize;

/// What entry.wgsl receives.
#[derive(Serialize)]
struct EntryCtx {
    /// The primary direction's scale per pixel (the plain form).
    x_scale: String,
    y_scale: String,
    /// Each component about its zero line (passes::primary), baked or live.
    components: [String; 3],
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
    // The eye is the tracing frame's origin, zero in the eye's frame; in the
    // world frame it is a position like any other.
    let at_origin = cam.eye == glam::DVec3::ZERO;
    let eye = if at_origin { vec3_literal(cam.eye) } else { live.vec3(ValueKind::Placement, cam.eye) };
    let ctx = EntryCtx {
        x_scale: f32_literal(2.0 / w),
        y_scale: f32_literal(2.0 / h),
        components: match (rays, live.on(ValueKind::CameraAxes)) {
            (Rays::Pinhole, true) => spec.primary.components.map(|c| live_component_expr(live, &c)),
            _ => spec.primary.components.map(|c| component_expr(&c)),
        },
        forward: live.vec3(ValueKind::CameraAxes, cam.forward),
        right: live.vec3(ValueKind::CameraAxes, right),
        up: live.vec3(ValueKind::CameraAxes, up),
        eye: eye.clone(),
        eye_plus: if at_origin { String::new() } else { format!("{eye} + ") },
        camera: match rays {
            Rays::Orthographic => "orthographic",
            Rays::Lens => "lens",
            Rays::Pinhole => "pinhole",
        },
        lens_radius: f32_literal(radius),
        focal_distance: f32_literal(focus),
        lens_right: lens_axis(live, lens.is_some(), cam.right * radius),
        lens_up: lens_axis(live, lens.is_some(), cam.up * radius),
        focal_forward: lens_axis(live, lens.is_some(), cam.forward * focus),
        focal_right: lens_axis(live, lens.is_some(), right * focus),
        focal_up: lens_axis(live, lens.is_some(), up * focus),
        trace: if looped { "trace" } else { "trace_0" },
        alpha: if spec.kernel.marks_cuts { "select(1.0, 0.0, qr_cut)" } else { "1.0" },
        samples,
        inv_samples: f32_literal(1.0 / f64::from(samples)),
        cone: (spec.features.filtered_textures && options.aov.is_none())
            .then(|| live.scalar(ValueKind::CameraAxes, module.image.cone_spread(cam, samples))),
        cone_start: start(samples),
        cone_start_adaptive: match module.image.cone_start(cam, 1) {
            0.0 => "0.0".to_string(),
            _ => format!("select({}, {}, refine)", start(1), start(samples)),
        },
        adaptive: spec.kernel.adaptive.is_some(),
        flat: spec.kernel.flat,
        cone_one: (spec.features.filtered_textures && spec.kernel.adaptive.is_some())
            .then(|| live.scalar(ValueKind::CameraAxes, module.image.cone_spread(cam, 1))),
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

/// A lens's axis, or the plane in focus's: baked with the camera, live with
/// it. Only a lens's rays read them, so only they take rows.
fn lens_axis(live: &mut Live, lens: bool, v: glam::DVec3) -> String {
    if lens { live.vec3(ValueKind::CameraAxes, v) } else { vec3_literal(v) }
}

/// [`component_expr`] with its numbers live: every term kept (a zero
/// coefficient of one eye is not zero at the next), its slopes and value
/// in one row, (α, β, value, 0), and its zero line's point in the next,
/// (X₀ whole, X₀ fraction, Y₀ whole, Y₀ fraction).
fn live_component_expr(live: &mut Live, c: &crate::passes::Component) -> String {
    let slope = live.row4(ValueKind::CameraAxes, [c.alpha, c.beta, c.value, 0.0]);
    let zero = live.row4(ValueKind::CameraAxes, [c.x0.0, c.x0.1, c.y0.0, c.y0.1]);
    format!(
        "qr_values[{slope}].x * ((f32(px.x) - qr_values[{zero}].x) + (s.x - qr_values[{zero}].y)) + \
         qr_values[{slope}].y * ((f32(px.y) - qr_values[{zero}].z) + (s.y - qr_values[{zero}].w)) + qr_values[{slope}].z"
    )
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
