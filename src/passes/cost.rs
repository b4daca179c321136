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
    let roots: usize = forms.iter().map(|f| if *f == Form::Plane { 1 } else { 2 }).sum();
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

/// Predicted cold pipeline creation, seconds, for a shader of `size`
/// inlined expressions that walks a table or not.
pub fn pipeline_seconds(size: usize, table: bool) -> f64 {
    let k = size as f64 / 1000.0;
    let walk = if table { SECONDS_WITH_TABLE } else { 0.0 };
    SECONDS_FIXED + SECONDS_PER_KEXPR * k + SECONDS_PER_KEXPR_SQUARED * k * k + walk
}
