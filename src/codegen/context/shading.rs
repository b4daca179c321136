//! shading.wgsl: the materials' cases, the lights, the light term, Fresnel
//! and the index outside nested dielectrics.

use super::super::CodegenOptions;
use super::super::literal::{f32_literal, vec3_literal};
use super::{Live, Names, tabulated};
use crate::ir;
use crate::limits::MAX_SWITCH_CASES;
use crate::passes::{CaseColour, Specialization, ValueKind};
use crate::terms::{self, Field, Term, Value as TermValue};
use minijinja::Value;
use serde::Serialize;

#[derive(Serialize, Clone)]
struct LightCtx {
    /// Its `light_sample` case, 0-based, and its number in words, 1-based.
    index: usize,
    number: usize,
    /// "point", "directional", "spot" or "cell".
    kind: &'static str,
    position: String,
    to_light: String,
    color: String,
    /// A spot's axis and the cosines of its cone and hotspot; a cell's
    /// corner is `position`, its sides `axis` and `edge`.
    axis: String,
    edge: String,
    cos_cone: String,
    cos_hotspot: String,
}

/// A dielectric the index outside another is tested against.
#[derive(Serialize)]
struct NestedCtx {
    id: usize,
    name: String,
    ior: String,
    absorption: String,
}

/// A dielectric case in `surface_medium`: what a shadow ray crossing it
/// needs (§4.4).
#[derive(Serialize, Clone)]
struct MediumCtx {
    label: u32,
    comment: String,
    /// Its ior, or (ior, absorption) where some dielectric absorbs.
    medium: String,
}

#[derive(Serialize, Clone)]
struct CaseCtx {
    label: u32,
    comment: String,
    /// The `Surface(...)` constructor arguments.
    fields: String,
    /// A texture in object space: the linear map to it, bound as
    /// `to_object` before the constructor (and, filtered, the footprint
    /// mapped by it as `fp_object`).
    to_object: Option<String>,
}

/// What shading.wgsl receives.
#[derive(Serialize)]
struct ShadingCtx {
    /// The ray-offset method and its constants.
    scaled_offset: bool,
    scaled_offset_value: String,
    fixed_offset_value: String,
    checker: bool,
    stripes: bool,
    /// Textures are box-filtered over a footprint `surface_at` receives.
    filtered: bool,
    /// Blocked lights step the pixel's discontinuity key (§3.1).
    adaptive: bool,
    /// `Surface` has its texture's mean, and `direct_light` adds up what
    /// it changes of the light (§3.1).
    flat: bool,
    /// The material terms with code of their own here.
    specular: bool,
    dielectric: bool,
    mirror: bool,
    shadows: bool,
    /// The lights, in switches of at most `max_cases`; whether one is a
    /// spot (which may not shine at a point).
    spots: bool,
    /// Some light is a cell of an area light, aimed at by the sample's
    /// jitter `qr_jitter` (§4.5).
    cells: bool,
    light_count: usize,
    lights: Vec<Vec<LightCtx>>,
    /// The `surface_at` cases, in switches of at most `max_cases`.
    cases: Vec<Vec<CaseCtx>>,
    max_cases: usize,
    /// The `Surface` struct's fields beside its colour.
    surface_fields: Vec<SurfaceFieldCtx>,
    /// The dielectrics the index outside another tests, last first.
    nested: Vec<NestedCtx>,
    /// Whether the index outside depends on position (§6), and whether
    /// some dielectric absorbs (§4.3): which searches of `nested` exist.
    nested_ior: bool,
    absorbing: bool,
    metal: bool,
    cast: bool,
    /// Some case's texture lies in an object's space: `footprint_in` maps
    /// its footprint (only where textures are filtered).
    object_space: bool,
    /// Shadow rays cross glass (§4.4): the dielectric cases, in switches,
    /// and the most crossings a shadow ray can make; `counted` where each
    /// crossing counts against the looped form's ray budget.
    glass: bool,
    media: Vec<Vec<MediumCtx>>,
    crossings: String,
    counted: bool,
}

pub(super) fn shading(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    names: &Names,
    live: &mut Live,
) -> (&'static str, Option<String>, Value) {
    let features = &spec.features;
    // Tested last first: the last dielectric in scene order containing p wins.
    let nested: Vec<NestedCtx> = (spec.shading.nested.iter().rev())
        .map(|&id| NestedCtx {
            id,
            name: names.objects[id].clone(),
            ior: f32_literal(module.materials[module.objects[id].material].terms.ior.unwrap_or(1.0)),
            absorption: vec3_literal(module.materials[module.objects[id].material].terms.absorption),
        })
        .collect();
    let lights: Vec<LightCtx> = module.lights.iter().enumerate().map(|(i, l)| light_ctx(i, l, live)).collect();
    let cases = surface_cases(module, spec, names, live);
    let absorbing = features.has(Term::Absorption);
    let media: Vec<MediumCtx> = (spec.shading.media.iter())
        .map(|&k| {
            let terms = &module.materials[spec.shading.cases[k].material].terms;
            let ior = f32_literal(terms.ior.unwrap_or(1.0));
            MediumCtx {
                label: cases[k].label,
                comment: cases[k].comment.clone(),
                medium: if absorbing {
                    let a = terms.absorption;
                    format!("vec4f({ior}, {}, {}, {})", f32_literal(a.x), f32_literal(a.y), f32_literal(a.z))
                } else {
                    ior
                },
            }
        })
        .collect();
    let ctx = ShadingCtx {
        scaled_offset: options.numerics.offset == crate::passes::Offset::Scaled,
        scaled_offset_value: f32_literal(crate::passes::SCALED_OFFSET),
        fixed_offset_value: f32_literal(crate::passes::FIXED_OFFSET),
        checker: features.checker,
        stripes: features.stripes,
        filtered: features.filtered_textures,
        adaptive: spec.kernel.adaptive.is_some(),
        flat: spec.kernel.flat,
        specular: features.has(Term::Specular),
        dielectric: features.has(Term::Dielectric),
        mirror: features.has(Term::Mirror),
        shadows: features.shadows,
        spots: spec.features.spots,
        cells: spec.features.area_lights,
        light_count: lights.len(),
        lights: lights.chunks(MAX_SWITCH_CASES).map(<[LightCtx]>::to_vec).collect(),
        cases: cases.chunks(MAX_SWITCH_CASES).map(<[CaseCtx]>::to_vec).collect(),
        max_cases: MAX_SWITCH_CASES,
        surface_fields: surface_fields(features),
        nested,
        nested_ior: spec.nested_ior(),
        absorbing,
        metal: features.has(Term::Metal),
        cast: spec.kernel.casts,
        object_space: spec.shading.cases.iter().any(|c| c.frame.is_some()),
        glass: spec.glass_shadows(),
        media: media.chunks(MAX_SWITCH_CASES).map(<[MediumCtx]>::to_vec).collect(),
        crossings: crate::codegen::literal::u32_literal(spec.kernel.crossings),
        counted: spec.kernel.form == crate::passes::KernelForm::Looped && options.aov.is_none(),
    };
    ("shading.wgsl", None, Value::from_serialize(&ctx))
}

fn light_ctx(index: usize, light: &ir::Light, live: &mut Live) -> LightCtx {
    use ValueKind::{LightColour as Tint, LightDirection as Direction, LightPlace as Place};
    let mut ctx = LightCtx {
        index,
        number: index + 1,
        kind: "point",
        position: String::new(),
        to_light: String::new(),
        color: String::new(),
        axis: String::new(),
        edge: String::new(),
        cos_cone: String::new(),
        cos_hotspot: String::new(),
    };
    match *light {
        ir::Light::Point { position, color } => {
            (ctx.position, ctx.color) = (live.vec3(Place, position), live.vec3(Tint, color));
        }
        ir::Light::Directional { to_light, color } => {
            (ctx.kind, ctx.to_light, ctx.color) =
                ("directional", live.vec3(Direction, to_light), live.vec3(Tint, color));
        }
        ir::Light::Spot { position, axis, cos_cone, cos_hotspot, color } => {
            (ctx.kind, ctx.position, ctx.color) = ("spot", live.vec3(Place, position), live.vec3(Tint, color));
            (ctx.axis, ctx.cos_cone, ctx.cos_hotspot) =
                (vec3_literal(axis), f32_literal(cos_cone), f32_literal(cos_hotspot));
        }
        ir::Light::Cell { corner, edges, color, .. } => {
            (ctx.kind, ctx.position, ctx.color) = ("cell", live.vec3(Place, corner), live.vec3(Tint, color));
            (ctx.axis, ctx.edge) = (vec3_literal(edges[0]), vec3_literal(edges[1]));
        }
    }
    ctx
}

/// A field of the WGSL `Surface` struct beside its colour.
#[derive(Serialize)]
struct SurfaceFieldCtx {
    name: &'static str,
    ty: &'static str,
    note: &'static str,
}

/// The `Surface` fields of the terms the shader has, in the list's order.
fn surface_fields(features: &crate::passes::Features) -> Vec<SurfaceFieldCtx> {
    (features.terms.iter())
        .flat_map(|t| t.fields())
        .map(|f| SurfaceFieldCtx { name: f.name, ty: f.kind.wgsl(), note: f.note })
        .collect()
}

/// A term's field value as WGSL: a watch draft's live fields read the
/// uniform buffer, the rest are literals.
fn term_value(field: &Field, value: TermValue, live: &mut Live) -> String {
    match (value, field.live) {
        (TermValue::Scalar(x), terms::Live::Live) => live.scalar(ValueKind::Factor, x),
        (TermValue::Scalar(x), terms::Live::Literal) => f32_literal(x),
        (TermValue::Colour(c), terms::Live::Live) => live.vec3(ValueKind::Factor, c),
        (TermValue::Colour(c), terms::Live::Literal) => vec3_literal(c),
    }
}

/// The colour expression of a case at hit point p; a filtered texture
/// averages over the footprint `fp`. A texture in object space maps the
/// point, and the footprint by `footprint_in` (§5).
fn color_expr(colour: CaseColour, filtered: bool, live: &mut Live) -> String {
    let point = |inset: f64, linear: Option<glam::DMat3>| match linear {
        Some(_) => format!("to_object * (p - n_out * {})", f32_literal(inset)),
        None => format!("p - n_out * {}", f32_literal(inset)),
    };
    let footprint = |linear: Option<glam::DMat3>| match linear {
        Some(_) => "fp_object".to_string(),
        None => "fp".to_string(),
    };
    match colour {
        CaseColour::Solid(c) => live.vec3(ValueKind::Colour, c),
        CaseColour::Checker { linear, inset, size, phase, even, odd } => format!(
            "checker{}({}, {}, {}, {}, {}{})",
            if filtered { "_box" } else { "" },
            point(inset, linear),
            f32_literal(size),
            live.vec3(ValueKind::Placement, phase),
            live.texture_colour(even),
            live.texture_colour(odd),
            if filtered { format!(", {}", footprint(linear)) } else { String::new() }
        ),
        CaseColour::Stripes { linear, inset, axis, width, phase, even, odd } => {
            let axis = ["x", "y", "z"][axis];
            let fp = footprint(linear);
            format!(
                "stripes{}(({}).{axis}, {}, {}, {}, {}{})",
                if filtered { "_box" } else { "" },
                point(inset, linear),
                f32_literal(width),
                live.scalar(ValueKind::Placement, phase),
                live.texture_colour(even),
                live.texture_colour(odd),
                if filtered { format!(", {fp}.step.{axis}, {fp}.w.{axis}, fp.taps") } else { String::new() }
            )
        }
    }
}

/// `mat3x3f(...)` of a matrix's columns as literals.
fn matrix_literal(m: glam::DMat3) -> String {
    let cols = [m.x_axis, m.y_axis, m.z_axis].map(vec3_literal);
    format!("mat3x3f({})", cols.join(", "))
}

/// One `switch` case per material (the shading pass's cases).
fn surface_cases(module: &ir::Module, spec: &Specialization, names: &Names, live: &mut Live) -> Vec<CaseCtx> {
    let features = &spec.features;
    (spec.shading.cases.iter())
        .enumerate()
        .map(|(k, case)| {
            let (mi, members) = (case.material, &case.members);
            let m = &module.materials[mi];
            let (in_table, literal): (Vec<usize>, Vec<usize>) = members.iter().partition(|&&o| tabulated(spec, o));
            let mut objects: Vec<String> = literal.iter().map(|&o| format!("\"{}\"", names.objects[o])).collect();
            if !in_table.is_empty() {
                objects.push(format!("{} in the table", in_table.len()));
            }
            let objects = objects.join(", ");
            let mut fields = vec![color_expr(case.colour, features.filtered_textures, live)];
            if spec.kernel.flat {
                fields.push(live.vec3(ValueKind::Colour, m.surface.mean()));
            }
            for &term in &features.terms {
                let values = m.terms.values(term).into_iter();
                fields.extend(term.fields().iter().zip(values).map(|(field, value)| term_value(field, value, live)));
            }
            CaseCtx {
                label: k as u32 + 1,
                comment: format!("material \"{}\": {objects}", names.materials[mi]),
                fields: fields.join(", "),
                to_object: case.colour.linear().map(matrix_literal),
            }
        })
        .collect()
}
