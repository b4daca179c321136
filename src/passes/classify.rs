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

/// The span fields of a quadric's crossings: a plane crosses a line once
/// (its span is a half-line from `lo`), every other form up to twice.
pub const ONE_ROOT: &[&str] = &["lo"];
/// See [`ONE_ROOT`].
pub const TWO_ROOTS: &[&str] = &["lo", "hi"];

impl Form {
    /// The span fields holding its crossings with a ray, which the object's
    /// routine tests as candidates.
    pub fn roots(&self) -> &'static [&'static str] {
        if *self == Form::Plane { ONE_ROOT } else { TWO_ROOTS }
    }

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

    /// The routine of a quadric of this form, traced in its centred frame
    /// where it has a `principal` one: what its WGSL comment and `inspect`
    /// say.
    pub fn routine(&self, principal: Option<&super::Principal>) -> &'static str {
        match (self, principal) {
            (Form::AxisAligned, Some(_)) => "axis-aligned quadratic, centred in f64; discriminant from u × d",
            (Form::General, Some(_)) => {
                "general quadratic in its principal frame (f64 eigenvectors), centred; discriminant from u × d"
            }
            _ => self.describe(),
        }
    }
}

pub(super) fn classify(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Vec<Vec<Form>> {
    (module.objects.iter().zip(module.quadric_ids()))
        .map(|(object, ids)| {
            (object.quadrics.iter().zip(ids))
                .map(|(q, id)| {
                    let form = if enabled { quadric_form(q) } else { Form::General };
                    if enabled {
                        log.push(PassEntry {
                            pass: "classify",
                            subject: format!("q{id} ({} of \"{}\")", q.source, object.name),
                            decision: form.describe().into(),
                        });
                    }
                    form
                })
                .collect()
        })
        .collect()
}

/// The form of a placed quadric. A sphere moved by a similarity (rotation,
/// uniform scale, translation) is a sphere (Hearn–Baker's routine applies),
/// and its centre and radius come from the placement in f64, not from
/// coefficients whose rounding would make x², y² and z² differ in the last
/// bit. Everything else is read off the coefficients ([`form_of`]).
pub fn quadric_form(q: &ir::Quadric) -> Form {
    if let Form::Sphere { center, radius_sq, scale } = form_of(&q.shape)
        && let Some(k2) = similarity_scale(&q.placement)
    {
        let centre = q.placement.transform_point3(DVec3::from_array(center));
        return Form::Sphere { center: centre.to_array(), radius_sq: radius_sq * k2, scale: scale / k2 };
    }
    form_of(&q.coeffs)
}

/// k² when the linear part M of `m` is k times a rotation (or reflection):
/// MᵀM = k²·I to f64 rounding, and nothing projective.
fn similarity_scale(m: &glam::DMat4) -> Option<f64> {
    if m.row(3) != glam::DVec4::W {
        return None;
    }
    let l = glam::DMat3::from_mat4(*m);
    let g = l.transpose() * l;
    let k2 = (g.x_axis.x + g.y_axis.y + g.z_axis.z) / 3.0;
    let off =
        (g - glam::DMat3::from_diagonal(DVec3::splat(k2))).to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    (k2 > 0.0 && off <= 1e-12 * k2).then_some(k2)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn quadrics(shape: &str, transform: &str) -> Vec<ir::Quadric> {
        let source = format!(
            r#"Scene(camera: (eye: (0.0, 0.0, 9.0), look_at: (0.0, 0.0, 0.0)), materials: {{ "m": () }},
            objects: [(name: "o", material: "m", shape: [{shape}], transform: {transform})])"#
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap().objects.remove(0).quadrics
    }

    #[test]
    fn a_sphere_rotated_and_scaled_uniformly_stays_a_sphere() {
        let q = quadrics(
            "Sphere(center: (0.5, 0.0, 0.0), radius: 0.4)",
            "(scale: (1.5, 1.5, 1.5), rotate: (33.0, -71.0, 12.0), translate: (3.0, -2.0, 1.0))",
        );
        // The rotation leaves rounding in the coefficients: not a sphere by them alone.
        assert!(!matches!(form_of(&q[0].coeffs), Form::Sphere { .. }), "{:?}", q[0].coeffs);
        let Form::Sphere { center, radius_sq, .. } = quadric_form(&q[0]) else { panic!("{:?}", quadric_form(&q[0])) };
        // Centre: (0.5·1.5, 0, 0) rotated, then moved; radius 0.4·1.5.
        let r = glam::DQuat::from_rotation_z(12f64.to_radians())
            * glam::DQuat::from_rotation_y((-71f64).to_radians())
            * glam::DQuat::from_rotation_x(33f64.to_radians());
        let want = r * DVec3::new(0.75, 0.0, 0.0) + DVec3::new(3.0, -2.0, 1.0);
        assert!((DVec3::from_array(center) - want).length() < 1e-12, "{center:?} against {want}");
        assert!((radius_sq - 0.36).abs() < 1e-12, "{radius_sq}");
    }

    #[test]
    fn non_uniform_scale_makes_an_ellipsoid_and_rigid_motion_keeps_slabs_and_planes() {
        let q = quadrics(
            "Sphere(center: (0.0, 0.0, 0.0), radius: 1.0), Slab(normal: (0.0, 1.0, 0.0), min: -0.2, max: 0.5), Plane(normal: (1.0, 0.0, 0.0), offset: 0.3)",
            "(scale: (1.0, 2.0, 1.0), rotate: (20.0, 30.0, 40.0), translate: (1.0, 1.0, 1.0))",
        );
        assert_eq!(quadric_form(&q[0]), Form::General);
        let Form::Slab { half, .. } = quadric_form(&q[1]) else { panic!("{:?}", quadric_form(&q[1])) };
        assert!((half - 0.7).abs() < 1e-12, "scaled by 2 along y: {half}");
        assert_eq!(quadric_form(&q[2]), Form::Plane);
    }
}
