//! Scene transforms as matrices.

use super::LowerError;
use super::check::{show, vector};
use super::place::Place;
use crate::scene::Transform;
use glam::{DMat4, DQuat};

/// M = T · Rz · Ry · Rx · S: scale, then rotate about x, y, z (degrees), then
/// translate. Errors are relative to the transform (`scale`).
pub fn transform_matrix(t: &Transform) -> Result<DMat4, LowerError> {
    let at = |field: &'static str| Place::root().field(field);
    let scale = vector(&at("scale"), t.scale)?;
    let rotate = vector(&at("rotate"), t.rotate)?;
    let translate = vector(&at("translate"), t.translate)?;
    if scale.abs().min_element() < 1e-12 {
        return Err(at("scale").error(format!(
            "scale ({}, {}, {}) is singular: no component may be zero",
            show(scale.x),
            show(scale.y),
            show(scale.z)
        )));
    }
    let r = rotate * (std::f64::consts::PI / 180.0);
    let rotation = DQuat::from_rotation_z(r.z) * DQuat::from_rotation_y(r.y) * DQuat::from_rotation_x(r.x);
    Ok(DMat4::from_scale_rotation_translation(scale, rotation, translate))
}
