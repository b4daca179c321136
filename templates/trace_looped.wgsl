{# The light a hit sends back before its children: ambient, and every light. #}
{% macro local() %}{% if ambient and direct %}{{ ambient }} * s.color + direct_light(p, o, n, d, s){% elif ambient %}{{ ambient }} * s.color{% elif direct %}direct_light(p, o, n, d, s){% else %}vec3f(0.0){% endif %}{% endmacro %}
{# The flat picture (§3.1): what a term of the primary hit changes, in the first pass. #}
{% macro add_flat(term) %}
            if qr_first && ray.depth == 0u {
                qr_flat += ray.w * ({{ term }});
            }
{% endmacro %}
{# Whether path weight w is traced on (§7). #}
{% macro kept_on(w) %}{% if tinted %}largest({{ w }}) > 0.0 && largest({{ w }}) >= MIN_WEIGHT{% else %}{{ w }} > 0.0 && {{ w }} >= MIN_WEIGHT{% endif %}{% endmacro %}
{% macro surface() %}
{% if adaptive %}
            key_step(hit.object);
{% endif %}
            let h = surface_hit(o, d, hit);
            let p = h.p;
            let n = h.n;
            let entering = h.entering;
{% if filtered %}
            // The cone's width at the hit: its textures' footprint (§5).
            let width = ray.width + spread * hit.t;
            let s = surface_at(hit.surface, p, h.n_out, footprint(d, h.n_out, width));
{% else %}
            let s = surface_at(hit.surface, p, h.n_out);
{% endif %}
{% if absorbing %}
            // What the medium this ray crossed lets through (§4.3): the
            // object it leaves, or the dielectric around the one it enters.
            var kept = exp(-s.absorption * hit.t);
            if entering {
                kept = exp(-outside_absorption(hit.object, p) * hit.t);
            }
            ray.w *= kept;
{% endif %}
{% endmacro %}
{% macro children(object) %}
            if ray.depth < {{ max_depth }} {
{% if dielectric %}
{% if tinted %}
                var reflected = vec3f({{ "s.mirror" if mirror else "0.0" }});
{% if metal %}
                if any(s.metal > vec3f(0.0)) {
                    reflected += schlick(s.metal, -dot(d, n));
                }
{% endif %}
{% else %}
                var reflected = {{ "s.mirror" if mirror else "0.0" }};
{% endif %}
                if s.ior > 0.0 {
{% if nested %}
                    let outside = outside_ior({{ object }}, p);
{% else %}
                    let outside = 1.0;
{% endif %}
                    let n1 = select(s.ior, outside, entering);
                    let n2 = select(outside, s.ior, entering);
                    let f = fresnel(d, n, n1, n2);
                    reflected += {{ "vec3f(f.x)" if tinted else "f.x" }};
                    let w = ray.w * (1.0 - f.x);
                    if {{ kept_on("w") }} {
                        pending[count] = Ray(offset_origin(p, o, -n), f.yzw, w, ray.depth + 1u{{ ", width" if filtered }});
                        count++;
                    }
                }
                let w = ray.w * reflected;
{% elif metal %}
                var tint = vec3f({{ "s.mirror" if mirror else "0.0" }});
                if any(s.metal > vec3f(0.0)) {
                    tint += schlick(s.metal, -dot(d, n));
                }
                let w = ray.w * tint;
{% else %}
                let w = ray.w * s.mirror;
{% endif %}
                if {{ kept_on("w") }} {
                    ray = Ray(offset_origin(p, o, n), reflect(d, n), w, ray.depth + 1u{{ ", width" if filtered }});
                    continue;
                }
            }
{% endmacro %}
{% if dielectric or mirror or metal %}

// A reflected or refracted ray is traced while its path weight is positive
// and at least this (docs/semantics.md §7).
const MIN_WEIGHT: f32 = {{ min_weight }};
{% endif %}

// Rays one pixel may trace, all samples together. Lavapipe's LLVM back end
// ends every loop once an invocation's loops have run 65,535 iterations
// between them, silently; stopping here first lets the pixel say its tree
// was cut (alpha 0), so the renderer reports it instead of writing a wrong
// picture. {{ "A pass of the loop casts one ray, a path ray or a shadow ray." if cast else "A ray costs one iteration here and one per light." }}
{% if ray_cost %}
// Counted in loop iterations: a ray {{ ray_cost }} (here, its lights' and their
// shadow tests' last searches, and its texture's taps), a crossing of glass one.
{% endif %}
const RAY_BUDGET: u32 = {{ ray_budget }};

// {{ "Loop iterations run" if ray_cost else "Rays traced" }} by this invocation.
var<private> qr_traced: u32 = 0u;

// A ray of the tree: origin, direction, the product of the {{ "reflection, Fresnel and absorption weights" if tinted else "mirror and\n// Fresnel weights" }} on its path from the primary ray{{ " (per channel)" if tinted }}, and its depth{% if filtered %}; the
// width of its cone at o (§5){% endif %}.
struct Ray {
    o: vec3f,
    d: vec3f,
    w: {{ "vec3f" if tinted else "f32" }},
    depth: u32,
{% if filtered %}
    width: f32,
{% endif %}
}

{% if cast %}
// A hit being lit: its shadow rays go through the loop, one a pass, so that
// they and the path rays share one `cast_ray`.
struct Shading {
    // The hit, the origin and direction of the ray that found it, and the
    // normal facing that ray.
    p: vec3f,
    o: vec3f,
    d: vec3f,
    n: vec3f,
    // Where its shadow rays start.
    start: vec3f,
    entering: bool,
    s: Surface,
{% if filtered %}
    // The cone's width at the hit, its children's at their origin.
    width: f32,
{% endif %}
{% if nested %}
    // The object hit (1-based), for the index outside it.
    object: u32,
{% endif %}
}

{% endif %}
// Every depth through one loop, so the nearest-hit search{{ " (shadow rays included)" if cast else " and the shadow test each" }}
// {{ "has" if cast else "have" }} one call site whatever max_bounces is: drivers inline every call,
// and the compiled size stays that of one level.
{% if stack > 0 %}
// A refracting hit continues with the reflected ray and keeps the refracted
// one for later: at most one pending ray per depth 1..={{ stack }}, so
// {{ stack }} slot{{ "s" if stack > 1 }} hold every tree.
{% else %}
// No dielectric: each ray has at most one child, a chain with nothing pending.
{% endif %}
{% if filtered %}
// cone: the primary ray's cone, its width at o0 and its spread.
fn trace(o0: vec3f, d0: vec3f, cone: vec2f) -> vec3f {
    let spread = cone.y;
    var ray = Ray(o0, d0, {{ "vec3f(1.0)" if tinted else "1.0" }}, 0u, cone.x);
{% else %}
fn trace(o0: vec3f, d0: vec3f) -> vec3f {
    var ray = Ray(o0, d0, {{ "vec3f(1.0)" if tinted else "1.0" }}, 0u);
{% endif %}
    var color = vec3f(0.0);
{% if stack > 0 %}
    var pending: array<Ray, {{ stack }}>;
    var count = 0u;
{% endif %}
{% if cast %}
    // The hit whose shadow rays are being cast, and the next light to test
    // ({{ lights }}: none).
    var shade: Shading;
    var light = {{ lights }}u;
{% if glass %}
    // A shadow ray past crossings of glass (§4.4): where it goes on from,
    // how far it has left to the light (−1: none crossed yet), and what it
    // has let through.
    var beyond = vec3f(0.0);
    var past = -1.0;
    var through = vec3f(1.0);
{% endif %}
{% endif %}
    loop {
{% if ray_cost %}
        qr_traced += {{ ray_cost }};
{% else %}
        qr_traced++;
{% endif %}
        if qr_traced > RAY_BUDGET {
            qr_cut = true;
            break;
        }
{% if cast %}
        // A pass casts one ray through `cast_ray`: the next shadow ray of the
        // hit being lit, else the path ray.
        let shadow = light < {{ lights }}u;
        var o = ray.o;
        var d = ray.d;
        var t_max = T_FAR;
        var sample: LightSample;
        if shadow {
            sample = light_sample(light, shade.p);
            o = shade.start;
            d = sample.l;
            t_max = sample.dist;
{% if glass %}
            if past >= 0.0 {
                o = beyond;
                t_max = past;
            }
{% endif %}
        }
        // A light behind the surface is not cast for: it counts as blocked.
        var hit = Hit(0.0, 1u, 0u, 0u);
        if !shadow || (dot(shade.n, sample.l) > 0.0{% if spots %} && sample.dist >= 0.0{% endif %}) {
            hit = cast_ray(o, d, t_max, shadow);
        }
        if shadow {
{% if glass %}
            let medium = surface_medium(hit.surface);
            let ior = medium{{ ".x" if absorbing }};
            if ior > 0.0 {
                // Glass: the light goes on past the crossing, dimmed, the
                // next pass casting the rest of its shadow ray.
                let crossing = cross_glass(o, d, hit, medium);
                through *= crossing.kept;
                beyond = crossing.next;
                past = t_max - hit.t;
                continue;
            }
{% endif %}
            if hit.object == 0u {
                color += ray.w * {{ "through * " if glass }}light_term(sample, shade.n, shade.d, shade.s);
{% if flat %}
{{ add_flat(("through * " if glass else "") ~ "flat_term(sample, shade.n, shade.s)") }}{% endif %}
{% if adaptive and glass %}
                if past >= 0.0 {
                    key_step(light | 0xC0000000u); // through glass
                }
{% endif %}
{% if adaptive %}
            } else if dot(shade.n, sample.l) > 0.0{% if spots %} && sample.dist >= 0.0{% endif %} {
                key_step(light | 0x80000000u);
{% endif %}
            }
{% if glass %}
            past = -1.0;
            through = vec3f(1.0);
{% endif %}
            light++;
            if light < {{ lights }}u {
                continue;
            }
{% if dielectric or mirror or metal %}
            // Every light done: the hit's children.
            let p = shade.p;
            let o = shade.o;
            let n = shade.n;
            let d = shade.d;
{% if dielectric %}
            let entering = shade.entering;
{% endif %}
            let s = shade.s;
{% if filtered %}
            let width = shade.width;
{% endif %}
{{ children("shade.object") }}{% endif %}
        } else if hit.object == 0u {
            color += ray.w * {{ background }};
        } else {
{{ surface() }}{% if ambient %}
            color += ray.w * ({{ ambient }} * s.color);
{% if flat %}
{{ add_flat(ambient ~ " * (s.mean - s.color)") }}{% endif %}
{% endif %}
            shade = Shading(p, o, d, n, offset_origin(p, o, n), entering, s{{ ", width" if filtered }}{{ ", hit.object" if nested }});
            light = 0u;
            continue;
        }
{% else %}
        let o = ray.o;
        let d = ray.d;
{% if objects %}
        let hit = intersect_scene(o, d);
        if hit.object == 0u {
            color += ray.w * {{ background }};
        } else {
{{ surface() }}            color += ray.w * ({{ local() }});
{% if flat %}
{{ add_flat(flat_local) }}            qr_first = false; // the primary hit is shaded
{% endif %}
{% if dielectric or mirror or metal %}
{{ children("hit.object") }}{% endif %}
        }
{% else %}
        color += ray.w * {{ background }};
{% endif %}
{% endif %}
{% if stack > 0 %}
        if count == 0u {
            break;
        }
        count--;
        ray = pending[count];
{% else %}
        break;
{% endif %}
    }
    return color;
}
