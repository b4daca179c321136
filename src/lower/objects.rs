//! Objects: names checked, materials resolved, shapes moved to world space.

use super::place::Place;
use super::{LowerError, shape_form, transform_matrix};
use crate::ir::{self, Coeffs};
use crate::scene::{Object, Scene, Shape, suggest};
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
        let object_matrix = transform_matrix(&object.transform).map_err(|e| e.within(&place.field("transform")))?;
        let glass = scene.materials.0[material].1.ior.is_some();
        let (quadrics, solid) = solid(object, &place, &object_matrix, glass)?;
        objects.push(ir::Object {
            name: object.name.clone(),
            material: slot[material],
            quadrics,
            shadows: object.shadows,
            solid,
            frame: (object_matrix != DMat4::IDENTITY).then(|| {
                let inverse = object_matrix.inverse();
                ir::Frame { linear: glam::DMat3::from_mat4(inverse), offset: inverse.w_axis.truncate() }
            }),
        });
    }
    Ok(objects)
}

/// The most quadrics of a difference, union or merge: the shaders keep
/// which of them contain a point as the bits of one u32.
pub const MAX_SOLID_QUADRICS: usize = 32;

/// The object's quadrics, in the order its shapes are written, and its
/// solid (§2.3): None for an intersection of shapes alone.
fn solid(
    object: &Object,
    place: &Place,
    object_matrix: &DMat4,
    glass: bool,
) -> Result<(Vec<ir::Quadric>, Option<ir::Solid>), LowerError> {
    let mut quadrics = Vec::new();
    let (parts, merged) = match (&object.union[..], &object.merge[..]) {
        ([], []) => {
            if object.shape.is_empty() {
                return Err(place.field("shape").error("an object needs at least one shape"));
            }
            let part = part(&object.shape, &object.minus, place, place, object_matrix, &mut quadrics)?;
            (vec![part], true)
        }
        ([_, ..], [_, ..]) => {
            return Err(place.field("merge").error("an object is a union or a merge, not both"));
        }
        (parts, []) | ([], parts) => {
            let field = if object.union.is_empty() { "merge" } else { "union" };
            if !object.shape.is_empty() || !object.minus.is_empty() {
                let which = if object.shape.is_empty() { "minus" } else { "shape" };
                return Err(place
                    .field(which)
                    .error(format!("the shapes of a {field} belong in its parts: move `{which}` into one of them")));
            }
            let mut lowered = Vec::with_capacity(parts.len());
            for (k, p) in parts.iter().enumerate() {
                let part_place = place.item(field, k, format!("part {}", k + 1));
                if p.shape.is_empty() {
                    return Err(part_place.field("shape").error("a part needs at least one shape"));
                }
                lowered.push(part(&p.shape, &p.minus, &part_place, place, object_matrix, &mut quadrics)?);
            }
            if !object.merge.is_empty() || lowered.len() == 1 {
                (lowered, true)
            } else if glass {
                return Err(place.field("union").error(
                    "a dielectric union would refract at the surfaces its parts keep inside the glass: \
                     write it as a `merge`",
                ));
            } else {
                (lowered, false)
            }
        }
    };
    if let [ir::Part { cuts, .. }] = &parts[..]
        && cuts.is_empty()
    {
        return Ok((quadrics, None));
    }
    if quadrics.len() > MAX_SOLID_QUADRICS {
        return Err(place.error(format!(
            "a difference, union or merge has at most {MAX_SOLID_QUADRICS} shapes; this one has {}",
            quadrics.len()
        )));
    }
    let bodies = if merged {
        vec![ir::Body { parts }]
    } else {
        parts.into_iter().map(|part| ir::Body { parts: vec![part] }).collect()
    };
    Ok((quadrics, Some(ir::Solid { bodies })))
}

/// A part: the intersection of `shapes` less each of `minus`, whose
/// quadrics are complemented (§2.3). `place` is where the two lists are,
/// `object` the object's place (where its transform is).
fn part(
    shapes: &[Shape],
    minus: &[Vec<Shape>],
    place: &Place,
    object: &Place,
    object_matrix: &DMat4,
    quadrics: &mut Vec<ir::Quadric>,
) -> Result<ir::Part, LowerError> {
    let mut keep = Vec::with_capacity(shapes.len());
    for (k, shape) in shapes.iter().enumerate() {
        let shape_place = place.item("shape", k, format!("shape {} ({})", k + 1, shape.kind_name()));
        keep.push(quadrics.len());
        quadrics.push(quadric(shape, &shape_place, object, object_matrix)?);
    }
    let mut cuts = Vec::with_capacity(minus.len());
    for (c, cut) in minus.iter().enumerate() {
        let cut_place = place.item("minus", c, format!("cut {}", c + 1));
        if cut.is_empty() {
            return Err(cut_place.error("a cut needs at least one shape"));
        }
        let mut members = Vec::with_capacity(cut.len());
        for (k, shape) in cut.iter().enumerate() {
            let shape_place = cut_place.entry(k, format!("shape {} ({})", k + 1, shape.kind_name()));
            members.push(quadrics.len());
            quadrics.push(quadric(shape, &shape_place, object, object_matrix)?.complement());
        }
        cuts.push(members);
    }
    Ok(ir::Part { keep, cuts })
}

/// One shape moved to world space by its own and its object's transforms.
fn quadric(
    shape: &Shape,
    shape_place: &Place,
    object_place: &Place,
    object_matrix: &DMat4,
) -> Result<ir::Quadric, LowerError> {
    let (local, anchor) = shape_form(shape).map_err(|e| e.within(shape_place))?;
    let shape_matrix = transform_matrix(&shape.transform()).map_err(|e| e.within(&shape_place.field("transform")))?;
    let placement = *object_matrix * shape_matrix * DMat4::from_translation(anchor);
    let quadric = ir::Quadric::placed(shape.kind_name(), local, placement);
    check_coeffs(&quadric.coeffs).map_err(|m| {
        let moved = "moved by this transform";
        shape_place.error(m).also(&shape_place.field("transform"), moved).also(&object_place.field("transform"), moved)
    })?;
    Ok(quadric)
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
