{# The light a hit sends back before its children: ambient, and every light. #}
{% macro local() %}{% if ambient and direct %}{{ ambient }} * s.color + direct_light(p, o, n, d, s){% elif ambient %}{{ ambient }} * s.color{% elif direct %}direct_light(p, o, n, d, s){% else %}vec3f(0.0){% endif %}{% endmacro %}

{% if level == 0 and not last %}
// A reflected or refracted ray is traced while its path weight is positive
// and at least this (docs/semantics.md §7).
const MIN_WEIGHT: f32 = {{ min_weight }};

{% endif %}
{% if level == 0 %}
// Primary rays{% if last %}, the only depth traced{% endif %}{% if filtered %}; cone is the ray cone's width at o and its spread{% endif %}.
fn trace_0(o: vec3f, d: vec3f{% if filtered %}, cone: vec2f{% endif %}) -> vec3f {
{% if not last %}
    let w = {{ "vec3f(1.0)" if tinted else "1.0" }};
{% endif %}
{% else %}
// Rays of depth {{ level }}{% if last %}, the deepest traced{% endif %}; w is the path weight{% if tinted %}, per channel{% endif %}{% if filtered %}, cone the ray cone's width at o and its spread{% endif %}.
fn trace_{{ level }}(o: vec3f, d: vec3f, w: {{ "vec3f" if tinted else "f32" }}{% if filtered %}, cone: vec2f{% endif %}) -> vec3f {
{% endif %}
{% if objects %}
    let hit = intersect_scene(o, d);
    if hit.object == 0u {
        return {{ background }};
    }
{% if adaptive %}
    key_step(hit.object);
{% endif %}
    let h = surface_hit(o, d, hit);
    let p = h.p;
    let n = h.n;
    let entering = h.entering;
{% if filtered %}
    // The cone's width at the hit: its textures' footprint (§5).
    let width = cone.x + cone.y * hit.t;
    let s = surface_at(hit.surface, p, h.n_out, footprint(d, h.n_out, width));
{% else %}
    let s = surface_at(hit.surface, p, h.n_out);
{% endif %}
    var color = {{ local() }};
{% if absorbing %}
    // What the medium this ray crossed lets through (§4.3): the object it
    // leaves, or the dielectric around the one it enters.
    var kept = exp(-s.absorption * hit.t);
    if entering {
        kept = exp(-outside_absorption(hit.object, p) * hit.t);
    }
{% if not last %}
    let wk = w * kept;
{% endif %}
{% endif %}
{% if flat and level == 0 %}
    if qr_first {
        // The flat picture (§3.1): the primary hit's texture at its mean.
        qr_flat = {% if absorbing %}kept * {% endif %}({{ flat_local }});
        qr_first = false;
    }
{% endif %}
{% if not last and dielectric %}
    // The two branches of the ray tree, reflected and refracted, through
{% if tinted %}
    // one call site so the inlined code stays linear in depth; their
    // weights per channel.
    var weight = array<vec3f, 2>(vec3f({{ "s.mirror" if mirror else "0.0" }}), vec3f(0.0));
{% if metal %}
    if any(s.metal > vec3f(0.0)) {
        weight[0] += schlick(s.metal, -dot(d, n));
    }
{% endif %}
{% else %}
    // one call site so the inlined code stays linear in depth.
    var weight = vec2f({{ "s.mirror" if mirror else "0.0" }}, 0.0);
{% endif %}
    var refracted = vec3f(0.0);
    if s.ior > 0.0 {
{% if nested %}
        let outside = outside_ior(hit.object, p);
{% else %}
        let outside = 1.0;
{% endif %}
        let n1 = select(s.ior, outside, entering);
        let n2 = select(outside, s.ior, entering);
        let f = fresnel(d, n, n1, n2);
{% if tinted %}
        weight[0] += vec3f(f.x);
        weight[1] = vec3f(1.0 - f.x);
{% else %}
        weight += vec2f(f.x, 1.0 - f.x);
{% endif %}
        refracted = f.yzw;
    }
    let branches = select(1u, 2u, {{ "largest(weight[1])" if tinted else "weight.y" }} > 0.0);
    for (var i = 0u; i < branches; i++) {
        let wi = weight[i];
{% if tinted %}
        let wc = {{ "wk" if absorbing else "w" }} * wi;
        if largest(wi) > 0.0 && largest(wc) >= MIN_WEIGHT {
{% else %}
        if wi > 0.0 && w * wi >= MIN_WEIGHT {
{% endif %}
            let child_o = offset_origin(p, o, select(n, -n, i == 1u));
            let child_d = select(reflect(d, n), refracted, i == 1u);
            color += wi * trace_{{ level + 1 }}(child_o, child_d, {{ "wc" if tinted else "w * wi" }}{% if filtered %}, vec2f(width, cone.y){% endif %});
        }
    }
{% elif not last and metal %}
    // The reflection, tinted per channel (§4.2).
    var tint = vec3f({{ "s.mirror" if mirror else "0.0" }});
    if any(s.metal > vec3f(0.0)) {
        tint += schlick(s.metal, -dot(d, n));
    }
    if largest(tint) > 0.0 && largest(w * tint) >= MIN_WEIGHT {
        color += tint * trace_{{ level + 1 }}(offset_origin(p, o, n), reflect(d, n), w * tint{% if filtered %}, vec2f(width, cone.y){% endif %});
    }
{% elif not last and mirror %}
    if s.mirror > 0.0 && w * s.mirror >= MIN_WEIGHT {
        color += s.mirror * trace_{{ level + 1 }}(offset_origin(p, o, n), reflect(d, n), w * s.mirror{% if filtered %}, vec2f(width, cone.y){% endif %});
    }
{% endif %}
    return color{{ " * kept" if absorbing }};
{% else %}
    return {{ background }};
{% endif %}
}
