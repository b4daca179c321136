//! prelude.wgsl: the header, the shared structs and the span helpers the
//! scene's routines use.

use super::super::CodegenOptions;
use super::super::literal::{comment_text, u32_literal};
use crate::ir;
use crate::passes::Specialization;
use minijinja::Value;
use serde::Serialize;

/// What prelude.wgsl receives.
#[derive(Serialize)]
struct PreludeCtx {
    version: &'static str,
    scene: String,
    /// The eye's world position when the shader traces in its frame.
    eye: Option<String>,
    /// The eye moves (its position is a live value): the header names none.
    moving_eye: bool,
    /// The kinds of value read from qr_values, in words (empty: none).
    live: String,
    width: String,
    height: String,
    samples: String,
    /// The span helpers the routines call (passes::SpanHelpers).
    quadratic: bool,
    centred: bool,
    naive_roots: bool,
    spheres: bool,
    slab: bool,
    general: bool,
    bounds: bool,
    cut: bool,
    aov_code: String,
    /// Rows of the `qr_values` uniform (0: none).
    values: usize,
    /// The adaptive threshold, when the shader refines.
    adaptive: Option<String>,
    /// The first pass writes each pixel's flat picture after its colour.
    flat: bool,
    key_prime: u32,
    /// The exposure and tone-map code, unless the picture is shown as it is.
    display: Option<(String, String)>,
}

pub(super) fn prelude(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    values: usize,
) -> (&'static str, Option<String>, Value) {
    let helpers = spec.span_helpers();
    let o = module.origin;
    let ctx = PreludeCtx {
        version: env!("CARGO_PKG_VERSION"),
        scene: comment_text(&options.scene_name),
        eye: (o != glam::DVec3::ZERO).then(|| format!("({}, {}, {})", o.x, o.y, o.z)),
        moving_eye: spec.binding.is_live(crate::passes::ValueKind::Placement),
        live: if values == 0 {
            String::new()
        } else {
            spec.binding.live_kinds().map(|k| k.name()).collect::<Vec<_>>().join(", ")
        },
        width: u32_literal(module.image.width),
        height: u32_literal(module.image.height),
        samples: u32_literal(module.image.samples),
        quadratic: helpers.quadratic,
        centred: helpers.centred,
        naive_roots: options.numerics.roots == crate::passes::Roots::Naive,
        spheres: helpers.sphere,
        slab: helpers.slab,
        general: helpers.general,
        bounds: helpers.boxes,
        cut: spec.kernel.marks_cuts,
        aov_code: u32_literal(options.aov.map_or(0, |a| a.code())),
        values,
        adaptive: spec.kernel.adaptive.map(super::super::literal::f32_literal),
        flat: spec.kernel.flat,
        key_prime: ir::KEY_PRIME,
        display: {
            let d = module.image.display;
            (!d.is_identity())
                .then(|| (super::super::literal::f32_literal(f64::from(d.exposure)), u32_literal(d.tone_map.code())))
        },
    };
    ("prelude.wgsl", None, Value::from_serialize(&ctx))
}
