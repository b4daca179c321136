
// object "{{ name }}": {% if kind %}a {{ kind }} of {% endif %}{{ quadrics | length }} quadric{{ "s" if quadrics | length > 1 }}, material "{{ material }}"
fn o{{ id }}_hit(o: vec3f, d: vec3f) -> Candidate {
{% if bounds %}
    if !hits_box(o, d, {{ bounds[0] }}, {{ bounds[1] }}) {
        return Candidate(T_FAR, 0u);
    }
{% endif %}
{% for q in quadrics %}
    let s{{ loop.index0 }} = q{{ q }}_span(o, d);
{% endfor %}
    var best = Candidate(T_FAR, 0u);
{% for c in candidates %}
    if ({{ c.root }} > 0.0) & ({{ c.root }} < best.t){% for test in c.inside %} & {{ test }}{% endfor %} {
        best = Candidate({{ c.root }}, {{ c.quadric }}u);
    }
{% endfor %}
    return best;
}
{% if with_inside %}

fn o{{ id }}_inside(p: vec3f) -> bool {
    return {{ inside }};
}
{% endif %}
