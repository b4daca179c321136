//! Objects: names checked, materials resolved, shapes moved to world space.

use super::place::Place;
use super::{LowerError, shape_form, transform_matrix};
use crate::ir::{self, Coeffs};
use crate::scene::{Scene, suggest};
use glam::DMat4;

/// The objects of `scene`; `slot[i]` is the IR index of material i.
pub(super) fn objects(scene: &Scene, slot: &[usize]) -> Result<Vec<ir::Object>, LowerError> {
    let mut objects = Vec::with_capacity(scene.objects.len());
    for (index, object) in scene.objects.iter().enumerate() {
        let place = Place::root().item("objects", index, format!("object \"{}\"", object.name));
        if let Some(first) = scene.objects[..index].iter().position(|o| o.name == object.name) {
            let first_name = Place::root().item("objects", first, String::new()).field("name");
            return Err(place.field("name").error("another object has this name").also(&first_name, "first used here"));
        }
        let material = scene
            .materials
            .position(&object.material)
            .ok_or_else(|| unknown_material(scene, &place, &object.material))?;
        if object.shape.is_empty() {
            return Err(place.field("shape").error("an object needs at least one shape"));
        }
        let object_matrix = transform_matrix(&object.transform).map_err(|e| e.within(&place.field("transform")))?;
        let mut quadrics = Vec::with_capacity(object.shape.len());
        for (shape_index, shape) in object.shape.iter().enumerate() {
            let shape_place =
                place.item("shape", shape_index, format!("shape {} ({})", shape_index + 1, shape.kind_name()));
            let (local, anchor) = shape_form(shape).map_err(|e| e.within(&shape_place))?;
            let shape_matrix =
                transform_matrix(&shape.transform()).map_err(|e| e.within(&shape_place.field("transform")))?;
            let placement = object_matrix * shape_matrix * DMat4::from_translation(anchor);
            let quadric = ir::Quadric::placed(shape.kind_name(), local, placement);
            check_coeffs(&quadric.coeffs).map_err(|m| {
                let moved = "moved by this transform";
                shape_place.error(m).also(&shape_place.field("transform"), moved).also(&place.field("transform"), moved)
            })?;
            quadrics.push(quadric);
        }
        objects.push(ir::Object {
            name: object.name.clone(),
            material: slot[material],
            quadrics,
            shadows: object.shadows,
            frame: (object_matrix != DMat4::IDENTITY).then(|| {
                let inverse = object_matrix.inverse();
                ir::Frame { linear: glam::DMat3::from_mat4(inverse), offset: inverse.w_axis.truncate() }
            }),
        });
    }
    Ok(objects)
}

fn unknown_material(scene: &Scene, place: &Place, name: &str) -> LowerError {
    let known: Vec<&str> = scene.materials.iter().map(|(n, _)| n).collect();
    let message = match suggest::closest(name, known.iter().copied()) {
        Some(near) => format!("no material named \"{name}\"; did you mean \"{near}\"?"),
        None if known.is_empty() => format!("no material named \"{name}\": the scene defines no materials"),
        None => format!("no material named \"{name}\" (materials: {})", known.join(", ")),
    };
    place.field("material").error(message)
}

/// World-space coefficients must survive rounding to f32 and describe a surface.
fn check_coeffs(c: &Coeffs) -> Result<(), String> {
    let values = c.to_array();
    if values.iter().any(|v| !v.is_finite() || v.abs() > f32::MAX as f64) {
        return Err("a coefficient overflows f32 after transformation".into());
    }
    if values.iter().all(|v| *v == 0.0) {
        return Err("degenerate quadric: every coefficient is zero, so f(p) = 0 everywhere".into());
    }
    let vanishes = |v: &f64| *v as f32 == 0.0;
    if values[..9].iter().all(vanishes) && !values[..9].iter().all(|v| *v == 0.0) {
        return Err("every non-constant coefficient rounds to zero in f32 after transformation".into());
    }
    Ok(())
}
