{% macro nearer(object) %}
    if c{{ object.id }}.t < hit.t {
        hit = Hit(c{{ object.id }}.t, {{ object.id + 1 }}u, c{{ object.id }}.quadric, {{ object.surface }}u);
    }
{% endmacro %}

{% if not cast %}
// The nearest hit over every object, unrolled.
fn intersect_scene(o: vec3f, d: vec3f) -> Hit {
    var hit = Hit(T_FAR, 0u, 0u, 0u);
{% for object in objects %}
    let c{{ object.id }} = o{{ object.id }}_hit(o, d); // "{{ object.name }}"
{{ nearer(object) }}{% endfor %}
{% if table %}
    hit = table_search(o, d, hit, false);
{% endif %}
    return hit;
}
{% endif %}

// Outward (unnormalised) normal of quadric `id` at p. One exit, and
// switches over at most {{ max_cases }} ids each: lavapipe miscompiles control flow
// nested deeper than 80 levels, and a return or a case nests one level.
fn surface_normal(id: u32, p: vec3f) -> vec3f {
    var g = vec3f(0.0, 1.0, 0.0);
{% if table %}
    if id >= {{ tabulated }} {
        g = table_grad(id, p);
    }
{% endif %}
{% for chunk in quadrics %}
    if id >= {{ chunk[0] }}u && id <= {{ chunk | last }}u {
        switch id {
{% for q in chunk %}
            {{ "default" if loop.last else "case " ~ q ~ "u" }}: { g = q{{ q }}_grad(p); }
{% endfor %}
        }
    }
{% endfor %}
    return g;
}
{% if refine %}

// f of quadric `id` at p, negative inside, for the quadrics refined; 0 for
// the others, whose hits need no Newton step.
fn surface_value(id: u32, p: vec3f) -> f32 {
    var f = 0.0;
{% for chunk in refined %}
    if id >= {{ chunk[0] }}u && id <= {{ chunk | last }}u {
        switch id {
{% for q in chunk %}
            case {{ q }}u: { f = q{{ q }}_value(p); }
{% endfor %}
            default: {}
        }
    }
{% endfor %}
    return f;
}

// The hit point after one Newton step of f(o + t·d) = 0 from the solved t,
// on the quadric crossed: f'(t) = 2·(½∇f)·d. Skipped where the step would
// move more than a hundredth of t, which includes a tangent ray (f' = 0:
// the test fails before any division) and a quadric not refined (f = 0).
fn hit_point(o: vec3f, d: vec3f, hit: Hit) -> vec3f {
    let p = o + d * hit.t;
    let slope = 2.0 * dot(surface_normal(hit.quadric, p), d);
    let f = surface_value(hit.quadric, p);
    if abs(f) < 0.01 * hit.t * abs(slope) {
        return o + d * (hit.t - f / slope);
    }
    return p;
}
{% elif surface_hit %}

// The hit point as solved: no quadric is refined.
fn hit_point(o: vec3f, d: vec3f, hit: Hit) -> vec3f {
    return o + d * hit.t;
}
{% endif %}
{% if surface_hit %}

{{ library.SurfaceHit }}

{{ library.surface_hit }}
{% endif %}
{% if cast %}

// The nearest hit before t_max: among every object for a path ray, among
// the shadow casters for a shadow ray (blocked when there is one). The
// looped kernel sends both kinds through this one call, so a driver
// inlines the object routines once.
fn cast_ray(o: vec3f, d: vec3f, t_max: f32, shadow: bool) -> Hit {
    var hit = Hit(t_max, 0u, 0u, 0u);
{% for object in objects %}
{% if object.caster %}
    let c{{ object.id }} = o{{ object.id }}_hit(o, d); // "{{ object.name }}"
{% else %}
    var c{{ object.id }} = Candidate(T_FAR, 0u); // "{{ object.name }}", casts no shadow
    if !shadow {
        c{{ object.id }} = o{{ object.id }}_hit(o, d);
    }
{% endif %}
{{ nearer(object) }}{% endfor %}
{% if table %}
    hit = table_search(o, d, hit, shadow);
{% endif %}
    return hit;
}
{% endif %}
{% if shadows and not cast and glass %}

// The nearest shadow caster on the ray before t_max, object 0 for none: a
// shadow ray crosses glass casters nearest first (docs/semantics.md §4.4).
fn shadow_search(o: vec3f, d: vec3f, t_max: f32) -> Hit {
    var hit = Hit(t_max, 0u, 0u, 0u);
{% for object in casters %}
    let c{{ object.id }} = o{{ object.id }}_hit(o, d); // "{{ object.name }}"
{{ nearer(object) }}{% endfor %}
{% if table %}
    hit = table_search(o, d, hit, true);
{% endif %}
    return hit;
}
{% elif shadows and not cast %}

// Whether any shadow-casting object lies on the ray before t_max; once one
// does, the rest are skipped. A flag, not early returns: Tint and
// SwiftShader took 43 s instead of 2 s to compile glass.ron with the
// returns inlined into the ray loop (docs/browser.md).
fn occluded(o: vec3f, d: vec3f, t_max: f32) -> bool {
    var blocked = false;
{% for object in casters %}
    blocked = blocked || o{{ object.id }}_hit(o, d).t < t_max; // "{{ object.name }}"
{% endfor %}
{% if table %}
    blocked = blocked || table_search(o, d, Hit(t_max, 0u, 0u, 0u), true).object != 0u;
{% endif %}
    return blocked;
}
{% endif %}
