{% if dielectric or mirror %}

// A reflected or refracted ray is traced while its path weight is positive
// and at least this (docs/semantics.md §7).
const MIN_WEIGHT: f32 = {{ min_weight }};
{% endif %}

// Rays one pixel may trace, all samples together. Lavapipe's LLVM back end
// ends every loop once an invocation's loops have run 65,535 iterations
// between them, silently; stopping here first lets the pixel say its tree
// was cut (alpha 0), so the renderer reports it instead of writing a wrong
// picture. A ray costs one iteration here and one per light.
const RAY_BUDGET: u32 = {{ ray_budget }};

// Rays traced by this invocation, and whether it ran out of budget.
var<private> qr_traced: u32 = 0u;
var<private> qr_cut: bool = false;

// A ray of the tree: origin, direction, the product of the mirror and
// Fresnel weights on its path from the primary ray, and its depth.
struct Ray {
    o: vec3f,
    d: vec3f,
    w: f32,
    depth: u32,
}

// Every depth through one loop, so the nearest-hit search and the shadow
// test each have one call site whatever max_bounces is: drivers inline
// every call, and the compiled size stays that of one level.
{% if stack > 0 %}
// A refracting hit continues with the reflected ray and keeps the refracted
// one for later: at most one pending ray per depth 1..={{ stack }}, so
// {{ stack }} slot{{ "s" if stack > 1 }} hold every tree.
{% else %}
// No dielectric: each ray has at most one child, a chain with nothing pending.
{% endif %}
fn trace(o0: vec3f, d0: vec3f) -> vec3f {
    var ray = Ray(o0, d0, 1.0, 0u);
    var color = vec3f(0.0);
{% if stack > 0 %}
    var pending: array<Ray, {{ stack }}>;
    var count = 0u;
{% endif %}
    loop {
        qr_traced++;
        if qr_traced > RAY_BUDGET {
            qr_cut = true;
            break;
        }
        let o = ray.o;
        let d = ray.d;
{% if objects %}
        let hit = intersect_scene(o, d);
        if hit.object == 0u {
            color += ray.w * {{ background }};
        } else {
            let p = {{ "refined_hit_point(o, d, hit)" if refine else "o + d * hit.t" }};
            let n_out = normalize(surface_normal(hit.quadric, p));
            let entering = dot(n_out, d) < 0.0;
            let n = select(-n_out, n_out, entering);
            let s = surface_at(hit.object, p, n_out);
            color += ray.w * ({{ local }});
{% if dielectric or mirror %}
            if ray.depth < {{ max_depth }} {
{% if dielectric %}
                var reflected = {{ "s.mirror" if mirror else "0.0" }};
                if s.ior > 0.0 {
                    let n1 = select(s.ior, s.ior_outside, entering);
                    let n2 = select(s.ior_outside, s.ior, entering);
                    let f = fresnel(d, n, n1, n2);
                    reflected += f.x;
                    let w = ray.w * (1.0 - f.x);
                    if w > 0.0 && w >= MIN_WEIGHT {
                        pending[count] = Ray(offset_origin(p, o, -n), f.yzw, w, ray.depth + 1u);
                        count++;
                    }
                }
                let w = ray.w * reflected;
{% else %}
                let w = ray.w * s.mirror;
{% endif %}
                if w > 0.0 && w >= MIN_WEIGHT {
                    ray = Ray(offset_origin(p, o, n), reflect(d, n), w, ray.depth + 1u);
                    continue;
                }
            }
{% endif %}
        }
{% else %}
        color += ray.w * {{ background }};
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
