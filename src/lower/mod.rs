//! Scene -> IR: shapes to world-space quadrics, names to indices, every
//! value checked. Errors name the object, shape and field.

mod shapes;
mod transform;

pub use shapes::shape_coeffs;
pub use transform::transform_matrix;

use crate::ir::{self, Coeffs};
use crate::scene::{self, Scene, Vec3};
use glam::DVec3;

/// The deepest `max_bounces` the compiler accepts; code size is linear in it.
pub const MAX_BOUNCES: u32 = 32;
/// The largest image side.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The most samples per pixel (a 16×16 grid).
pub const MAX_SAMPLES: u32 = 256;

/// A scene value that cannot be compiled, with where it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{place}: {message}")]
pub struct LowerError {
    /// Where in the scene, e.g. `object "lens", shape 2 (Sphere), radius`.
    pub place: String,
    pub message: String,
}

fn err(place: impl Into<String>, message: impl Into<String>) -> LowerError {
    LowerError { place: place.into(), message: message.into() }
}

/// A non-fatal remark about a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    pub place: String,
    pub message: String,
}

/// Lowers a parsed scene to the IR.
pub fn lower(scene: &Scene) -> Result<ir::Module, LowerError> {
    let camera = lower_camera(&scene.camera)?;
    let image = lower_image(&scene.image)?;
    if scene.max_bounces > MAX_BOUNCES {
        return Err(err(
            "max_bounces",
            format!("{} is above the limit of {MAX_BOUNCES}", scene.max_bounces),
        ));
    }
    let ambient = color("ambient", scene.ambient)?;
    let background = color("background", scene.background)?;
    let lights = scene
        .lights
        .iter()
        .enumerate()
        .map(|(i, light)| lower_light(i, light))
        .collect::<Result<Vec<_>, _>>()?;

    // Only materials some object uses reach the IR, in file order.
    let mut material_slot = vec![None; scene.materials.len()];
    for object in &scene.objects {
        if let Some(index) = scene.materials.position(&object.material) {
            material_slot[index] = Some(());
        }
    }
    let mut materials = Vec::new();
    let mut remap = vec![usize::MAX; scene.materials.len()];
    for (index, (name, material)) in scene.materials.iter().enumerate() {
        let lowered = lower_material(name, material)?;
        if material_slot[index].is_some() {
            remap[index] = materials.len();
            materials.push(lowered);
        }
    }

    let mut objects = Vec::with_capacity(scene.objects.len());
    for (index, object) in scene.objects.iter().enumerate() {
        let place = format!("object \"{}\"", object.name);
        if scene.objects[..index].iter().any(|o| o.name == object.name) {
            return Err(err(place, "duplicate object name"));
        }
        let material = scene.materials.position(&object.material).ok_or_else(|| {
            let known: Vec<&str> = scene.materials.iter().map(|(n, _)| n).collect();
            err(
                format!("{place}, material"),
                format!("no material named \"{}\" (materials: {})", object.material, list(&known)),
            )
        })?;
        if object.shape.is_empty() {
            return Err(err(format!("{place}, shape"), "an object needs at least one shape"));
        }
        let object_matrix = transform_matrix(&object.transform)
            .map_err(|m| err(format!("{place}, transform"), m))?;
        let mut quadrics = Vec::with_capacity(object.shape.len());
        for (shape_index, shape) in object.shape.iter().enumerate() {
            let shape_place = format!("{place}, shape {} ({})", shape_index + 1, shape.kind_name());
            let local = shape_coeffs(shape).map_err(|(field, m)| {
                err(if field.is_empty() { shape_place.clone() } else { format!("{shape_place}, {field}") }, m)
            })?;
            let shape_matrix = transform_matrix(&shape.transform())
                .map_err(|m| err(format!("{shape_place}, transform"), m))?;
            let coeffs = local.transformed(&(object_matrix * shape_matrix));
            check_coeffs(&coeffs).map_err(|m| err(shape_place.clone(), m))?;
            quadrics.push(ir::Quadric { source: shape.kind_name(), coeffs });
        }
        objects.push(ir::Object {
            name: object.name.clone(),
            material: remap[material],
            quadrics,
            shadows: object.shadows,
        });
    }

    Ok(ir::Module {
        camera,
        image,
        max_bounces: scene.max_bounces,
        ambient,
        background,
        lights,
        materials,
        objects,
    })
}

/// Remarks that do not stop compilation.
pub fn warnings(scene: &Scene) -> Vec<Warning> {
    scene
        .materials
        .iter()
        .filter(|(name, _)| !scene.objects.iter().any(|o| o.material == *name))
        .map(|(name, _)| Warning {
            place: format!("material \"{name}\""),
            message: "no object uses this material".into(),
        })
        .collect()
}

fn list(names: &[&str]) -> String {
    if names.is_empty() { "none".into() } else { names.join(", ") }
}

pub(crate) fn finite(place: &str, v: f64) -> Result<f64, LowerError> {
    if v.is_finite() { Ok(v) } else { Err(err(place, format!("{v} is not a finite number"))) }
}

pub(crate) fn vector(place: &str, v: Vec3) -> Result<DVec3, LowerError> {
    Ok(DVec3::new(finite(place, v.0)?, finite(place, v.1)?, finite(place, v.2)?))
}

fn direction(place: &str, v: Vec3) -> Result<DVec3, LowerError> {
    let v = vector(place, v)?;
    let length = v.length();
    if !(length > 1e-12) || !length.is_finite() {
        return Err(err(place, "a direction must have non-zero length"));
    }
    Ok(v / length)
}

fn color(place: &str, v: Vec3) -> Result<DVec3, LowerError> {
    let c = vector(place, v)?;
    if c.min_element() < 0.0 {
        return Err(err(place, "colour components must be >= 0"));
    }
    Ok(c)
}

fn lower_camera(camera: &scene::Camera) -> Result<ir::Camera, LowerError> {
    let eye = vector("camera.eye", camera.eye)?;
    let look_at = vector("camera.look_at", camera.look_at)?;
    let forward = (look_at - eye).try_normalize().ok_or_else(|| {
        err("camera.look_at", "look_at must differ from eye")
    })?;
    let up = direction("camera.up", camera.up)?;
    let right = forward.cross(up);
    if right.length() < 1e-9 {
        return Err(err("camera.up", "up is parallel to the view direction"));
    }
    let right = right.normalize();
    let fov = finite("camera.fov_y", camera.fov_y)?;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(err("camera.fov_y", format!("{fov} is outside (0, 180) degrees")));
    }
    Ok(ir::Camera {
        eye,
        forward,
        right,
        up: right.cross(forward),
        tan_half_fov: (fov.to_radians() / 2.0).tan(),
    })
}

fn lower_image(image: &scene::ImageSettings) -> Result<ir::Image, LowerError> {
    for (field, value) in [("width", image.width), ("height", image.height)] {
        if value == 0 || value > MAX_IMAGE_SIDE {
            return Err(err(
                format!("image.{field}"),
                format!("{value} is outside 1..={MAX_IMAGE_SIDE}"),
            ));
        }
    }
    let k = (image.samples as f64).sqrt().round() as u32;
    if image.samples == 0 || k * k != image.samples || image.samples > MAX_SAMPLES {
        return Err(err(
            "image.samples",
            format!("{} is not a square k² in 1..={MAX_SAMPLES} (1, 4, 9, 16, ...)", image.samples),
        ));
    }
    Ok(ir::Image { width: image.width, height: image.height, samples_per_axis: k })
}

fn lower_light(index: usize, light: &scene::Light) -> Result<ir::Light, LowerError> {
    let place = format!("light {}", index + 1);
    Ok(match light {
        scene::Light::Point { position, color: c } => ir::Light::Point {
            position: vector(&format!("{place}, position"), *position)?,
            color: color(&format!("{place}, color"), *c)?,
        },
        scene::Light::Directional { direction: d, color: c } => ir::Light::Directional {
            to_light: -direction(&format!("{place}, direction"), *d)?,
            color: color(&format!("{place}, color"), *c)?,
        },
    })
}

fn lower_material(name: &str, m: &scene::Material) -> Result<ir::Material, LowerError> {
    let place = format!("material \"{name}\"");
    let field = |f: &str| format!("{place}, {f}");
    let surface = match (&m.color, &m.texture) {
        (Some(_), Some(_)) => {
            return Err(err(place, "give either color or texture, not both"));
        }
        (Some(c), None) => ir::Surface::Solid(color(&field("color"), *c)?),
        (None, None) => ir::Surface::Solid(DVec3::ONE),
        (None, Some(scene::Texture::Checker { a, b, size })) => ir::Surface::Checker {
            a: color(&field("texture.a"), *a)?,
            b: color(&field("texture.b"), *b)?,
            size: positive(&field("texture.size"), *size)?,
        },
        (None, Some(scene::Texture::Stripes { a, b, width, axis })) => ir::Surface::Stripes {
            a: color(&field("texture.a"), *a)?,
            b: color(&field("texture.b"), *b)?,
            width: positive(&field("texture.width"), *width)?,
            axis: axis.index(),
        },
    };
    let non_negative = |f: &str, v: f64| -> Result<f64, LowerError> {
        let v = finite(&field(f), v)?;
        if v < 0.0 { Err(err(field(f), format!("{v} must be >= 0"))) } else { Ok(v) }
    };
    let mirror = non_negative("mirror", m.mirror)?;
    if mirror > 1.0 {
        return Err(err(field("mirror"), format!("{mirror} is outside 0..1")));
    }
    let ior = match m.ior {
        Some(v) => Some(positive(&field("ior"), v)?),
        None => None,
    };
    Ok(ir::Material {
        name: name.to_string(),
        surface,
        diffuse: non_negative("diffuse", m.diffuse)?,
        specular: non_negative("specular", m.specular)?,
        shininess: non_negative("shininess", m.shininess)?,
        mirror,
        ior,
    })
}

pub(crate) fn positive(place: &str, v: f64) -> Result<f64, LowerError> {
    let v = finite(place, v)?;
    if v > 0.0 { Ok(v) } else { Err(err(place, format!("{v} must be > 0"))) }
}

/// World-space coefficients must survive rounding to f32 and not vanish.
fn check_coeffs(c: &Coeffs) -> Result<(), String> {
    let values = c.to_array();
    if values.iter().any(|v| !v.is_finite() || v.abs() > f32::MAX as f64) {
        return Err("a coefficient overflows f32 after transformation".into());
    }
    if values[..9].iter().all(|v| *v == 0.0) {
        return Err("degenerate quadric: every non-constant coefficient is zero".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests;
