//! What each template receives: decisions made and numbers formatted.

use super::CodegenOptions;
use super::literal::{comment_text, f32_literal, linear_combination, u32_literal, vec3_literal};
use crate::abi;
use crate::ir::{self, Coeffs, Surface};
use crate::limits::MAX_SWITCH_CASES;
use crate::passes::{Form, KernelForm, Principal, Specialization, TableKind};
use crate::terms::{self, Field, Kind, Term, Value as TermValue};
use minijinja::Value;
use serde::Serialize;

/// The sections of a shader in order: (template, subject, context).
pub(super) type Plan = Vec<(&'static str, Option<String>, Value)>;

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

#[derive(Serialize)]
struct CandidateCtx {
    root: String,
    quadric: usize,
    inside: Vec<String>,
}

#[derive(Serialize)]
struct ObjectCtx {
    id: usize,
    name: String,
    material: String,
    quadrics: Vec<usize>,
    candidates: Vec<CandidateCtx>,
    with_inside: bool,
    /// [min, max] of the bounding box, when the object has one.
    bounds: Option<[String; 2]>,
}

#[derive(Serialize)]
struct NamedCtx {
    id: usize,
    /// Its `surface_at` case.
    surface: u32,
    name: String,
    caster: bool,
}

#[derive(Serialize)]
struct LightCtx {
    /// Its `light_sample` case, 0-based, and its number in words, 1-based.
    index: usize,
    number: usize,
    point: bool,
    position: String,
    to_light: String,
    color: String,
}

/// A dielectric the index outside another is tested against.
#[derive(Serialize)]
struct NestedCtx {
    id: usize,
    name: String,
    ior: String,
}

#[derive(Serialize)]
struct CaseCtx {
    label: u32,
    comment: String,
    /// The `Surface(...)` constructor arguments.
    fields: String,
}

/// Every section of the shader, in order, each from the passes' decisions.
/// With `live_values`, also the rows of `qr_values`.
pub(super) fn plan(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    rows: &[Row],
) -> (Plan, Vec<[f32; 4]>) {
    let names = Names {
        objects: module.objects.iter().map(|o| comment_text(&o.name)).collect(),
        materials: module.materials.iter().map(|m| comment_text(&m.name)).collect(),
    };
    let live = Live { on: options.live_values, rows: Default::default() };
    let mut plan: Plan = Vec::new();
    plan.extend(quadrics(module, spec, options, &names));
    plan.extend(objects(module, spec, &names));
    plan.extend(table(module, spec, options, rows));
    plan.push(scene(module, spec, &names));
    plan.push(shading(module, spec, options, &names, &live));
    plan.extend(trace(module, spec, options, &live));
    plan.push(entry(module, spec, options, &live));
    // The prelude declares qr_values, whose length is known only now.
    let values = live.rows.into_inner();
    plan.insert(0, prelude(module, spec, options, values.len()));
    (plan, values)
}

/// Where the values an edit most often changes go (colours, diffuse,
/// specular and shininess, lights, ambient, background, the camera's
/// axes): literals, or with `live_values` rows of the `qr_values` uniform,
/// so that a shader of the same structure takes new values without a new
/// pipeline. Each value takes one row; the text names the row.
struct Live {
    on: bool,
    rows: std::cell::RefCell<Vec<[f32; 4]>>,
}

impl Live {
    fn row(&self, row: [f64; 3]) -> usize {
        let mut rows = self.rows.borrow_mut();
        rows.push([row[0] as f32, row[1] as f32, row[2] as f32, 0.0]);
        rows.len() - 1
    }

    fn vec3(&self, v: glam::DVec3) -> String {
        if self.on { format!("qr_values[{}].xyz", self.row(v.to_array())) } else { vec3_literal(v) }
    }

    fn scalar(&self, x: f64) -> String {
        if self.on { format!("qr_values[{}].x", self.row([x, 0.0, 0.0])) } else { f32_literal(x) }
    }
}

/// Object and material names as they may appear in comments.
struct Names {
    objects: Vec<String>,
    materials: Vec<String>,
}

fn prelude(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    values: usize,
) -> (&'static str, Option<String>, Value) {
    let forms = || spec.forms.iter().flatten();
    (
        "prelude.wgsl",
        None,
        minijinja::context! {
            version => env!("CARGO_PKG_VERSION"),
            scene => comment_text(&options.scene_name),
            eye => (module.origin != glam::DVec3::ZERO).then(|| {
                let o = module.origin;
                format!("({}, {}, {})", o.x, o.y, o.z)
            }),
            width => u32_literal(module.image.width),
            height => u32_literal(module.image.height),
            samples => u32_literal(module.image.samples()),
            quadratic => forms().any(|f| !matches!(f, Form::Plane | Form::Slab { .. })),
            centred => spec.principal.iter().flatten().any(Option::is_some),
            naive_roots => options.numerics.roots == super::Roots::Naive,
            spheres => forms().any(|f| matches!(f, Form::Sphere { .. })),
            slab => forms().any(|f| matches!(f, Form::Slab { .. })),
            // span_general: for General forms, and for table records of the
            // General kind (any quadratic, with --naive-roots).
            general => forms().any(|f| matches!(f, Form::General))
                || spec.table.iter().flat_map(|t| &t.groups).any(|g| g.kinds.contains(&crate::passes::TableKind::General)),
            bounds => spec.bounds.iter().any(Option::is_some),
            cut => spec.kernel.marks_cuts,
            aov_code => u32_literal(options.aov.map_or(0, |a| a.code())),
            values => values,
        },
    )
}

/// Whether object `oi` is in the table (its quadrics and routine are not
/// emitted one by one).
fn tabulated(spec: &Specialization, oi: usize) -> bool {
    spec.table.as_ref().is_some_and(|t| t.holds(oi))
}

/// One section per quadric, numbered across the scene.
fn quadrics(module: &ir::Module, spec: &Specialization, options: &CodegenOptions, names: &Names) -> Plan {
    let mut plan = Plan::new();
    for ((oi, object), ids) in module.objects.iter().enumerate().zip(module.quadric_ids()) {
        if tabulated(spec, oi) {
            continue;
        }
        for ((si, q), id) in object.quadrics.iter().enumerate().zip(ids) {
            let form = &spec.forms[oi][si];
            let with_value = spec.inside_tests[oi] || spec.refined.contains(&id);
            let ctx = quadric_ctx(id, &names.objects[oi], si + 1, q, form, with_value, spec.principal[oi][si].as_ref());
            let ctx = minijinja::context! { naive_roots => options.numerics.roots == super::Roots::Naive, ..Value::from_serialize(&ctx) };
            plan.push(("quadric.wgsl", Some(object.name.clone()), ctx));
        }
    }
    plan
}

/// One section per object: its nearest crossing, and its inside test if needed.
fn objects(module: &ir::Module, spec: &Specialization, names: &Names) -> Plan {
    let mut plan = Plan::new();
    for ((oi, object), ids) in module.objects.iter().enumerate().zip(module.quadric_ids()) {
        let ids: Vec<usize> = ids.collect();
        if tabulated(spec, oi) {
            continue;
        }
        let mut candidates = Vec::new();
        for li in 0..object.quadrics.len() {
            let others: Vec<String> =
                (0..object.quadrics.len()).filter(|&j| j != li).map(|j| format!("s{j}")).collect();
            // A plane's span ends at T_FAR, which is never a hit.
            let roots = spec.forms[oi][li].roots();
            for root in roots {
                candidates.push(CandidateCtx {
                    root: format!("s{li}.{root}"),
                    quadric: ids[li],
                    inside: others.clone(),
                });
            }
        }
        let ctx = ObjectCtx {
            id: oi,
            name: names.objects[oi].clone(),
            material: names.materials[object.material].clone(),
            quadrics: ids,
            candidates,
            with_inside: spec.inside_tests[oi],
            bounds: spec.bounds[oi]
                .map(|b| [vec3_literal(glam::DVec3::from_array(b.min)), vec3_literal(glam::DVec3::from_array(b.max))]),
        };
        plan.push(("object.wgsl", Some(object.name.clone()), Value::from_serialize(&ctx)));
    }
    plan
}

fn scene(module: &ir::Module, spec: &Specialization, names: &Names) -> (&'static str, Option<String>, Value) {
    let labels = &spec.shading.labels;
    let named = |id: usize| NamedCtx {
        id,
        surface: labels[id],
        name: names.objects[id].clone(),
        caster: module.objects[id].shadows,
    };
    let literal = || (0..module.objects.len()).filter(|&oi| !tabulated(spec, oi));
    let objects: Vec<NamedCtx> = literal().map(named).collect();
    let casters: Vec<NamedCtx> = literal().filter(|&id| module.objects[id].shadows).map(named).collect();
    let quadrics: Vec<usize> = (module.quadric_ids().into_iter().enumerate())
        .filter(|&(oi, _)| !tabulated(spec, oi))
        .flat_map(|(_, ids)| ids)
        .collect();
    (
        "scene.wgsl",
        None,
        minijinja::context! {
            objects => Value::from_serialize(&objects),
            casters => Value::from_serialize(&casters),
            quadrics => switch_chunks(&quadrics),
            max_cases => MAX_SWITCH_CASES,
            table => spec.table.is_some(),
            tabulated => format!("0x{TABULATED:x}u"),
            shadows => spec.features.shadows,
            refine => !spec.refined.is_empty(),
            refined => switch_chunks(&spec.refined),
            surface_hit => spec.kernel.shades_hits,
            cast => spec.kernel.casts,
        },
    )
}

/// Ascending ids in runs of at most [`MAX_SWITCH_CASES`], one switch each.
fn switch_chunks(ids: &[usize]) -> Vec<Vec<usize>> {
    ids.chunks(MAX_SWITCH_CASES).map(<[usize]>::to_vec).collect()
}

fn shading(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    names: &Names,
    live: &Live,
) -> (&'static str, Option<String>, Value) {
    let features = &spec.features;
    // Tested last first: the last dielectric in scene order containing p wins.
    let nested: Vec<NestedCtx> = (spec.shading.nested.iter().rev())
        .map(|&id| NestedCtx {
            id,
            name: names.objects[id].clone(),
            ior: f32_literal(module.materials[module.objects[id].material].terms.ior.unwrap_or(1.0)),
        })
        .collect();
    let lights: Vec<LightCtx> = module.lights.iter().enumerate().map(|(i, l)| light_ctx(i, l, live)).collect();
    let cases = surface_cases(module, spec, names, module.origin, live);
    (
        "shading.wgsl",
        None,
        minijinja::context! {
            scaled_offset => options.numerics.offset == super::Offset::Scaled,
            scaled_offset_value => f32_literal(crate::passes::SCALED_OFFSET),
            fixed_offset_value => f32_literal(crate::passes::FIXED_OFFSET),
            checker => features.checker,
            stripes => features.stripes,
            specular => features.has(Term::Specular),
            dielectric => features.has(Term::Dielectric),
            mirror => features.has(Term::Mirror),
            shadows => features.shadows,
            lights => Value::from_serialize(lights.chunks(MAX_SWITCH_CASES).collect::<Vec<_>>()),
            light_count => lights.len(),
            cases => Value::from_serialize(cases.chunks(MAX_SWITCH_CASES).collect::<Vec<_>>()),
            max_cases => MAX_SWITCH_CASES,
            surface_fields => Value::from_serialize(surface_fields(features)),
            empty_surface => empty_surface(features),
            nested => Value::from_serialize(&nested),
            cast => spec.kernel.casts,
        },
    )
}

/// The trace sections of the kernel form the passes chose: one per level
/// unrolled, or the one loop. An AOV shader has none: it writes the primary
/// hit's quantity instead.
fn trace(module: &ir::Module, spec: &Specialization, options: &CodegenOptions, live: &Live) -> Plan {
    if options.aov.is_some() {
        return Plan::new();
    }
    let features = &spec.features;
    // The light a hit sends back before its children: ambient, and (unless
    // `cast` turns shadow rays into passes of the loop) every light.
    let ambient = (module.ambient != glam::DVec3::ZERO).then(|| format!("{} * s.color", live.vec3(module.ambient)));
    let direct = features.shadows.then(|| "direct_light(p, o, n, d, s)".to_string());
    let local = match [ambient.clone(), direct].into_iter().flatten().collect::<Vec<_>>() {
        terms if terms.is_empty() => "vec3f(0.0)".to_string(),
        terms => terms.join(" + "),
    };
    let common = minijinja::context! {
        cast => spec.kernel.casts,
        lights => module.lights.len(),
        ambient => ambient,
        min_weight => f32_literal(module.min_weight),
        objects => !module.objects.is_empty(),
        background => live.vec3(module.background),
        local => local,
        mirror => features.has(Term::Mirror),
        dielectric => features.has(Term::Dielectric),
        nested => !spec.shading.nested.is_empty(),
        refine => !spec.refined.is_empty(),
    };
    match spec.kernel.form {
        KernelForm::Looped => vec![(
            "trace_looped.wgsl",
            None,
            minijinja::context! {
                stack => spec.kernel.stack,
                max_depth => u32_literal(features.trace_levels - 1),
                ray_budget => u32_literal(spec.kernel.loop_budget),
                ..common
            },
        )],
        KernelForm::Unrolled => (0..features.trace_levels)
            .map(|level| {
                let last = level + 1 == features.trace_levels;
                ("trace.wgsl", None, minijinja::context! { level => level, last => last, ..common.clone() })
            })
            .collect(),
    }
}

fn entry(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    live: &Live,
) -> (&'static str, Option<String>, Value) {
    let cam = &module.camera;
    let (w, h) = (module.image.width as f64, module.image.height as f64);
    let k = module.image.samples_per_axis;
    let looped = spec.kernel.form == KernelForm::Looped;
    (
        "entry.wgsl",
        None,
        minijinja::context! {
            x_scale => f32_literal(2.0 / w),
            y_scale => f32_literal(2.0 / h),
            // A draft's camera is live: it keeps the form of forward, right and up.
            components => (!live.on).then(|| spec.primary.components.map(|c| component_expr(&c))),
            forward => live.vec3(cam.forward),
            right => live.vec3(cam.right * (cam.tan_half_fov * w / h)),
            up => live.vec3(cam.up * cam.tan_half_fov),
            eye => vec3_literal(cam.eye),
            refine => !spec.refined.is_empty(),
            trace => if looped { "trace" } else { "trace_0" },
            alpha => if spec.kernel.marks_cuts { "select(1.0, 0.0, qr_cut)" } else { "1.0" },
            samples_per_axis => k,
            inv_k => f32_literal(1.0 / k as f64),
            inv_samples => f32_literal(1.0 / (k * k) as f64),
            workgroup => options.workgroup,
            aov => options.aov.map(|a| a.name()),
            objects => !module.objects.is_empty(),
            lights => module.lights.len(),
            lights_f32 => f32_literal(module.lights.len() as f64),
        },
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

fn quadric_ctx(
    id: usize,
    object: &str,
    shape: usize,
    q: &ir::Quadric,
    form: &Form,
    with_value: bool,
    principal: Option<&Principal>,
) -> QuadricCtx {
    let Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c } = q.coeffs;
    let l = glam::DVec3::new(x, y, z) / 2.0;
    // f(p) = p·(g + l) + c with g = Q p + l.
    let value = |p: &str| {
        let g_plus_l = if l == glam::DVec3::ZERO { "g".to_string() } else { format!("g + {}", vec3_literal(l)) };
        let dot = format!("dot({g_plus_l}, {p})");
        linear_combination(&[(1.0, &dot), (c, "")])
    };
    let mut ctx = QuadricCtx {
        id,
        name: format!("q{id}"),
        object: object.to_string(),
        shape,
        kind: q.source,
        routine: form.describe(),
        value_at_o: value("o"),
        value_at_p: value("p"),
        with_value,
        ..Default::default()
    };
    if let (Form::AxisAligned | Form::General, Some(pr)) = (form, principal) {
        ctx.form = "centred";
        ctx.routine = if *form == Form::AxisAligned {
            "axis-aligned quadratic, centred in f64; discriminant from u × d"
        } else {
            "general quadratic in its principal frame (f64 eigenvectors), centred; discriminant from u × d"
        };
        ctx.centre = vec3_literal(pr.centre);
        ctx.scales = vec3_literal(pr.scales);
        ctx.linear = vec3_literal(pr.linear);
        ctx.constant = f32_literal(pr.constant);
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
            ctx.center = vec3_literal(glam::DVec3::from_array(center));
            ctx.radius_sq = f32_literal(radius_sq);
        }
        Form::Slab { normal, middle, half } => {
            ctx.form = "slab";
            let n = glam::DVec3::from_array(normal);
            let along = |v: &str| {
                let (x, y, z) = (format!("{v}.x"), format!("{v}.y"), format!("{v}.z"));
                linear_combination(&[(n.x, &x), (n.y, &y), (n.z, &z), (-middle, "")])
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
            ctx.linear = vec3_literal(l);
            ctx.constant = f32_literal(c);
        }
        Form::Plane | Form::AxisAligned => {
            ctx.form = if *form == Form::Plane { "plane" } else { "axis_aligned" };
            ctx.grad = [
                linear_combination(&[(xx, "p.x"), (xy / 2.0, "p.y"), (xz / 2.0, "p.z"), (l.x, "")]),
                linear_combination(&[(xy / 2.0, "p.x"), (yy, "p.y"), (yz / 2.0, "p.z"), (l.y, "")]),
                linear_combination(&[(xz / 2.0, "p.x"), (yz / 2.0, "p.y"), (zz, "p.z"), (l.z, "")]),
            ];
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

#[derive(Serialize)]
struct RowCtx {
    values: String,
    comment: Option<String>,
}

#[derive(Serialize)]
struct KindCtx {
    name: &'static str,
    /// The top four bits of its hit.quadric codes.
    nibble: u32,
    code: String,
}

#[derive(Serialize)]
struct TableCandidateCtx {
    root: String,
    code: String,
    inside: Vec<String>,
}

#[derive(Serialize)]
struct GroupCtx {
    id: usize,
    shape: String,
    members: usize,
    spans: Vec<String>,
    candidates: Vec<TableCandidateCtx>,
}

/// A tabulated quadric's hit.quadric: its kind's nibble in the top four
/// bits (from [`KIND_SHIFT`]), its first row below ([`ROW_MASK`]). Every
/// nibble has the top bit, [`TABULATED`], so literal quadrics, numbered
/// from 0, lie far below.
const KIND_SHIFT: u32 = 28;
const ROW_MASK: u32 = (1 << KIND_SHIFT) - 1;
const TABULATED: u32 = 1 << 31;

/// The top four bits of the hit.quadric of a tabulated quadric of `kind`.
fn kind_nibble(kind: TableKind) -> u32 {
    match kind {
        TableKind::Sphere => 8,
        TableKind::Slab => 9,
        TableKind::Plane => 10,
        TableKind::Centred => 11,
        TableKind::General => 12,
    }
}

/// One row of QR_TABLE: its four values (as the shader reads them) and a
/// comment.
#[derive(Debug, Clone)]
pub(super) struct Row {
    pub values: [f32; 4],
    pub comment: Option<String>,
}

/// QR_TABLE's rows: the hierarchy's nodes, then a record per tabulated
/// object in the order its leaves come (see templates/table_rows.wgsl).
pub(super) fn table_rows(module: &ir::Module, spec: &Specialization) -> Vec<Row> {
    let Some(table) = &spec.table else {
        return Vec::new();
    };
    let labels = &spec.shading.labels;
    let row = |v: [f64; 4], comment: Option<String>| Row { values: v.map(|x| x as f32), comment };
    let record_rows = |oi: usize| -> usize {
        1 + table.groups[table.group_of(oi).expect("tabulated")].kinds.iter().map(|k| k.records()).sum::<usize>()
    };
    // Where each object's record starts: after every node, in leaf order.
    let mut next = 2 * table.nodes.len();
    let mut starts = vec![0; module.objects.len()];
    for &oi in table.nodes.iter().flat_map(|n| &n.items) {
        starts[oi] = next;
        next += record_rows(oi);
    }
    let mut rows = Vec::with_capacity(next);
    for node in &table.nodes {
        let (b, record) = (node.bounds, node.items.first().map_or(0, |&oi| starts[oi]));
        rows.push(row([b.min[0], b.min[1], b.min[2], node.miss as f64], None));
        rows.push(row([b.max[0], b.max[1], b.max[2], record as f64], None));
    }
    if let Some(first) = rows.first_mut() {
        first.comment = Some("nodes".into());
    }
    for node in &table.nodes {
        for (k, &oi) in node.items.iter().enumerate() {
            let object = &module.objects[oi];
            let group = table.group_of(oi).expect("tabulated");
            let id = (oi + 1) as f64 * if object.shadows { 1.0 } else { -1.0 };
            let following = node.items.get(k + 1).map_or(0, |&next| starts[next]);
            let header = [group as f64, id, f64::from(labels[oi]), following as f64];
            rows.push(row(header, Some(format!("\"{}\"", comment_text(&object.name)))));
            for (si, (q, form)) in object.quadrics.iter().zip(&spec.forms[oi]).enumerate() {
                for values in table_records(q, form, spec.principal[oi][si].as_ref()) {
                    rows.push(row(values, None));
                }
            }
        }
    }
    rows
}

/// The table's sections: QR_TABLE's rows, then one routine per group and
/// the walk of the hierarchy.
fn table(module: &ir::Module, spec: &Specialization, options: &CodegenOptions, rows: &[Row]) -> Plan {
    let Some(table) = &spec.table else {
        return Plan::new();
    };
    let rows: Vec<RowCtx> = rows
        .iter()
        .map(|r| RowCtx {
            values: format!("vec4f({})", r.values.map(|x| f32_literal(f64::from(x))).join(", ")),
            comment: r.comment.clone(),
        })
        .collect();
    let mut kinds: Vec<TableKind> = table.groups.iter().flat_map(|g| g.kinds.iter().copied()).collect();
    kinds.sort_by_key(|k| kind_nibble(*k));
    kinds.dedup();
    let groups: Vec<GroupCtx> = table
        .groups
        .iter()
        .enumerate()
        .map(|(id, group)| {
            let mut offsets = Vec::new();
            let mut at = 0;
            for kind in &group.kinds {
                offsets.push(at);
                at += kind.records();
            }
            let row = |k: usize| {
                if offsets[k] == 0 { "r".to_string() } else { format!("r + {}u", offsets[k]) }
            };
            let spans = group
                .kinds
                .iter()
                .enumerate()
                .map(|(k, kind)| format!("table_{}_span(o, d, {})", kind.name(), row(k)))
                .collect();
            let mut candidates = Vec::new();
            for (k, kind) in group.kinds.iter().enumerate() {
                let others: Vec<String> = (0..group.kinds.len()).filter(|&j| j != k).map(|j| format!("s{j}")).collect();
                let roots = kind.roots();
                for root in roots {
                    candidates.push(TableCandidateCtx {
                        root: format!("s{k}.{root}"),
                        code: format!("TABLE_{} | ({})", kind.name().to_uppercase(), row(k)),
                        inside: others.clone(),
                    });
                }
            }
            let shape = group.kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(" ∩ ");
            GroupCtx { id, shape, members: group.members.len(), spans, candidates }
        })
        .collect();
    let kinds: Vec<KindCtx> = kinds
        .into_iter()
        .map(|k| KindCtx {
            name: k.name(),
            nibble: kind_nibble(k),
            code: format!("0x{:x}u", kind_nibble(k) << KIND_SHIFT),
        })
        .collect();
    let non_casters = table.groups.iter().flat_map(|g| &g.members).any(|&oi| !module.objects[oi].shadows);
    let objects: usize = table.groups.iter().map(|g| g.members.len()).sum();
    vec![
        (
            "table_rows.wgsl",
            None,
            minijinja::context! { rows => Value::from_serialize(&rows), nodes => table.nodes.len(), objects => objects },
        ),
        (
            "table.wgsl",
            None,
            minijinja::context! {
                nodes => table.nodes.len(),
                memory => Value::from_serialize(table.memory()),
                rows => table.rows(),
                texture_mask => u32_literal(abi::TABLE_TEXTURE_WIDTH - 1),
                texture_shift => u32_literal(abi::TABLE_TEXTURE_WIDTH.trailing_zeros()),
                kind_shift => u32_literal(KIND_SHIFT),
                row_mask => format!("0x{ROW_MASK:08x}u"),
                kinds => Value::from_serialize(&kinds),
                groups => Value::from_serialize(&groups),
                non_casters => non_casters,
                steps => (spec.kernel.table_steps > 0).then(|| u32_literal(spec.kernel.table_steps)),
                naive_roots => options.numerics.roots == super::Roots::Naive,
            },
        ),
    ]
}

/// The rows of one tabulated quadric (see templates/table.wgsl).
fn table_records(q: &ir::Quadric, form: &Form, principal: Option<&Principal>) -> Vec<[f64; 4]> {
    match (*form, principal) {
        (Form::Sphere { center: c, radius_sq, .. }, _) => vec![[c[0], c[1], c[2], radius_sq]],
        (Form::Slab { normal: n, middle, half }, _) => vec![[n[0] / half, n[1] / half, n[2] / half, middle / half]],
        (Form::Plane, _) => {
            let c = &q.coeffs;
            vec![[c.x / 2.0, c.y / 2.0, c.z / 2.0, c.c]]
        }
        (_, Some(pr)) => {
            // Only General quadrics turn; AxisAligned ones keep the axes.
            let rt = if *form == Form::General { pr.rotation.transpose() } else { glam::DMat3::IDENTITY };
            let (c, s, l) = (pr.centre, pr.scales, pr.linear);
            vec![
                [rt.x_axis.x, rt.x_axis.y, rt.x_axis.z, c.x],
                [rt.y_axis.x, rt.y_axis.y, rt.y_axis.z, c.y],
                [rt.z_axis.x, rt.z_axis.y, rt.z_axis.z, c.z],
                [s.x, s.y, s.z, pr.constant],
                [l.x, l.y, l.z, 0.0],
            ]
        }
        (Form::AxisAligned | Form::General, None) => {
            let c = &q.coeffs;
            vec![
                [c.xx, c.yy, c.zz, c.c],
                [c.xy / 2.0, c.xz / 2.0, c.yz / 2.0, 0.0],
                [c.x / 2.0, c.y / 2.0, c.z / 2.0, 0.0],
            ]
        }
    }
}

fn light_ctx(index: usize, light: &ir::Light, live: &Live) -> LightCtx {
    let (point, position, to_light, color) = match *light {
        ir::Light::Point { position, color } => (true, live.vec3(position), String::new(), live.vec3(color)),
        ir::Light::Directional { to_light, color } => (false, String::new(), live.vec3(to_light), live.vec3(color)),
    };
    LightCtx { index, number: index + 1, point, position, to_light, color }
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

/// `Surface(...)` arguments for a scene with no objects.
fn empty_surface(features: &crate::passes::Features) -> String {
    let zero = |kind: Kind| if kind == Kind::Colour { "vec3f(0.0)" } else { "0.0" };
    let fields = (features.terms.iter()).flat_map(|t| t.fields()).map(|f| zero(f.kind));
    std::iter::once("vec3f(0.0)").chain(fields).collect::<Vec<_>>().join(", ")
}

/// A term's field value as WGSL: a watch draft's live fields read the
/// uniform buffer, the rest are literals.
fn term_value(field: &Field, value: TermValue, live: &Live) -> String {
    match (value, field.live) {
        (TermValue::Scalar(x), terms::Live::Live) => live.scalar(x),
        (TermValue::Scalar(x), terms::Live::Literal) => f32_literal(x),
        (TermValue::Colour(c), terms::Live::Live) => live.vec3(c),
        (TermValue::Colour(c), terms::Live::Literal) => vec3_literal(c),
    }
}

/// The colour expression of a material at hit point p, in a tracing frame
/// whose origin is `origin` in world space.
fn color_expr(surface: &Surface, origin: glam::DVec3, live: &Live) -> String {
    // Textures live in world space, p + origin. The whole cells of
    // origin / size only decide which colour is even, and its fraction is a
    // phase: both split off in f64 here, so the shader never adds the
    // (possibly large) origin to p.
    let split = |v: glam::DVec3, cell: f64| {
        let cells = (v / cell).floor();
        let odd = (cells.x + cells.y + cells.z).rem_euclid(2.0) == 1.0;
        (v / cell - cells, odd)
    };
    let ordered = |a, b, odd: bool| if odd { (b, a) } else { (a, b) };
    match *surface {
        Surface::Solid(c) => live.vec3(c),
        Surface::Checker { a, b, size } => {
            let (phase, odd) = split(origin, size);
            let (a, b) = ordered(a, b, odd);
            format!(
                "checker(p - n_out * {}, {}, {}, {}, {})",
                f32_literal(size * crate::ir::TEXTURE_INSET),
                f32_literal(size),
                vec3_literal(phase),
                live.vec3(a),
                live.vec3(b)
            )
        }
        Surface::Stripes { a, b, width, axis } => {
            let mut along = glam::DVec3::ZERO;
            along[axis] = origin[axis];
            let (phase, odd) = split(along, width);
            let (a, b) = ordered(a, b, odd);
            format!(
                "stripes((p - n_out * {}).{}, {}, {}, {}, {})",
                f32_literal(width * crate::ir::TEXTURE_INSET),
                ["x", "y", "z"][axis],
                f32_literal(width),
                f32_literal(phase[axis]),
                live.vec3(a),
                live.vec3(b)
            )
        }
    }
}

/// One `switch` case per material (the shading pass's cases).
fn surface_cases(
    module: &ir::Module,
    spec: &Specialization,
    names: &Names,
    origin: glam::DVec3,
    live: &Live,
) -> Vec<CaseCtx> {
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
            let mut fields = vec![color_expr(&m.surface, origin, live)];
            for &term in &features.terms {
                let values = m.terms.values(term).into_iter();
                fields.extend(term.fields().iter().zip(values).map(|(field, value)| term_value(field, value, live)));
            }
            CaseCtx {
                label: k as u32 + 1,
                comment: format!("material \"{}\": {objects}", names.materials[mi]),
                fields: fields.join(", "),
            }
        })
        .collect()
}
