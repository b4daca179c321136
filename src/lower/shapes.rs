//! Each scene shape as one quadric in its own frame (before transforms).

use crate::ir::Coeffs;
use crate::scene::{Axis, Shape, Vec3};
use glam::DVec3;

type ShapeError = (&'static str, String);

fn v(field: &'static str, t: Vec3) -> Result<DVec3, ShapeError> {
    let p = DVec3::new(t.0, t.1, t.2);
    if p.is_finite() { Ok(p) } else { Err((field, "every component must be a finite number".into())) }
}

fn num(field: &'static str, x: f64) -> Result<f64, ShapeError> {
    if x.is_finite() { Ok(x) } else { Err((field, format!("{x} is not a finite number"))) }
}

fn positive(field: &'static str, x: f64) -> Result<f64, ShapeError> {
    let x = num(field, x)?;
    if x > 0.0 { Ok(x) } else { Err((field, format!("{x} must be > 0"))) }
}

fn normal(field: &'static str, t: Vec3) -> Result<DVec3, ShapeError> {
    let n = v(field, t)?;
    if n.length() > 1e-12 { Ok(n) } else { Err((field, "the normal must have non-zero length".into())) }
}

fn unit(axis: usize) -> DVec3 {
    let mut e = DVec3::ZERO;
    e[axis] = 1.0;
    e
}

/// Adds Σ over the axes other than `axis` of ((p_i − c_i)/r_i)².
fn radial(q: &mut Coeffs, axis: Axis, center: DVec3, radii: DVec3) {
    for i in (0..3).filter(|&i| i != axis.index()) {
        q.add_square(1.0 / (radii[i] * radii[i]), unit(i), -center[i]);
    }
}

/// The quadric of `shape`, without its transform.
pub fn shape_coeffs(shape: &Shape) -> Result<Coeffs, ShapeError> {
    let mut q = Coeffs::default();
    match *shape {
        Shape::Sphere { center, radius, .. } => {
            let c = v("center", center)?;
            let r = positive("radius", radius)?;
            for i in 0..3 {
                q.add_square(1.0, unit(i), -c[i]);
            }
            q.c -= r * r;
        }
        Shape::Ellipsoid { center, radii, .. } => {
            let c = v("center", center)?;
            let r = v("radii", radii)?;
            if r.min_element() <= 0.0 {
                return Err(("radii", "every radius must be > 0".into()));
            }
            for i in 0..3 {
                q.add_square(1.0 / (r[i] * r[i]), unit(i), -c[i]);
            }
            q.c -= 1.0;
        }
        Shape::Cylinder { axis, center, radius, .. } => {
            let c = v("center", center)?;
            let r = positive("radius", radius)?;
            radial(&mut q, axis, c, DVec3::ONE);
            q.c -= r * r;
        }
        Shape::Cone { axis, apex, half_angle, .. } => {
            let a = v("apex", apex)?;
            let angle = num("half_angle", half_angle)?;
            if !(angle > 0.0 && angle < 90.0) {
                return Err(("half_angle", format!("{angle} is outside (0, 90) degrees")));
            }
            let k = axis.index();
            radial(&mut q, axis, a, DVec3::ONE);
            let slope = angle.to_radians().tan();
            q.add_square(-slope * slope, unit(k), -a[k]);
        }
        Shape::Paraboloid { axis, vertex, focal, .. } => {
            let vtx = v("vertex", vertex)?;
            let f = positive("focal", focal)?;
            let k = axis.index();
            radial(&mut q, axis, vtx, DVec3::ONE);
            q.add_linear(unit(k) * (-4.0 * f), 4.0 * f * vtx[k]);
        }
        Shape::Hyperboloid { axis, center, radii, sheets, .. } => {
            let c = v("center", center)?;
            let r = v("radii", radii)?;
            if r.min_element() <= 0.0 {
                return Err(("radii", "every radius must be > 0".into()));
            }
            let k = axis.index();
            radial(&mut q, axis, c, r);
            q.add_square(-1.0 / (r[k] * r[k]), unit(k), -c[k]);
            q.c += match sheets {
                1 => -1.0,
                2 => 1.0,
                n => return Err(("sheets", format!("{n} must be 1 or 2"))),
            };
        }
        Shape::Plane { normal: n, offset, .. } => {
            let n = normal("normal", n)?;
            q.add_linear(n, -num("offset", offset)?);
        }
        Shape::Slab { normal: n, min, max, .. } => {
            let n = normal("normal", n)?;
            let (lo, hi) = (num("min", min)?, num("max", max)?);
            if lo > hi {
                return Err(("min", format!("min {lo} is greater than max {hi}")));
            }
            // (n·p − lo)(n·p − hi) = (n·p − m)² − h², m the middle, h the half-width.
            let (middle, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
            q.add_square(1.0, n, -middle);
            q.c -= half * half;
        }
        Shape::Quadric { xx, yy, zz, xy, xz, yz, x, y, z, c, .. } => {
            q = Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c };
            if q.to_array().iter().any(|v| !v.is_finite()) {
                return Err(("", "every coefficient must be a finite number".into()));
            }
        }
        Shape::Matrix(ref rows) => {
            if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
                return Err(("", "the matrix must have 4 rows of 4 numbers".into()));
            }
            if rows.iter().flatten().any(|v| !v.is_finite()) {
                return Err(("", "every matrix entry must be a finite number".into()));
            }
            let mut array = [[0.0; 4]; 4];
            for (r, row) in rows.iter().enumerate() {
                array[r].copy_from_slice(row);
            }
            // RON rows are rows; glam matrices are built from columns.
            let m = glam::DMat4::from_cols_array_2d(&array).transpose();
            q = Coeffs::from_matrix(&m);
        }
    }
    Ok(q)
}
