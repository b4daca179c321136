
{% if memory == "uniform" %}
@group(0) @binding(2) var<uniform> qr_table: array<vec4f, {{ rows }}>;

// Row r of the table.
fn qr_row(r: u32) -> vec4f {
    return qr_table[r];
}
{% else %}
@group(0) @binding(2) var qr_table: texture_2d<f32>;

// Row r of the table: texel (r mod width, r / width).
fn qr_row(r: u32) -> vec4f {
    return textureLoad(qr_table, vec2u(r & {{ texture_mask }}, r >> {{ texture_shift }}), 0);
}
{% endif %}

const TABLE_NODES: u32 = {{ nodes }}u;

// The hit.quadric of a tabulated quadric: its kind in the top four bits,
// its row below.
{% for kind in kinds %}
const TABLE_{{ kind.name | upper }}: u32 = {{ kind.code }};
{% endfor %}
{% if steps %}

// Nodes and records the walks of one invocation may visit, all rays
// together: past this the pixel is marked cut (see the ray budget).
const TABLE_STEPS: u32 = {{ steps }};
var<private> qr_steps: u32 = 0u;
{% endif %}
{% for kind in kinds %}
{% if kind.name == "sphere" %}

fn table_sphere_span(o: vec3f, d: vec3f, r: u32) -> Span {
    let q = qr_row(r);
    let oc = o - q.xyz;
{% if naive_roots %}
    return span_quadratic(dot(d, d), dot(oc, d), dot(oc, oc) - q.w);
{% else %}
    return span_sphere(oc, d, q.w);
{% endif %}
}
{% elif kind.name == "slab" %}

// |n·p − m| <= 1, the normal and middle divided by the half width.
fn table_slab_span(o: vec3f, d: vec3f, r: u32) -> Span {
    let q = qr_row(r);
    return span_slab(dot(q.xyz, d), dot(q.xyz, o) - q.w, 1.0);
}
{% elif kind.name == "plane" %}

// 2·l·p + c <= 0.
fn table_plane_span(o: vec3f, d: vec3f, r: u32) -> Span {
    let q = qr_row(r);
    return span_linear(dot(q.xyz, d), 2.0 * dot(q.xyz, o) + q.w);
}
{% elif kind.name == "general" %}

// Rows: (xx, yy, zz, c), half the cross terms (xy, xz, yz), half the
// linear part: f(p) = pᵀQp + 2·l·p + c.
fn table_general_q(r: u32) -> mat3x3f {
    let a = qr_row(r);
    let b = qr_row(r + 1u);
    return mat3x3f(vec3f(a.x, b.x, b.y), vec3f(b.x, a.y, b.z), vec3f(b.y, b.z, a.z));
}

fn table_general_span(o: vec3f, d: vec3f, r: u32) -> Span {
    return span_general(o, d, table_general_q(r), qr_row(r + 2u).xyz, qr_row(r).w);
}
{% else %}

// Rows: the rotation into the principal frame by columns with the centre
// in w, then (scales, constant) and (linear part, 0).
fn table_centred_span(o: vec3f, d: vec3f, r: u32) -> Span {
    let a = qr_row(r);
    let b = qr_row(r + 1u);
    let c = qr_row(r + 2u);
    let s = qr_row(r + 3u);
    let l = qr_row(r + 4u);
    let m = mat3x3f(a.xyz, b.xyz, c.xyz);
    return span_centred(m * (o - vec3f(a.w, b.w, c.w)), m * d, s.xyz, l.xyz, s.w);
}
{% endif %}
{% endfor %}
{% for group in groups %}

// Group {{ group.id }}: {{ group.members }} object{{ "s" if group.members > 1 }} of shape {{ group.shape }}; r is the row of the first quadric.
fn g{{ group.id }}_hit(o: vec3f, d: vec3f, r: u32) -> Candidate {
{% for span in group.spans %}
    let s{{ loop.index0 }} = {{ span }};
{% endfor %}
    var best = Candidate(T_FAR, 0u);
{% for c in group.candidates %}
    if ({{ c.root }} > 0.0) & ({{ c.root }} < best.t){% for test in c.inside %} & in_span({{ test }}, {{ c.root }}){% endfor %} {
        best = Candidate({{ c.root }}, {{ c.code }});
    }
{% endfor %}
    return best;
}
{% endfor %}

// The ray's entry into a box (0 from inside), or T_FAR when it misses.
fn box_entry(o: vec3f, inv_d: vec3f, lo: vec3f, hi: vec3f) -> f32 {
    let t0 = (lo - o) * inv_d;
    let t1 = (hi - o) * inv_d;
    let near = max(0.0, max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z)));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z));
    return select(T_FAR, near, near <= far);
}

{% if steps %}
// One step of a walk counted; true (and the pixel marked cut) past the
// budget.
fn table_step_over() -> bool {
    qr_steps++;
    qr_cut = qr_cut || qr_steps > TABLE_STEPS;
    return qr_steps > TABLE_STEPS;
}

{% endif %}// `nearest` improved by the tabulated objects: the walk skips every subtree
// whose box the ray enters no nearer than the best hit so far, and tests a
// leaf's objects nearest the eye first. A shadow ray looks only at shadow
// casters and {{ "finds the nearest, which may be glass it crosses" if glass else "stops at the first blocker" }}. The walk alternates two loops,
// down the hierarchy to the next leaf the ray enters, then through that
// leaf's objects ("while-while", Aila and Laine 2009): the lanes of a SIMD
// group then step through nodes together and objects together, where one
// loop doing either per step runs both bodies whenever lanes disagree
// (crowd.ron's frame on lavapipe: 286 ms in one loop, 181 ms in two).
fn table_search(o: vec3f, d: vec3f, nearest: Hit, shadow: bool) -> Hit {
    var hit = nearest;
    let inv_d = 1.0 / select(d, vec3f(1e-30), abs(d) < vec3f(1e-30));
    var i = 0u; // the next node
    var record = 0u; // the next record of the leaf being tested, 0 for none
    loop {
        loop {
            if record != 0u || i >= TABLE_NODES {
                break;
            }
{% if steps %}
            if table_step_over() {
                return hit;
            }
{% endif %}
            let lo = qr_row(2u * i);
            let hi = qr_row(2u * i + 1u);
            let leaf = u32(hi.w);
            let entered = box_entry(o, inv_d, lo.xyz, hi.xyz) < hit.t;
            if entered && leaf == 0u {
                i++; // into the subtree
            } else {
                i = u32(lo.w); // past it
                record = select(0u, leaf, entered);
            }
        }
        if record == 0u {
            break;
        }
        loop {
            if record == 0u {
                break;
            }
{% if steps %}
            if table_step_over() {
                return hit;
            }
{% endif %}
            let at = record;
            let head = qr_row(at);
            record = u32(head.w);
{% if non_casters %}
            if shadow && head.y < 0.0 {
                continue;
            }
{% endif %}
{% if groups | length == 1 %}
            let c = g{{ groups[0].id }}_hit(o, d, at + 1u);
{% else %}
            var c: Candidate;
            switch u32(head.x) {
{% for group in groups %}
                {{ "default" if loop.last else "case " ~ group.id ~ "u" }}: { c = g{{ group.id }}_hit(o, d, at + 1u); }
{% endfor %}
            }
{% endif %}
            if c.t < hit.t {
                hit = Hit(c.t, u32(abs(head.y)), c.quadric, u32(head.z));
{% if not glass %}
                if shadow {
                    return hit;
                }
{% endif %}
            }
        }
    }
    return hit;
}

// Outward (unnormalised) normal of tabulated quadric `id` at p (one exit,
// as surface_normal).
fn table_grad(id: u32, p: vec3f) -> vec3f {
    let r = id & {{ row_mask }};
    let a = qr_row(r);
    var g: vec3f;
    switch id >> {{ kind_shift }} {
{% for kind in kinds %}
        {{ "default" if loop.last else "case " ~ kind.nibble ~ "u" }}: { // {{ kind.name }}
{% if kind.name == "sphere" %}
            g = p - a.xyz;
{% elif kind.name == "slab" %}
            g = a.xyz * (dot(a.xyz, p) - a.w);
{% elif kind.name == "plane" %}
            g = a.xyz;
{% elif kind.name == "general" %}
            g = table_general_q(r) * p + qr_row(r + 2u).xyz;
{% else %}
            let m = mat3x3f(a.xyz, qr_row(r + 1u).xyz, qr_row(r + 2u).xyz);
            let u = m * (p - vec3f(a.w, qr_row(r + 1u).w, qr_row(r + 2u).w));
            g = (qr_row(r + 3u).xyz * u + qr_row(r + 4u).xyz) * m;
{% endif %}
        }
{% endfor %}
    }
    return g;
}
