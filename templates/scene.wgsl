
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
{% if shadows %}

// Whether any shadow-casting object lies on the ray before t_max.
fn occluded(o: vec3f, d: vec3f, t_max: f32) -> bool {
{% for object in casters %}
    if o{{ object.id }}_hit(o, d).t < t_max { return true; } // "{{ object.name }}"
{% endfor %}
    return false;
}
{% endif %}
