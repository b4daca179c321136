//! The scene format: serde types of the RON files users write.
//!
//! Every type rejects unknown fields, and every optional field has a
//! documented default. Each type's doc shows the RON that builds it.

mod explain;
mod named;
mod parse;
pub mod spans;
pub mod suggest;

pub use named::NamedMap;
pub use parse::{ParseError, from_str, parse};
pub use spans::{Step, ValuePath};

/// Every `.ron` file in `dir`, in file-name order: the scenes a folder holds
/// (subfolders such as scenes/stress/ are not entered).
pub fn files(dir: &std::path::Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut files: Vec<_> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    Ok(files)
}

use serde::Deserialize;

/// A 3-vector as written in RON: `(x, y, z)`.
pub type Vec3 = (f64, f64, f64);

/// The root of a scene file.
///
/// ```
/// let scene: quadray::scene::Scene = quadray::scene::from_str(r#"Scene(
///     camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.0, 0.0)),
///     objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
///     materials: { "white": () },
/// )"#).unwrap();
/// assert_eq!(scene.objects.len(), 1);
/// assert_eq!(scene.max_bounces, 5);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Where the picture is taken from.
    pub camera: Camera,
    /// Default: 640×480, 1 sample.
    #[serde(default)]
    pub image: ImageSettings,
    /// Deepest reflected or refracted ray traced (the primary ray is depth 0). Default 5.
    #[serde(default = "default_bounces")]
    pub max_bounces: u32,
    /// Reflected and refracted rays whose path weight (the product of the
    /// mirror and Fresnel factors from the primary ray) falls below this are
    /// not traced (docs/semantics.md §7). Default [`DEFAULT_MIN_WEIGHT`];
    /// 0 traces the full tree.
    #[serde(default = "default_min_weight")]
    pub min_weight: f64,
    /// Default (0, 0, 0).
    #[serde(default)]
    pub ambient: Vec3,
    /// Colour of rays that hit nothing. Default (0, 0, 0).
    #[serde(default)]
    pub background: Vec3,
    /// Default: none (only ambient light).
    #[serde(default)]
    pub lights: Vec<Light>,
    /// Materials by name, in file order. Duplicate names are an error.
    #[serde(default)]
    pub materials: NamedMap<Material>,
    /// Default: none; an empty scene renders the background.
    #[serde(default)]
    pub objects: Vec<Object>,
}

fn default_bounces() -> u32 {
    5
}

/// The default `min_weight`, chosen from a sweep of error against time
/// (docs/performance.md).
pub const DEFAULT_MIN_WEIGHT: f64 = 1.0 / 1024.0;

fn default_min_weight() -> f64 {
    DEFAULT_MIN_WEIGHT
}

impl Default for Scene {
    /// An empty scene seen from (0, 0, 5): it renders the background.
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            image: ImageSettings::default(),
            max_bounces: default_bounces(),
            min_weight: DEFAULT_MIN_WEIGHT,
            ambient: (0.0, 0.0, 0.0),
            background: (0.0, 0.0, 0.0),
            lights: Vec::new(),
            materials: NamedMap::default(),
            objects: Vec::new(),
        }
    }
}

/// The pinhole camera.
///
/// ```
/// let c: quadray::scene::Camera = quadray::scene::from_str(
///     "(eye: (0.0, 1.5, 6.0), look_at: (0.0, 0.8, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0)").unwrap();
/// assert_eq!(c.fov_y, 40.0);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// The pinhole's position.
    pub eye: Vec3,
    /// The point at the centre of the picture.
    pub look_at: Vec3,
    /// Default (0, 1, 0).
    #[serde(default = "default_up")]
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180). Default 40.
    #[serde(default = "default_fov")]
    pub fov_y: f64,
}

impl Default for Camera {
    /// At (0, 0, 5) looking at the origin.
    fn default() -> Self {
        Self { eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), up: default_up(), fov_y: default_fov() }
    }
}

fn default_up() -> Vec3 {
    (0.0, 1.0, 0.0)
}
fn default_fov() -> f64 {
    40.0
}

/// Output size and anti-aliasing.
///
/// ```
/// let i: quadray::scene::ImageSettings = quadray::scene::from_str("(width: 320, samples: 4)").unwrap();
/// assert_eq!((i.width, i.height, i.samples), (320, 480, 4));
/// ```
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSettings {
    /// Default 640.
    #[serde(default = "default_width")]
    pub width: u32,
    /// Default 480.
    #[serde(default = "default_height")]
    pub height: u32,
    /// Samples per pixel, a square k² (a k×k grid). Default 1.
    #[serde(default = "default_samples")]
    pub samples: u32,
}

impl Default for ImageSettings {
    fn default() -> Self {
        Self { width: default_width(), height: default_height(), samples: default_samples() }
    }
}

fn default_width() -> u32 {
    640
}
fn default_height() -> u32 {
    480
}
fn default_samples() -> u32 {
    1
}

/// A light source. No falloff with distance.
///
/// ```
/// let l: Vec<quadray::scene::Light> = quadray::scene::from_str("[
///     Point(position: (-4.0, 6.0, 4.0), color: (1.0, 1.0, 1.0)),
///     Directional(direction: (1.0, -1.0, -0.5)),
/// ]").unwrap();
/// assert_eq!(l.len(), 2);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Light {
    /// Light from one point, in every direction.
    Point {
        /// Where the light is.
        position: Vec3,
        /// Default (1, 1, 1).
        #[serde(default = "white")]
        color: Vec3,
    },
    /// Light travelling along `direction` (it comes from −direction).
    Directional {
        /// The way the light travels; must not be zero.
        direction: Vec3,
        /// Default (1, 1, 1).
        #[serde(default = "white")]
        color: Vec3,
    },
}

fn white() -> Vec3 {
    (1.0, 1.0, 1.0)
}

/// A Phong-Blinn material with optional mirror and dielectric terms.
///
/// ```
/// let m: quadray::scene::Material = quadray::scene::from_str(
///     "(color: (0.9, 0.9, 0.9), diffuse: 0.05, specular: 0.8, shininess: 200.0, mirror: 0.9)").unwrap();
/// assert_eq!(m.ior, None);
/// let glass: quadray::scene::Material = quadray::scene::from_str("(diffuse: 0.0, ior: Some(1.5))").unwrap();
/// assert_eq!(glass.ior, Some(1.5));
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Surface colour; give this or `texture`, not both. Default (1, 1, 1).
    #[serde(default)]
    pub color: Option<Vec3>,
    /// A procedural colour, evaluated in world space.
    #[serde(default)]
    pub texture: Option<Texture>,
    /// Default 1.
    #[serde(default = "one")]
    pub diffuse: f64,
    /// Default 0.
    #[serde(default)]
    pub specular: f64,
    /// Phong-Blinn exponent. Default 32.
    #[serde(default = "default_shininess")]
    pub shininess: f64,
    /// Reflectance of the mirror term, 0..1. Default 0.
    #[serde(default)]
    pub mirror: f64,
    /// Index of refraction; present means the material is a dielectric. Default None.
    #[serde(default)]
    pub ior: Option<f64>,
}

impl Default for Material {
    /// White, fully diffuse, no specular, mirror or dielectric term.
    fn default() -> Self {
        Self {
            color: None,
            texture: None,
            diffuse: 1.0,
            specular: 0.0,
            shininess: default_shininess(),
            mirror: 0.0,
            ior: None,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_shininess() -> f64 {
    32.0
}

/// Procedural textures.
///
/// ```
/// let t: quadray::scene::Texture = quadray::scene::from_str(
///     "Stripes(a: (1.0, 1.0, 1.0), b: (0.0, 0.0, 0.0), width: 0.5, axis: X)").unwrap();
/// assert!(matches!(t, quadray::scene::Texture::Stripes { .. }));
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Texture {
    /// `a` where floor(x/size)+floor(y/size)+floor(z/size) is even, else `b`.
    Checker {
        /// Colour of the even cells.
        a: Vec3,
        /// Colour of the odd cells.
        b: Vec3,
        /// Side of a cell, > 0.
        size: f64,
    },
    /// `a` where floor(p<sub>axis</sub> / width) is even, else `b`.
    Stripes {
        /// Colour of the even stripes.
        a: Vec3,
        /// Colour of the odd stripes.
        b: Vec3,
        /// Width of a stripe, > 0.
        width: f64,
        /// The axis the stripes change along.
        axis: Axis,
    },
}

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Axis {
    #[allow(missing_docs)]
    X,
    #[allow(missing_docs)]
    Y,
    #[allow(missing_docs)]
    Z,
}

impl Axis {
    /// 0, 1 or 2: the coordinate's index.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A scene object: the intersection of the insides of its shapes.
///
/// ```
/// let o: quadray::scene::Object = quadray::scene::from_str(r#"(name: "pillar", material: "red", shape: [
///     Cylinder(axis: Y, center: (2.2, 0.0, -1.0), radius: 0.4),
///     Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: 2.0),
/// ], shadows: false)"#).unwrap();
/// assert_eq!(o.shape.len(), 2);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// Unique among the objects; names the object in messages and shader comments.
    pub name: String,
    /// Name of an entry of `materials`.
    pub material: String,
    /// At least one; the object is the intersection of their insides.
    pub shape: Vec<Shape>,
    /// Applied to every shape, after the shape's own transform. Default: identity.
    #[serde(default)]
    pub transform: Transform,
    /// Whether the object blocks shadow rays. Default true.
    #[serde(default = "yes")]
    pub shadows: bool,
}

impl Object {
    /// An object with no transform that casts shadows.
    pub fn new(name: impl Into<String>, material: impl Into<String>, shape: Vec<Shape>) -> Self {
        Self { name: name.into(), material: material.into(), shape, transform: Transform::default(), shadows: true }
    }
}

fn yes() -> bool {
    true
}

/// Scale, then rotate (degrees about x, then y, then z), then translate.
///
/// ```
/// let t: quadray::scene::Transform = quadray::scene::from_str("(rotate: (0.0, 30.0, 0.0))").unwrap();
/// assert_eq!(t.scale, (1.0, 1.0, 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    /// Default (0, 0, 0).
    #[serde(default)]
    pub translate: Vec3,
    /// Degrees about x, then y, then z. Default (0, 0, 0).
    #[serde(default)]
    pub rotate: Vec3,
    /// Default (1, 1, 1).
    #[serde(default = "white")]
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self { translate: (0.0, 0.0, 0.0), rotate: (0.0, 0.0, 0.0), scale: (1.0, 1.0, 1.0) }
    }
}

/// One quadric surface; its inside is where f(p) <= 0.
///
/// ```
/// let s: Vec<quadray::scene::Shape> = quadray::scene::from_str("[
///     Sphere(center: (0.0, 1.0, 0.0), radius: 1.0),
///     Ellipsoid(center: (0.0, 0.0, 0.0), radii: (1.0, 2.0, 1.0)),
///     Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: 0.5),
///     Cone(axis: Y, apex: (0.0, 1.0, 0.0), half_angle: 25.0),
///     Paraboloid(axis: Y, vertex: (0.0, 0.0, 0.0), focal: 0.25),
///     Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (0.5, 1.0, 0.5), sheets: 1),
///     Plane(normal: (0.0, 1.0, 0.0), offset: 0.0),
///     Slab(normal: (0.0, 0.0, 1.0), min: -0.35, max: 0.35),
///     Quadric(xx: 1.0, zz: -1.0, y: -1.0),
///     Matrix([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, -1.0]]),
///     Sphere(center: (0.0, 0.0, 0.0), radius: 1.0, transform: (scale: (2.0, 1.0, 1.0))),
/// ]").unwrap();
/// assert_eq!(s.len(), 11);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
// The fields are the parameters of the README's table of shapes, one name
// each; a line of documentation per field would only repeat it.
#[allow(missing_docs)]
pub enum Shape {
    /// |p − center| <= radius.
    Sphere {
        center: Vec3,
        radius: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// Σ((p − center)ᵢ / radiiᵢ)² <= 1.
    Ellipsoid {
        center: Vec3,
        radii: Vec3,
        #[serde(default)]
        transform: Transform,
    },
    /// Infinite circular cylinder.
    Cylinder {
        axis: Axis,
        center: Vec3,
        radius: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// Infinite double cone; `half_angle` in degrees, in (0, 90).
    Cone {
        axis: Axis,
        apex: Vec3,
        half_angle: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// Opens toward +axis: radial² − 4·focal·(axial − vertex) <= 0.
    Paraboloid {
        axis: Axis,
        vertex: Vec3,
        focal: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// `radii` per coordinate; the component along `axis` scales the axial term.
    Hyperboloid {
        axis: Axis,
        center: Vec3,
        radii: Vec3,
        sheets: u8,
        #[serde(default)]
        transform: Transform,
    },
    /// The half-space n·p <= offset.
    Plane {
        normal: Vec3,
        offset: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// min <= n·p <= max.
    Slab {
        normal: Vec3,
        min: f64,
        max: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// f(p) = xx·x² + yy·y² + zz·z² + xy·xy + xz·xz + yz·yz + x·x + y·y + z·z + c.
    Quadric {
        #[serde(default)]
        xx: f64,
        #[serde(default)]
        yy: f64,
        #[serde(default)]
        zz: f64,
        #[serde(default)]
        xy: f64,
        #[serde(default)]
        xz: f64,
        #[serde(default)]
        yz: f64,
        #[serde(default)]
        x: f64,
        #[serde(default)]
        y: f64,
        #[serde(default)]
        z: f64,
        #[serde(default)]
        c: f64,
        #[serde(default)]
        transform: Transform,
    },
    /// The 4×4 matrix A of f(p) = (p,1)ᵀ A (p,1), as four rows of four; it is
    /// symmetrised as (A + Aᵀ)/2. Transform it through its object.
    Matrix(Vec<Vec<f64>>),
}

impl Shape {
    /// The variant's name as written in RON.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "Sphere",
            Shape::Ellipsoid { .. } => "Ellipsoid",
            Shape::Cylinder { .. } => "Cylinder",
            Shape::Cone { .. } => "Cone",
            Shape::Paraboloid { .. } => "Paraboloid",
            Shape::Hyperboloid { .. } => "Hyperboloid",
            Shape::Plane { .. } => "Plane",
            Shape::Slab { .. } => "Slab",
            Shape::Quadric { .. } => "Quadric",
            Shape::Matrix(_) => "Matrix",
        }
    }

    /// The shape's own transform (identity for the matrix form).
    pub fn transform(&self) -> Transform {
        match self {
            Shape::Sphere { transform, .. }
            | Shape::Ellipsoid { transform, .. }
            | Shape::Cylinder { transform, .. }
            | Shape::Cone { transform, .. }
            | Shape::Paraboloid { transform, .. }
            | Shape::Hyperboloid { transform, .. }
            | Shape::Plane { transform, .. }
            | Shape::Slab { transform, .. }
            | Shape::Quadric { transform, .. } => *transform,
            Shape::Matrix(_) => Transform::default(),
        }
    }
}
