//! Camera, image, lights and materials: checked and converted to the IR.

use super::check::{color, direction, non_negative, number, positive, vector};
use super::place::Place;
use super::{LowerError, MAX_IMAGE_SIDE, MAX_SAMPLES};
use crate::ir;
use crate::scene;
use crate::terms::{Check, Terms};
use glam::DVec3;

pub(super) fn camera(camera: &scene::Camera, image: &ir::Image) -> Result<ir::Camera, LowerError> {
    let at = |field| Place::root().field("camera").field(field);
    let eye = vector(&at("eye"), camera.eye)?;
    let look_at = vector(&at("look_at"), camera.look_at)?;
    let forward = (look_at - eye)
        .try_normalize()
        .ok_or_else(|| at("look_at").error("look_at must differ from eye").also(&at("eye"), "the same point"))?;
    let up = direction(&at("up"), camera.up)?;
    let right = forward.cross(up);
    if right.length() < 1e-9 {
        return Err(at("up")
            .error("up is parallel to the view direction (from eye to look_at)")
            .also(&at("look_at"), "the view direction ends here"));
    }
    let right = right.normalize();
    let checked = |field: &'static str, fov: f64| {
        let fov = number(&at(field), fov)?;
        if fov > 0.0 && fov < 180.0 {
            Ok(fov)
        } else {
            Err(at(field).error(format!("{fov} is outside (0, 180) degrees")))
        }
    };
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let (projection, half_height) = match camera.projection {
        scene::Projection::Orthographic { height } => {
            let height_at = at("projection").field("height");
            let height = number(&height_at, height)?;
            if height <= 0.0 {
                return Err(height_at.error(format!("{height} is not a positive view height")));
            }
            if let Some((field, _)) =
                [("fov_y", camera.fov_y), ("fov_x", camera.fov_x)].iter().find(|(_, v)| v.is_some())
            {
                return Err(at(field)
                    .error(format!(
                        "an orthographic camera has no field of view: its view is `height` tall, not {field}"
                    ))
                    .also(&height_at, "the orthographic view's height"));
            }
            (ir::Projection::Orthographic, height / 2.0)
        }
        scene::Projection::Perspective => {
            let half = match (camera.fov_y, camera.fov_x) {
                (Some(_), Some(_)) => {
                    return Err(at("fov_x")
                        .error("give fov_x or fov_y, not both")
                        .also(&at("fov_y"), "fov_y given here"));
                }
                (None, Some(x)) => (checked("fov_x", x)?.to_radians() / 2.0).tan() * h / w,
                (y, None) => (checked("fov_y", y.unwrap_or(scene::DEFAULT_FOV_Y))?.to_radians() / 2.0).tan(),
            };
            (ir::Projection::Perspective, half)
        }
    };
    let aperture = number(&at("aperture"), camera.aperture)?;
    if aperture < 0.0 {
        return Err(at("aperture").error(format!("{aperture} is not a lens diameter (>= 0; 0 is a pinhole)")));
    }
    let focal_distance = match camera.focal_distance {
        Some(f) => {
            let f = number(&at("focal_distance"), f)?;
            if f <= 0.0 {
                return Err(at("focal_distance").error(format!("{f} is not a positive distance along the view")));
            }
            f
        }
        None => (look_at - eye).length(),
    };
    let lens = (aperture > 0.0).then_some(ir::Lens { radius: aperture / 2.0, focal_distance });
    if lens.is_some() {
        if projection == ir::Projection::Orthographic {
            return Err(at("aperture")
                .error("depth of field needs a perspective camera: give aperture 0 or drop Orthographic")
                .also(&at("projection"), "orthographic here"));
        }
        if image.adaptive.is_some() {
            return Err(at("aperture")
                .error(
                    "adaptive sampling decides from one sharp sample per pixel, which cannot see a lens's blur: \
                     give image.adaptive false (a fixed `samples`) for depth of field",
                )
                .also(&Place::root().field("image").field("adaptive"), "adaptive here"));
        }
    }
    Ok(ir::Camera { eye, forward, right, up: right.cross(forward), half_height, projection, lens })
}

/// The image; `lens`: whether the camera has an aperture, which makes the
/// default samples fixed (§3.1, §3.2).
pub(super) fn image(image: &scene::ImageSettings, lens: bool) -> Result<ir::Image, LowerError> {
    let at = |field| Place::root().field("image").field(field);
    for (field, value) in [("width", image.width), ("height", image.height)] {
        if value == 0 || value > MAX_IMAGE_SIDE {
            return Err(at(field).error(format!("{value} is outside 1..={MAX_IMAGE_SIDE}")));
        }
    }
    let (samples, adaptive) = match (image.samples, image.adaptive) {
        (None, None) => (scene::DEFAULT_SAMPLES, !lens),
        (None, Some(true)) => (scene::DEFAULT_SAMPLES, true),
        (None, Some(false)) => (1, false),
        (Some(n), adaptive) => (n, adaptive.unwrap_or(false)),
    };
    if samples == 0 || samples > MAX_SAMPLES {
        return Err(at("samples").error(format!("{samples} is outside 1..={MAX_SAMPLES}")));
    }
    let texture_filter = match image.texture_filter {
        scene::TextureFilter::Box => ir::TextureFilter::Box,
        scene::TextureFilter::Point => ir::TextureFilter::Point,
    };
    if !(0.0..=1.0).contains(&image.threshold) {
        return Err(at("threshold").error(format!("{} is outside 0..=1 (a share of 8-bit levels)", image.threshold)));
    }
    if adaptive && samples == 1 {
        return Err(at("adaptive")
            .error("an adaptive image refines pixels with `samples`, which is 1 here: give samples > 1".to_string()));
    }
    let adaptive = adaptive.then_some(image.threshold);
    let exposure = number(&at("exposure"), image.exposure)?;
    if exposure.abs() > f64::from(ir::Display::MAX_STOPS) {
        return Err(at("exposure").error(format!("{exposure} is outside ±{} stops", ir::Display::MAX_STOPS)));
    }
    let tone_map = match image.tone_map {
        scene::ToneMap::None => ir::ToneMap::None,
        scene::ToneMap::Reinhard => ir::ToneMap::Reinhard,
        scene::ToneMap::Aces => ir::ToneMap::Aces,
    };
    let display = ir::Display { exposure: exposure as f32, tone_map };
    Ok(ir::Image { width: image.width, height: image.height, samples, texture_filter, adaptive, display })
}

/// The most cells along one side of an area light.
pub const MAX_LIGHT_GRID: u32 = 16;

/// A scene light as IR lights: itself, or an area light's cells row by row
/// (§4.5).
pub(super) fn light(index: usize, light: &scene::Light) -> Result<Vec<ir::Light>, LowerError> {
    let place = Place::root().item("lights", index, format!("light {}", index + 1));
    Ok(vec![match light {
        scene::Light::Point { position, color: c } => ir::Light::Point {
            position: vector(&place.field("position"), *position)?,
            color: color(&place.field("color"), *c)?,
        },
        scene::Light::Directional { direction: d, color: c } => ir::Light::Directional {
            to_light: -direction(&place.field("direction"), *d)?,
            color: color(&place.field("color"), *c)?,
        },
        scene::Light::Spot { position, direction: d, cone, hotspot, color: c } => {
            let cone_at = place.field("cone");
            let cone = number(&cone_at, *cone)?;
            if !(cone > 0.0 && cone <= 90.0) {
                return Err(cone_at.error(format!("{cone} is outside (0, 90] degrees (the cone's half-angle)")));
            }
            let hotspot = match hotspot {
                Some(h) => {
                    let at = place.field("hotspot");
                    let h = number(&at, *h)?;
                    if !(0.0..=cone).contains(&h) {
                        return Err(at
                            .error(format!("{h} is outside [0, {cone}] degrees: the hotspot lies within the cone"))
                            .also(&cone_at, "the cone"));
                    }
                    h
                }
                None => cone,
            };
            ir::Light::Spot {
                position: vector(&place.field("position"), *position)?,
                axis: direction(&place.field("direction"), *d)?,
                cos_cone: cone.to_radians().cos(),
                cos_hotspot: hotspot.to_radians().cos(),
                color: color(&place.field("color"), *c)?,
            }
        }
        scene::Light::Area { corner, edges, grid, color: c } => return area_light(&place, *corner, *edges, *grid, *c),
    }])
}

/// An area light's cells (§4.5), row by row.
fn area_light(
    place: &Place,
    corner: scene::Vec3,
    edges: (scene::Vec3, scene::Vec3),
    grid: (u32, u32),
    c: scene::Vec3,
) -> Result<Vec<ir::Light>, LowerError> {
    let corner = vector(&place.field("corner"), corner)?;
    let at = place.field("edges");
    let edges = [vector(&at, edges.0)?, vector(&at, edges.1)?];
    let area = edges[0].cross(edges[1]).length();
    if !(area > 1e-12 * edges[0].length_squared().max(edges[1].length_squared())) {
        return Err(at.error("the two edges must be non-zero and not parallel: the light would have no area"));
    }
    let (nu, nv) = grid;
    if !(1..=MAX_LIGHT_GRID).contains(&nu) || !(1..=MAX_LIGHT_GRID).contains(&nv) {
        return Err(place
            .field("grid")
            .error(format!("({nu}, {nv}): each side takes 1 to {MAX_LIGHT_GRID} cells (one shadow ray each)")));
    }
    let color = color(&place.field("color"), c)?;
    let cells = nu * nv;
    let step = [edges[0] / f64::from(nu), edges[1] / f64::from(nv)];
    Ok((0..cells)
        .map(|k| ir::Light::Cell {
            corner: corner + f64::from(k % nu) * step[0] + f64::from(k / nu) * step[1],
            edges: step,
            color: color / f64::from(cells),
            cells,
        })
        .collect())
}

fn texture_space(space: scene::TextureSpace) -> ir::TextureSpace {
    match space {
        scene::TextureSpace::Object => ir::TextureSpace::Object,
        scene::TextureSpace::World => ir::TextureSpace::World,
    }
}

pub(super) fn material(index: usize, name: &str, m: &scene::Material) -> Result<ir::Material, LowerError> {
    let place = Place::root().item("materials", index, format!("material \"{name}\""));
    let at = |field| place.field(field);
    let texture = at("texture");
    let surface = match (&m.color, &m.texture) {
        (Some(_), Some(_)) => {
            return Err(texture.error("give either color or texture, not both").also(&at("color"), "color given here"));
        }
        (Some(c), None) => ir::Surface::Solid(color(&at("color"), *c)?),
        (None, None) => ir::Surface::Solid(DVec3::ONE),
        (None, Some(scene::Texture::Checker { a, b, size, space })) => ir::Surface::Checker {
            a: color(&texture.field("a"), *a)?,
            b: color(&texture.field("b"), *b)?,
            size: positive(&texture.field("size"), *size)?,
            space: texture_space(*space),
        },
        (None, Some(scene::Texture::Stripes { a, b, width, axis, space })) => ir::Surface::Stripes {
            a: color(&texture.field("a"), *a)?,
            b: color(&texture.field("b"), *b)?,
            width: positive(&texture.field("width"), *width)?,
            axis: axis.index(),
            space: texture_space(*space),
        },
    };
    let terms = terms(m, &at)?;
    if terms.metal != DVec3::ZERO {
        if terms.mirror > 0.0 {
            return Err(at("metal")
                .error("a metal is a tinted mirror: give metal or mirror, not both")
                .also(&at("mirror"), "mirror given here"));
        }
        if terms.ior.is_some() {
            return Err(at("metal")
                .error("a metal is a conductor, not a dielectric: give metal or ior, not both")
                .also(&at("ior"), "ior given here"));
        }
    }
    if terms.absorption != DVec3::ZERO && terms.ior.is_none() {
        return Err(at("absorption").error("absorption is of light inside a dielectric: give ior too"));
    }
    Ok(ir::Material { name: name.to_string(), surface, terms })
}

// The terms' checks, expanded from the one list (`crate::terms`).
macro_rules! lower_terms {
    ($( $(#[$doc:meta])* $field:ident : $kind:ident = $default:expr, $check:ident; )+) => {
        fn terms(m: &scene::Material, at: &dyn Fn(&'static str) -> Place) -> Result<Terms, LowerError> {
            Ok(Terms { $($field: Checked::checked(&m.$field, Check::$check, &at(stringify!($field)))?,)+ })
        }
    };
}

crate::terms::material_terms!(crate::terms::fields_of[lower_terms]);

/// A scene value checked into its IR value.
trait Checked: Sized {
    type Ir;
    fn checked(&self, check: Check, place: &Place) -> Result<Self::Ir, LowerError>;
}

impl Checked for f64 {
    type Ir = f64;
    fn checked(&self, check: Check, place: &Place) -> Result<f64, LowerError> {
        match check {
            Check::NonNegative => non_negative(place, *self),
            Check::Unit => {
                let v = non_negative(place, *self)?;
                if v > 1.0 { Err(place.error(format!("{v} is outside 0..1"))) } else { Ok(v) }
            }
            Check::Positive => positive(place, *self),
        }
    }
}

impl Checked for Option<f64> {
    type Ir = Option<f64>;
    fn checked(&self, check: Check, place: &Place) -> Result<Option<f64>, LowerError> {
        self.map(|v| v.checked(check, place)).transpose()
    }
}

impl Checked for scene::Vec3 {
    type Ir = DVec3;
    fn checked(&self, check: Check, place: &Place) -> Result<DVec3, LowerError> {
        let c = color(place, *self)?;
        [c.x, c.y, c.z].into_iter().try_for_each(|v| v.checked(check, place).map(drop))?;
        Ok(c)
    }
}
