//! Each scene shape as one quadric in its own frame (before transforms).
//!
//! Errors are relative to the shape (`radius`); the caller adds the object.

use super::LowerError;
use super::check::{AXES, direction, number, positive, show, vector};
use super::place::Place;
use crate::ir::Coeffs;
use crate::scene::{Axis, Shape, Vec3};
use glam::{DMat4, DVec3};

fn unit(axis: usize) -> DVec3 {
    let mut e = DVec3::ZERO;
    e[axis] = 1.0;
    e
}

/// Adds Σ over the axes other than `axis` of (p_i/r_i)².
fn radial(q: &mut Coeffs, axis: Axis, radii: DVec3) {
    for i in (0..3).filter(|&i| i != axis.index()) {
        q.add_square(1.0 / (radii[i] * radii[i]), unit(i), 0.0);
    }
}

/// Three radii, each > 0.
fn radii(place: &Place, r: Vec3) -> Result<DVec3, LowerError> {
    let r = vector(place, r)?;
    for i in 0..3 {
        let component = place.component(i);
        if r[i] <= 0.0 {
            return Err(component.error(format!("{} is {}; every radius must be > 0", AXES[i], show(r[i]))));
        }
        positive(&component, r[i])?;
    }
    Ok(r)
}

/// The quadric of `shape`, without its transform.
pub fn shape_coeffs(shape: &Shape) -> Result<Coeffs, LowerError> {
    let (q, anchor) = shape_form(shape)?;
    Ok(if anchor == DVec3::ZERO { q } else { q.transformed(&DMat4::from_translation(anchor)) })
}

/// The quadric of `shape` about its anchor (a centre, apex or vertex; for a
/// slab the point of its middle plane nearest the origin), and that anchor:
/// the shape is the quadric moved by the anchor. Lowering composes the
/// anchor into the placement, so that a large centre is never squared.
pub fn shape_form(shape: &Shape) -> Result<(Coeffs, DVec3), LowerError> {
    let at = |field: &'static str| Place::root().field(field);
    let mut q = Coeffs::default();
    let mut anchor = DVec3::ZERO;
    match *shape {
        Shape::Sphere { center, radius, .. } => {
            anchor = vector(&at("center"), center)?;
            let r = positive(&at("radius"), radius)?;
            for i in 0..3 {
                q.add_square(1.0, unit(i), 0.0);
            }
            q.c -= r * r;
        }
        Shape::Ellipsoid { center, radii: r, .. } => {
            anchor = vector(&at("center"), center)?;
            let r = radii(&at("radii"), r)?;
            for i in 0..3 {
                q.add_square(1.0 / (r[i] * r[i]), unit(i), 0.0);
            }
            q.c -= 1.0;
        }
        Shape::Cylinder { axis, center, radius, .. } => {
            anchor = vector(&at("center"), center)?;
            let r = positive(&at("radius"), radius)?;
            radial(&mut q, axis, DVec3::ONE);
            q.c -= r * r;
        }
        Shape::Cone { axis, apex, half_angle, .. } => {
            anchor = vector(&at("apex"), apex)?;
            let angle = number(&at("half_angle"), half_angle)?;
            if !(angle > 0.0 && angle < 90.0) {
                return Err(at("half_angle").error(format!("{} is outside (0, 90) degrees", show(angle))));
            }
            let k = axis.index();
            radial(&mut q, axis, DVec3::ONE);
            let slope = angle.to_radians().tan();
            q.add_square(-slope * slope, unit(k), 0.0);
        }
        Shape::Paraboloid { axis, vertex, focal, .. } => {
            anchor = vector(&at("vertex"), vertex)?;
            let f = positive(&at("focal"), focal)?;
            let k = axis.index();
            radial(&mut q, axis, DVec3::ONE);
            q.add_linear(unit(k) * (-4.0 * f), 0.0);
        }
        Shape::Hyperboloid { axis, center, radii: r, sheets, .. } => {
            anchor = vector(&at("center"), center)?;
            let r = radii(&at("radii"), r)?;
            let k = axis.index();
            radial(&mut q, axis, r);
            q.add_square(-1.0 / (r[k] * r[k]), unit(k), 0.0);
            q.c += match sheets {
                1 => -1.0,
                2 => 1.0,
                n => return Err(at("sheets").error(format!("{n} must be 1 or 2"))),
            };
        }
        Shape::Plane { normal, offset, .. } => {
            // Not normalised: f = n·p − offset keeps the plane the user wrote.
            direction(&at("normal"), normal)?;
            let n = vector(&at("normal"), normal)?;
            q.add_linear(n, -number(&at("offset"), offset)?);
        }
        Shape::Slab { normal, min, max, .. } => {
            direction(&at("normal"), normal)?;
            let n = vector(&at("normal"), normal)?;
            let (lo, hi) = (number(&at("min"), min)?, number(&at("max"), max)?);
            if lo >= hi {
                let problem = if lo == hi { "so the slab has no thickness" } else { "so the slab is empty" };
                let message = format!("min {} is not below max {}, {problem}", show(lo), show(hi));
                return Err(at("min").error(message).also(&at("max"), "max"));
            }
            // (n·p − lo)(n·p − hi) = (n·p − m)² − h², m the middle, h the half-width.
            // The anchor a = n·middle/|n|² has n·a = middle.
            let (middle, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
            anchor = n * (middle / n.length_squared());
            q.add_square(1.0, n, 0.0);
            q.c -= half * half;
        }
        Shape::Quadric { xx, yy, zz, xy, xz, yz, x, y, z, c, .. } => {
            let names = ["xx", "yy", "zz", "xy", "xz", "yz", "x", "y", "z", "c"];
            let values = [xx, yy, zz, xy, xz, yz, x, y, z, c];
            for (name, v) in names.into_iter().zip(values) {
                number(&at(name), v)?;
            }
            q = Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c };
        }
        Shape::Matrix(ref rows) => {
            let whole = Place::root().component(0);
            if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
                return Err(whole.error("the matrix must have 4 rows of 4 numbers"));
            }
            for (r, row) in rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    let entry = whole.component(r).component(c);
                    number(&entry, *v)
                        .map_err(|e| entry.error(format!("row {}, column {}: {}", r + 1, c + 1, e.message)))?;
                }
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
    Ok((q, anchor))
}
