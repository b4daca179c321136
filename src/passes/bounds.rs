//! Bounds: an axis-aligned box around each bounded object's interior, in the
//! frame the shader traces in (the module it is given: the eye's frame),
//! computed at compile time, so rays that miss it skip the object's quadrics.
//!
//! Interval propagation over quadrics without cross terms: on the inside,
//! Σᵢ (qᵢ·pᵢ² + lᵢ·pᵢ) + c <= 0, so each axis term is at most −c minus the
//! smallest the other terms can be within the current box. Repeating this
//! bounds spheres, ellipsoids, capped cylinders, cones, paraboloids and
//! hyperboloids cut by axis-aligned slabs. Anything else is left unbounded:
//! the box is always conservative, never a guess.

use super::PassEntry;
use crate::ir;

/// An axis-aligned box; `min <= max` on every axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Aabb {
    /// The corner with the smallest x, y and z, in world space.
    pub min: [f64; 3],
    /// The corner with the largest x, y and z, in world space.
    pub max: [f64; 3],
}

pub(super) fn bound(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Vec<Option<Aabb>> {
    module
        .objects
        .iter()
        .map(|object| {
            if !enabled {
                return None;
            }
            let subject = format!("object \"{}\"", object.name);
            // A box pays where it skips expensive routines. Spheres, slabs
            // and planes cost about what the box test does: on 30 spheres
            // cut by slabs, dropping their boxes took the cold render from
            // 0.66–0.82 s to 0.53 s and the frame from 50 to 43–47 ms.
            let cheap = object.quadrics.iter().all(|q| {
                matches!(
                    super::classify::form_of(&q.coeffs),
                    super::Form::Sphere { .. } | super::Form::Slab { .. } | super::Form::Plane
                )
            });
            let decision;
            let result = match object_box(object) {
                Some(_) if cheap => {
                    decision = "none: its spheres, slabs and planes are as cheap to test as a box".to_string();
                    None
                }
                Some(b) => {
                    decision = format!(
                        "box ({:.3}, {:.3}, {:.3}) .. ({:.3}, {:.3}, {:.3})",
                        b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]
                    );
                    Some(b)
                }
                None => {
                    decision = "none: the interior is unbounded (or not provably bounded)".to_string();
                    None
                }
            };
            log.push(PassEntry { pass: "bounds", subject, decision });
            result
        })
        .collect()
}

/// The box of an object's interior, when every axis ends up finite.
pub fn object_box(object: &ir::Object) -> Option<Aabb> {
    let diagonal: Vec<&ir::Coeffs> =
        object.quadrics.iter().map(|q| &q.coeffs).filter(|c| c.xy == 0.0 && c.xz == 0.0 && c.yz == 0.0).collect();
    let mut lo = [f64::NEG_INFINITY; 3];
    let mut hi = [f64::INFINITY; 3];
    // A few rounds reach the fixed point for the shapes above.
    for _ in 0..4 {
        for q in &diagonal {
            let quad = [q.xx, q.yy, q.zz];
            let lin = [q.x, q.y, q.z];
            for i in 0..3 {
                // The other terms' smallest value over the box.
                let rest: f64 = (0..3).filter(|&j| j != i).map(|j| term_min(quad[j], lin[j], lo[j], hi[j])).sum();
                if !rest.is_finite() {
                    continue;
                }
                let budget = -q.c - rest; // qᵢ·x² + lᵢ·x <= budget
                if let Some((a, b)) = solve_at_most(quad[i], lin[i], budget) {
                    lo[i] = lo[i].max(a);
                    hi[i] = hi[i].min(b);
                }
            }
        }
    }
    let finite = (0..3).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i]);
    finite.then(|| {
        // Widen by a hair so f32 rounding of the box never clips the surface.
        let pad = |i: usize| 1e-5 * (1.0 + lo[i].abs().max(hi[i].abs())) + 1e-6 * (hi[i] - lo[i]);
        Aabb { min: [0, 1, 2].map(|i| lo[i] - pad(i)), max: [0, 1, 2].map(|i| hi[i] + pad(i)) }
    })
}

/// min of q·x² + l·x over x in [lo, hi] (bounds may be infinite).
fn term_min(q: f64, l: f64, lo: f64, hi: f64) -> f64 {
    let at = |x: f64| {
        if x.is_infinite() {
            if q > 0.0 || (q == 0.0 && l * x > 0.0) {
                f64::INFINITY
            } else if q == 0.0 && l == 0.0 {
                0.0
            } else {
                f64::NEG_INFINITY
            }
        } else {
            q * x * x + l * x
        }
    };
    let mut best = at(lo).min(at(hi));
    if q > 0.0 {
        let vertex = -l / (2.0 * q);
        if vertex >= lo && vertex <= hi {
            best = best.min(q * vertex * vertex + l * vertex);
        }
    }
    best
}

/// The interval of x with q·x² + l·x <= budget, when it is bounded.
fn solve_at_most(q: f64, l: f64, budget: f64) -> Option<(f64, f64)> {
    if q > 0.0 {
        // q(x + l/2q)² <= budget + l²/4q
        let center = -l / (2.0 * q);
        let r2 = (budget + l * l / (4.0 * q)) / q;
        if r2 < 0.0 {
            return Some((center, center)); // empty: any degenerate interval
        }
        let r = r2.sqrt();
        Some((center - r, center + r))
    } else if q == 0.0 && l > 0.0 {
        Some((f64::NEG_INFINITY, budget / l))
    } else if q == 0.0 && l < 0.0 {
        Some((budget / l, f64::INFINITY))
    } else {
        None
    }
}
