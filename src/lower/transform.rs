//! Scene transforms as matrices.

use crate::scene::Transform;
use glam::{DMat4, DQuat, DVec3};

/// M = T · Rz · Ry · Rx · S: scale, then rotate about x, y, z (degrees), then translate.
pub fn transform_matrix(t: &Transform) -> Result<DMat4, String> {
    let scale = DVec3::new(t.scale.0, t.scale.1, t.scale.2);
    let rotate = DVec3::new(t.rotate.0, t.rotate.1, t.rotate.2);
    let translate = DVec3::new(t.translate.0, t.translate.1, t.translate.2);
    if !(scale.is_finite() && rotate.is_finite() && translate.is_finite()) {
        return Err("every component must be a finite number".into());
    }
    if scale.abs().min_element() < 1e-12 {
        return Err(format!(
            "scale ({}, {}, {}) is singular: no component may be zero",
            scale.x, scale.y, scale.z
        ));
    }
    let r = rotate * (std::f64::consts::PI / 180.0);
    let rotation = DQuat::from_rotation_z(r.z) * DQuat::from_rotation_y(r.y) * DQuat::from_rotation_x(r.x);
    Ok(DMat4::from_scale_rotation_translation(scale, rotation, translate))
}
