//! The camera-centred frame: the compiler knows the eye, so it moves every
//! quadric and light (in f64) so that the eye is the origin before anything
//! is rounded to an f32 literal. Far from the world origin this keeps the
//! precision f32 would otherwise lose in every coefficient. The move is
//! composed into each quadric's placement before its coefficients are
//! formed ([`ir::Quadric::moved`]): moving world coefficients instead would
//! subtract from a constant term of the order of the offset squared, whose
//! low digits f64 has already lost (1e14 at 1e7 from the origin).

use crate::ir;
use glam::{DMat4, DVec3};

/// The scene in the frame whose origin is the eye, and that origin in world space.
pub fn camera_centred(module: &ir::Module) -> (ir::Module, DVec3) {
    let origin = module.camera.eye;
    let mut moved = module.clone();
    let to_camera = DMat4::from_translation(-origin);
    for object in &mut moved.objects {
        for quadric in &mut object.quadrics {
            *quadric = quadric.moved(&to_camera);
        }
    }
    for light in &mut moved.lights {
        if let ir::Light::Point { position, .. } = light {
            *position -= origin;
        }
    }
    moved.camera.eye = DVec3::ZERO;
    (moved, origin)
}
