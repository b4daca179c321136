
{% if not cast %}
// The nearest hit over every object, unrolled.
fn intersect_scene(o: vec3f, d: vec3f) -> Hit {
    var hit = Hit(T_FAR, 0u, 0u);
{% for object in objects %}
    let c{{ object.id }} = o{{ object.id }}_hit(o, d); // "{{ object.name }}"
    if c{{ object.id }}.t < hit.t {
        hit = Hit(c{{ object.id }}.t, {{ object.id + 1 }}u, c{{ object.id }}.quadric);
    }
{% endfor %}
    return hit;
}
{% endif %}

// Outward (unnormalised) normal of quadric `id` at p.
fn surface_normal(id: u32, p: vec3f) -> vec3f {
    switch id {
{% for q in quadrics %}
{% if loop.last %}
        default: { return q{{ q }}_grad(p); }
{% else %}
        case {{ q }}u: { return q{{ q }}_grad(p); }
{% endif %}
{% else %}
        default: { return vec3f(0.0, 1.0, 0.0); } // no objects: never called
{% endfor %}
    }
}
{% if refine %}

// f of quadric `id` at p, negative inside, for the quadrics refined; 0 for
// the others, whose hits need no Newton step.
fn surface_value(id: u32, p: vec3f) -> f32 {
    switch id {
{% for q in refined %}
        case {{ q }}u: { return q{{ q }}_value(p); }
{% endfor %}
        default: { return 0.0; }
    }
}

// The hit point after one Newton step of f(o + t·d) = 0 from the solved t,
// on the quadric crossed: f'(t) = 2·(½∇f)·d. Skipped where the step would
// move more than a hundredth of t, which includes a tangent ray (f' = 0:
// the test fails before any division) and a quadric not refined (f = 0).
fn refined_hit_point(o: vec3f, d: vec3f, hit: Hit) -> vec3f {
    let p = o + d * hit.t;
    let slope = 2.0 * dot(surface_normal(hit.quadric, p), d);
    let f = surface_value(hit.quadric, p);
    if abs(f) < 0.01 * hit.t * abs(slope) {
        return o + d * (hit.t - f / slope);
    }
    return p;
}
{% endif %}
{% if cast %}

// The nearest hit before t_max: among every object for a path ray, among
// the shadow casters for a shadow ray (blocked when there is one). The
// looped kernel sends both kinds through this one call, so a driver
// inlines the object routines once.
fn cast_ray(o: vec3f, d: vec3f, t_max: f32, shadow: bool) -> Hit {
    var hit = Hit(t_max, 0u, 0u);
{% for object in objects %}
{% if object.caster %}
    let c{{ object.id }} = o{{ object.id }}_hit(o, d); // "{{ object.name }}"
{% else %}
    var c{{ object.id }} = Candidate(T_FAR, 0u); // "{{ object.name }}", casts no shadow
    if !shadow {
        c{{ object.id }} = o{{ object.id }}_hit(o, d);
    }
{% endif %}
    if c{{ object.id }}.t < hit.t {
        hit = Hit(c{{ object.id }}.t, {{ object.id + 1 }}u, c{{ object.id }}.quadric);
    }
{% endfor %}
    return hit;
}
{% endif %}
{% if shadows and not cast %}

// Whether any shadow-casting object lies on the ray before t_max.
fn occluded(o: vec3f, d: vec3f, t_max: f32) -> bool {
{% for object in casters %}
    if o{{ object.id }}_hit(o, d).t < t_max { return true; } // "{{ object.name }}"
{% endfor %}
    return false;
}
{% endif %}
