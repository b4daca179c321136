
{% if scaled_offset %}
// Secondary rays start just off the surface, by an amount proportional to
// the magnitudes that p = o + t·d was computed from: p's rounding error
// grows with them (as pbrt-v4 bounds it), so the offset stays above f32
// rounding far from the origin and below the scene's detail at small scales.
fn offset_origin(p: vec3f, o: vec3f, n: vec3f) -> vec3f {
    let m = max(max(abs(p.x), max(abs(p.y), abs(p.z))), max(abs(o.x), max(abs(o.y), abs(o.z))));
    return p + n * ({{ scaled_offset_value }} * m + 1e-30f);
}
{% else %}
// Secondary rays start a fixed 1e-3 off the surface (the naive form).
fn offset_origin(p: vec3f, o: vec3f, n: vec3f) -> vec3f {
    return p + n * {{ fixed_offset_value }};
}
{% endif %}
{% if filtered %}

{{ library.square_box }}

{{ library.Footprint }}

{{ library.footprint }}
{% if object_space %}

{{ library.footprint_in }}
{% endif %}
{% if checker %}

{{ library.checker_box }}
{% endif %}
{% if stripes %}

{{ library.stripes_box }}
{% endif %}
{% else %}
{% if checker %}

{{ library.checker }}
{% endif %}
{% if stripes %}

{{ library.stripes }}
{% endif %}
{% endif %}

// What a hit sees of its material.
struct Surface {
    color: vec3f,
{% if flat %}
    // The texture's mean colour (color where there is none).
    mean: vec3f,
{% endif %}
{% for field in surface_fields %}
{% if field.note %}
    // {{ field.note }}
{% endif %}
    {{ field.name }}: {{ field.ty }},
{% endfor %}
}

// The material at p of a hit with this surface case (hit.surface): one
// case per material{% if filtered %}, textures averaged over the footprint fp{% endif %}. One
// exit, ranges of at most {{ max_cases }} cases (see surface_normal).
fn surface_at(surface: u32, p: vec3f, n_out: vec3f{% if filtered %}, fp: Footprint{% endif %}) -> Surface {
    var s: Surface;
{% for chunk in cases %}
    if surface >= {{ chunk[0].label }}u && surface <= {{ (chunk | last).label }}u {
        switch surface {
{% for case in chunk %}
            {{ "default" if loop.last else "case " ~ case.label ~ "u" }}: { // {{ case.comment }}
{% if case.to_object %}
                let to_object = {{ case.to_object }}; // world to the object's space
{% if filtered %}
                let fp_object = footprint_in(fp, to_object);
{% endif %}
{% endif %}
                s = Surface({{ case.fields }});
            }
{% endfor %}
        }
    }
{% endfor %}
    return s;
}
{% if shadows %}

{{ library.LightSample }}
{% if spots %}

{{ library.spot_factor }}
{% endif %}

{% if cells %}
// The sample's point in each area light's cells (docs/semantics.md §4.5),
// set before its primary ray is traced: their centres until then.
var<private> qr_jitter: vec2f = vec2f(0.5);

{% endif %}
{% if spots %}
// A spot light that does not shine at p (outside its cone) gives a
// negative distance: it is not cast for.
{% endif %}
fn light_sample(i: u32, p: vec3f) -> LightSample {
    var light = LightSample(vec3f(0.0, 1.0, 0.0), T_FAR, vec3f(0.0));
{% for chunk in lights %}
    if i >= {{ chunk[0].index }}u && i <= {{ (chunk | last).index }}u {
        switch i {
{% for light in chunk %}
            {{ "default" if loop.last else "case " ~ light.index ~ "u" }}: { // light {{ light.number }}: {{ light.kind }}
{% if light.kind == "point" %}
                let to_light = {{ light.position }} - p;
                let dist = length(to_light);
                light = LightSample(to_light / dist, dist, {{ light.color }});
{% elif light.kind == "spot" %}
                let to_light = {{ light.position }} - p;
                let dist = length(to_light);
                let l = to_light / dist;
                let factor = spot_factor(dot(-l, {{ light.axis }}), {{ light.cos_cone }}, {{ light.cos_hotspot }});
                light = LightSample(l, select(-1.0, dist, factor > 0.0), {{ light.color }} * factor);
{% elif light.kind == "cell" %}
                let to_light = {{ light.position }} + qr_jitter.x * {{ light.axis }} + qr_jitter.y * {{ light.edge }} - p;
                let dist = length(to_light);
                light = LightSample(to_light / dist, dist, {{ light.color }});
{% else %}
                light = LightSample({{ light.to_light }}, T_FAR, {{ light.color }});
{% endif %}
            }
{% endfor %}
        }
    }
{% endfor %}
    return light;
}

// Phong-Blinn light from one unblocked light seen along d, with n facing
// the ray and n·l > 0.
fn light_term(light: LightSample, n: vec3f, d: vec3f, s: Surface) -> vec3f {
    let n_dot_l = dot(n, light.l);
{% if specular %}
    let n_dot_h = dot(n, normalize(light.l - d));
    let highlight = select(0.0, s.specular * pow(max(n_dot_h, 0.0), s.shininess), n_dot_h > 0.0);
    return light.color * (s.diffuse * s.color * n_dot_l + vec3f(highlight));
{% else %}
    return light.color * (s.diffuse * s.color * n_dot_l);
{% endif %}
}
{% if flat %}

// What a texture at its mean changes of an unblocked light's term: its
// diffuse part, the one the colour scales.
fn flat_term(light: LightSample, n: vec3f, s: Surface) -> vec3f {
    return light.color * (s.diffuse * (s.mean - s.color) * dot(n, light.l));
}
{% endif %}
{% if glass %}

// What a shadow ray crossing a hit of this surface case needs (§4.4): the
// index of refraction of its material{{ ", and its absorption per unit length" if absorbing }}.
// 0 for an opaque material, which blocks the light.
fn surface_medium(surface: u32) -> {{ "vec4f" if absorbing else "f32" }} {
    var m = {{ "vec4f(0.0)" if absorbing else "0.0" }};
{% for chunk in media %}
    if surface >= {{ chunk[0].label }}u && surface <= {{ (chunk | last).label }}u {
        switch surface {
{% for case in chunk %}
            case {{ case.label }}u: { m = {{ case.medium }}; } // {{ case.comment }}
{% endfor %}
            default: {}
        }
    }
{% endfor %}
    return m;
}

// What a shadow ray crossing glass at `hit` keeps (§4.4), the ray from o
// along d and the glass's medium as surface_medium gives it, and where it
// goes on from: 1 − F, Fresnel from the lower index into the higher at the
// straight ray's angle (a pane's exact share, whatever the side){{ ", times
// exp(−σ·t) of the medium before the crossing" if absorbing }}.
struct Crossing {
    kept: vec3f,
    next: vec3f,
}

fn cross_glass(o: vec3f, d: vec3f, hit: Hit, medium: {{ "vec4f" if absorbing else "f32" }}) -> Crossing {
    let h = surface_hit(o, d, hit);
    let ior = medium{{ ".x" if absorbing }};
{% if nested_ior %}
    let outside = outside_ior(hit.object, h.p);
{% else %}
    let outside = 1.0;
{% endif %}
    var kept = vec3f(1.0 - fresnel(d, h.n, min(ior, outside), max(ior, outside)).x);
{% if absorbing %}
    var absorption = medium.yzw;
    if h.entering {
        absorption = outside_absorption(hit.object, h.p);
    }
    kept *= exp(-absorption * hit.t);
{% endif %}
    return Crossing(kept, offset_origin(h.p, o, -h.n));
}
{% if not cast %}

// What of a light reaches o along d from t_max away (docs/semantics.md
// §4.4): the shadow casters' crossings, nearest first, each letting through
// 1 − F, and the medium before each exp(−σ·length). w is −1 where an
// opaque caster blocks it (the rest 0), 1 where it crossed glass, 0 where
// nothing was in the way.
fn shadow_through(o: vec3f, d: vec3f, t_max: f32) -> vec4f {
    var kept = vec3f(1.0);
    var crossed = 0.0;
    var start = o;
    var left = t_max;
    for (var k = 0u; k <= {{ crossings }}; k++) {
        let hit = shadow_search(start, d, left);
        if hit.object == 0u {
            break;
        }
        let medium = surface_medium(hit.surface);
        let ior = medium{{ ".x" if absorbing }};
        if ior == 0.0 {
            return vec4f(0.0, 0.0, 0.0, -1.0);
        }
{% if counted %}
        // A crossing counts one iteration against the loop budget.
        qr_traced++;
        if qr_traced > RAY_BUDGET {
            qr_cut = true;
            break;
        }
{% endif %}
        let crossing = cross_glass(start, d, hit, medium);
        kept *= crossing.kept;
        crossed = 1.0;
        start = crossing.next;
        left -= hit.t;
    }
    return vec4f(kept, crossed);
}
{% endif %}
{% endif %}
{% if not cast %}

// Ambient-free direct light from every light not blocked, Phong-Blinn.
// One shadow-ray call site, whatever the number of lights: drivers inline
// every call, so the code must not repeat per light.
fn direct_light(p: vec3f, o: vec3f, n: vec3f, d: vec3f, s: Surface) -> vec3f {
    let origin = offset_origin(p, o, n);
    var sum = vec3f(0.0);
{% if flat %}
    qr_flat_light = vec3f(0.0);
{% endif %}
    for (var i = 0u; i < {{ light_count }}u; i++) {
        let light = light_sample(i, p);
{% if glass %}
        if dot(n, light.l) > 0.0{% if spots %} && light.dist >= 0.0{% endif %} {
            let shadow = shadow_through(origin, light.l, light.dist);
{% if adaptive %}
            if shadow.w < 0.0 {
                key_step(i | 0x80000000u);
            } else {
                if shadow.w > 0.0 {
                    key_step(i | 0xC0000000u); // through glass
                }
                sum += shadow.xyz * light_term(light, n, d, s);
{% if flat %}
                if qr_first {
                    qr_flat_light += shadow.xyz * flat_term(light, n, s);
                }
{% endif %}
            }
{% else %}
            if shadow.w >= 0.0 {
                sum += shadow.xyz * light_term(light, n, d, s);
            }
{% endif %}
        }
{% elif adaptive %}
        if dot(n, light.l) > 0.0{% if spots %} && light.dist >= 0.0{% endif %} {
            if occluded(origin, light.l, light.dist) {
                key_step(i | 0x80000000u);
            } else {
                sum += light_term(light, n, d, s);
{% if flat %}
                if qr_first {
                    qr_flat_light += flat_term(light, n, s);
                }
{% endif %}
            }
        }
{% else %}
        if dot(n, light.l) > 0.0{% if spots %} && light.dist >= 0.0{% endif %} && !occluded(origin, light.l, light.dist) {
            sum += light_term(light, n, d, s);
        }
{% endif %}
    }
    return sum;
}
{% endif %}
{% endif %}
{% if dielectric or glass %}

{{ library.fresnel }}
{% endif %}
{% if metal %}

{{ library.schlick }}
{% endif %}
{% if metal or absorbing %}

{{ library.largest }}
{% endif %}
{% if nested_ior %}

// Index of refraction just outside dielectric object `object` (1-based)
// at p: that of the last other dielectric, in scene order, containing p,
// else 1. Each dielectric is tested once, last first.
fn outside_ior(object: u32, p: vec3f) -> f32 {
    var ior = 1.0;
    var found = false;
{% for other in nested %}
    if !found && object != {{ other.id + 1 }}u && o{{ other.id }}_inside(p) { ior = {{ other.ior }}; found = true; } // "{{ other.name }}"
{% endfor %}
    return ior;
}
{% endif %}
{% if absorbing %}

// Absorption per unit length of the medium just outside object `object`
// (1-based) at p (docs/semantics.md §4.3): that of the last other
// dielectric, in scene order, containing p, else none (air). Each
// dielectric is tested once, last first.
fn outside_absorption(object: u32, p: vec3f) -> vec3f {
    var absorption = vec3f(0.0);
    var found = false;
{% for other in nested %}
    if !found && object != {{ other.id + 1 }}u && o{{ other.id }}_inside(p) { absorption = {{ other.absorption }}; found = true; } // "{{ other.name }}"
{% endfor %}
    return absorption;
}
{% endif %}
