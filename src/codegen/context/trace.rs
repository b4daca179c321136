//! trace.wgsl (a level of the unrolled form) and trace_looped.wgsl.

use super::super::CodegenOptions;
use super::super::literal::{f32_literal, u32_literal};
use super::{Live, Plan};
use crate::ir;
use crate::passes::{KernelForm, Specialization, ValueKind};
use crate::terms::Term;
use minijinja::Value;
use serde::Serialize;

/// What trace.wgsl and trace_looped.wgsl both receive.
#[derive(Serialize, Clone)]
struct TraceCommon {
    cast: bool,
    lights: usize,
    /// The ambient light (an expression), when there is some.
    ambient: Option<String>,
    /// The hit is lit by `direct_light` (some light, and shadow rays are
    /// not passes of the loop).
    direct: bool,
    min_weight: String,
    objects: bool,
    background: String,
    mirror: bool,
    dielectric: bool,
    /// Tinted reflection (§4.2) and absorbing media (§4.3); `tinted` when
    /// either: path weights are then vec3f.
    metal: bool,
    absorbing: bool,
    tinted: bool,
    nested: bool,
    /// Rays carry their cone for the textures' footprint (§5).
    filtered: bool,
    /// Each hit steps the pixel's discontinuity key (§3.1).
    adaptive: bool,
    /// The first pass adds up the pixel's flat picture (§3.1); what the
    /// primary hit's texture at its mean changes of its local light.
    flat: bool,
    flat_local: String,
    /// Some light is a spot, which may not shine at a point (§4.1).
    spots: bool,
    /// Shadow rays cross glass (§4.4).
    glass: bool,
}

/// One level of the unrolled form.
#[derive(Serialize)]
struct LevelCtx {
    #[serde(flatten)]
    common: TraceCommon,
    level: u32,
    last: bool,
}

/// The looped form.
#[derive(Serialize)]
struct LoopCtx {
    #[serde(flatten)]
    common: TraceCommon,
    stack: u32,
    max_depth: String,
    ray_budget: String,
    /// What a ray adds to `qr_traced` where it counts loop iterations.
    ray_cost: Option<String>,
}

/// The trace sections of the kernel form the passes chose: one per level
/// unrolled, or the one loop. An AOV shader has none: it writes the primary
/// hit's quantity instead.
pub(super) fn trace(module: &ir::Module, spec: &Specialization, options: &CodegenOptions, live: &mut Live) -> Plan {
    if options.aov.is_some() {
        return Plan::new();
    }
    let features = &spec.features;
    let ambient = (module.ambient != glam::DVec3::ZERO).then(|| live.vec3(ValueKind::Sky, module.ambient));
    let common = TraceCommon {
        cast: spec.kernel.casts,
        lights: module.lights.len(),
        ambient: ambient.clone(),
        direct: features.shadows,
        min_weight: f32_literal(module.min_weight),
        objects: !module.objects.is_empty(),
        background: live.vec3(ValueKind::Sky, module.background),
        mirror: features.has(Term::Mirror),
        dielectric: features.has(Term::Dielectric),
        metal: features.has(Term::Metal),
        absorbing: features.has(Term::Absorption),
        tinted: features.has(Term::Metal) || features.has(Term::Absorption),
        nested: spec.nested_ior(),
        filtered: features.filtered_textures,
        adaptive: spec.kernel.adaptive.is_some(),
        flat: spec.kernel.flat,
        flat_local: flat_local(ambient.as_deref(), features.shadows),
        spots: spec.features.spots,
        glass: spec.glass_shadows(),
    };
    match spec.kernel.form {
        KernelForm::Looped => {
            let ctx = LoopCtx {
                common,
                stack: spec.kernel.stack,
                max_depth: u32_literal(features.trace_levels - 1),
                ray_budget: u32_literal(spec.kernel.loop_budget),
                ray_cost: spec.kernel.ray_cost.map(u32_literal),
            };
            vec![("trace_looped.wgsl", None, Value::from_serialize(&ctx))]
        }
        KernelForm::Unrolled => (0..features.trace_levels)
            .map(|level| {
                let ctx = LevelCtx { common: common.clone(), level, last: level + 1 == features.trace_levels };
                ("trace.wgsl", None, Value::from_serialize(&ctx))
            })
            .collect(),
    }
}

/// What a hit's texture at its mean changes of its local light (§3.1): the
/// ambient part and, with lights, `qr_flat_light` (direct_light's part).
fn flat_local(ambient: Option<&str>, direct: bool) -> String {
    match (ambient, direct) {
        (Some(a), true) => format!("{a} * (s.mean - s.color) + qr_flat_light"),
        (Some(a), false) => format!("{a} * (s.mean - s.color)"),
        (None, true) => "qr_flat_light".to_string(),
        (None, false) => "vec3f(0.0)".to_string(),
    }
}
