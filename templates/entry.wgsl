{# The primary ray's origin and direction for pixel px at offset s (a pinhole's or an orthographic camera's). #}
{% macro ray(px, s) %}{% if camera == "orthographic" %}primary_origin({{ px }}, {{ s }}), {{ forward }}{% else %}{{ eye }}, primary_direction({{ px }}, {{ s }}){% endif %}{% endmacro %}
{% if camera == "pinhole" %}

// The primary ray through sample offset s of pixel px (docs/semantics.md).
// Each component is written about a pixel where it vanishes (the horizon,
// the middle column), so that the differences are exact and a small
// component keeps its digits.
fn primary_direction(px: vec2u, s: vec2f) -> vec3f {
    let x = {{ components[0] }};
    let y = {{ components[1] }};
    let z = {{ components[2] }};
    return normalize(vec3f(x, y, z));
}
{% elif camera == "orthographic" %}

// An orthographic camera (docs/semantics.md §3.2): every primary ray runs
// along {{ forward }}, from the view's plane through the eye.
fn primary_origin(px: vec2u, s: vec2f) -> vec3f {
    let x = (f32(px.x) + s.x) * {{ x_scale }} - 1.0;
    let y = 1.0 - (f32(px.y) + s.y) * {{ y_scale }};
    return {{ eye_plus }}x * {{ right }} + y * {{ up }};
}
{% else %}

// A thin lens (docs/semantics.md §3.2): a sample's ray starts at its point l
// of the lens's disk (radius {{ lens_radius }}) and passes through the pinhole ray's point
// on the plane in focus, {{ focal_distance }} along the view.
fn lens_origin(l: vec2f) -> vec3f {
    return {{ eye_plus }}l.x * {{ lens_right }} + l.y * {{ lens_up }};
}

fn lens_direction(px: vec2u, s: vec2f, o: vec3f) -> vec3f {
    let x = (f32(px.x) + s.x) * {{ x_scale }} - 1.0;
    let y = 1.0 - (f32(px.y) + s.y) * {{ y_scale }};
    return normalize({{ focal_forward }} + x * {{ focal_right }} + y * {{ focal_up }} - {% if eye_plus %}(o - {{ eye }}){% else %}o{% endif %});
}
{% endif %}

{% if (samples > 1 or adaptive) and not aov %}
{{ library.pcg }}

{{ library.sample_seed }}

{{ library.sample_offset }}
{% if camera == "lens" or cells %}

{{ library.lens_seed }}
{% endif %}
{% if camera == "lens" %}

{{ library.lens_offset }}

{{ library.concentric_disk }}
{% endif %}
{% if cells %}

{{ library.light_seed }}

{{ library.light_jitter }}
{% endif %}
{% endif %}
{% if aov %}

// The {{ aov }} AOV of the primary ray through the pixel centre.
fn primary_aov(o: vec3f, d: vec3f) -> vec4f {
{% if not objects %}
    return vec4f(0.0, 0.0, 0.0, 1.0);
{% else %}
    let hit = intersect_scene(o, d);
    if hit.object == 0u {
        return vec4f(0.0, 0.0, 0.0, 1.0);
    }
{% if aov == "id" %}
    return vec4f(f32(hit.object), 0.0, 0.0, 1.0);
{% elif aov == "depth" %}
    return vec4f(hit.t, 0.0, 0.0, 1.0);
{% elif aov == "normal" %}
    return vec4f(normalize(surface_normal(hit.quadric, o + d * hit.t)), 1.0);
{% else %}
{% if lights %}
    // The share of lights that reach the hit: in front of the facing
    // normal and not blocked{{ " (through glass counts, §4.4)" if glass }}.
    let h = surface_hit(o, d, hit);
    let origin = offset_origin(h.p, o, h.n);
{% if light_shares %}
    // Each cell of an area light is a share of its light (§4.5), aimed at
    // from the cells' centres.
    let shares = array<f32, {{ lights }}>({{ light_shares }});
{% endif %}
    var reached = 0.0;
    for (var i = 0u; i < {{ lights }}u; i++) {
        let light = light_sample(i, h.p);
{% if glass %}
        if dot(h.n, light.l) > 0.0{% if spots %} && light.dist >= 0.0{% endif %} && shadow_through(origin, light.l, light.dist).w >= 0.0 {
{% else %}
        if dot(h.n, light.l) > 0.0{% if spots %} && light.dist >= 0.0{% endif %} && !occluded(origin, light.l, light.dist) {
{% endif %}
            reached += {{ "shares[i]" if light_shares else "1.0" }};
        }
    }
    return vec4f(reached / {{ scene_lights if light_shares else lights_f32 }}, 0.0, 0.0, 1.0);
{% else %}
    return vec4f(1.0, 0.0, 0.0, 1.0);
{% endif %}
{% endif %}
{% endif %}
}
{% endif %}

@compute @workgroup_size({{ workgroup[0] }}, {{ workgroup[1] }}, 1)
fn qr_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= qr_tile.size.x || gid.y >= qr_tile.size.y {
        return;
    }
    let px = qr_tile.origin + gid.xy;
{% if aov %}
    let value = primary_aov({{ ray("px", "vec2f(0.5)") }});
    qr_output[gid.y * qr_tile.size.x + gid.x] = vec4f(value.xyz, {{ alpha }});
}
{% elif adaptive %}
    // Adaptive (docs/semantics.md §3.1), one sample an invocation: the first
    // pass traces each pixel's centre; a later one, over a grid {{ refine_row }} wide,
    // traces sample qr_refine[1] + j mod qr_refine[2] of listed pixel j / qr_refine[2]
    // (the renderer averages them). Each keeps 1 + its key in alpha. No loop
    // around the trace: lavapipe runs a trace in a loop of run-time length at
    // about half speed.
    let listed = qr_refine[0];
    let refine = listed > 0u;
    var pixel = px;
    var s = vec2f(0.5);
    if refine {
        let count = qr_refine[2];
        let j = px.y * {{ refine_row }}u + px.x;
        if j >= listed * count {
            return;
        }
        let index = qr_refine[3u + j / count];
        let i = qr_refine[1] + j % count;
        pixel = vec2u(index % QR_WIDTH, index / QR_WIDTH);
        s = sample_offset(sample_seed(pixel), i);
{% if cells %}
        qr_jitter = light_jitter(light_seed(lens_seed(sample_seed(pixel))), i);
{% endif %}
    }
{% if flat %}
    qr_first = !refine;
{% endif %}
    let color = {{ trace }}({{ ray("pixel", "s") }}{% if cone %}, vec2f({{ cone_start_adaptive }}, select({{ cone_one }}, {{ cone }}, refine)){% endif %});
    let key = f32(qr_key & {{ key_mask }}u) + 1.0;
{% if flat %}
    let alpha = {{ "select(key, 0.0, qr_cut)" if cuts else "key" }};
    let at = gid.y * qr_tile.size.x + gid.x;
    if refine {
        qr_output[at] = vec4f(color, alpha);
    } else {
        // The colour, then the flat picture the colour test reads (QR_FLAT).
        qr_output[2u * at] = vec4f(color, alpha);
        qr_output[2u * at + 1u] = vec4f(color + qr_flat, alpha);
    }
{% else %}
    qr_output[gid.y * qr_tile.size.x + gid.x] = vec4f(color, {{ "select(key, 0.0, qr_cut)" if cuts else "key" }});
{% endif %}
}
{% else %}
{% if samples == 1 %}
    let color = {{ trace }}({{ ray("px", "vec2f(0.5)") }}{% if cone %}, vec2f({{ cone_start }}, {{ cone }}){% endif %});
{% else %}
    // {{ samples }} samples, the R2 sequence shifted per pixel (docs/semantics.md §3){% if camera == "lens" %},
    // each through its own point of the lens (§3.2){% endif %}.
    let seed = sample_seed(px);
{% if camera == "lens" or cells %}
    let lens = lens_seed(seed);
{% endif %}
{% if cells %}
    let cells = light_seed(lens);
{% endif %}
    var sum = vec3f(0.0);
    for (var i = 0u; i < {{ samples }}u; i++) {
{% if cells %}
        qr_jitter = light_jitter(cells, i);
{% endif %}
{% if camera == "lens" %}
        let s = sample_offset(seed, i);
        let o = lens_origin(concentric_disk(lens_offset(lens, i)));
        sum += {{ trace }}(o, lens_direction(px, s, o){% if cone %}, vec2f({{ cone_start }}, {{ cone }}){% endif %});
{% else %}
        sum += {{ trace }}({{ ray("px", "sample_offset(seed, i)") }}{% if cone %}, vec2f({{ cone_start }}, {{ cone }}){% endif %});
{% endif %}
    }
    let color = sum * {{ inv_samples }};
{% endif %}
    qr_output[gid.y * qr_tile.size.x + gid.x] = vec4f(color, {{ alpha }});
}
{% endif %}
