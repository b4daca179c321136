//! Objects and their shapes: the quadrics, the axes they run along and the
//! transforms that place them.

use super::Vec3;
use serde::Deserialize;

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

/// A scene object: the intersection of the insides of its shapes, less the
/// parts in `minus`; or a `union` or `merge` of parts (docs/semantics.md §2.3).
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
    /// The object is the intersection of their insides. At least one,
    /// unless the object is a `union` or `merge`.
    #[serde(default)]
    pub shape: Vec<Shape>,
    /// Parts taken away from the intersection, each the intersection of its
    /// shapes (POV-Ray's `difference`). Default none.
    #[serde(default)]
    pub minus: Vec<Vec<Shape>>,
    /// The object is the union of these parts, each keeping its own surfaces
    /// where it lies inside another (POV-Ray's `union`). Default none.
    #[serde(default)]
    pub union: Vec<Part>,
    /// The object is the union of these parts without the surfaces inside
    /// it (POV-Ray's `merge`). Default none.
    #[serde(default)]
    pub merge: Vec<Part>,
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
        Self {
            name: name.into(),
            material: material.into(),
            shape,
            minus: Vec::new(),
            union: Vec::new(),
            merge: Vec::new(),
            transform: Transform::default(),
            shadows: true,
        }
    }
}

/// One part of a `union` or `merge`: the intersection of its shapes, less
/// the parts in `minus`.
///
/// ```
/// let p: quadray::scene::Part = quadray::scene::from_str(r#"(shape: [
///     Slab(normal: (1.0, 0.0, 0.0), min: -1.0, max: 1.0),
///     Slab(normal: (0.0, 1.0, 0.0), min: -1.0, max: 1.0),
/// ], minus: [[Sphere(center: (0.0, 0.0, 0.0), radius: 0.5)]])"#).unwrap();
/// assert_eq!(p.minus.len(), 1);
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// At least one; the part is the intersection of their insides.
    pub shape: Vec<Shape>,
    /// Parts taken away, each the intersection of its shapes. Default none.
    #[serde(default)]
    pub minus: Vec<Vec<Shape>>,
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
    #[serde(default = "super::white")]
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
