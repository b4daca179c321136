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
use glam::{DMat3, DMat4, DVec3};

/// An axis-aligned box; `min <= max` on every axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Aabb {
    /// The corner with the smallest x, y and z, in the frame of the module
    /// it bounds (the eye's frame, where the shader traces).
    pub min: [f64; 3],
    /// The corner with the largest x, y and z, in that frame.
    pub max: [f64; 3],
}

/// Literal objects get a box only in scenes of at least this many objects.
/// On lavapipe a box is a branch, and where a SIMD group's rays disagree
/// about it they run both sides: every catalogue scene's frame measured
/// 0.63–1.00× as fast with its boxes as without, literal mixed scenes of
/// 3–30 objects 0.94–1.02×, of 100 objects 1.09× (`frame_time`, 7 rounds).
pub const LITERAL_BOX_MIN_OBJECTS: usize = 64;

pub(super) fn bound(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Vec<Option<Aabb>> {
    let few = module.objects.len() < LITERAL_BOX_MIN_OBJECTS;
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
                    super::classify::quadric_form(q),
                    super::Form::Sphere { .. } | super::Form::Slab { .. } | super::Form::Plane
                )
            });
            let decision;
            let result = match world_box(object) {
                Some(b) if few && !cheap => {
                    decision = format!(
                        "{}, not tested: in a scene of fewer than {LITERAL_BOX_MIN_OBJECTS} objects a box's branch \
                         costs more than the routines it skips",
                        describe(&b, module.origin)
                    );
                    None
                }
                Some(_) if cheap => {
                    decision = "none: its spheres, slabs and planes are as cheap to test as a box".to_string();
                    None
                }
                Some(b) => {
                    decision = describe(&b, module.origin);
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

/// A box as `inspect` shows it: in world space, and in the tracing frame
/// where that frame is not world space (the box the shader tests).
fn describe(b: &Aabb, origin: DVec3) -> String {
    // Three decimals, without a "-0.000" for a rounding error's -1e-17.
    let c = |v: f64| if v.abs() < 5e-4 { 0.0 } else { v };
    let corners = |lo: DVec3, hi: DVec3| {
        let (lo, hi) = (lo.map(c), hi.map(c));
        format!("({:.3}, {:.3}, {:.3}) .. ({:.3}, {:.3}, {:.3})", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z)
    };
    let (lo, hi) = (DVec3::from(b.min), DVec3::from(b.max));
    let world = format!("box {} in world space", corners(lo + origin, hi + origin));
    if origin == DVec3::ZERO { world } else { format!("{world}; {} in the eye's frame", corners(lo, hi)) }
}

/// The box of an object's interior, when every axis ends up finite.
///
/// Three conservative boxes, intersected: interval propagation in world
/// axes, the same in the principal frame of each of the object's quadrics
/// (a rotated capped cylinder is axis-aligned there, its box then turned
/// back into world axes), and the exact box of each ellipsoid among them.
///
/// A solid's box (§2.3) is the box around its parts' boxes, each from the
/// quadrics the part keeps (its cuts only take away).
pub fn object_box(object: &ir::Object) -> Option<Aabb> {
    union_of(object, intersection_box)
}

/// The box around `of` each part's kept quadrics (the object's quadrics
/// for an intersection); None where one part has none.
fn union_of(object: &ir::Object, of: impl Fn(&[ir::Quadric]) -> Option<Aabb>) -> Option<Aabb> {
    let Some(solid) = &object.solid else { return of(&object.quadrics) };
    let parts = solid.bodies.iter().flat_map(|b| &b.parts);
    let boxes: Option<Vec<Aabb>> =
        parts.map(|part| of(&part.keep.iter().map(|&j| object.quadrics[j].clone()).collect::<Vec<_>>())).collect();
    boxes?.into_iter().reduce(|a, b| Aabb {
        min: [0, 1, 2].map(|i| a.min[i].min(b.min[i])),
        max: [0, 1, 2].map(|i| a.max[i].max(b.max[i])),
    })
}

fn intersection_box(quadrics: &[ir::Quadric]) -> Option<Aabb> {
    let mut frames = vec![DMat3::IDENTITY];
    for q in quadrics {
        let c = &q.coeffs;
        if !c.is_linear() && (c.xy != 0.0 || c.xz != 0.0 || c.yz != 0.0) {
            frames.push(super::principal::principal(c, false).rotation);
        }
    }
    let boxes =
        frames.iter().filter_map(|r| box_in_frame(quadrics, r)).chain(quadrics.iter().filter_map(ellipsoid_box));
    let b = boxes.reduce(|a, b| Aabb {
        min: [0, 1, 2].map(|i| a.min[i].max(b.min[i])),
        max: [0, 1, 2].map(|i| a.max[i].min(b.max[i])),
    })?;
    // Disjoint boxes mean an empty interior: any small box will do.
    Some(Aabb { min: b.min, max: [0, 1, 2].map(|i| b.max[i].max(b.min[i])) })
}

/// The box interval propagation finds in world axes alone: what a literal
/// object's routine tests. A rotated object gets none here, on purpose:
/// with its box from [`object_box`], transformed.ron's frame measured 21.0
/// against 23.9 ms (`frame_time`, 9 rounds), its objects large on screen;
/// the table, which needs every member bounded, takes the tighter one.
pub fn world_box(object: &ir::Object) -> Option<Aabb> {
    union_of(object, |quadrics| box_in_frame(quadrics, &DMat3::IDENTITY))
}

/// Interval propagation over the object's quadrics written in the frame
/// whose axes are the columns of `r` (u = rᵀp), turned back into a world box.
fn box_in_frame(quadrics: &[ir::Quadric], r: &DMat3) -> Option<Aabb> {
    let to_local = DMat4::from_mat3(r.transpose());
    let local: Vec<ir::Coeffs> = quadrics
        .iter()
        .map(|q| if *r == DMat3::IDENTITY { q.coeffs } else { clean(q.coeffs.transformed(&to_local)) })
        .filter(|c| c.xy == 0.0 && c.xz == 0.0 && c.yz == 0.0)
        .collect();
    let (lo, hi) = propagate(&local)?;
    // Widen by a hair so f32 rounding of the box never clips the surface.
    let pad = |i: usize| 1e-5 * (1.0 + lo[i].abs().max(hi[i].abs())) + 1e-6 * (hi[i] - lo[i]);
    let (lo, hi) =
        (DVec3::from_array([0, 1, 2].map(|i| lo[i] - pad(i))), DVec3::from_array([0, 1, 2].map(|i| hi[i] + pad(i))));
    let (centre, half) = (*r * ((lo + hi) / 2.0), abs(r) * ((hi - lo) / 2.0));
    Some(Aabb { min: (centre - half).to_array(), max: (centre + half).to_array() })
}

/// Terms left by rounding in a rotated frame (a cylinder's zero axis, the
/// cross terms of an axis-aligned shape) set to zero: at most 1e-12 of the
/// largest term of their kind, which the box's padding far exceeds.
fn clean(mut c: ir::Coeffs) -> ir::Coeffs {
    let quad = [c.xx, c.yy, c.zz, c.xy, c.xz, c.yz].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for v in [&mut c.xx, &mut c.yy, &mut c.zz, &mut c.xy, &mut c.xz, &mut c.yz] {
        if v.abs() <= 1e-12 * quad {
            *v = 0.0;
        }
    }
    let lin = [c.x, c.y, c.z].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for v in [&mut c.x, &mut c.y, &mut c.z] {
        if v.abs() <= 1e-12 * lin {
            *v = 0.0;
        }
    }
    c
}

/// The exact box of an ellipsoid, from its shape and placement (no
/// coefficient formed far from the shape's anchor): for the inside of
/// (x − c)ᵀQ(x − c) <= k placed by p = Lx + t, the half extent along axis i
/// is √(k·(L Q⁻¹ Lᵀ)ᵢᵢ).
fn ellipsoid_box(q: &ir::Quadric) -> Option<Aabb> {
    let s = &q.shape;
    let m = s.to_matrix();
    let quad = DMat3::from_mat4(m);
    let (_, scales) = super::principal::symmetric_eigen(quad);
    // Definite beyond rounding: a slab's two zero axes come out of the
    // eigen solver as ±1e-17, which is no ellipsoid.
    if !(scales.min_element() > 1e-9 * scales.max_element()) || q.placement.row(3) != glam::DVec4::W {
        return None;
    }
    let inv = quad.inverse();
    let centre = -(inv * m.col(3).truncate());
    let k = -s.eval(centre);
    if !(k > 0.0) {
        return None;
    }
    let l = DMat3::from_mat4(q.placement);
    let spread = l * inv * l.transpose();
    let half = DVec3::new(spread.x_axis.x, spread.y_axis.y, spread.z_axis.z).map(|v| (k * v).max(0.0).sqrt());
    let c = q.placement.transform_point3(centre);
    let pad = |i: usize| 1e-5 * (1.0 + c[i].abs() + half[i]);
    Some(Aabb { min: [0, 1, 2].map(|i| c[i] - half[i] - pad(i)), max: [0, 1, 2].map(|i| c[i] + half[i] + pad(i)) })
}

fn abs(m: &DMat3) -> DMat3 {
    DMat3::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs())
}

/// Interval propagation over quadrics without cross terms: the finite box
/// (lo, hi) the inside lies in, if every axis ends up bounded.
fn propagate(diagonal: &[ir::Coeffs]) -> Option<([f64; 3], [f64; 3])> {
    let mut lo = [f64::NEG_INFINITY; 3];
    let mut hi = [f64::INFINITY; 3];
    // A few rounds reach the fixed point for the shapes above.
    for _ in 0..4 {
        for q in diagonal {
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
    (0..3).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i]).then_some((lo, hi))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn object(shape: &str, transform: &str) -> ir::Object {
        let source = format!(
            r#"Scene(camera: (eye: (0.0, 0.0, 9.0), look_at: (0.0, 0.0, 0.0)), materials: {{ "m": () }},
            objects: [(name: "o", material: "m", shape: [{shape}], transform: {transform})])"#
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap().objects.remove(0)
    }

    /// Points of the surface found along rays from a point inside, in
    /// many directions, by bisection on the object's own inside test.
    fn surface_points(o: &ir::Object, inside: DVec3) -> Vec<DVec3> {
        let is_in = |p: DVec3| o.quadrics.iter().all(|q| q.coeffs.eval(p) <= 0.0);
        assert!(is_in(inside));
        let mut points = Vec::new();
        for i in 0..400 {
            // A Fibonacci sphere of directions.
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 400.0;
            let phi = i as f64 * 2.399_963_229_728_653;
            let d = DVec3::new((1.0 - z * z).sqrt() * phi.cos(), (1.0 - z * z).sqrt() * phi.sin(), z);
            let (mut a, mut b) = (0.0, 100.0);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if is_in(inside + d * m) { a = m } else { b = m }
            }
            points.push(inside + d * a);
        }
        points
    }

    /// The box holds every surface point, and is at most `slack` wider than
    /// their spread on each axis.
    fn assert_tight(o: &ir::Object, inside: DVec3, slack: f64) {
        let b = object_box(o).expect("bounded");
        let points = surface_points(o, inside);
        for i in 0..3 {
            let lo = points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
            let hi = points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max);
            assert!(b.min[i] <= lo && b.max[i] >= hi, "axis {i}: box {b:?} misses {lo}..{hi}");
            assert!(b.max[i] - b.min[i] <= slack * (hi - lo) + 1e-3, "axis {i}: box {b:?} against {lo}..{hi}");
        }
    }

    #[test]
    fn a_rotated_capped_cylinder_is_bounded_in_its_own_frame() {
        let o = object(
            "Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: 0.3), Slab(normal: (0.0, 1.0, 0.0), min: -0.4, max: 0.4)",
            "(scale: (0.8, 1.1, 0.6), rotate: (35.0, -20.0, 70.0), translate: (2.0, 1.0, -3.0))",
        );
        assert!(o.quadrics[0].coeffs.xy != 0.0, "the cylinder is not axis-aligned in world space");
        // The box of the box in its frame: not the exact box, but close.
        assert_tight(&o, DVec3::new(2.0, 1.0, -3.0), 1.5);
    }

    #[test]
    fn rotated_cones_paraboloids_and_hyperboloids_cut_by_slabs_are_bounded() {
        let cut = "Slab(normal: (0.0, 1.0, 0.0), min: -0.4, max: 0.4)";
        let transform = "(scale: (0.7, 1.0, 0.9), rotate: (-60.0, 15.0, 100.0), translate: (-1.0, 0.5, 2.0))";
        for (shape, inside) in [
            ("Cone(axis: Y, apex: (0.0, 0.4, 0.0), half_angle: 25.0)", DVec3::new(0.0, -0.2, 0.0)),
            ("Paraboloid(axis: Y, vertex: (0.0, -0.4, 0.0), focal: 0.05)", DVec3::new(0.0, 0.2, 0.0)),
            ("Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (0.15, 0.3, 0.15), sheets: 1)", DVec3::ZERO),
        ] {
            let o = object(&format!("{shape}, {cut}"), transform);
            // The local point, placed like the object.
            let t = crate::scene::from_str::<crate::scene::Transform>(transform).unwrap();
            let m = crate::lower::transform_matrix(&t).unwrap();
            assert_tight(&o, m.transform_point3(inside), 2.0);
        }
    }

    #[test]
    fn a_rotated_ellipsoid_gets_its_exact_box() {
        let o = object(
            "Ellipsoid(center: (0.0, 0.0, 0.0), radii: (0.5, 0.35, 0.25))",
            "(rotate: (30.0, 40.0, 50.0), translate: (1.0, 2.0, 3.0))",
        );
        // Half extent along world axis i: |row i of R·diag(radii)|.
        let r = glam::DMat3::from_quat(
            glam::DQuat::from_rotation_z(50f64.to_radians())
                * glam::DQuat::from_rotation_y(40f64.to_radians())
                * glam::DQuat::from_rotation_x(30f64.to_radians()),
        ) * glam::DMat3::from_diagonal(DVec3::new(0.5, 0.35, 0.25));
        let b = object_box(&o).unwrap();
        for i in 0..3 {
            let half = r.row(i).length();
            let centre = [1.0, 2.0, 3.0][i];
            assert!(b.min[i] <= centre - half && b.max[i] >= centre + half, "axis {i}: {b:?}");
            assert!(b.min[i] >= centre - half - 1e-4 && b.max[i] <= centre + half + 1e-4, "axis {i}: {b:?}");
        }
    }

    #[test]
    fn an_infinite_rotated_cylinder_stays_unbounded() {
        let o = object("Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: 0.3)", "(rotate: (35.0, -20.0, 70.0))");
        assert_eq!(object_box(&o), None);
    }
}
