//! quadric.wgsl: one routine per quadric in the form the passes chose.

use super::super::CodegenOptions;
use super::super::literal::{f32_literal, linear_combination, vec3_literal};
use super::{Live, Names, Plan, plus, tabulated};
use crate::ir::{self, Coeffs};
use crate::passes::{Form, Principal, Specialization, ValueKind};
use minijinja::Value;
use serde::Serialize;

#[derive(Serialize, Default)]
struct QuadricCtx {
    id: usize,
    name: String,
    object: String,
    shape: usize,
    kind: &'static str,
    /// plane, sphere, slab, axis_aligned or general (see passes::Form).
    form: &'static str,
    routine: &'static str,
    grad: [String; 3],
    a: String,
    value_at_o: String,
    value_at_p: String,
    with_value: bool,
    /// The textbook roots (`--naive-roots`), not the stable ones.
    naive_roots: bool,
    // The sphere form.
    center: String,
    radius_sq: String,
    // The slab form: n·d, n·o − m, n·p − m, h.
    normal: String,
    along_d: String,
    offset_o: String,
    offset_p: String,
    half: String,
    // The unspecialised form; `linear` and `constant` also of the centred one.
    matrix: String,
    linear: String,
    constant: String,
    // The centred form (passes::Form::AxisAligned and General with stable
    // roots): u = Rᵀ(p − centre), f = Σ λᵢuᵢ² + 2·l·u + c.
    centre: String,
    scales: String,
    /// Rᵀ and R, empty for axis-aligned quadrics.
    to_principal: String,
    from_principal: String,
}

/// One section per quadric, numbered across the scene.
pub(super) fn quadrics(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    names: &Names,
    live: &mut Live,
) -> Plan {
    let mut plan = Plan::new();
    for ((oi, object), ids) in module.objects.iter().enumerate().zip(module.quadric_ids()) {
        if tabulated(spec, oi) {
            continue;
        }
        for ((si, q), id) in object.quadrics.iter().enumerate().zip(ids) {
            let form = &spec.forms[oi][si];
            let with_value = spec.inside_tests[oi] || spec.refined.contains(&id);
            let principal = spec.principal[oi][si].as_ref();
            let ctx = quadric_ctx(id, &names.objects[oi], si + 1, q, form, with_value, principal, live);
            let ctx = QuadricCtx { naive_roots: options.numerics.roots == crate::passes::Roots::Naive, ..ctx };
            plan.push(("quadric.wgsl", Some(object.name.clone()), Value::from_serialize(&ctx)));
        }
    }
    plan
}

fn quadric_ctx(
    id: usize,
    object: &str,
    shape: usize,
    q: &ir::Quadric,
    form: &Form,
    with_value: bool,
    principal: Option<&Principal>,
    live: &mut Live,
) -> QuadricCtx {
    let Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c } = q.coeffs;
    let l = glam::DVec3::new(x, y, z) / 2.0;
    // What a move of the eye by t changes: f(p + t) = pᵀQp + 2(Qt + l)·p + f(t),
    // so the constant, and the linear part unless Q is zero (a plane), one
    // row each when positions are live.
    let moved = live.on(ValueKind::Placement);
    let uses_l = principal.is_none()
        && (matches!(form, Form::Plane | Form::AxisAligned) || (*form == Form::General && with_value));
    let live_l = (moved && uses_l && *form != Form::Plane).then(|| live.components(ValueKind::Placement, l)).flatten();
    let live_c = (moved && uses_l).then(|| live.scalar(ValueKind::Placement, c));
    let l_text = |l_live: &Option<[String; 3]>| match l_live {
        Some(l) => Some(format!("vec3f({})", l.join(", "))),
        None => (l != glam::DVec3::ZERO).then(|| vec3_literal(l)),
    };
    // f(p) = p·(g + l) + c with g = Q p + l.
    let value = |p: &str| {
        let g_plus_l = l_text(&live_l).map_or_else(|| "g".to_string(), |l| format!("g + {l}"));
        let dot = format!("dot({g_plus_l}, {p})");
        match &live_c {
            Some(c) => format!("{dot} + {c}"),
            None => linear_combination(&[(1.0, &dot), (c, "")]),
        }
    };
    let mut ctx = QuadricCtx {
        id,
        name: format!("q{id}"),
        object: object.to_string(),
        shape,
        kind: q.source,
        routine: form.routine(principal),
        value_at_o: value("o"),
        value_at_p: value("p"),
        with_value,
        ..Default::default()
    };
    if let (Form::AxisAligned | Form::General, Some(pr)) = (form, principal) {
        ctx.form = "centred";
        ctx.centre = live.vec3(ValueKind::Placement, pr.centre);
        ctx.scales = vec3_literal(pr.scales);
        ctx.linear = live.vec3(ValueKind::Placement, pr.linear);
        ctx.constant = live.scalar(ValueKind::Placement, pr.constant);
        if *form == Form::General {
            let mat = |m: glam::DMat3| {
                format!("mat3x3f({}, {}, {})", vec3_literal(m.x_axis), vec3_literal(m.y_axis), vec3_literal(m.z_axis))
            };
            ctx.to_principal = mat(pr.rotation.transpose());
            ctx.from_principal = mat(pr.rotation);
        }

        return ctx;
    }
    match *form {
        Form::Sphere { center, radius_sq, .. } => {
            ctx.form = "sphere";
            ctx.center = live.vec3(ValueKind::Placement, glam::DVec3::from_array(center));
            ctx.radius_sq = f32_literal(radius_sq);
        }
        Form::Slab { normal, middle, half } => {
            ctx.form = "slab";
            let n = glam::DVec3::from_array(normal);
            let live_middle = moved.then(|| live.scalar(ValueKind::Placement, middle));
            let along = |v: &str| {
                let (x, y, z) = (format!("{v}.x"), format!("{v}.y"), format!("{v}.z"));
                match &live_middle {
                    Some(m) => format!("{} - {m}", linear_combination(&[(n.x, &x), (n.y, &y), (n.z, &z)])),
                    None => linear_combination(&[(n.x, &x), (n.y, &y), (n.z, &z), (-middle, "")]),
                }
            };
            ctx.normal = vec3_literal(n);
            ctx.along_d = linear_combination(&[(n.x, "d.x"), (n.y, "d.y"), (n.z, "d.z")]);
            ctx.offset_o = along("o");
            ctx.offset_p = along("p");
            ctx.half = f32_literal(half);
        }
        Form::General => {
            ctx.form = "general";
            let m = q.coeffs.to_matrix();
            let cols: Vec<String> = (0..3).map(|i| vec3_literal(m.col(i).truncate())).collect();
            ctx.matrix = format!("mat3x3f({})", cols.join(", "));
            ctx.linear = live.vec3(ValueKind::Placement, l);
            ctx.constant = live.scalar(ValueKind::Placement, c);
        }
        Form::Plane | Form::AxisAligned => {
            ctx.form = if *form == Form::Plane { "plane" } else { "axis_aligned" };
            let rows = [[xx, xy / 2.0, xz / 2.0], [xy / 2.0, yy, yz / 2.0], [xz / 2.0, yz / 2.0, zz]];
            ctx.grad = [0, 1, 2].map(|i| {
                let [qx, qy, qz] = rows[i];
                let quadratic = [(qx, "p.x"), (qy, "p.y"), (qz, "p.z")];
                match &live_l {
                    Some(l) => plus(linear_combination(&quadratic), &l[i]),
                    None => linear_combination(&[quadratic[0], quadratic[1], quadratic[2], (l[i], "")]),
                }
            });
            ctx.a = linear_combination(&[
                (xx, "d.x * d.x"),
                (yy, "d.y * d.y"),
                (zz, "d.z * d.z"),
                (xy, "d.x * d.y"),
                (xz, "d.x * d.z"),
                (yz, "d.y * d.z"),
            ]);
        }
    }
    ctx
}
