//! Scene -> IR: shapes to world-space quadrics, names to indices, every
//! value checked. Errors name the object, shape and field, and carry the
//! path to the value so [`locate`] can point at it in the file.

mod check;
mod interior;
mod locate;
mod objects;
mod place;
mod settings;
mod shapes;
mod transform;

pub use locate::locate;
pub use objects::MAX_SOLID_QUADRICS;
pub use shapes::{shape_coeffs, shape_form};
pub use transform::transform_matrix;

use crate::ir;
use crate::scene::{Scene, ValuePath};
use place::Place;

/// The deepest `max_bounces` the compiler accepts; code size is linear in it.
pub const MAX_BOUNCES: u32 = 32;
/// The largest image side.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The most samples per pixel (a 16×16 grid).
pub const MAX_SAMPLES: u32 = 256;

/// A scene value that cannot be compiled, with where it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", if place.is_empty() { String::new() } else { format!("{place}: ") })]
pub struct LowerError {
    /// Where in the scene, e.g. `object "lens", shape 2 (Sphere), radius`.
    pub place: String,
    /// What is wrong with the value.
    pub message: String,
    /// Where in the file: the value at fault, and others worth showing.
    pub at: Location,
}

/// The values an error or warning is about, as paths into the scene file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Location {
    /// The value at fault (underlined).
    pub path: ValuePath,
    /// Other values, each with a label, e.g. the first of two equal names.
    pub related: Vec<(ValuePath, String)>,
}

impl Location {
    fn at(path: ValuePath) -> Self {
        Self { path, related: Vec::new() }
    }
}

/// A non-fatal remark about a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Where in the scene, worded like [`LowerError::place`].
    pub place: String,
    /// What looks wrong.
    pub message: String,
    /// Where in the file; see [`Warning::render`].
    pub at: Location,
}

/// Lowers a parsed scene to the IR.
pub fn lower(scene: &Scene) -> Result<ir::Module, LowerError> {
    let image = settings::image(&scene.image, scene.camera.aperture > 0.0)?;
    let camera = settings::camera(&scene.camera, &image)?;
    if scene.max_bounces > MAX_BOUNCES {
        return Err(Place::root()
            .field("max_bounces")
            .error(format!("{} is above the limit of {MAX_BOUNCES}", scene.max_bounces)));
    }
    if !(0.0..=1.0).contains(&scene.min_weight) {
        return Err(Place::root().field("min_weight").error(format!("{} is not a weight in 0..=1", scene.min_weight)));
    }
    let ambient = check::color(&Place::root().field("ambient"), scene.ambient)?;
    let background = check::color(&Place::root().field("background"), scene.background)?;
    let mut lights = Vec::new();
    for (i, light) in scene.lights.iter().enumerate() {
        lights.extend(settings::light(i, light)?);
    }

    // Every material is checked; only those some object uses reach the IR, in file order.
    let mut materials = Vec::new();
    let mut slot = vec![usize::MAX; scene.materials.len()];
    for (index, (name, material)) in scene.materials.iter().enumerate() {
        let lowered = settings::material(index, name, material)?;
        if scene.objects.iter().any(|o| o.material == name) {
            slot[index] = materials.len();
            materials.push(lowered);
        }
    }
    let objects = objects::objects(scene, &slot)?;
    Ok(ir::Module {
        camera,
        image,
        max_bounces: scene.max_bounces,
        min_weight: scene.min_weight,
        ambient,
        background,
        lights,
        materials,
        objects,
        origin: glam::DVec3::ZERO,
    })
}

/// Remarks that do not stop compilation: unused materials, and objects or
/// shapes that can draw nothing (the `interior` module says what is
/// detected). Lowers the scene itself; a scene that does not lower gets
/// only the material warnings.
pub fn warnings(scene: &Scene) -> Vec<Warning> {
    let mut out: Vec<Warning> = scene
        .materials
        .iter()
        .enumerate()
        .filter(|(_, (name, _))| !scene.objects.iter().any(|o| o.material == *name))
        .map(|(i, (name, _))| {
            Place::root().item("materials", i, format!("material \"{name}\"")).warning("no object uses this material")
        })
        .collect();
    if scene.objects.is_empty() {
        out.push(Place::root().field("objects").warning("the scene has no objects: every pixel is the background"));
    }
    if let Ok(module) = lower(scene) {
        out.extend(module.objects.iter().enumerate().flat_map(|(i, o)| object_warnings(i, o)));
        if module.camera.lens.is_some() && module.image.samples == 1 {
            out.push(Place::root().field("camera").field("aperture").warning(
                "one sample a pixel traces the lens's centre only: the picture is sharp; give image.samples > 1 \
                 to see the depth of field",
            ));
        }
        if module.image.samples == 1 {
            for (i, light) in scene.lights.iter().enumerate() {
                if let crate::scene::Light::Area { grid, .. } = light {
                    let place = Place::root().item("lights", i, format!("light {}", i + 1));
                    out.push(place.warning(format!(
                        "one sample a pixel aims at the centres of the light's {} cell(s) only: its shadow has                          hard edges; give image.samples > 1 to soften it",
                        grid.0 * grid.1
                    )));
                }
            }
        }
    }
    out
}

/// The warning for a camera that sees none of the scene's objects (the
/// passes find it: [`crate::passes::sees_nothing`]).
pub fn empty_view_warning() -> Warning {
    Place::root().field("camera").warning("the camera sees no object: every pixel is the background")
}

fn object_warnings(index: usize, object: &ir::Object) -> Vec<Warning> {
    let place = Place::root().item("objects", index, format!("object \"{}\"", object.name));
    let mut out = Vec::new();
    if object.solid.is_some() {
        // Its quadrics are not the `shape` list these warnings point into.
        return out;
    }
    let mut empty_shape = false;
    for (k, q) in object.quadrics.iter().enumerate() {
        if q.coeffs.to_array()[..9].iter().any(|v| *v != 0.0) {
            continue;
        }
        let shape = place.item("shape", k, format!("shape {} ({})", k + 1, q.source));
        empty_shape |= q.coeffs.c > 0.0;
        out.push(if q.coeffs.c > 0.0 {
            shape.warning("only a positive constant: no point is inside this shape, so the object draws nothing")
        } else {
            shape.warning("only a negative constant: every point is inside this shape, so it changes nothing")
        });
    }
    let coeffs: Vec<ir::Coeffs> = object.quadrics.iter().map(|q| q.coeffs).collect();
    if !empty_shape && interior::provably_empty(&coeffs) {
        out.push(place.field("shape").warning("no point is inside every shape: the object is empty and draws nothing"));
    }
    out
}

#[cfg(test)]
mod tests;
