//! Whether an object's interior (the points where every quadric's f <= 0)
//! is provably empty: such an object compiles but draws nothing, which is
//! almost always a mistake (a slab that misses its sphere).
//!
//! The test is sufficient, not complete: `true` is a proof, `false` only
//! means none was found. It proves emptiness when
//! - one quadric is empty on its own: a positive constant, or a
//!   positive-definite form whose minimum is above zero;
//! - the insides of single-axis quadrics (axis-aligned slabs, planes,
//!   ellipsoid-like boxes) leave an empty interval on some axis;
//! - a finite box holds the interior (from the positive-definite quadrics and
//!   the single-axis intervals) and splitting it, box by box, shows on every
//!   piece some quadric whose lower bound there is above zero. The bound is
//!   the centred form f(c) + ∇f(c)·δ + δᵀQδ over |δᵢ| <= hᵢ, which tightens
//!   quadratically as boxes shrink. The search stops at [`BUDGET`] boxes or as
//!   soon as a box centre lies inside every quadric.

use crate::ir::Coeffs;
use glam::{DMat3, DVec3};

/// Boxes examined per object before giving up.
const BUDGET: usize = 4096;

/// A closed box, possibly unbounded on some axes.
#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: DVec3,
    hi: DVec3,
}

pub(crate) fn provably_empty(quadrics: &[Coeffs]) -> bool {
    if quadrics.iter().any(empty_alone) {
        return true;
    }
    let mut bounds = Aabb { lo: DVec3::NEG_INFINITY, hi: DVec3::INFINITY };
    for q in quadrics {
        if let Some(b) = ellipsoid_box(q).or_else(|| axis_interval(q)) {
            bounds = Aabb { lo: bounds.lo.max(b.lo), hi: bounds.hi.min(b.hi) };
        }
    }
    if (0..3).any(|i| bounds.lo[i] > bounds.hi[i]) {
        return true;
    }
    bounds.lo.is_finite() && bounds.hi.is_finite() && boxes_all_excluded(quadrics, bounds)
}

/// Q as a symmetric matrix and b with f(p) = pᵀQp + 2b·p + c.
fn form(q: &Coeffs) -> (DMat3, DVec3) {
    let h = 0.5;
    let m = DMat3::from_cols(
        DVec3::new(q.xx, h * q.xy, h * q.xz),
        DVec3::new(h * q.xy, q.yy, h * q.yz),
        DVec3::new(h * q.xz, h * q.yz, q.zz),
    );
    (m, DVec3::new(q.x, q.y, q.z) * h)
}

/// Q positive definite, by Sylvester's criterion (leading minors > 0) with
/// margins far above rounding error, so that the rank-one form of a rotated
/// slab, whose minors are zero up to rounding, is never taken for one.
fn positive_definite(m: &DMat3) -> bool {
    let (a, b) = (m.x_axis, m.y_axis);
    let s = m.to_cols_array().iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    let margin = 1e-9;
    a.x > margin * s && a.x * b.y - a.y * b.x > margin * s * s && m.determinant() > margin * s * s * s
}

fn empty_alone(q: &Coeffs) -> bool {
    let only_constant = q.to_array()[..9].iter().all(|v| *v == 0.0);
    if only_constant {
        return q.c > 0.0;
    }
    let (m, b) = form(q);
    // The minimum of a positive-definite form is c − bᵀQ⁻¹b.
    let k = b.dot(m.inverse() * b);
    positive_definite(&m) && q.c - k > 1e-6 * (q.c.abs() + k.abs())
}

/// The box of a positive-definite quadric's inside: centre −Q⁻¹b, half
/// extents √(k·(Q⁻¹)ᵢᵢ) with k = bᵀQ⁻¹b − c.
fn ellipsoid_box(q: &Coeffs) -> Option<Aabb> {
    let (m, b) = form(q);
    if !positive_definite(&m) {
        return None;
    }
    let inverse = m.inverse();
    let center = -(inverse * b);
    let k = b.dot(inverse * b) - q.c;
    let diagonal = DVec3::new(inverse.x_axis.x, inverse.y_axis.y, inverse.z_axis.z);
    let half = (diagonal * k.max(0.0)).map(f64::sqrt) * (1.0 + 1e-6) + DVec3::splat(1e-9);
    Some(Aabb { lo: center - half, hi: center + half })
}

/// The inside of a quadric in one coordinate only (a·t² + l·t + c <= 0),
/// when that inside is an interval or a half-line.
fn axis_interval(q: &Coeffs) -> Option<Aabb> {
    let v = q.to_array();
    let (squares, crosses, linear) = (&v[0..3], &v[3..6], &v[6..9]);
    if crosses.iter().any(|x| *x != 0.0) {
        return None;
    }
    let axis = (0..3).find(|&i| squares[i] != 0.0 || linear[i] != 0.0)?;
    if (0..3).any(|i| i != axis && (squares[i] != 0.0 || linear[i] != 0.0)) {
        return None;
    }
    let (a, l, c) = (squares[axis], linear[axis], q.c);
    let (lo, hi) = if a == 0.0 {
        let root = -c / l;
        if l > 0.0 { (f64::NEG_INFINITY, root) } else { (root, f64::INFINITY) }
    } else if a > 0.0 {
        let disc = l * l - 4.0 * a * c;
        if disc < 0.0 {
            (f64::INFINITY, f64::NEG_INFINITY)
        } else {
            let s = disc.sqrt();
            ((-l - s) / (2.0 * a), (-l + s) / (2.0 * a))
        }
    } else {
        return None; // the outside of an interval: not a box
    };
    let slack = 1e-9 * (lo.abs().max(hi.abs()).min(1e300)) + 1e-12;
    let mut b = Aabb { lo: DVec3::NEG_INFINITY, hi: DVec3::INFINITY };
    b.lo[axis] = lo - slack;
    b.hi[axis] = hi + slack;
    Some(b)
}

/// Branch and bound over `start`: true when every piece is excluded.
fn boxes_all_excluded(quadrics: &[Coeffs], start: Aabb) -> bool {
    let mut stack = vec![start];
    let mut examined = 0;
    while let Some(b) = stack.pop() {
        examined += 1;
        if examined > BUDGET {
            return false;
        }
        let center = (b.lo + b.hi) * 0.5;
        let half = (b.hi - b.lo) * 0.5;
        if quadrics.iter().any(|q| excludes(q, center, half)) {
            continue;
        }
        if quadrics.iter().all(|q| q.eval(center) <= 0.0) {
            return false; // a point inside every quadric
        }
        let axis = if half.x >= half.y && half.x >= half.z {
            0
        } else if half.y >= half.z {
            1
        } else {
            2
        };
        let (mut left, mut right) = (b, b);
        left.hi[axis] = center[axis];
        right.lo[axis] = center[axis];
        stack.push(left);
        stack.push(right);
    }
    true
}

/// Whether f > 0 on the whole box centre ± half, with a margin for rounding.
fn excludes(q: &Coeffs, center: DVec3, half: DVec3) -> bool {
    let gradient = 2.0 * q.half_gradient(center);
    let value = q.eval(center);
    let squares = DVec3::new(q.xx, q.yy, q.zz);
    let h2 = half * half;
    let linear = gradient.abs().dot(half);
    let square_low = squares.min(DVec3::ZERO).dot(h2);
    let cross = q.xy.abs() * half.x * half.y + q.xz.abs() * half.x * half.z + q.yz.abs() * half.y * half.z;
    let lower = value - linear + square_low - cross;
    let scale = value.abs() + linear + squares.abs().dot(h2) + cross;
    lower > 1e-9 * scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lower::{shape_coeffs, transform_matrix};
    use crate::scene::Shape;

    fn shapes(ron: &str) -> Vec<Coeffs> {
        let shapes: Vec<Shape> = crate::scene::from_str(ron).unwrap();
        shapes
            .iter()
            .map(|s| shape_coeffs(s).unwrap().transformed(&transform_matrix(&s.transform()).unwrap()))
            .collect()
    }

    #[test]
    fn disjoint_shapes_are_proved_empty() {
        // A slab beside the sphere, axis-aligned and tilted.
        assert!(provably_empty(&shapes(
            "[Sphere(center: (0.0, 0.0, 0.0), radius: 1.0), Slab(normal: (0.0, 1.0, 0.0), min: 2.0, max: 3.0)]"
        )));
        assert!(provably_empty(&shapes(
            "[Sphere(center: (0.0, 0.0, 0.0), radius: 1.0), Slab(normal: (1.0, 1.0, 0.0), min: 1.5, max: 3.0)]"
        )));
        assert!(provably_empty(&shapes(
            "[Sphere(center: (0.0, 0.0, 0.0), radius: 1.0), Sphere(center: (2.5, 0.0, 0.0), radius: 1.0)]"
        )));
        // Two axis-aligned slabs, no bounded shape at all.
        assert!(provably_empty(&shapes(
            "[Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: 1.0), Slab(normal: (0.0, 1.0, 0.0), min: 2.0, max: 3.0)]"
        )));
        assert!(provably_empty(&shapes("[Quadric(c: 1.0)]")));
        assert!(provably_empty(&shapes("[Quadric(xx: 1.0, yy: 1.0, zz: 1.0, c: 1.0)]")));
    }

    #[test]
    fn overlapping_and_unbounded_shapes_are_not() {
        for ron in [
            "[Sphere(center: (0.0, 1.0, 0.0), radius: 1.0), Slab(normal: (0.0, 0.0, 1.0), min: -0.35, max: 0.35)]",
            "[Sphere(center: (0.0, 0.0, 0.0), radius: 1.0), Sphere(center: (1.9, 0.0, 0.0), radius: 1.0)]",
            "[Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: 0.4), Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: 2.0)]",
            "[Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]",
            "[Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (1.0, 1.0, 1.0), sheets: 2)]",
            "[Cone(axis: Y, apex: (0.0, 0.0, 0.0), half_angle: 30.0), Sphere(center: (0.0, 3.0, 0.0), radius: 0.1)]",
            "[Quadric(c: -1.0)]",
        ] {
            assert!(!provably_empty(&shapes(ron)), "{ron}");
        }
    }
}
