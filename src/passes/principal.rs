//! A quadric in its principal frame, computed in f64 at compile time:
//! f(p) = Σ λᵢuᵢ² + 2·l·u + c with u = Rᵀ(p − centre), l non-zero only along
//! axes where λᵢ = 0, and the centre chosen so that f is formed from small
//! numbers near the quadric. The shader's `span_centred` then forms the
//! discriminant without the cancellation of f summed term by term far from
//! the frame origin: the generalisation of the Hearn–Baker sphere test.

use crate::ir::Coeffs;
use glam::{DMat3, DVec3};

/// The quadric in its principal frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Principal {
    /// Columns are the principal axes (R); the identity for axis-aligned quadrics.
    pub rotation: DMat3,
    /// λ, the quadratic coefficient along each principal axis.
    pub scales: DVec3,
    /// Where u = 0, in the quadric's frame.
    pub centre: DVec3,
    /// l in the principal frame, non-zero only where λᵢ = 0.
    pub linear: DVec3,
    /// f(centre).
    pub constant: f64,
}

/// Eigenvalues below this share of the largest are taken as zero.
const ZERO_EIGENVALUE: f64 = 1e-12;

/// The principal frame of `q`; `axis_aligned` promises no cross terms, so
/// the axes are the coordinate axes and no rotation is applied.
pub fn principal(q: &Coeffs, axis_aligned: bool) -> Principal {
    let quadratic = DMat3::from_cols(
        DVec3::new(q.xx, q.xy / 2.0, q.xz / 2.0),
        DVec3::new(q.xy / 2.0, q.yy, q.yz / 2.0),
        DVec3::new(q.xz / 2.0, q.yz / 2.0, q.zz),
    );
    let (rotation, mut scales) =
        if axis_aligned { (DMat3::IDENTITY, DVec3::new(q.xx, q.yy, q.zz)) } else { symmetric_eigen(quadratic) };
    let largest = scales.abs().max_element();
    let linear_world = DVec3::new(q.x, q.y, q.z) / 2.0;
    let l = rotation.transpose() * linear_world;
    let mut centre_local = DVec3::ZERO;
    let mut linear = DVec3::ZERO;
    // A linear term this small against the largest is rounding left by the
    // rotation (a cylinder's axis), not a paraboloid's.
    let linear_floor = ZERO_EIGENVALUE * l.abs().max_element();
    for i in 0..3 {
        if scales[i].abs() <= ZERO_EIGENVALUE * largest {
            scales[i] = 0.0;
            linear[i] = if l[i].abs() > linear_floor { l[i] } else { 0.0 };
        } else {
            centre_local[i] = -l[i] / scales[i];
        }
    }
    // Along the axis with the largest remaining linear term (a paraboloid's
    // axis), move the centre to where f = 0: the vertex.
    let value = |centre_local: DVec3| q.eval(rotation * centre_local);
    let k = (0..3).max_by(|&i, &j| linear[i].abs().total_cmp(&linear[j].abs())).unwrap_or(0);
    if linear[k] != 0.0 {
        centre_local[k] -= value(centre_local) / (2.0 * linear[k]);
    }
    Principal { rotation, scales, centre: rotation * centre_local, linear, constant: value(centre_local) }
}

/// Largest cancellation, λmax·|eye − centre|² / |f(eye)|, at which the
/// principal form is used: beyond it the eye sits close to the surface of a
/// quadric large against its distance, where f formed about the centre
/// cancels and the frame-origin form (f(eye) an exact literal) is better.
/// Secondary rays bound it: they start on surfaces off by an offset
/// proportional to their distance from the eye (SCALED_OFFSET·|p|), while
/// the principal form's rounding of f there is 2⁻²⁴·λ|u|² whatever that
/// distance, so near the eye it passes the offset's own change of f once
/// the cancellation passes SCALED_OFFSET·2²⁴ ≈ 170: reflections came out
/// speckled at 347 (a paraboloid 0.04 from the eye, tests/differential.rs).
/// 30 keeps a margin.
const MAX_CANCELLATION_AT_EYE: f64 = 30.0;

/// Whether the principal-frame routine pays for rays from `eye` (the
/// primary rays, most of the work): the quadric is small or far against
/// the eye's distance from its surface.
pub fn pays_from(q: &Coeffs, eye: DVec3) -> bool {
    let pr = principal(q, q.xy == 0.0 && q.xz == 0.0 && q.yz == 0.0);
    let u = pr.rotation.transpose() * (eye - pr.centre);
    // Only axes with a quadratic term enter f.
    let curved = DVec3::select(pr.scales.cmpne(DVec3::ZERO), u, DVec3::ZERO);
    let size = pr.scales.abs().max_element() * curved.length_squared();
    size <= MAX_CANCELLATION_AT_EYE * q.eval(eye).abs()
}

/// Eigenvectors (columns) and eigenvalues of a symmetric matrix, by cyclic
/// Jacobi rotations: exact to f64 rounding for 3×3.
// Each rotation updates two columns (or rows) together, by index.
#[allow(clippy::needless_range_loop)]
pub(super) fn symmetric_eigen(m: DMat3) -> (DMat3, DVec3) {
    let mut a = m.to_cols_array_2d(); // a[col][row], symmetric
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    for _sweep in 0..50 {
        let off = a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[2][1] * a[2][1];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for (p, r) in [(0, 1), (0, 2), (1, 2)] {
            if a[r][p] == 0.0 {
                continue;
            }
            let theta = (a[r][r] - a[p][p]) / (2.0 * a[r][p]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
            // A ← Jᵀ A J with J the rotation in the (p, r) plane.
            for k in 0..3 {
                let (akp, akr) = (a[p][k], a[r][k]);
                a[p][k] = c * akp - s * akr;
                a[r][k] = s * akp + c * akr;
            }
            for k in 0..3 {
                let (apk, ark) = (a[k][p], a[k][r]);
                a[k][p] = c * apk - s * ark;
                a[k][r] = s * apk + c * ark;
            }
            for k in 0..3 {
                let (vkp, vkr) = (v[p][k], v[r][k]);
                v[p][k] = c * vkp - s * vkr;
                v[r][k] = s * vkp + c * vkr;
            }
        }
    }
    (DMat3::from_cols_array_2d(&v), DVec3::new(a[0][0], a[1][1], a[2][2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xx, yy, zz, xy, xz, yz, x, y, z, c.
    fn coeffs([xx, yy, zz, xy, xz, yz, x, y, z, c]: [f64; 10]) -> Coeffs {
        Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c }
    }

    /// f at p from the principal form, for comparison with Coeffs::eval.
    fn eval(pr: &Principal, p: DVec3) -> f64 {
        let u = pr.rotation.transpose() * (p - pr.centre);
        (pr.scales * u).dot(u) + 2.0 * pr.linear.dot(u) + pr.constant
    }

    #[test]
    fn the_principal_form_is_the_same_function() {
        let cases = [
            coeffs([2.0, 3.0, 5.0, 0.7, -0.4, 1.1, 0.3, -2.0, 4.0, -7.0]), // general, definite
            coeffs([1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0]),  // saddle: one zero axis, linear term
            coeffs([1.0, 1.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, -0.25]),  // cylinder-like, rotated
            coeffs([1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -4.0, 0.0, 2.0]),   // paraboloid along y
        ];
        // A rotated cylinder 40 away: its constant must stay -r², not pick up
        // the rotation's rounding along the axis.
        let (c30, s30) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let axis_free = |p: DVec3| {
            // x'² + z'² − r² with x' = c·x + s·y about the point (0.12, 0.05, −40).
            let q = p - DVec3::new(0.12, 0.05, -40.0);
            let x = c30 * q.x + s30 * q.y;
            x * x + q.z * q.z - 0.015 * 0.015
        };
        let rod = coeffs([
            c30 * c30,
            s30 * s30,
            1.0,
            2.0 * c30 * s30,
            0.0,
            0.0,
            -2.0 * (c30 * c30 * 0.12 + c30 * s30 * 0.05),
            -2.0 * (s30 * s30 * 0.05 + c30 * s30 * 0.12),
            80.0,
            axis_free(DVec3::ZERO),
        ]);
        let pr = principal(&rod, false);
        assert!((pr.constant + 0.015 * 0.015).abs() < 1e-9, "constant {}", pr.constant);
        assert!((eval(&pr, DVec3::new(0.1, 0.2, -39.0)) - axis_free(DVec3::new(0.1, 0.2, -39.0))).abs() < 1e-9);
        let points = [DVec3::new(0.3, -1.2, 2.0), DVec3::new(40.0, 3.0, -17.0), DVec3::ZERO];
        for q in cases {
            for axis_aligned in [false, q.xy == 0.0 && q.xz == 0.0 && q.yz == 0.0] {
                let pr = principal(&q, axis_aligned);
                for p in points {
                    let (want, got) = (q.eval(p), eval(&pr, p));
                    assert!((want - got).abs() <= 1e-9 * (1.0 + want.abs()), "{q:?} at {p}: {want} vs {got}");
                }
                let r = pr.rotation;
                assert!((r.transpose() * r - DMat3::IDENTITY).to_cols_array().iter().all(|e| e.abs() < 1e-12));
            }
        }
    }

    #[test]
    fn a_paraboloid_is_centred_on_its_vertex() {
        // y >= x² + z² moved to (10, 20, 30): f = (x−10)² + (z−30)² − (y−20).
        let q = coeffs([1.0, 0.0, 1.0, 0.0, 0.0, 0.0, -20.0, -1.0, -60.0, 100.0 + 900.0 + 20.0]);
        let pr = principal(&q, true);
        assert!((pr.centre - DVec3::new(10.0, 20.0, 30.0)).length() < 1e-9, "{}", pr.centre);
        assert!(pr.constant.abs() < 1e-9);
    }
}
