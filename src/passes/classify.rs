//! Classify: the cheapest exact intersection routine for each quadric.

use super::PassEntry;
use crate::ir::{self, Coeffs};
use glam::DVec3;

/// The routine a quadric is intersected with, with the constants it needs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "form")]
pub enum Form {
    /// No quadratic terms: a half-space, one division.
    Plane,
    /// s·(|p − c|² − r²): the geometric sphere form.
    Sphere {
        /// c, in world space.
        center: [f64; 3],
        /// r², > 0.
        radius_sq: f64,
        /// s, the common coefficient of x², y² and z², > 0.
        scale: f64,
    },
    /// s·((n·p − m)² − h²), s > 0: the interval between two planes.
    Slab {
        /// n, a unit vector.
        normal: [f64; 3],
        /// m: the value of n·p on the middle plane.
        middle: f64,
        /// h >= 0: half the distance between the two planes.
        half: f64,
    },
    /// No cross terms: the axis-aligned quadratic (zero terms folded).
    AxisAligned,
    /// The full ten-coefficient form.
    General,
}

impl Form {
    /// The routine in words, for `inspect` and the pass log.
    pub fn describe(&self) -> &'static str {
        match self {
            Form::Plane => "plane: one division",
            Form::Sphere { .. } => "sphere: geometric form",
            Form::Slab { .. } => "slab: interval between two planes",
            Form::AxisAligned => "axis-aligned quadratic: no cross terms",
            Form::General => "general quadratic: all ten coefficients",
        }
    }
}

pub(super) fn classify(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Vec<Vec<Form>> {
    let mut next = 0;
    module
        .objects
        .iter()
        .map(|object| {
            object
                .quadrics
                .iter()
                .map(|q| {
                    let form = if enabled { form_of(&q.coeffs) } else { Form::General };
                    if enabled {
                        log.push(PassEntry {
                            pass: "classify",
                            subject: format!("q{next} ({} of \"{}\")", q.source, object.name),
                            decision: form.describe().into(),
                        });
                    }
                    next += 1;
                    form
                })
                .collect()
        })
        .collect()
}

/// Reads the form off the coefficients (not the shape name), so a slab or
/// sphere stays one after any transform.
pub fn form_of(q: &Coeffs) -> Form {
    if q.is_linear() {
        return Form::Plane;
    }
    let cross = q.xy != 0.0 || q.xz != 0.0 || q.yz != 0.0;
    if !cross && q.xx == q.yy && q.yy == q.zz && q.xx > 0.0 {
        let s = q.xx;
        let center = -DVec3::new(q.x, q.y, q.z) / (2.0 * s);
        let radius_sq = center.length_squared() - q.c / s;
        if radius_sq > 0.0 {
            return Form::Sphere { center: center.to_array(), radius_sq, scale: s };
        }
    }
    if let Some(slab) = slab_form(q) {
        return slab;
    }
    if cross { Form::General } else { Form::AxisAligned }
}

/// s·((u·p − m)² − h²) with s > 0 and u a unit vector: the quadratic part is
/// s·u·uᵀ (rank one) and the linear part is parallel to u.
fn slab_form(q: &Coeffs) -> Option<Form> {
    let m = q.to_matrix();
    let quad = glam::DMat3::from_cols(m.col(0).truncate(), m.col(1).truncate(), m.col(2).truncate());
    let s = quad.x_axis.x + quad.y_axis.y + quad.z_axis.z; // trace = s for s·u·uᵀ
    if !(s > 0.0) {
        return None;
    }
    // The column with the largest diagonal entry is s·u_k·u.
    let k = (0..3).max_by(|&a, &b| quad.col(a)[a].total_cmp(&quad.col(b)[b]))?;
    let u = quad.col(k) / (s * quad.col(k)[k]).sqrt();
    let u = u * quad.col(k)[k].signum().max(0.0);
    let rank_one = (0..3).all(|c| (quad.col(c) - u * (s * u[c])).abs().max_element() <= 1e-12 * s);
    let l = m.col(3).truncate();
    if !rank_one || (l - u * l.dot(u)).abs().max_element() > 1e-12 * (1.0 + l.length()) {
        return None;
    }
    let middle = -l.dot(u) / s;
    let half_sq = middle * middle - q.c / s;
    (half_sq >= 0.0).then(|| Form::Slab { normal: u.to_array(), middle, half: half_sq.sqrt() })
}
