// The WGSL the compiled shaders and the generic one share, template-free:
// each definition, with the comment lines just above it, is inserted where
// a template writes {{ library.NAME }} or generic.wgsl a `// library: NAME`
// line (src/codegen/library.rs). A definition ends at the first line that
// is a lone closing brace.

// The part of a ray inside one quadric: [lo, hi], or everything but
// (lo, hi) when `outside` is set. lo = hi = -1 encodes all or nothing.
struct Span {
    lo: f32,
    hi: f32,
    outside: bool,
}

// The nearest boundary crossing of one object, and the quadric crossed.
struct Candidate {
    t: f32,
    quadric: u32,
}

// Root tests combine with `&`, not `&&`: each part is cheap and pure, and
// a short-circuit is a branch. In a loop, SwiftShader's compile grew with
// those branches past 300 s for mirrors.ron's looped kernel (0.7 s with
// `&`); lavapipe's frames are the same either way.
fn in_span(s: Span, t: f32) -> bool {
    return ((t >= s.lo) & (t <= s.hi)) != s.outside;
}

// Inside of 2·half_b·t + c <= 0, a half-line (or all / nothing).
fn span_linear(half_b: f32, c: f32) -> Span {
    if half_b == 0.0 {
        return Span(-1.0, -1.0, c <= 0.0);
    }
    let root = -c / (2.0 * half_b);
    return Span(root, T_FAR, half_b > 0.0);
}

// Inside of a·t² + 2·half_b·t + c <= 0: between the roots when a > 0, the
// two pieces outside them when a < 0. Roots in the form without
// cancellation: q = -(half_b + sign(half_b)·sqrt(disc)), t = q/a and c/q.
fn span_quadratic(a: f32, half_b: f32, c: f32) -> Span {
    if a == 0.0 {
        return span_linear(half_b, c);
    }
    let disc = half_b * half_b - a * c;
    if disc < 0.0 {
        return Span(-1.0, -1.0, a < 0.0);
    }
    return span_roots(a, half_b, c, disc);
}

fn span_roots(a: f32, half_b: f32, c: f32, disc: f32) -> Span {
    let q = -(half_b + select(-1.0, 1.0, half_b >= 0.0) * sqrt(disc));
    let t0 = q / a;
    let t1 = select(c / q, 0.0, q == 0.0);
    return Span(min(t0, t1), max(t0, t1), a < 0.0);
}

// Colour a where the cells floor(p/size + phase) sum to an even number.
// The compiler folds the tracing frame's origin into phase (its fraction of
// a cell) and into the order of a and b (the parity of its whole cells), so
// p stays small and precise far from the world origin.
fn checker(p: vec3f, size: f32, phase: vec3f, a: vec3f, b: vec3f) -> vec3f {
    let cell = floor(p / size + phase);
    let s = cell.x + cell.y + cell.z;
    return select(b, a, s - 2.0 * floor(0.5 * s) == 0.0);
}

// Colour a where floor(x/width + phase) is even, x the chosen coordinate;
// phase and the order of a and b as for checker.
fn stripes(x: f32, width: f32, phase: f32, a: vec3f, b: vec3f) -> vec3f {
    let s = floor(x / width + phase);
    return select(b, a, s - 2.0 * floor(0.5 * s) == 0.0);
}

// The square wave (-1)^floor(x) box-filtered over [x - w/2, x + w/2], w
// in cells: its integral, a triangle wave, differenced across the box and
// divided by w. x is first folded into its period [0, 2), exactly, so the
// difference keeps its digits; below w = 1e-3 the cancellation would cost
// more than the filter changes, and the point value is taken.
fn square_box(x: f32, w: f32) -> f32 {
    let f = x - 2.0 * floor(0.5 * x);
    let lo = f - 0.5 * w;
    let hi = f + 0.5 * w;
    let integral_lo = 1.0 - abs(1.0 - (lo - 2.0 * floor(0.5 * lo)));
    let integral_hi = 1.0 - abs(1.0 - (hi - 2.0 * floor(0.5 * hi)));
    return select(select(-1.0, 1.0, f < 1.0), (integral_hi - integral_lo) / w, w >= 1e-3);
}

// Where a ray cone meets a surface, the footprint a texture is averaged
// over (docs/semantics.md §5): `taps` boxes of widths w along the world
// axes, centred `step` apart along the ray's direction in the surface,
// that together cover the ellipse the cone cuts, `width` across the ray
// and width/|n·d| along it. One box over the whole ellipse would average a
// checker seen diagonally to grey where its cells keep their colour.
struct Footprint {
    w: vec3f,
    step: vec3f,
    taps: u32,
}

// The footprint of a cone `width` across, for a ray along unit d meeting a
// surface of unit normal n: ceil(1/|n·d|) taps, at most 8, so that each
// box is about as long as it is wide (one for a cone of width 0); |n·d| is
// held at 1e-4 or more.
fn footprint(d: vec3f, n: vec3f, width: f32) -> Footprint {
    let across = cross(n, d);
    let sine = length(across);
    if sine < 1e-6 {
        // Head-on: a disc, whatever the axes in the surface.
        return Footprint(width * sqrt(max(vec3f(0.0), 1.0 - n * n)), vec3f(0.0), 1u);
    }
    let u = across / sine;
    let v = cross(n, u);
    let c = max(abs(dot(n, d)), 1e-4);
    let taps = select(u32(min(ceil(1.0 / c), 8.0)), 1u, width == 0.0);
    let part = width / c / f32(taps);
    return Footprint(sqrt(width * width * u * u + part * part * v * v), v * part, taps);
}

// A footprint seen in the space the linear map m takes world space to (a
// texture in object space, docs/semantics.md §5): its boxes' centres and
// steps mapped, each box's widths those of the box bounding its mapped box.
fn footprint_in(f: Footprint, m: mat3x3f) -> Footprint {
    let bounds = mat3x3f(abs(m[0]), abs(m[1]), abs(m[2]));
    return Footprint(bounds * f.w, m * f.step, f.taps);
}

// checker averaged over footprint f: per box, the product of the filtered
// square waves is the filtered parity; the boxes' mean mixes a and b.
fn checker_box(p: vec3f, size: f32, phase: vec3f, a: vec3f, b: vec3f, f: Footprint) -> vec3f {
    let k = f.w / size;
    var parity = 0.0;
    for (var i = 0u; i < f.taps; i++) {
        let q = (p + f.step * (f32(i) - 0.5 * f32(f.taps - 1u))) / size + phase;
        parity += square_box(q.x, k.x) * square_box(q.y, k.y) * square_box(q.z, k.z);
    }
    return mix(b, a, 0.5 + 0.5 * parity / f32(f.taps));
}

// stripes averaged over footprint f, x and step the chosen coordinate's
// and w its width.
fn stripes_box(x: f32, width: f32, phase: f32, a: vec3f, b: vec3f, step: f32, w: f32, taps: u32) -> vec3f {
    var parity = 0.0;
    for (var i = 0u; i < taps; i++) {
        let q = (x + step * (f32(i) - 0.5 * f32(taps - 1u))) / width + phase;
        parity += square_box(q, w / width);
    }
    return mix(b, a, 0.5 + 0.5 * parity / f32(taps));
}

// Light i as seen from p: unit direction l toward it, distance, colour.
struct LightSample {
    l: vec3f,
    dist: f32,
    color: vec3f,
}

// Exact unpolarised Fresnel reflectance for a ray d meeting a surface with
// normal n (facing the ray) from index n1 into n2; 1 under total internal
// reflection. Returns (F, refracted direction).
fn fresnel(d: vec3f, n: vec3f, n1: f32, n2: f32) -> vec4f {
    let cos_i = min(-dot(d, n), 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * max(0.0, 1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return vec4f(1.0, 0.0, 0.0, 0.0);
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    let refracted = refract(d, n, eta);
    return vec4f(0.5 * (rs * rs + rp * rp), refracted);
}

// Where a ray o + t·d meets its nearest hit: the point, the outward
// normal, whether the ray enters the object, and the normal facing the
// ray. The shader defines hit_point (refined or not) and surface_normal.
struct SurfaceHit {
    p: vec3f,
    n_out: vec3f,
    entering: bool,
    n: vec3f,
}

fn surface_hit(o: vec3f, d: vec3f, hit: Hit) -> SurfaceHit {
    let p = hit_point(o, d, hit);
    let n_out = normalize(surface_normal(hit.quadric, p));
    let entering = dot(n_out, d) < 0.0;
    return SurfaceHit(p, n_out, entering, select(-n_out, n_out, entering));
}

// The 32-bit PCG hash (PCG-RXS-M-XS) that shifts a pixel's samples.
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// The shift of pixel px's samples, in 32-bit fixed point (docs/semantics.md §3).
fn sample_seed(px: vec2u) -> vec2u {
    let h = pcg(px.x ^ pcg(px.y));
    return vec2u(h, pcg(h));
}

// Sample i's offset in the pixel: the R2 sequence (steps 2³²/φ and 2³²/φ²,
// φ the plastic number) from the pixel's seed, in wrapping integers so that
// every renderer takes the same offsets; the top 24 bits are exact in f32.
fn sample_offset(seed: vec2u, i: u32) -> vec2f {
    let u = (seed + i * vec2u(3242174889u, 2447445414u)) >> vec2u(8u);
    return vec2f(u) * (1.0 / 16777216.0);
}

// The shift of pixel px's lens points: the next two hashes of the chain its
// sample seed started (docs/semantics.md §3.2).
fn lens_seed(seed: vec2u) -> vec2u {
    let h = pcg(seed.y);
    return vec2u(h, pcg(h));
}

// Sample i's point on the lens's unit square: a second additive sequence
// (steps 2³²/ψ³ and 2³²/ψ⁴, ψ the root of x⁵ = x + 1) from the lens seed.
fn lens_offset(seed: vec2u, i: u32) -> vec2f {
    let u = (seed + i * vec2u(2700274806u, 2313257605u)) >> vec2u(8u);
    return vec2f(u) * (1.0 / 16777216.0);
}

// The pixel's seed for its light jitters: the two hashes after the lens
// seed in the pixel's seed chain (docs/semantics.md §4.5).
fn light_seed(lens: vec2u) -> vec2u {
    let h = pcg(lens.y);
    return vec2u(h, pcg(h));
}

// Sample i's point in each area light's cells: a third additive sequence
// (steps 2³²/ψ and 2³²/ψ²) from the light seed.
fn light_jitter(seed: vec2u, i: u32) -> vec2f {
    let u = (seed + i * vec2u(3679390609u, 3152041523u)) >> vec2u(8u);
    return vec2f(u) * (1.0 / 16777216.0);
}

// Shirley and Chiu's concentric map of the unit square onto the unit disk:
// rings to rings, so that evenly spread points stay evenly spread.
fn concentric_disk(u: vec2f) -> vec2f {
    let a = 2.0 * u - 1.0;
    if a.x == 0.0 && a.y == 0.0 {
        return vec2f(0.0);
    }
    let quarter = 0.7853981633974483;
    if abs(a.x) > abs(a.y) {
        let phi = quarter * (a.y / a.x);
        return a.x * vec2f(cos(phi), sin(phi));
    }
    let phi = 2.0 * quarter - quarter * (a.x / a.y);
    return a.y * vec2f(cos(phi), sin(phi));
}

// A conductor's reflectance at incidence cos_i: Schlick's approximation
// F0 + (1 − F0)(1 − cos θ)⁵, per channel (docs/semantics.md §4.2).
fn schlick(f0: vec3f, cos_i: f32) -> vec3f {
    let m = 1.0 - clamp(cos_i, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (vec3f(1.0) - f0) * (m2 * m2 * m);
}

// The largest channel of a path weight: what the weight cut-off compares
// (docs/semantics.md §7).
fn largest(v: vec3f) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// The share of a spot light that reaches a point cos_a off its axis
// (docs/semantics.md §4.1): 1 within the hotspot, 0 outside the cone, a
// smoothstep in the cosine between.
fn spot_factor(cos_a: f32, cos_cone: f32, cos_hotspot: f32) -> f32 {
    if cos_a >= cos_hotspot {
        return 1.0;
    }
    if cos_a <= cos_cone {
        return 0.0;
    }
    let t = (cos_a - cos_cone) / (cos_hotspot - cos_cone);
    return t * t * (3.0 - 2.0 * t);
}
