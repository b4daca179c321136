//! Property tests of the emitted root solving, run through the generated
//! WGSL on the GPU (lavapipe on a machine without one): random quadrics of
//! every kind the scene format has, near-degenerate ones among them, and
//! batches of random, aimed, near-tangent and primary rays. A probe entry
//! point appended to the compiled shader calls each quadric's `q{id}_span`
//! and the prelude's `in_span`; the f64 coefficients of the IR, in the frame
//! the shader traces in, are the truth.
//!
//! Checked with the robust numerics (camera frame, specialised; and
//! `--no-specialize`; and the world frame):
//! - every root t the shader reports has a small backward error
//!   |f(o+t·d)| / terms(t), terms(t) = A·t² + 2B·|t| + C, with A, B and C the
//!   sums of the absolute terms of a, half_b and c (f's coefficients
//!   expanded along the ray), which bound their f32 rounding;
//! - the number of crossings agrees with the f64 roots where the f64
//!   discriminant is clearly away from zero;
//! - points along the rays whose |f| is clearly away from 0 are inside the
//!   span iff f < 0.
//!
//! The naive roots run on the same cases and are printed, not asserted, as
//! is the backward error against |a|t² + 2|half_b||t| + |c|:
//! `cargo test --test roots -- --nocapture` (`PROPTEST_CASES=N` for more cases).
//! The seed is fixed, so CI runs the same cases every time;
//! `PROPTEST_RNG_SEED=N` explores others. A failing case is saved to
//! tests/roots.proptest-regressions (commit it) and runs first next time.

mod common;

use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use quadray::CompileOptions;
use quadray::codegen::{Frame, Numerics, Roots};
use quadray::gpu::{Dispatch, Gpu};
use quadray::ir::Coeffs;
use quadray::passes::PassOptions;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Largest backward error accepted from the robust numerics, per routine
/// (the names [`routine`] gives): three times the largest measured on
/// lavapipe over 360 cases (60 + 300, `PROPTEST_CASES=300`, every asserted
/// variant together), rounded up. Measured: plane 1.03e-7, sphere 1.31e-7,
/// slab 1.60e-7, axis-aligned from the frame origin 1.14e-7 and in its
/// principal frame 2.83e-7, general from the frame origin 1.66e-7 and in its
/// principal frame 2.59e-6. The principal-frame routine (far better on small
/// quadrics far from the eye: small_far.ron, docs/accuracy.md) keeps a
/// bound of its own from an earlier session's one measured case of 4.4e-5:
/// a nearly flat general quadric whose centre lies ~100 from rays that start
/// near its surface, where f formed about the centre cancels. Later runs
/// of the release tier found the sphere and slab routines past their first
/// bounds, both at the root behind the ray's start: sphere 9.65e-7 (a ray
/// starting 1.8 outside a sphere of radius 90: c = |oc|² − r², 8409 − 8075
/// in f32, cancels) and slab 2.18e-6; and the axis-aligned routine in its
/// principal frame 9.07e-7 in the world frame (an ellipsoid of radii 8.3,
/// 238 and 174, the exit root of a ray that starts inside it). CI's random
/// seed later found the axis-aligned principal-frame routine at 5.91e-6 in
/// the camera frame: a hyperboloid of one sheet (radii 15.7, 20.4, 4.6) and a
/// ray that starts on it and runs along one of its straight lines, missing
/// it by an f64 discriminant of −1.8e-13. Along such a ray a, half_b and c
/// are all ~1e-4 of their terms, and Lagrange's form of the discriminant
/// sums products of mixed sign (an indefinite quadric's qᵢqⱼ), so it cancels
/// to an error of ~80 ε of a·C where hb² − a·c would be within ~1 ε; the
/// reported span lies within 6e-6 of the surface along its whole length.
/// The cases are kept in tests/roots.proptest-regressions and the bounds
/// are three times them.
const MAX_BACKWARD: &[(&str, f64)] = &[
    ("plane", 3.1e-7),
    ("sphere", 2.9e-6),
    ("slab", 6.6e-6),
    ("axis-aligned, frame origin", 3.5e-7),
    ("axis-aligned, principal", 1.8e-5),
    ("general, frame origin", 5.0e-7),
    ("general, principal", 1.0e-4),
];
/// A discriminant is "clearly away from zero" where it exceeds its
/// first-order rounding error (f32 a, half_b and c each within ε of A, B
/// and C) by 1 / DISC_MARGIN; at 0.5 no count was wrong either.
const DISC_MARGIN: f64 = 0.1;
/// A point is "clearly away from the boundary" where |f| exceeds this share
/// of its terms(t): about 80 ε. The frame-origin routine had no point wrong
/// at 1e-7; the principal-frame routine got one wrong at 1.02e-6 in 1000
/// cases (the nearly planar quadric, ray origin 460 from its vertex).
const POINT_MARGIN: f64 = 1e-5;
/// Rays per quadric in each case.
const RAYS: usize = 48;
/// Shapes per case: `shapes()` gives one of each kind.
const KINDS: usize = 14;
/// The probe's bindings (group 0), clear of the shader's own 0 and 1.
const PROBE_IN: u32 = 8;
const PROBE_OUT: u32 = 9;
/// Sentinel of the span encoding (templates/prelude.wgsl): no crossing.
const NONE: f32 = -1.0;
/// templates/prelude.wgsl's T_FAR, the open end of a half-line span.
const T_FAR: f32 = 1e30;

/// A scene shape as RON, with a point and a size to aim rays by.
#[derive(Debug, Clone)]
struct Shape {
    kind: &'static str,
    ron: String,
    center: DVec3,
    size: f64,
}

fn v3(v: DVec3) -> String {
    format!("({:?}, {:?}, {:?})", v.x, v.y, v.z)
}

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![-10.0..10.0f64, -1e3..1e3f64]
}

fn point() -> impl Strategy<Value = DVec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Log-uniform in [10^lo, 10^hi].
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e| 10f64.powf(e))
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).try_normalize().unwrap_or(DVec3::Y))
}

/// Degrees about x, y and z; none half of the time, so axis-aligned forms occur.
fn rotation() -> impl Strategy<Value = DVec3> {
    prop_oneof![Just(DVec3::ZERO), (0.0..360.0f64, 0.0..360.0f64, 0.0..360.0f64).prop_map(DVec3::from)]
}

fn axis() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just("X"), Just("Y"), Just("Z")]
}

/// A shape written `Kind(fields, transform: (rotate: r, translate: c))`:
/// built at the origin, rotated, then moved to `c`.
fn placed(kind: &'static str, fields: String, rotate: DVec3, center: DVec3, size: f64) -> Shape {
    let name = kind.split(' ').next().unwrap_or(kind);
    let ron = format!("{name}({fields}transform: (rotate: {}, translate: {}))", v3(rotate), v3(center));
    Shape { kind, ron, center, size }
}

fn radii(size: f64) -> impl Strategy<Value = DVec3> {
    let exponent = || -1.0..1.0f64;
    (exponent(), exponent(), exponent()).prop_map(move |(a, b, c)| size * DVec3::new(a, b, c).map(|e| 10f64.powf(e)))
}

/// One shape of every kind, the near-degenerate ones of issue 7 among them.
fn shapes() -> impl Strategy<Value = Vec<Shape>> {
    let size = || log_uniform(-2.0, 2.0);
    let o = "center: (0.0, 0.0, 0.0), ";
    let kinds: Vec<BoxedStrategy<Shape>> = vec![
        (point(), size())
            .prop_map(|(c, r)| {
                let ron = format!("Sphere(center: {}, radius: {r:?})", v3(c));
                Shape { kind: "Sphere", ron, center: c, size: r }
            })
            .boxed(),
        (point(), size(), rotation())
            .prop_flat_map(move |(c, s, rot)| {
                radii(s).prop_map(move |r| placed("Ellipsoid", format!("{o}radii: {}, ", v3(r)), rot, c, s))
            })
            .boxed(),
        (point(), size(), rotation(), axis())
            .prop_map(move |(c, s, rot, ax)| placed("Cylinder", format!("axis: {ax}, {o}radius: {s:?}, "), rot, c, s))
            .boxed(),
        (point(), size(), rotation(), axis(), 1.0..89.0f64)
            .prop_map(|(c, s, rot, ax, angle)| {
                placed("Cone", format!("axis: {ax}, apex: (0.0, 0.0, 0.0), half_angle: {angle:?}, "), rot, c, s)
            })
            .boxed(),
        (point(), size(), rotation(), axis())
            .prop_map(|(c, s, rot, ax)| {
                placed("Paraboloid", format!("axis: {ax}, vertex: (0.0, 0.0, 0.0), focal: {:?}, ", 0.25 * s), rot, c, s)
            })
            .boxed(),
        (point(), size(), rotation(), axis())
            .prop_flat_map(move |(c, s, rot, ax)| {
                radii(s).prop_map(move |r| {
                    placed("Hyperboloid one sheet", format!("axis: {ax}, {o}radii: {}, sheets: 1, ", v3(r)), rot, c, s)
                })
            })
            .boxed(),
        (point(), size(), rotation(), axis())
            .prop_flat_map(move |(c, s, rot, ax)| {
                radii(s).prop_map(move |r| {
                    placed("Hyperboloid two sheets", format!("axis: {ax}, {o}radii: {}, sheets: 2, ", v3(r)), rot, c, s)
                })
            })
            .boxed(),
        (point(), size(), unit_vector())
            .prop_map(|(c, s, n)| placed("Plane", format!("normal: {}, offset: 0.0, ", v3(n)), DVec3::ZERO, c, s))
            .boxed(),
        (point(), size(), unit_vector(), log_uniform(-4.0, 1.0))
            .prop_map(|(c, s, n, h)| {
                placed("Slab", format!("normal: {}, min: {:?}, max: {:?}, ", v3(n), -h * s, h * s), DVec3::ZERO, c, s)
            })
            .boxed(),
        (point(), size(), prop::array::uniform10(-1.0..1.0f64))
            .prop_map(|(c, s, k)| {
                // Scaled so that f keeps its shape at size s: f(p / s).
                let q: Vec<f64> = k[..6].iter().map(|v| v / (s * s)).collect();
                let l: Vec<f64> = k[6..9].iter().map(|v| v / s).collect();
                let fields = format!(
                    "xx: {:?}, yy: {:?}, zz: {:?}, xy: {:?}, xz: {:?}, yz: {:?}, x: {:?}, y: {:?}, z: {:?}, c: {:?}, ",
                    q[0], q[1], q[2], q[3], q[4], q[5], l[0], l[1], l[2], k[9]
                );
                placed("Quadric", fields, DVec3::ZERO, c, s)
            })
            .boxed(),
        // Nearly a plane: the a ≈ 0 case of the root solver.
        (point(), size(), rotation())
            .prop_map(|(c, s, rot)| placed("Quadric xx 1e-7", format!("xx: {:?}, y: 1.0, ", 1e-7 / s), rot, c, s))
            .boxed(),
        // A double plane: f = x² >= 0, a double root wherever it is crossed.
        (point(), size(), rotation())
            .prop_map(|(c, s, rot)| placed("Quadric double plane", "xx: 1.0, ".into(), rot, c, s))
            .boxed(),
        (point(), size(), rotation(), axis(), prop_oneof![Just(0.1), Just(89.9)])
            .prop_map(|(c, s, rot, ax, angle)| {
                placed("Cone extreme", format!("axis: {ax}, apex: (0.0, 0.0, 0.0), half_angle: {angle:?}, "), rot, c, s)
            })
            .boxed(),
        // Throat 1e-3 of the size the rays see: nearly a cone.
        (point(), size(), rotation(), axis())
            .prop_map(move |(c, s, rot, ax)| {
                let r = v3(DVec3::splat(1e-3 * s));
                placed("Hyperboloid near cone", format!("axis: {ax}, {o}radii: {r}, sheets: 1, "), rot, c, s)
            })
            .boxed(),
    ];
    assert_eq!(kinds.len(), KINDS);
    kinds
}

/// The random numbers a ray is made from, given its quadric.
#[derive(Debug, Clone)]
struct RaySeed {
    /// 0 random, 1 aimed at the shape, 2 near-tangent, 3 a primary ray:
    /// from the eye, aimed at the shape.
    aim: u8,
    /// Distance of the origin: 10^-1 .. 10^3.
    distance: f64,
    u: DVec3,
    v: DVec3,
    /// Offset of a near-tangent direction off the tangent plane.
    tilt: f64,
    /// Where the inside test's points lie (see `probe_points`).
    fracs: [f64; 4],
}

fn ray_seed() -> impl Strategy<Value = RaySeed> {
    let fracs = prop::array::uniform4(0.0..1.0f64);
    (0..4u8, log_uniform(-1.0, 3.0), unit_vector(), unit_vector(), log_uniform(-7.0, -1.0), fracs)
        .prop_map(|(aim, distance, u, v, tilt, fracs)| RaySeed { aim, distance, u, v, tilt, fracs })
}

/// A world-space ray for one seed: random, aimed at the shape, or nearly
/// tangent to its surface (through a surface point found in f64).
fn world_ray(q: &Coeffs, shape: &Shape, seed: &RaySeed, eye: DVec3) -> (DVec3, DVec3) {
    let random = (shape.center + seed.distance * seed.u, seed.v);
    let aim_from = |o: DVec3| {
        let target = shape.center + 0.5 * shape.size * seed.v;
        (o, (target - o).try_normalize().unwrap_or(seed.v))
    };
    let aimed = || aim_from(shape.center + seed.distance * seed.u);
    match seed.aim {
        0 => random,
        1 => aimed(),
        3 => aim_from(eye),
        _ => {
            // A surface point on the line through the shape's centre along v.
            let roots = common::roots64(along(q, shape.center, seed.v));
            let Some(&t) = roots.iter().min_by(|a, b| a.abs().total_cmp(&b.abs())) else { return aimed() };
            let p = shape.center + t * seed.v;
            let Some(n) = q.half_gradient(p).try_normalize() else { return aimed() };
            let Some(tangent) = seed.u.cross(n).try_normalize() else { return aimed() };
            let d = (tangent + seed.tilt * n).normalize();
            (p - seed.distance * d, d)
        }
    }
}

/// One ray of the probe's input (WGSL `ProbeRay`, 48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ProbeRay {
    o: [f32; 3],
    quadric: u32,
    d: [f32; 3],
    pad: u32,
    t: [f32; 4],
}

/// What the probe writes per ray (WGSL `ProbeOut`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct ProbeOut {
    lo: f32,
    hi: f32,
    outside: u32,
    /// Bit k: in_span(span, t[k]).
    inside: u32,
}

/// The probe entry point, appended to a compiled shader: each invocation
/// calls one quadric's span routine on one ray and `in_span` at four points.
fn probe_source(quadrics: usize) -> String {
    let mut cases = String::new();
    for k in 0..quadrics {
        writeln!(cases, "        case {k}u: {{ s = q{k}_span(r.o, r.d); }}").unwrap();
    }
    format!(
        r"
struct ProbeRay {{
    o: vec3f,
    quadric: u32,
    d: vec3f,
    pad: u32,
    t: array<f32, 4>,
}}

struct ProbeOut {{
    lo: f32,
    hi: f32,
    outside: u32,
    inside: u32,
}}

@group(0) @binding({PROBE_IN}) var<storage, read> probe_in: array<ProbeRay>;
@group(0) @binding({PROBE_OUT}) var<storage, read_write> probe_out: array<ProbeOut>;

@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) id: vec3u) {{
    let i = id.x;
    if i >= arrayLength(&probe_in) {{
        return;
    }}
    let r = probe_in[i];
    var s = Span({NONE:?}, {NONE:?}, false);
    switch r.quadric {{
{cases}        default: {{}}
    }}
    var inside = 0u;
    for (var k = 0u; k < 4u; k++) {{
        if in_span(s, probe_in[i].t[k]) {{
            inside |= 1u << k;
        }}
    }}
    probe_out[i] = ProbeOut(s.lo, s.hi, u32(s.outside), inside);
}}
"
    )
}

/// The scene: one object per shape, so quadric k is object k's only one.
fn scene_ron(shapes: &[Shape], eye: DVec3) -> String {
    let object = |(k, s): (usize, &Shape)| format!("(name: \"o{k}\", material: \"m\", shape: [{}])", s.ron);
    let objects: Vec<String> = shapes.iter().enumerate().map(object).collect();
    format!(
        "Scene(camera: (eye: {}, look_at: {}), image: (samples: 1, width: 8, height: 8), max_bounces: 0, \
         materials: {{ \"m\": () }}, objects: [{}])",
        v3(eye),
        v3(eye - DVec3::Z),
        objects.join(", ")
    )
}

/// A ray in the tracing frame (f32, as the shader gets it) with its quadric
/// and, in f64 at exactly those f32 values, what the checks need.
struct Case {
    ray: ProbeRay,
    /// f(o + t·d) = a·t² + 2·half_b·t + c, from the f64 coefficients.
    abc: (f64, f64, f64),
    /// The sums of the absolute terms of a, half_b and c.
    terms: (f64, f64, f64),
    /// Whether it starts at the eye.
    primary: bool,
}

impl Case {
    fn f(&self, t: f64) -> f64 {
        let (a, b, c) = self.abc;
        (a * t + 2.0 * b) * t + c
    }
    fn terms_at(&self, t: f64) -> f64 {
        let (a, b, c) = self.terms;
        a * t * t + 2.0 * b * t.abs() + c
    }
    /// The brief's form of the denominator: |a|·t² + 2|half_b|·|t| + |c|.
    fn abc_abs_at(&self, t: f64) -> f64 {
        let (a, b, c) = self.abc;
        a.abs() * t * t + 2.0 * b.abs() * t.abs() + c.abs()
    }
}

fn abs_coeffs(q: &Coeffs) -> Coeffs {
    let k = q.to_array().map(f64::abs);
    Coeffs { xx: k[0], yy: k[1], zz: k[2], xy: k[3], xz: k[4], yz: k[5], x: k[6], y: k[7], z: k[8], c: k[9] }
}

/// f(o + t·d) = a·t² + 2·half_b·t + c, as (a, half_b, c), in f64. `a` is
/// formed from the quadratic coefficients alone: `Coeffs::along_ray` takes
/// it as (Qd + l)·d − l·d, which cancels when |l| ≫ |Qd| (the nearly
/// planar quadrics here) and is then no truth for f32 to be measured by.
fn along(q: &Coeffs, o: DVec3, d: DVec3) -> (f64, f64, f64) {
    let a = q.xx * d.x * d.x + q.yy * d.y * d.y + q.zz * d.z * d.z;
    let a = a + q.xy * d.x * d.y + q.xz * d.x * d.z + q.yz * d.y * d.z;
    (a, q.half_gradient(o).dot(d), q.eval(o))
}

/// Points for the inside test: far along the ray, behind it, and on both
/// sides of the f64 roots (relative offsets up to 1e-2).
fn probe_points(roots: &[f64], seed: &RaySeed, reach: f64) -> [f32; 4] {
    let near = |i: usize, frac: f64| match roots.get(i.min(roots.len().saturating_sub(1))) {
        Some(&r) => r + (frac - 0.5) * 2e-2 * r.abs().max(1e-3 * reach),
        None => frac * reach,
    };
    let [a, b, c, d] = seed.fracs;
    [(a * reach) as f32, (-b * reach) as f32, near(0, c) as f32, near(1, d) as f32]
}

/// The largest value seen and the case it came from.
#[derive(Debug, Default)]
struct Max {
    value: f64,
    case: String,
}

impl Max {
    fn record(&mut self, value: f64, case: impl FnOnce() -> String) {
        if value > self.value {
            *self = Max { value, case: case() };
        }
    }

    fn merge(&mut self, other: Max) {
        if other.value > self.value {
            *self = other;
        }
    }
}

/// What one variant of the numerics did.
#[derive(Debug, Default)]
struct Stats {
    rays: usize,
    roots: usize,
    /// Infinite roots; NaN ones are counted as wrong crossings.
    non_finite: usize,
    /// |f| / terms(t), the measure asserted, per routine.
    backward: BTreeMap<&'static str, Max>,
    /// |f| / (|a|t² + 2|half_b||t| + |c|), printed only: where a, half_b or
    /// c cancel, their f32 rounding alone makes it large.
    backward_abc: Max,
    /// The same on primary rays (from the eye, the frame's origin).
    backward_abc_primary: Max,
    counts_checked: usize,
    count_mismatches: Vec<String>,
    points_checked: usize,
    point_mismatches: Vec<String>,
}

impl Stats {
    fn merge(&mut self, other: Stats) {
        self.rays += other.rays;
        self.roots += other.roots;
        self.non_finite += other.non_finite;
        for (routine, max) in other.backward {
            self.backward.entry(routine).or_default().merge(max);
        }
        self.backward_abc.merge(other.backward_abc);
        self.backward_abc_primary.merge(other.backward_abc_primary);
        self.counts_checked += other.counts_checked;
        self.count_mismatches.extend(other.count_mismatches);
        self.points_checked += other.points_checked;
        self.point_mismatches.extend(other.point_mismatches);
    }

    fn print(&self, name: &str) {
        eprintln!(
            "{name}: {} rays, {} roots, {} non-finite\n  \
             max backward error {}\n  \
             against |a|t²+2|b||t|+|c|: {:.3e}, on primary rays {:.3e}   (at {})\n  \
             crossing counts checked {}, wrong {}; points checked {}, wrong {}",
            self.rays,
            self.roots,
            self.non_finite,
            self.backward.iter().map(|(r, m)| format!("{r} {:.3e}", m.value)).collect::<Vec<_>>().join(", "),
            self.backward_abc.value,
            self.backward_abc_primary.value,
            self.backward_abc_primary.case,
            self.counts_checked,
            self.count_mismatches.len(),
            self.points_checked,
            self.point_mismatches.len(),
        );
        for line in self.count_mismatches.iter().chain(&self.point_mismatches).take(3) {
            eprintln!("    {line}");
        }
    }
}

/// The routine the shader intersects object k's quadric with.
fn routine(spec: &quadray::passes::Specialization, k: usize) -> &'static str {
    use quadray::passes::Form;
    let principal = spec.principal[k][0].is_some();
    match spec.forms[k][0] {
        Form::Plane => "plane",
        Form::Sphere { .. } => "sphere",
        Form::Slab { .. } => "slab",
        Form::AxisAligned if principal => "axis-aligned, principal",
        Form::AxisAligned => "axis-aligned, frame origin",
        Form::General if principal => "general, principal",
        Form::General => "general, frame origin",
    }
}

/// Compiles the scene with `options`, runs the probe on every ray and
/// checks each answer against the f64 truth.
fn run_variant(gpu: &Gpu, scene: &(Vec<Shape>, DVec3, Vec<RaySeed>), options: &CompileOptions, stats: &mut Stats) {
    let (shapes, eye, seeds) = (&scene.0, scene.1, &scene.2);
    let ron = scene_ron(shapes, eye);
    let compiled =
        quadray::compile_source(&ron, "roots.ron", options).unwrap_or_else(|e| panic!("{}\n{ron}", e.report()));
    let traced = match options.numerics.frame {
        Frame::Camera => compiled.ir.centred_on_eye(),
        Frame::World => compiled.ir.clone(),
    };
    let origin = traced.origin;
    let quadrics: Vec<Coeffs> = traced.objects.iter().map(|o| o.quadrics[0].coeffs).collect();
    assert_eq!(quadrics.len(), KINDS);
    let routines: Vec<&'static str> = (0..KINDS).map(|k| routine(&compiled.spec, k)).collect();
    let world: Vec<Coeffs> = compiled.ir.objects.iter().map(|o| o.quadrics[0].coeffs).collect();

    let mut cases = Vec::new();
    for (k, shape) in shapes.iter().enumerate() {
        for seed in &seeds[k * RAYS..(k + 1) * RAYS] {
            let (o, d) = world_ray(&world[k], shape, seed, eye);
            let (o, d) = ((o - origin).as_vec3(), d.as_vec3());
            let (o64, d64) = (o.as_dvec3(), d.as_dvec3());
            let abc = along(&quadrics[k], o64, d64);
            let terms = along(&abs_coeffs(&quadrics[k]), o64.abs(), d64.abs());
            let reach = 2.0 * (seed.distance + shape.size);
            let t = probe_points(&common::roots64(abc), seed, reach);
            let ray = ProbeRay { o: o.to_array(), quadric: k as u32, d: d.to_array(), pad: 0, t };
            cases.push(Case { ray, abc, terms, primary: seed.aim == 3 });
        }
    }

    let source = format!("{}\n{}", compiled.shader.wgsl, probe_source(shapes.len()));
    let module = quadray::validate::validate(&source, "probe.wgsl").unwrap_or_else(|e| panic!("{}", e.rendered)).module;
    let input: Vec<ProbeRay> = cases.iter().map(|c| c.ray).collect();
    let workgroups = [cases.len().div_ceil(64) as u32, 1, 1];
    let output_len = cases.len() * size_of::<ProbeOut>();
    let inputs = [(PROBE_IN, bytemuck::cast_slice(&input))];
    let dispatch =
        Dispatch { entry_point: "probe", inputs: &inputs, output_binding: PROBE_OUT, output_len, workgroups };
    let bytes = quadray::gpu::run_kernel(gpu, &module, &dispatch).unwrap();
    let outputs: Vec<ProbeOut> = bytemuck::pod_collect_to_vec(&bytes);

    for (case, out) in cases.iter().zip(&outputs) {
        let kind = shapes[case.ray.quadric as usize].kind;
        let (o, d, abc, terms) = (case.ray.o, case.ray.d, case.abc, case.terms);
        let describe = || format!("{kind}: o {o:?} d {d:?} -> {out:?}; f64 a, half_b, c {abc:?}, terms {terms:?}");
        stats.rays += 1;
        if out.lo.is_nan() || out.hi.is_nan() {
            stats.non_finite += 1;
            stats.count_mismatches.push(format!("NaN: {}", describe()));
            continue;
        }
        // The crossings the shader reports: none, one (a half-line) or two.
        let crossings: Vec<f32> = if out.lo == NONE && out.hi == NONE {
            vec![]
        } else if out.hi == T_FAR {
            vec![out.lo]
        } else {
            vec![out.lo, out.hi]
        };
        for &t in &crossings {
            if !t.is_finite() {
                stats.non_finite += 1;
                continue;
            }
            let t = t as f64;
            stats.roots += 1;
            let f = case.f(t).abs();
            let at = || format!("t {t}: {}", describe());
            stats.backward.entry(routines[case.ray.quadric as usize]).or_default().record(f / case.terms_at(t), at);
            stats.backward_abc.record(f / case.abc_abs_at(t), at);
            if case.primary {
                stats.backward_abc_primary.record(f / case.abc_abs_at(t), at);
            }
        }
        // The discriminant's rounding error is at most ~ε(2|b|B + |a|C + |c|A).
        let (a, b, c) = case.abc;
        let (ta, tb, tc) = case.terms;
        let disc = b * b - a * c;
        let eps = f32::EPSILON as f64;
        let disc_error = eps * (2.0 * b.abs() * tb + a.abs() * tc + c.abs() * ta + b * b + (a * c).abs());
        let expected = if a == 0.0 {
            // A plane (or a ray along a paraboloid's axis): one crossing.
            (b.abs() > eps * tb / DISC_MARGIN).then_some(1)
        } else {
            (disc.abs() > disc_error / DISC_MARGIN).then_some(if disc > 0.0 { 2 } else { 0 })
        };
        if let Some(expected) = expected {
            stats.counts_checked += 1;
            if crossings.len() != expected {
                stats.count_mismatches.push(format!("{} crossings, f64 {expected}: {}", crossings.len(), describe()));
            }
        }
        for (k, &t) in case.ray.t.iter().enumerate() {
            let t64 = t as f64;
            let f = case.f(t64);
            if f.abs() > POINT_MARGIN * case.terms_at(t64) {
                stats.points_checked += 1;
                let inside = out.inside >> k & 1 == 1;
                if inside != (f < 0.0) {
                    stats.point_mismatches.push(format!("t {t}: inside {inside}, f64 f {f:e}: {}", describe()));
                }
            }
        }
    }
}

/// The numerics compared: (name, options, whether the properties are asserted).
fn variants() -> Vec<(&'static str, CompileOptions, bool)> {
    let base = CompileOptions { width: Some(8), height: Some(8), ..Default::default() };
    let naive = Numerics { roots: Roots::Naive, ..Default::default() };
    let world = Numerics { frame: Frame::World, ..Default::default() };
    vec![
        ("stable", base.clone(), true),
        ("stable, --no-specialize", CompileOptions { passes: PassOptions::none(), ..base.clone() }, true),
        ("stable, world frame", CompileOptions { numerics: world, ..base.clone() }, true),
        ("naive roots", CompileOptions { numerics: naive, ..base }, false),
    ]
}

/// The cases' seed, unless PROPTEST_RNG_SEED gives another.
const SEED: u64 = 26;

/// Failing cases are kept here and run first next time (commit them).
const REGRESSIONS: &str = "tests/roots.proptest-regressions";

#[test]
fn emitted_roots_have_small_backward_error_and_the_right_inside() {
    // Few cases, many rays each: every case creates a pipeline per variant.
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(8);
    check_roots(cases);
}

/// The same over eight times the cases: the release tier.
#[test]
#[ignore]
fn many_emitted_roots_have_small_backward_error_and_the_right_inside() {
    check_roots(64);
}

fn check_roots(cases: u32) {
    let Some(gpu) = common::gpu() else { return };
    let persistence = proptest::test_runner::FileFailurePersistence::Direct(REGRESSIONS);
    let defaults = Config::default();
    // Config::default() reads PROPTEST_RNG_SEED; without it, the fixed seed.
    let rng_seed = match std::env::var_os("PROPTEST_RNG_SEED") {
        Some(_) => defaults.rng_seed,
        None => RngSeed::Fixed(SEED),
    };
    let config =
        Config { cases, max_shrink_iters: 32, failure_persistence: Some(Box::new(persistence)), rng_seed, ..defaults };
    let strategy = (shapes(), point(), prop::collection::vec(ray_seed(), KINDS * RAYS));
    let variants = variants();
    let totals = RefCell::new(variants.iter().map(|_| Stats::default()).collect::<Vec<_>>());
    let started = std::time::Instant::now();
    let result = TestRunner::new(config).run(&strategy, |scene| {
        for ((name, options, asserted), total) in variants.iter().zip(totals.borrow_mut().iter_mut()) {
            let mut stats = Stats::default();
            run_variant(gpu, &scene, options, &mut stats);
            if *asserted {
                let fail = |what: &str, list: &[String]| {
                    TestCaseError::fail(format!("{name}: {} {what}, first: {}", list.len(), list[0]))
                };
                if !stats.count_mismatches.is_empty() {
                    return Err(fail("wrong crossing counts or NaN", &stats.count_mismatches));
                }
                if !stats.point_mismatches.is_empty() {
                    return Err(fail("points on the wrong side", &stats.point_mismatches));
                }
                prop_assert_eq!(stats.non_finite, 0, "{}: infinite roots", name);
                for (routine, max) in &stats.backward {
                    let bound = MAX_BACKWARD.iter().find(|(r, _)| r == routine).map_or(0.0, |(_, b)| *b);
                    prop_assert!(
                        max.value <= bound,
                        "{}: {} routine's backward error {:e} above {:e} at {}",
                        name,
                        routine,
                        max.value,
                        bound,
                        max.case
                    );
                }
            }
            total.merge(stats);
        }
        Ok(())
    });
    for ((name, ..), stats) in variants.iter().zip(totals.borrow().iter()) {
        stats.print(name);
    }
    eprintln!("{cases} cases in {:.1} s", started.elapsed().as_secs_f64());
    result.unwrap();
}
