
// {{ name }}: shape {{ shape }} of object "{{ object }}" ({{ kind }}); {{ routine }}
{% if form == "sphere" %}
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return p - {{ center }};
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    let oc = o - {{ center }};
{% if naive_roots %}
    return span_quadratic(dot(d, d), dot(oc, d), dot(oc, oc) - {{ radius_sq }});
{% else %}
    return span_sphere(oc, d, {{ radius_sq }});
{% endif %}
}
{% elif form == "slab" %}
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return {{ normal }} * ({{ offset_p }});
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    return span_slab({{ along_d }}, {{ offset_o }}, {{ half }});
}
{% elif form == "centred" %}
{% if to_principal %}
fn q{{ id }}_local(p: vec3f) -> vec3f {
    return {{ to_principal }} * (p - {{ centre }});
}

fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return {{ from_principal }} * ({{ scales }} * q{{ id }}_local(p) + {{ linear }});
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    return span_centred(q{{ id }}_local(o), {{ to_principal }} * d, {{ scales }}, {{ linear }}, {{ constant }});
}
{% else %}
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return {{ scales }} * (p - {{ centre }}) + {{ linear }};
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    return span_centred(o - {{ centre }}, d, {{ scales }}, {{ linear }}, {{ constant }});
}
{% endif %}
{% elif form == "general" %}
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return {{ matrix }} * p + {{ linear }};
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    return span_general(o, d, {{ matrix }}, {{ linear }}, {{ constant }});
}
{% else %}
fn q{{ id }}_grad(p: vec3f) -> vec3f {
    return vec3f({{ grad[0] }}, {{ grad[1] }}, {{ grad[2] }});
}

fn q{{ id }}_span(o: vec3f, d: vec3f) -> Span {
    let g = q{{ id }}_grad(o);
    let half_b = dot(g, d);
    let c = {{ value_at_o }};
{% if form == "plane" %}
    return span_linear(half_b, c);
{% else %}
    let a = {{ a }};
    return span_quadratic(a, half_b, c);
{% endif %}
}
{% endif %}
{% if with_value %}

// f(p), negative inside, scaled so that half its gradient is q{{ id }}_grad
// and formed without cancellation where the form allows.
fn q{{ id }}_value(p: vec3f) -> f32 {
{% if form == "sphere" %}
    let v = p - {{ center }};
    return dot(v, v) - {{ radius_sq }};
{% elif form == "slab" %}
    let x = {{ offset_p }};
    return (x - {{ half }}) * (x + {{ half }});
{% elif form == "centred" %}
    let u = {{ "q" ~ id ~ "_local(p)" if to_principal else "p - " ~ centre }};
    return dot({{ scales }} * u, u) + 2.0 * dot({{ linear }}, u) + {{ constant }};
{% else %}
    let g = q{{ id }}_grad(p);
    return {{ value_at_p }};
{% endif %}
}
{% endif %}
