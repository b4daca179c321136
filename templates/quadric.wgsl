
// {{ name }}: shape {{ shape }} of object "{{ object }}" ({{ kind }})
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return vec3f({{ grad[0] }}, {{ grad[1] }}, {{ grad[2] }});
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    let g = q{{ id }}_grad(o);
    let half_b = dot(g, d);
    let c = {{ value_at_o }};
{% if linear %}
    return span_linear(half_b, c);
{% else %}
    let a = {{ a }};
    return span_quadratic(a, half_b, c);
{% endif %}
}
{% if with_value %}

fn q{{ id }}_value(p: vec3f) -> f32 {
    let g = q{{ id }}_grad(p);
    return {{ value_at_p }};
}
{% endif %}
