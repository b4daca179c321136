// quadray's generic baseline renderer: one hand-written, scene-independent
// compute shader. Where quadray's compiler bakes a scene into its shader,
// this one reads the scene from buffers and loops over it at run time:
// quadrics, objects, materials and lights in read-only storage buffers, the
// camera, image and counts in a uniform header. It traverses the same Whitted
// ray tree as the generated shader (docs/semantics.md), with a fixed-size
// stack of weighted rays instead of one unrolled function per depth level.
//
// The math is the generated shader's (templates/*.wgsl) with its default
// numerics and without the specialisation passes (`--no-specialize`): the
// general routine for every quadric, spans with the inside convention, roots
// without cancellation, candidates = roots inside every other quadric of the
// object (or, for a difference, union or merge, roots where its solid's
// surface is: §2.3), the camera-centred frame, the same shading, Fresnel, textures,
// outside-ior rule and secondary-ray offsets. The Rust side is
// src/generic/mod.rs (packing, layouts checked against this file through
// naga) and src/gpu/generic.rs (dispatch).
//
// ABI shared with generated shaders: the tile uniform qr_tile at group 0
// binding 0, the storage buffer qr_output at group 0 binding 1 (one vec4f per
// pixel of the tile, row-major, the unclamped linear average of the samples), the
// compute entry point qr_main. The scene lives at bindings 2..=7.

struct QrTile {
    origin: vec2u,
    size: vec2u,
}

@group(0) @binding(0) var<uniform> qr_tile: QrTile;
@group(0) @binding(1) var<storage, read_write> qr_output: array<vec4f>;

// Camera, image and scene-wide values.
struct Header {
    eye: vec3f,
    width: u32,
    ambient: vec3f,
    height: u32,
    background: vec3f,
    samples: u32,
    // The tracing frame's origin in world space: the scene is traced with
    // the eye at the origin (quadrics and lights moved on the host, in f64),
    // textures are evaluated at world positions p + origin.
    origin: vec3f,
    max_bounces: u32,
    object_count: u32,
    light_count: u32,
    // Each sample's ray cone widens by this per unit of path length; 0
    // when textures are point sampled (docs/semantics.md §5).
    spread: f32,
    inv_samples: f32,
    // Secondary-ray origin offset, relative to max(|p|∞, |o|∞).
    offset_scale: f32,
    // A child ray is traced while its path weight is positive and at least this.
    min_weight: f32,
    // The crossings of glass casters (docs/semantics.md §4.4) this
    // invocation's shadow rays may make, all together, within lavapipe's
    // loop limit; 0 where no dielectric casts shadows.
    crossings: u32,
    // The primary direction's components about their zero lines, as the
    // compiled shader writes them: per component (α, β, value, 0) and
    // (X₀ whole, X₀ fraction, Y₀ whole, Y₀ fraction).
    slope: array<vec4f, 3>,
    zero: array<vec4f, 3>,
    // A camera whose rays do not all start at the eye (docs/semantics.md
    // §3.2): its unit axes and the view's half sizes (at unit distance, or
    // in world units when orthographic is 1), the lens's radius (0: none)
    // and the distance in focus, and each primary cone's width at its start.
    right: vec3f,
    half_width: f32,
    up: vec3f,
    half_height: f32,
    forward: vec3f,
    orthographic: u32,
    lens_radius: f32,
    focal_distance: f32,
    cone_start: f32,
    x_scale: f32,
    // An adaptive picture's first pass (docs/semantics.md §3.1): its one
    // sample's spread and cone start (spread and cone_start are its
    // refined samples').
    spread_one: f32,
    cone_start_one: f32,
    tail: vec2u,
}

// A quadric as its symmetric 4×4 matrix A = [[Q, l], [lᵀ, c]], by rows:
// r0..r2 = (row i of Q, l_i), r3 = (l, c). Then Q p + l = (r_i · (p, 1))_i,
// which is ∇f/2, and f(p) = (Q p + l + l)·p + c.
struct Quadric {
    r0: vec4f,
    r1: vec4f,
    r2: vec4f,
    r3: vec4f,
}

// An object: the intersection of quadrics first .. first + count, or with
// parts > 0 the solid (docs/semantics.md §2.3) whose parts are the
// entries of binding 7 from index `solid` on.
struct Object {
    first: u32,
    count: u32,
    material: u32,
    // 1 when the object blocks shadow rays.
    shadows: u32,
    // World space to the space its texture lies in, by rows (the linear
    // part's row, the offset); the identity for world space.
    frame: array<vec4f, 3>,
    solid: u32,
    parts: u32,
    pad: vec2u,
}

const PATTERN_SOLID: u32 = 0u;
const PATTERN_CHECKER: u32 = 1u;
const PATTERN_STRIPES: u32 = 2u;

struct Material {
    // The colour (solid), or colour a of the pattern.
    color_a: vec3f,
    pattern: u32,
    color_b: vec3f,
    // Checker size or stripe width.
    scale: f32,
    // How far against the outward normal the pattern is evaluated: scale·1e-3.
    epsilon: f32,
    // Stripes: 0 x, 1 y, 2 z.
    axis: u32,
    // The terms of the one list (src/terms.rs); ior is 0 for opaque materials.
    // material terms
}

const LIGHT_POINT: u32 = 0u;
const LIGHT_DIRECTIONAL: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
const LIGHT_CELL: u32 = 3u;

struct Light {
    // Point and spot: the position. Directional: the unit vector toward the light.
    position: vec3f,
    kind: u32,
    color: vec3f,
    // A spot's cone and hotspot half-angles' cosines, and its unit axis.
    // A cell of an area light: its corner is the position, axis and edge
    // its two sides.
    cos_cone: f32,
    axis: vec3f,
    cos_hotspot: f32,
    edge: vec3f,
}

@group(0) @binding(2) var<uniform> header: Header;
// The host loads a module with these five in uniform buffers of fixed
// length for scenes that fit them (lavapipe reads a storage buffer one lane
// and one component at a time, a uniform buffer in vector gathers).
@group(0) @binding(3) var<storage, read> quadrics: array<Quadric>;
@group(0) @binding(4) var<storage, read> objects: array<Object>;
@group(0) @binding(5) var<storage, read> materials: array<Material>;
@group(0) @binding(6) var<storage, read> lights: array<Light>;
// The lines from a "solids: begin" to its "solids: end" are only in the
// module for scenes with a difference, union or merge (§2.3), those from
// an "adaptive: begin" to its "adaptive: end" only for adaptive pictures,
// and those of "flat" only for adaptive pictures with filtered textures.
// solids: begin
// A solid's part: (its body's quadrics, the quadrics it keeps, its first
// cut's index here, its cuts), each set a mask of the object's quadrics
// (bit j: quadric first + j); a cut: (the mask of its quadrics, 0, 0, 0).
@group(0) @binding(7) var<storage, read> solids: array<vec4u>;
// solids: end
// adaptive: begin
// An adaptive picture's pixels to refine (docs/semantics.md §3.1): their
// count, the first sample traced and the samples a pixel, then their image
// indices (y·width + x); no pixel in the first pass.
@group(0) @binding(8) var<storage, read> qr_refine: array<u32>;

// The pixel's key (§3.1): a hash over what its ray tree met, in the order
// traced, kept to its low 24 bits.
var<private> qr_key: u32 = 0u;
const KEY_MASK: u32 = 0xFFFFFFu;
// A later pass's grid is REFINE_ROW invocations wide.
const REFINE_ROW: u32 = 256u;

// qr_key after meeting an object id, or a blocked light's index + 2³¹.
fn key_step(value: u32) {
    qr_key = (qr_key ^ value) * 16777619u;
}
// adaptive: end
// flat: begin
// The first pass writes two values a pixel, at 2i and 2i + 1: its colour,
// then its flat picture, the colour with its primary hit's filtered
// texture at its mean, which the colour test reads (docs/semantics.md §3.1).
const QR_FLAT: bool = true;
// In the first pass, until its primary hit is shaded (qr_first), what the
// pixel's flat picture adds to its colour: the primary hit's light with its
// texture at its mean, less its light; qr_flat_light is the direct light's
// part. A texture seen in a mirror or through glass keeps its colour: the
// cone a reflected ray carries does not follow the surface's curvature.
var<private> qr_first: bool = false;
var<private> qr_flat: vec3f = vec3f(0.0);
var<private> qr_flat_light: vec3f = vec3f(0.0);
// flat: end

const T_FAR: f32 = 1e30f;


// Pending rays of the ray tree. A ray with two children continues with the
// reflected one and pushes the refracted one, so the stack holds at most one
// ray per depth level 1..=max_bounces, with depths strictly increasing: 32
// entries suffice for every scene quadray accepts (max_bounces <= 32). Were
// it ever full, the refracted child would be dropped (its contribution lost).
const STACK_SIZE: u32 = 32u;

// Whether pixels take more than one sample. The host loads a module with
// this false for scenes of one sample per pixel: lavapipe runs everything
// inside a loop with a run-time trip count at about half speed, even one trip.
const SAMPLES: bool = true;

// Whether a ray can have children (a mirror or a dielectric, and
// max_bounces > 0). The host loads a module with this false otherwise,
// whose trace has no loop: 300 → 270 ms on the anchors' lens scene.
const BOUNCES: bool = true;

// Whether the scene has exactly one light. The host loads a module with
// this true for such scenes, whose light term has no loop: 270 → 240 ms.
const ONE_LIGHT: bool = false;

// Whether some dielectric absorbs (docs/semantics.md §4.3). The host loads a
// module with this false otherwise, which looks up no medium at a hit.
const ABSORBS: bool = true;

// library: Span

// library: Candidate

// The nearest hit of a ray; object is 1-based, 0 for a miss.
struct Hit {
    t: f32,
    object: u32,
    quadric: u32,
}

// library: in_span

// library: span_linear

// library: span_quadratic

// library: span_roots

// Q p + l = ∇f(p)/2, the outward (unnormalised) normal.
fn quadric_grad(q: Quadric, p: vec3f) -> vec3f {
    let ph = vec4f(p, 1.0);
    return vec3f(dot(q.r0, ph), dot(q.r1, ph), dot(q.r2, ph));
}

// The outward (unnormalised) normal of quadric q (0-based) at p, and a
// hit's point: what the library's surface_hit reads.
fn surface_normal(q: u32, p: vec3f) -> vec3f {
    return quadric_grad(quadrics[q], p);
}

fn hit_point(o: vec3f, d: vec3f, hit: Hit) -> vec3f {
    return o + d * hit.t;
}

// library: SurfaceHit

// library: surface_hit

fn quadric_value(q: Quadric, p: vec3f) -> f32 {
    let g = quadric_grad(q, p);
    return dot(g + q.r3.xyz, p) + q.r3.w;
}

// f(o + t d) = a t² + 2 half_b t + c with a = dᵀQd, half_b = (Q o + l)·d,
// c = f(o). A plane has Q = 0, so a is exactly 0 and the span is linear.
fn quadric_span(q: Quadric, o: vec3f, d: vec3f) -> Span {
    let g = quadric_grad(q, o);
    let half_b = dot(g, d);
    let c = dot(g + q.r3.xyz, o) + q.r3.w;
    let qd = vec3f(dot(q.r0.xyz, d), dot(q.r1.xyz, d), dot(q.r2.xyz, d));
    let a = dot(qd, d);
    return span_quadratic(a, half_b, c);
}

// Whether t lies inside every quadric of obj but its i-th, each span
// computed where it is needed: a function-local array of spans, indexed at
// run time, costs lavapipe more than computing them again.
fn inside_others(obj: Object, i: u32, t: f32, o: vec3f, d: vec3f) -> bool {
    for (var j = 0u; j < obj.count; j++) {
        if j != i && !in_span(quadric_span(quadrics[obj.first + j], o, d), t) {
            return false;
        }
    }
    return true;
}

// The nearest crossing among the roots of span s (quadric q) nearer than
// best that lies inside the other span.
fn pair_candidate(s: Span, other: Span, q: u32, best: Candidate) -> Candidate {
    var c = best;
    if s.lo > 0.0 && s.lo < c.t && in_span(other, s.lo) {
        c = Candidate(s.lo, q);
    }
    if s.hi > 0.0 && s.hi < c.t && in_span(other, s.hi) {
        c = Candidate(s.hi, q);
    }
    return c;
}

// solids: begin
// The insides at t of the quadrics of obj but its i-th, as a mask.
fn inside_mask(obj: Object, i: u32, t: f32, o: vec3f, d: vec3f) -> u32 {
    var mask = 0u;
    for (var j = 0u; j < obj.count; j++) {
        if j != i && in_span(quadric_span(quadrics[obj.first + j], o, d), t) {
            mask |= 1u << j;
        }
    }
    return mask;
}

// Whether the insides `mask` are in the part: inside all it keeps, and
// inside one quadric of each cut at least (cuts are complemented).
fn part_holds(part: vec4u, mask: u32) -> bool {
    if (mask & part.y) != part.y {
        return false;
    }
    for (var c = 0u; c < part.w; c++) {
        if (mask & solids[part.z + c].x) == 0u {
            return false;
        }
    }
    return true;
}

// Whether a point on quadric i of obj, inside the others as `mask` says, is
// on its solid's surface: i's body holds it with i inside and not without.
fn solid_crosses(obj: Object, i: u32, mask: u32) -> bool {
    let bit = 1u << i;
    var within = false;
    var without = false;
    for (var k = 0u; k < obj.parts; k++) {
        let part = solids[obj.solid + k];
        if (part.x & bit) != 0u {
            within = within || part_holds(part, mask | bit);
            without = without || part_holds(part, mask & ~bit);
        }
    }
    return within && !without;
}

// object_hit for a solid: the smallest root t > 0 of one of its quadrics
// where its solid's surface is.
fn solid_hit(obj: Object, o: vec3f, d: vec3f, t_best: f32) -> Candidate {
    var best = Candidate(t_best, 0u);
    for (var i = 0u; i < obj.count; i++) {
        let si = quadric_span(quadrics[obj.first + i], o, d);
        if si.lo > 0.0 && si.lo < best.t && solid_crosses(obj, i, inside_mask(obj, i, si.lo, o, d)) {
            best = Candidate(si.lo, obj.first + i);
        }
        if si.hi > 0.0 && si.hi < best.t && solid_crosses(obj, i, inside_mask(obj, i, si.hi, o, d)) {
            best = Candidate(si.hi, obj.first + i);
        }
    }
    return best;
}

// solids: end

// The nearest boundary crossing of `obj` closer than t_best: the smallest
// root t > 0 of one of its quadrics that lies inside every other one (or
// on its solid's surface). Returns t_best when there is none. One and two
// quadrics (most objects) keep their spans in locals.
fn object_hit(obj: Object, o: vec3f, d: vec3f, t_best: f32) -> Candidate {
// solids: begin
    if obj.parts > 0u {
        return solid_hit(obj, o, d, t_best);
    }
// solids: end
    if obj.count == 1u {
        // One quadric: its nearer root in range (lo <= hi), nothing else to test.
        let s = quadric_span(quadrics[obj.first], o, d);
        if s.lo > 0.0 && s.lo < t_best {
            return Candidate(s.lo, obj.first);
        }
        if s.hi > 0.0 && s.hi < t_best {
            return Candidate(s.hi, obj.first);
        }
        return Candidate(t_best, 0u);
    }
    if obj.count == 2u {
        let s0 = quadric_span(quadrics[obj.first], o, d);
        let s1 = quadric_span(quadrics[obj.first + 1u], o, d);
        let best = pair_candidate(s0, s1, obj.first, Candidate(t_best, 0u));
        return pair_candidate(s1, s0, obj.first + 1u, best);
    }
    var best = Candidate(t_best, 0u);
    for (var i = 0u; i < obj.count; i++) {
        let si = quadric_span(quadrics[obj.first + i], o, d);
        if si.lo > 0.0 && si.lo < best.t && inside_others(obj, i, si.lo, o, d) {
            best = Candidate(si.lo, obj.first + i);
        }
        if si.hi > 0.0 && si.hi < best.t && inside_others(obj, i, si.hi, o, d) {
            best = Candidate(si.hi, obj.first + i);
        }
    }
    return best;
}

// The nearest hit over every object. Each object only looks for crossings
// nearer than the best so far.
fn intersect_scene(o: vec3f, d: vec3f) -> Hit {
    var hit = Hit(T_FAR, 0u, 0u);
    for (var k = 0u; k < header.object_count; k++) {
        let c = object_hit(objects[k], o, d, hit.t);
        if c.t < hit.t {
            hit = Hit(c.t, k + 1u, c.quadric);
        }
    }
    return hit;
}

// Whether any shadow-casting object lies on the ray before t_max.
fn occluded(o: vec3f, d: vec3f, t_max: f32) -> bool {
    for (var k = 0u; k < header.object_count; k++) {
        let obj = objects[k];
        if obj.shadows != 0u && object_hit(obj, o, d, t_max).t < t_max {
            return true;
        }
    }
    return false;
}

// The nearest shadow caster on the ray before t_max, object 0 for none.
fn shadow_search(o: vec3f, d: vec3f, t_max: f32) -> Hit {
    var hit = Hit(t_max, 0u, 0u);
    for (var k = 0u; k < header.object_count; k++) {
        let obj = objects[k];
        if obj.shadows != 0u {
            let c = object_hit(obj, o, d, hit.t);
            if c.t < hit.t {
                hit = Hit(c.t, k + 1u, c.quadric);
            }
        }
    }
    return hit;
}

fn object_inside(obj: Object, p: vec3f) -> bool {
// solids: begin
    if obj.parts > 0u {
        var mask = 0u;
        for (var j = 0u; j < obj.count; j++) {
            if quadric_value(quadrics[obj.first + j], p) <= 0.0 {
                mask |= 1u << j;
            }
        }
        for (var k = 0u; k < obj.parts; k++) {
            if part_holds(solids[obj.solid + k], mask) {
                return true;
            }
        }
        return false;
    }
// solids: end
    for (var j = 0u; j < obj.count; j++) {
        if quadric_value(quadrics[obj.first + j], p) > 0.0 {
            return false;
        }
    }
    return true;
}

// Index of refraction just outside dielectric object k at p: the last other
// dielectric (scene order) containing p, else 1.
fn outside_ior(k: u32, p: vec3f) -> f32 {
    for (var j = header.object_count; j > 0u; j--) {
        let other = j - 1u;
        if other == k {
            continue;
        }
        let obj = objects[other];
        let ior = materials[obj.material].ior;
        if ior > 0.0 && object_inside(obj, p) {
            return ior;
        }
    }
    return 1.0;
}

// Absorption per unit length of the medium just outside object k at p: the
// last other dielectric (scene order) containing p, else none.
fn outside_absorption(k: u32, p: vec3f) -> vec3f {
    for (var j = header.object_count; j > 0u; j--) {
        let other = j - 1u;
        if other == k {
            continue;
        }
        let obj = objects[other];
        let m = materials[obj.material];
        if m.ior > 0.0 && object_inside(obj, p) {
            return m.absorption;
        }
    }
    return vec3f(0.0);
}

// What the medium a ray crossed for t before hitting object k at p lets
// through (§4.3): the object it leaves, or the dielectric around the one it
// enters.
fn kept(k: u32, p: vec3f, t: f32, entering: bool, s: Surface) -> vec3f {
    if !ABSORBS {
        return vec3f(1.0);
    }
    var absorption = s.absorption;
    if entering {
        absorption = outside_absorption(k, p);
    }
    return exp(-absorption * t);
}

// Secondary rays start just off the surface, by an amount proportional to
// the magnitudes that p = o + t·d was computed from (as the compiled shader).
fn offset_origin(p: vec3f, o: vec3f, n: vec3f) -> vec3f {
    let m = max(max(abs(p.x), max(abs(p.y), abs(p.z))), max(abs(o.x), max(abs(o.y), abs(o.z))));
    return p + n * (header.offset_scale * m + 1e-30f);
}

// library: square_box

// library: Footprint

// library: footprint

// library: footprint_in

// library: checker_box

// library: stripes_box

// library: schlick

// library: largest

// What a hit sees of its material.
struct Surface {
    color: vec3f,
// flat: begin
    // The texture's mean colour (color where there is none).
    mean: vec3f,
// flat: end
    // surface terms
    // The index just outside the object at the hit point.
    ior_outside: f32,
}

// The material of object k (0-based) at p, textures averaged over the
// footprint fp (zero widths: the point value); the outside index only when
// the hit spawns rays (`bounce`), the only time it is read.
fn surface_at(k: u32, p: vec3f, n_out: vec3f, fp: Footprint, bounce: bool) -> Surface {
    let obj = objects[k];
    let m = materials[obj.material];
    var color = m.color_a;
    if m.pattern != PATTERN_SOLID {
        // In the texture's space (docs/semantics.md §5): the object's own,
        // or the world's through the identity.
        let world = (p + header.origin) - n_out * m.epsilon;
        let f = obj.frame;
        let q = vec3f(dot(f[0], vec4f(world, 1.0)), dot(f[1], vec4f(world, 1.0)), dot(f[2], vec4f(world, 1.0)));
        let linear = transpose(mat3x3f(f[0].xyz, f[1].xyz, f[2].xyz));
        let mapped = footprint_in(fp, linear);
        if m.pattern == PATTERN_CHECKER {
            color = checker_box(q, m.scale, vec3f(0.0), m.color_a, m.color_b, mapped);
        } else {
            let axis = m.axis;
            color = stripes_box(q[axis], m.scale, 0.0, m.color_a, m.color_b, mapped.step[axis], mapped.w[axis], fp.taps);
        }
    }
    var ior_outside = 1.0;
    if bounce && m.ior > 0.0 {
        ior_outside = outside_ior(k, p);
    }
    var s: Surface;
    s.color = color;
// flat: begin
    s.mean = select(color, 0.5 * (m.color_a + m.color_b), m.pattern != PATTERN_SOLID);
// flat: end
    // copy the terms
    s.ior_outside = ior_outside;
    return s;
}

// library: LightSample

// library: spot_factor

// The sample's point in each area light's cells (docs/semantics.md §4.5),
// set before its primary ray is traced.
var<private> qr_jitter: vec2f = vec2f(0.5);

fn light_sample(i: u32, p: vec3f) -> LightSample {
    let light = lights[i];
    if light.kind == LIGHT_POINT || light.kind == LIGHT_CELL {
        var at = light.position;
        if light.kind == LIGHT_CELL {
            at += qr_jitter.x * light.axis + qr_jitter.y * light.edge;
        }
        let to_light = at - p;
        let dist = length(to_light);
        return LightSample(to_light / dist, dist, light.color);
    }
    if light.kind == LIGHT_SPOT {
        // Outside its cone a spot does not shine: a negative distance.
        let to_light = light.position - p;
        let dist = length(to_light);
        let l = to_light / dist;
        let factor = spot_factor(dot(-l, light.axis), light.cos_cone, light.cos_hotspot);
        return LightSample(l, select(-1.0, dist, factor > 0.0), light.color * factor);
    }
    return LightSample(light.position, T_FAR, light.color);
}

// What of a light reaches o along d from t_max away (docs/semantics.md
// §4.4): without glass casters 1 or 0 (blocked); with them the casters'
// crossings, nearest first, each letting through 1 − F and the medium
// before each exp(−σ·length), 0 at an opaque one.
// Crossings made so far, and whether the pixel went past header.crossings
// (its value would be wrong: alpha 0, which the host refuses).
var<private> qr_crossed: u32 = 0u;
var<private> qr_cut: bool = false;
// What the last shadow ray met: 0 nothing, 1 glass alone, 2 an opaque caster.
var<private> qr_shadow: u32 = 0u;
// The spread and start of this invocation's primary ray cone (§5.1).
var<private> qr_spread: f32 = 0.0;
var<private> qr_cone_start: f32 = 0.0;

fn shadow_kept(o: vec3f, d: vec3f, t_max: f32) -> vec3f {
    qr_shadow = 0u;
    if header.crossings == 0u {
        let blocked = occluded(o, d, t_max);
        qr_shadow = select(0u, 2u, blocked);
        return select(vec3f(1.0), vec3f(0.0), blocked);
    }
    var kept = vec3f(1.0);
    var start = o;
    var left = t_max;
    loop {
        let hit = shadow_search(start, d, left);
        if hit.object == 0u {
            break;
        }
        let m = materials[objects[hit.object - 1u].material];
        if m.ior == 0.0 {
            qr_shadow = 2u;
            return vec3f(0.0);
        }
        qr_shadow = 1u;
        qr_crossed++;
        if qr_crossed > header.crossings {
            qr_cut = true;
            return vec3f(0.0);
        }
        let h = surface_hit(start, d, hit);
        let outside = outside_ior(hit.object - 1u, h.p);
        // Fresnel from the lower index into the higher at the straight ray's angle.
        kept *= 1.0 - fresnel(d, h.n, min(m.ior, outside), max(m.ior, outside)).x;
        if ABSORBS {
            var absorption = m.absorption;
            if h.entering {
                absorption = outside_absorption(hit.object - 1u, h.p);
            }
            kept *= exp(-absorption * hit.t);
        }
        start = offset_origin(h.p, start, -h.n);
        left -= hit.t;
    }
    return kept;
}

// Light i's Phong-Blinn term at p, 0 when it is behind the surface or
// blocked, dimmed by the glass its shadow ray crosses.
fn light_term(i: u32, p: vec3f, origin: vec3f, n: vec3f, d: vec3f, s: Surface) -> vec3f {
    let light = light_sample(i, p);
    let n_dot_l = dot(n, light.l);
    var term = vec3f(0.0);
    if n_dot_l > 0.0 && light.dist >= 0.0 {
        let kept = shadow_kept(origin, light.l, light.dist);
// adaptive: begin
        if qr_shadow == 2u {
            key_step(i | 0x80000000u);
        } else if qr_shadow == 1u {
            key_step(i | 0xC0000000u); // through glass
        }
// adaptive: end
        if any(kept > vec3f(0.0)) {
            var highlight = 0.0;
            if s.specular > 0.0 {
                let n_dot_h = dot(n, normalize(light.l - d));
                highlight = select(0.0, s.specular * pow(max(n_dot_h, 0.0), s.shininess), n_dot_h > 0.0);
            }
            term = kept * light.color * (s.diffuse * s.color * n_dot_l + vec3f(highlight));
// flat: begin
            if qr_first {
                // What the texture at its mean changes: the diffuse part.
                qr_flat_light += kept * light.color * (s.diffuse * (s.mean - s.color) * n_dot_l);
            }
// flat: end
        }
    }
    return term;
}

// Ambient-free direct light from every light not blocked, Phong-Blinn.
fn direct_light(p: vec3f, o: vec3f, n: vec3f, d: vec3f, s: Surface) -> vec3f {
    let origin = offset_origin(p, o, n);
// flat: begin
    qr_flat_light = vec3f(0.0);
// flat: end
    if ONE_LIGHT {
        return light_term(0u, p, origin, n, d, s);
    }
    var sum = vec3f(0.0);
    for (var i = 0u; i < header.light_count; i++) {
        sum += light_term(i, p, origin, n, d, s);
    }
    return sum;
}

// library: fresnel

// A ray of the tree with the product of the weights on its path from the
// primary ray, per channel (reflection, Fresnel, absorption); it
// contributes weight · (its local shading). width: its cone's width at o (§5).
struct Ray {
    o: vec3f,
    depth: u32,
    d: vec3f,
    width: f32,
    weight: vec3f,
}

// The radiance of a primary ray that has no children: its hit's local light.
fn trace_once(o: vec3f, d: vec3f) -> vec3f {
    let hit = intersect_scene(o, d);
    if hit.object == 0u {
        return header.background;
    }
// adaptive: begin
    key_step(hit.object);
// adaptive: end
    let h = surface_hit(o, d, hit);
    let fp = footprint(d, h.n_out, qr_cone_start + qr_spread * hit.t);
    let s = surface_at(hit.object - 1u, h.p, h.n_out, fp, false);
    var color = header.ambient * s.color;
    if header.light_count > 0u {
        color += direct_light(h.p, o, h.n, d, s);
    }
    let k = kept(hit.object - 1u, h.p, hit.t, h.entering, s);
// flat: begin
    if qr_first {
        qr_flat = k * (header.ambient * (s.mean - s.color) + qr_flat_light);
    }
// flat: end
    return color * k;
}

// The radiance of a primary ray: the ray tree walked depth-first.
fn trace(eye: vec3f, dir: vec3f) -> vec3f {
    if !BOUNCES {
        return trace_once(eye, dir);
    }
    var stack: array<Ray, STACK_SIZE>;
    var top = 0u;
    var ray = Ray(eye, 0u, dir, qr_cone_start, vec3f(1.0));
    var total = vec3f(0.0);
    loop {
        let hit = intersect_scene(ray.o, ray.d);
        var more = false;
        if hit.object == 0u {
            total += ray.weight * header.background;
        } else {
// adaptive: begin
            key_step(hit.object);
// adaptive: end
            let h = surface_hit(ray.o, ray.d, hit);
            let p = h.p;
            let n_out = h.n_out;
            let entering = h.entering;
            let n = h.n;
            let bounce = ray.depth < header.max_bounces;
            // The cone's width at the hit: its textures' footprint (§5).
            let width = ray.width + qr_spread * hit.t;
            let s = surface_at(hit.object - 1u, p, n_out, footprint(ray.d, n_out, width), bounce);
            ray.weight *= kept(hit.object - 1u, p, hit.t, entering, s);
            var color = header.ambient * s.color;
            if header.light_count > 0u {
                color += direct_light(p, ray.o, n, ray.d, s);
            }
            total += ray.weight * color;
// flat: begin
            if qr_first {
                // The flat picture: the primary hit's texture at its mean.
                qr_flat = ray.weight * (header.ambient * (s.mean - s.color) + qr_flat_light);
                qr_first = false;
            }
// flat: end
            if bounce {
                // Weights of the reflected (per channel) and refracted children.
                var reflected = vec3f(s.mirror);
                if any(s.metal > vec3f(0.0)) {
                    reflected += schlick(s.metal, -dot(ray.d, n));
                }
                var transmitted = 0.0;
                var refracted = vec3f(0.0);
                if s.ior > 0.0 {
                    let n1 = select(s.ior, s.ior_outside, entering);
                    let n2 = select(s.ior_outside, s.ior, entering);
                    let f = fresnel(ray.d, n, n1, n2);
                    reflected += vec3f(f.x);
                    transmitted = 1.0 - f.x;
                    refracted = f.yzw;
                }
                let depth = ray.depth + 1u;
                // Children too faint to matter are not traced (semantics §7).
                let path_r = ray.weight * reflected;
                let path_t = ray.weight * transmitted;
                let go_r = largest(path_r) > 0.0 && largest(path_r) >= header.min_weight;
                let go_t = largest(path_t) > 0.0 && largest(path_t) >= header.min_weight;
                let reflect_ray = Ray(offset_origin(p, ray.o, n), depth, reflect(ray.d, n), width, path_r);
                let refract_ray = Ray(offset_origin(p, ray.o, -n), depth, refracted, width, path_t);
                if go_r && go_t {
                    // The reflected subtree first, as the compiled shader
                    // traces it (the order of the adaptive key, §3.1); the
                    // refracted child waits.
                    ray = reflect_ray;
                    if top < STACK_SIZE {
                        stack[top] = refract_ray;
                        top++;
                    }
                    more = true;
                } else if go_r {
                    ray = reflect_ray;
                    more = true;
                } else if go_t {
                    ray = refract_ray;
                    more = true;
                }
            }
        }
        if !more {
            if top == 0u {
                break;
            }
            top--;
            ray = stack[top];
        }
    }
    return total;
}

// library: pcg

// library: sample_seed

// library: sample_offset

// library: lens_seed

// library: lens_offset

// library: concentric_disk

// library: light_seed

// library: light_jitter

// The primary ray through sample offset s of pixel px (docs/semantics.md),
// each component α·(X − X₀) + β·(Y − Y₀) + value about a pixel where it
// vanishes, so that the differences are exact and a small component (a
// floor's at its horizon) keeps its digits.
fn primary_direction(px: vec2u, s: vec2f) -> vec3f {
    var d: vec3f;
    for (var k = 0; k < 3; k++) {
        let slope = header.slope[k];
        let zero = header.zero[k];
        let dx = (f32(px.x) - zero.x) + (s.x - zero.y);
        let dy = (f32(px.y) - zero.z) + (s.y - zero.w);
        d[k] = slope.x * dx + slope.y * dy + slope.z;
    }
    return normalize(d);
}

// A primary ray: where it starts and its unit direction.
struct Primary {
    o: vec3f,
    d: vec3f,
}

// The primary ray through sample offset s of pixel px, through point l of
// the lens's unit square (docs/semantics.md §3, §3.2).
fn primary(px: vec2u, s: vec2f, l: vec2f) -> Primary {
    if header.orthographic == 0u && header.lens_radius == 0.0 {
        return Primary(header.eye, primary_direction(px, s));
    }
    let x = ((f32(px.x) + s.x) * header.x_scale - 1.0) * header.half_width;
    let y = (1.0 - (f32(px.y) + s.y) * (2.0 / f32(header.height))) * header.half_height;
    let view = x * header.right + y * header.up;
    if header.orthographic != 0u {
        return Primary(header.eye + view, header.forward);
    }
    let disk = concentric_disk(l) * header.lens_radius;
    let start = disk.x * header.right + disk.y * header.up;
    return Primary(header.eye + start, normalize((header.forward + view) * header.focal_distance - start));
}

@compute @workgroup_size(8, 8, 1)
fn qr_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= qr_tile.size.x || gid.y >= qr_tile.size.y {
        return;
    }
    let px = qr_tile.origin + gid.xy;
    qr_spread = header.spread;
    qr_cone_start = header.cone_start;
// adaptive: begin
    // Adaptive (docs/semantics.md §3.1), one sample an invocation: the first
    // pass traces each pixel's centre; a later one, over a grid REFINE_ROW
    // wide, traces sample qr_refine[1] + j mod qr_refine[2] of listed pixel
    // j / qr_refine[2] (the host averages them). Each keeps 1 + its key in
    // alpha.
    let listed = qr_refine[0];
    var pixel = px;
    var s = vec2f(0.5);
    qr_spread = header.spread_one;
    qr_cone_start = header.cone_start_one;
    if listed > 0u {
        let count = qr_refine[2];
        let j = px.y * REFINE_ROW + px.x;
        if j >= listed * count {
            return;
        }
        let index = qr_refine[3u + j / count];
        let i = qr_refine[1] + j % count;
        pixel = vec2u(index % header.width, index / header.width);
        let seed = sample_seed(pixel);
        s = sample_offset(seed, i);
        qr_jitter = light_jitter(light_seed(lens_seed(seed)), i);
        qr_spread = header.spread;
        qr_cone_start = header.cone_start;
    }
    let first = primary(pixel, s, vec2f(0.5));
// flat: begin
    qr_first = listed == 0u;
// flat: end
    let color = trace(first.o, first.d);
    let key = f32(qr_key & KEY_MASK) + 1.0;
    let at = gid.y * qr_tile.size.x + gid.x;
// flat: begin
    if listed == 0u {
        // The colour, then the flat picture the colour test reads (QR_FLAT).
        qr_output[2u * at] = vec4f(color, select(key, 0.0, qr_cut));
        qr_output[2u * at + 1u] = vec4f(color + qr_flat, select(key, 0.0, qr_cut));
        return;
    }
// flat: end
    qr_output[at] = vec4f(color, select(key, 0.0, qr_cut));
    return;
// adaptive: end
    // The pixel's samples, the R2 sequence shifted per pixel (docs/semantics.md
    // §3), or its centre alone in the module for one sample per pixel.
    var sum = vec3f(0.0);
    if SAMPLES {
        let seed = sample_seed(px);
        let lens = lens_seed(seed);
        let cells = light_seed(lens);
        for (var i = 0u; i < header.samples; i++) {
            qr_jitter = light_jitter(cells, i);
            let ray = primary(px, sample_offset(seed, i), lens_offset(lens, i));
            sum += trace(ray.o, ray.d);
        }
    } else {
        let ray = primary(px, vec2f(0.5), vec2f(0.5));
        sum = trace(ray.o, ray.d);
    }
    qr_output[gid.y * qr_tile.size.x + gid.x] = vec4f(sum * header.inv_samples, select(1.0, 0.0, qr_cut));
}
