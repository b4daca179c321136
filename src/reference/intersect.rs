//! Rays against quadrics and objects (docs/semantics.md §2), in f64.

use crate::ir::{Coeffs, Module, Object};
use glam::DVec3;

/// r(t) = origin + t·dir; `dir` is a unit vector for every ray the renderer makes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point, in world space.
    pub origin: DVec3,
    /// Direction, in world space.
    pub dir: DVec3,
}

impl Ray {
    /// The point at parameter t: origin + t·dir.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }
}

/// The nearest hit of a ray in the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit: its distance along a unit-direction ray.
    pub t: f64,
    /// Index into `Module::objects`.
    pub object: usize,
    /// Index into that object's `quadrics`: the surface that was hit.
    pub quadric: usize,
    /// Outward unit normal of the hit quadric (not flipped toward the ray).
    pub normal: DVec3,
}

/// S = { t : f(o + t·d) <= 0 }, the inside of one quadric along a ray (§2.1).
/// Every set it can be is listed, so no caller can assume "between the roots".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inside {
    /// No t: the ray never enters.
    Nothing,
    /// Every t: the ray never leaves.
    All,
    /// t₁ <= t <= t₂.
    Between(f64, f64),
    /// t <= t₁ or t >= t₂ (t₁ <= t₂): two pieces.
    Outside(f64, f64),
    /// t <= root.
    Below(f64),
    /// t >= root.
    Above(f64),
}

impl Inside {
    /// Whether t lies in S (S is closed: its roots belong to it).
    pub fn contains(&self, t: f64) -> bool {
        match *self {
            Inside::Nothing => false,
            Inside::All => true,
            Inside::Between(t1, t2) => t1 <= t && t <= t2,
            Inside::Outside(t1, t2) => t <= t1 || t >= t2,
            Inside::Below(r) => t <= r,
            Inside::Above(r) => t >= r,
        }
    }

    /// The roots of the quadric along the ray, the candidates for a hit.
    pub fn roots(&self) -> [Option<f64>; 2] {
        match *self {
            Inside::Nothing | Inside::All => [None, None],
            Inside::Between(t1, t2) | Inside::Outside(t1, t2) => [Some(t1), Some(t2)],
            Inside::Below(r) | Inside::Above(r) => [Some(r), None],
        }
    }
}

/// The inside of quadric `q` along `ray`, with the cancellation-free root
/// formulas: q = −(b′ + sign(b′)·√disc), roots q/a and c/q. Inlined into
/// `object_hit`, the reference's hot loop: left to LLVM it stopped being
/// inlined once the tracer grew (the 400-object scene's CPU render went
/// from 6.5 to 9.7 s).
#[inline(always)]
pub fn inside_along_ray(q: &Coeffs, ray: &Ray) -> Inside {
    let (a, half_b, c) = q.along_ray(ray.origin, ray.dir);
    if a == 0.0 {
        if half_b == 0.0 {
            return if c <= 0.0 { Inside::All } else { Inside::Nothing };
        }
        let root = -c / (2.0 * half_b);
        return if half_b > 0.0 { Inside::Below(root) } else { Inside::Above(root) };
    }
    let disc = half_b * half_b - a * c;
    if disc < 0.0 {
        return if a > 0.0 { Inside::Nothing } else { Inside::All };
    }
    let sign = if half_b < 0.0 { -1.0 } else { 1.0 };
    let big = -(half_b + sign * disc.sqrt());
    // big == 0 only when b′ = 0 and disc = 0, hence c = 0: a double root at 0.
    let (r1, r2) = if big == 0.0 { (0.0, 0.0) } else { (big / a, c / big) };
    let (t1, t2) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
    if a > 0.0 { Inside::Between(t1, t2) } else { Inside::Outside(t1, t2) }
}

/// Objects with at most this many quadrics keep their spans on the stack;
/// larger ones recompute them, so no ray allocates.
const SPAN_BUFFER: usize = 8;

/// The object's hit (§2.2): the smallest root t of any quadric fᵢ with
/// t_min < t < t_max and t inside every other quadric. Returns (t, i).
pub fn object_hit(object: &Object, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, usize)> {
    if object.solid.is_some() {
        return solid_hit(object, ray, t_min, t_max);
    }
    let n = object.quadrics.len();
    let buffered = n <= SPAN_BUFFER;
    let mut spans = [Inside::Nothing; SPAN_BUFFER];
    if buffered {
        for (slot, quadric) in spans.iter_mut().zip(&object.quadrics) {
            *slot = inside_along_ray(&quadric.coeffs, ray);
            if *slot == Inside::Nothing {
                return None; // the intersection of the insides is empty
            }
        }
    }
    let span = |j: usize| {
        if buffered { spans[j] } else { inside_along_ray(&object.quadrics[j].coeffs, ray) }
    };
    let mut best: Option<(f64, usize)> = None;
    for i in 0..n {
        for t in span(i).roots().into_iter().flatten() {
            let limit = best.map_or(t_max, |(b, _)| b);
            if t > t_min && t < limit && (0..n).all(|j| j == i || span(j).contains(t)) {
                best = Some((t, i));
            }
        }
    }
    best
}

/// The hit of an object with a solid (§2.3): the smallest root t of a
/// quadric fᵢ with t_min < t < t_max where the solid's surface is, by the
/// insides of the other quadrics at t. At most 32 quadrics (lowering keeps
/// to it), so the spans live on the stack.
fn solid_hit(object: &Object, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, usize)> {
    let n = object.quadrics.len();
    let mut spans = [Inside::Nothing; crate::lower::MAX_SOLID_QUADRICS];
    for (slot, quadric) in spans.iter_mut().zip(&object.quadrics) {
        *slot = inside_along_ray(&quadric.coeffs, ray);
    }
    let mut best: Option<(f64, usize)> = None;
    for i in 0..n {
        for t in spans[i].roots().into_iter().flatten() {
            let limit = best.map_or(t_max, |(b, _)| b);
            if t > t_min && t < limit && object.crosses(i, |j| spans[j].contains(t)) {
                best = Some((t, i));
            }
        }
    }
    best
}

/// The ray's nearest hit in the scene with t > t_min, or None for a miss.
pub fn intersect(module: &Module, ray: &Ray, t_min: f64) -> Option<Hit> {
    nearest(module, ray, t_min, f64::INFINITY, false)
}

/// The nearest hit with t_min < t < t_max on the objects a ray of its
/// kind meets: every object, or for a shadow ray (`shadow`) the shadow
/// casters alone.
pub fn nearest(module: &Module, ray: &Ray, t_min: f64, t_max: f64, shadow: bool) -> Option<Hit> {
    let mut best: Option<(f64, usize, usize)> = None;
    for (index, object) in module.objects.iter().enumerate() {
        if shadow && !object.shadows {
            continue;
        }
        let limit = best.map_or(t_max, |(t, _, _)| t);
        if let Some((t, quadric)) = object_hit(object, ray, t_min, limit) {
            best = Some((t, index, quadric));
        }
    }
    let (t, object, quadric) = best?;
    let coeffs = &module.objects[object].quadrics[quadric].coeffs;
    // The gradient vanishes only at singular points (a cone's apex), a set
    // of measure zero; there the normal is taken to face the ray.
    let normal = coeffs.half_gradient(ray.at(t)).normalize_or(-ray.dir);
    Some(Hit { t, object, quadric, normal })
}

/// Whether p is in the object's interior: every fᵢ(p) <= 0, or by its solid (§2.3).
pub fn contains_point(object: &Object, p: DVec3) -> bool {
    object.contains(|j| object.quadrics[j].coeffs.eval(p) <= 0.0)
}
