//! Cost: every size and time estimate the passes decide by, in one place.
//!
//! Sizes are naga expressions after inlining every call into the entry
//! point (Mesa's NIR inlines everything, so this is what the driver
//! compiles), counted per routine form; the constants were read off
//! generated modules, and `inspect` prints the estimate beside naga's count
//! on the emitted module. Times are lavapipe's cold pipeline creation
//! against that size, fitted over 1,000 to 150,000 expressions by
//! `examples/compile_cost.rs` (docs/performance.md, "The compile-cost
//! model"): LLVM's compile grows faster than the code, so the fit has a
//! square term, which dominates past about 20,000 expressions.

use super::{Form, Principal};

/// Expressions of one object's nearest-crossing routine: its quadrics'
/// spans, a comparison per root and an inside test per other quadric, and
/// its box test if it has one. A General quadric with a principal frame is
/// traced turned into it (a matrix product for the ray's origin and
/// direction).
pub(super) fn object_size(forms: &[Form], principal: &[Option<Principal>], boxed: bool) -> usize {
    let n = forms.len();
    let roots: usize = forms.iter().map(|f| f.roots().len()).sum();
    let turned = |f: &Form, p: &Option<Principal>| *f == Form::General && p.is_some();
    let spans: usize =
        forms.iter().zip(principal).map(|(f, p)| routine_size(f) + if turned(f, p) { ROTATION } else { 0 }).sum();
    spans + roots * (CANDIDATE + INSIDE_TEST * n.saturating_sub(1)) + if boxed { BOX_TEST } else { 0 }
}

/// Expressions of one intersection routine (span, candidates, inside tests).
fn routine_size(form: &Form) -> usize {
    match form {
        Form::Plane => 26,
        Form::Sphere { .. } => 76,
        Form::Slab { .. } => 57,
        Form::AxisAligned => 133,
        Form::General => 152,
    }
}

/// Turning the ray into a rotated principal frame: two matrix products.
const ROTATION: usize = 100;
/// Per root candidate: the comparison, and per other quadric of the object an inside test.
const CANDIDATE: usize = 11;
const INSIDE_TEST: usize = 15;
/// The box test of a bounded object.
pub(super) const BOX_TEST: usize = 57;
/// One level's shading: normal, surface switch, light samples, the
/// Phong-Blinn sum, Fresnel; per light and per material case.
pub(super) const SHADE_BASE: usize = 114;
pub(super) const SHADE_PER_LIGHT: usize = 38;
pub(super) const SHADE_PER_CASE: usize = 23;
pub(super) const DIELECTRIC: usize = 114;
/// A shadow ray's crossing of glass (§4.4): the hit's normal, Fresnel, the
/// medium's switch. Counted as a dielectric's refraction, which is the same
/// code less the child ray; not fitted on its own.
pub(super) const GLASS_CROSSING: usize = DIELECTRIC;
/// The index outside a dielectric: per dielectric it tests, the test of
/// its interior (a quadric's value per quadric) and the choice of index.
pub(super) const OUTSIDE_PER_OBJECT: usize = 8;
pub(super) const OUTSIDE_PER_QUADRIC: usize = 20;

/// Expressions of the index outside a dielectric, over the quadric counts
/// of the dielectrics it tests.
pub(super) fn outside_ior_size(quadrics: impl Iterator<Item = usize>) -> usize {
    quadrics.map(|n| OUTSIDE_PER_OBJECT + OUTSIDE_PER_QUADRIC * n).sum()
}

/// The walk of the hierarchy (box test, loop, group switch), and the loads
/// of one group's record.
pub(super) const TABLE_WALK: usize = 90;
pub(super) const TABLE_RECORD: usize = 12;
/// The loop and stack bookkeeping of the looped form.
pub(super) const LOOP_OVERHEAD: usize = 76;

/// Lavapipe's cold pipeline creation, the fixed part: seconds.
pub const SECONDS_FIXED: f64 = 0.059;
/// The linear part: seconds per 1,000 inlined expressions.
pub const SECONDS_PER_KEXPR: f64 = 0.037;
/// The superlinear part: seconds per (1,000 inlined expressions)².
pub const SECONDS_PER_KEXPR_SQUARED: f64 = 0.0124;
/// What a shader that walks the table costs beyond its expressions: the
/// walk's loop and its table reads compile slower than straight code.
pub const SECONDS_WITH_TABLE: f64 = 0.118;

/// What a looped shader with a stack of pending rays (a dielectric's ray
/// tree) costs beyond its expressions: the stack is an array indexed at run
/// time, which LLVM keeps in memory per lane. Measured with Mesa's cache
/// empty (`inspect --measure`, one run each): glass.ron 0.51–0.65 s, N
/// glass spheres 0.72 / 1.36 / 2.52 s at N = 20 / 40 / 80, showcase.ron
/// 0.52 s, against 0.18, 0.28 / 0.63 / 1.82 and 0.33 s by the curve alone.
pub const SECONDS_WITH_STACK: f64 = 0.4;

/// What a shader's control flow adds to its compile beyond its size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Shape {
    /// It walks a table's hierarchy.
    pub table: bool,
    /// It keeps pending rays in a stack (the looped form of a ray tree).
    pub stack: bool,
}

/// Predicted cold pipeline creation, seconds, for a shader of `size`
/// inlined expressions of this shape.
pub fn pipeline_seconds(size: usize, shape: Shape) -> f64 {
    let k = size as f64 / 1000.0;
    let walk = if shape.table { SECONDS_WITH_TABLE } else { 0.0 };
    let stack = if shape.stack { SECONDS_WITH_STACK } else { 0.0 };
    SECONDS_FIXED + SECONDS_PER_KEXPR * k + SECONDS_PER_KEXPR_SQUARED * k * k + walk + stack
}

/// The generic shader's time to a picture with its pipeline in Mesa's
/// cache (it is one shader for every scene, so a user has it cached):
/// every ray tests every quadric. A fixed part, then per million
/// pixel-samples × quadrics for the primary ray and each light's shadow
/// ray, and for each further ray of the pixel's tree (its bound, at most
/// 64: past that the weights thin the tree). Fitted (weighted 1/t²) to warm
/// `render --generic` at 640×480 on the catalogue, 20 and 40 glass spheres
/// and mixed scenes of 30 and 100 objects: within 0.79–1.43× of each
/// (docs/performance.md, "The compile-cost model").
pub const GENERIC_FIXED_S: f64 = 0.338;
/// Per million pixel-sample-quadric tests of the primary and shadow rays.
pub const GENERIC_PER_MTEST_S: f64 = 0.0207;
/// Per million pixel-sample-quadric tests of the further rays.
pub const GENERIC_PER_MBOUNCE_TEST_S: f64 = 0.00457;
/// The generic shader's pipeline created cold: a render's whole process,
/// cold against cached, showcase.ron 3.84 against 0.90 s, 20 glass spheres
/// 4.75 against 1.41 s. Whether a user's cache holds it (each of its
/// variants) is not known before the render, so the generic shader is
/// taken only where it wins with this paid.
pub const GENERIC_PIPELINE_S: f64 = 2.9;
/// The compiled shader's fixed part of a render, its pipeline aside: the
/// least a warm compiled render took (no_lights.ron, 0.105 s).
pub const COMPILED_FIXED_S: f64 = 0.1;

/// Predicted seconds to the first picture with the generic shader, its
/// pipeline cached; `rays` is the bound on one sample's rays.
pub fn generic_picture_seconds(pixel_samples: u64, lights: usize, quadrics: usize, rays: f64) -> f64 {
    let m = pixel_samples as f64 * quadrics as f64 / 1e6;
    let further = rays.clamp(1.0, 64.0) - 1.0;
    GENERIC_FIXED_S + m * (GENERIC_PER_MTEST_S * (1 + lights) as f64 + GENERIC_PER_MBOUNCE_TEST_S * further)
}

/// Loop iterations the generic shader may run for one pixel, at most, given
/// at most `rays` rays per pixel: per ray a pass over every object, its
/// quadrics and each candidate's inside tests against the others, the same
/// per light for the shadow ray, the lights and a filtered texture's `taps`;
/// per pixel the sample loop. Through glass (§4.4) each shadow ray crossing
/// `crossings` times adds per crossing a pass, an outside-index search as
/// long and its loop's own iteration.
/// Lavapipe ends an invocation's loops past 65,535 iterations without a
/// word ([`super::LOOP_ITERATIONS`]), so past that the generic shader's
/// picture would be wrong and it is not chosen.
pub fn generic_iterations(
    objects: &[crate::ir::Object],
    lights: usize,
    crossings: u32,
    taps: u32,
    rays: f64,
    samples: u32,
) -> f64 {
    let per_pass = generic_pass_iterations(objects);
    let per_shadow = per_pass + 1 + (2 * per_pass + 1) * crossings as usize;
    let per_ray = (per_pass + per_shadow * lights) as f64 + f64::from(taps);
    rays * per_ray + f64::from(sample_loop_iterations(samples))
}

/// Loop iterations of one of the generic shader's passes over the objects:
/// per object its loop's, its quadrics' and each candidate's inside tests
/// against the others, and for a solid (§2.3) each candidate's walk over
/// its parts, each part's cuts tested twice (with the candidate's quadric
/// inside and outside).
pub fn generic_pass_iterations(objects: &[crate::ir::Object]) -> usize {
    objects
        .iter()
        .map(|o| {
            let q = o.quadrics.len();
            let parts = o.solid.iter().flat_map(|s| &s.bodies).flat_map(|b| &b.parts);
            let solid: usize = parts.map(|p| 1 + 2 * p.cuts.len()).sum();
            1 + q + 2 * q * (q + solid)
        })
        .sum()
}

/// Iterations of a pixel's sample loop: one per sample, none for one
/// sample (the pixel centre, traced without a loop).
pub fn sample_loop_iterations(samples: u32) -> u32 {
    if samples > 1 { samples } else { 0 }
}
