//! The scene format: serde types of the RON files users write.
//!
//! Every type rejects unknown fields, and every optional field has a
//! documented default. Each type's doc shows the RON that builds it.

mod explain;
mod material;
mod named;
mod parse;
mod shape;
pub mod spans;
pub mod suggest;

pub use material::{Material, Texture, TextureSpace};
pub use named::NamedMap;
pub use parse::{ParseError, from_str, parse};
pub use shape::{Axis, Object, Part, Shape, Transform};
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
/// assert_eq!(c.vertical_fov(640, 480), 40.0);
/// // The horizontal field of view instead: 2·atan(tan(60°/2)·480/640).
/// let wide: quadray::scene::Camera = quadray::scene::from_str(
///     "(eye: (0.0, 1.5, 6.0), look_at: (0.0, 0.8, 0.0), fov_x: 60.0)").unwrap();
/// assert!((wide.vertical_fov(640, 480) - 46.826).abs() < 1e-3);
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
    /// Vertical field of view in degrees, in (0, 180). Default 40 when
    /// neither it nor `fov_x` is given.
    #[serde(default)]
    pub fov_y: Option<f64>,
    /// Horizontal field of view in degrees, in (0, 180), instead of `fov_y`.
    #[serde(default)]
    pub fov_x: Option<f64>,
    /// `Perspective` (default) or `Orthographic(height: h)`: parallel rays
    /// along the view, over a view h world units tall (docs/semantics.md
    /// §3.2).
    #[serde(default)]
    pub projection: Projection,
    /// The lens's diameter, for depth of field; 0 (default) is a pinhole.
    /// Sampled with the pixel's samples (docs/semantics.md §3.2).
    #[serde(default)]
    pub aperture: f64,
    /// Distance along the view from the eye to the plane in focus. Default:
    /// the distance from eye to look_at.
    #[serde(default)]
    pub focal_distance: Option<f64>,
}

/// How the camera's view maps to rays (docs/semantics.md §3.2).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Projection {
    /// Rays from the eye through the view, `fov_y` (or `fov_x`) wide.
    #[default]
    Perspective,
    /// Parallel rays along the view from the plane through the eye.
    Orthographic {
        /// The view's height in world units; its width follows the image's
        /// aspect.
        height: f64,
    },
}

impl Camera {
    /// The vertical field of view in degrees of a `width` × `height`
    /// picture: `fov_y`, or the one `fov_x` gives, tan(fov_y/2) =
    /// tan(fov_x/2)·height/width, or the default 40.
    pub fn vertical_fov(&self, width: u32, height: u32) -> f64 {
        match (self.fov_y, self.fov_x) {
            (Some(y), _) => y,
            (None, Some(x)) => {
                let tan_y = (x.to_radians() / 2.0).tan() * f64::from(height) / f64::from(width);
                2.0 * tan_y.atan().to_degrees()
            }
            (None, None) => DEFAULT_FOV_Y,
        }
    }
}

/// The vertical field of view when a camera gives none, in degrees.
pub const DEFAULT_FOV_Y: f64 = 40.0;

impl Default for Camera {
    /// At (0, 0, 5) looking at the origin.
    fn default() -> Self {
        Self {
            eye: (0.0, 0.0, 5.0),
            look_at: (0.0, 0.0, 0.0),
            up: default_up(),
            fov_y: None,
            fov_x: None,
            projection: Projection::Perspective,
            aperture: 0.0,
            focal_distance: None,
        }
    }
}

fn default_up() -> Vec3 {
    (0.0, 1.0, 0.0)
}

/// Output size and anti-aliasing.
///
/// ```
/// let i: quadray::scene::ImageSettings = quadray::scene::from_str("(width: 320, samples: 4)").unwrap();
/// assert_eq!((i.width, i.height, i.samples), (320, 480, Some(4)));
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
    /// Samples per pixel, in 1..=256: the pixel centre for 1, else the R2
    /// sequence shifted per pixel (docs/semantics.md §3). Absent, with
    /// `adaptive` absent too: [`DEFAULT_SAMPLES`] adaptive ones (fixed with
    /// a lens); with `adaptive: true`, [`DEFAULT_SAMPLES`]; with `adaptive:
    /// false`, 1.
    #[serde(default)]
    pub samples: Option<u32>,
    /// How procedural textures are sampled: `Box`, filtered over each
    /// sample's footprint so that a far checker does not alias, or
    /// `Point`, at the hit point alone (docs/semantics.md §5). Default Box.
    #[serde(default)]
    pub texture_filter: TextureFilter,
    /// Adaptive anti-aliasing: a first pass at one sample (the centre)
    /// per pixel, then `samples` only where a pixel differs from a
    /// neighbour, in what its rays hit or in colour by more than
    /// `threshold` (docs/semantics.md §3.1). Absent: adaptive when
    /// `samples` is absent too (and no lens asks for fixed samples), else
    /// every pixel takes `samples`.
    #[serde(default)]
    pub adaptive: Option<bool>,
    /// The colour difference, in [0, 1] units of 8-bit sRGB on any channel,
    /// past which an adaptive pixel is refined. Default 0.1.
    #[serde(default = "default_threshold")]
    pub threshold: f64,
    /// Stops the picture is brightened by (negative: darkened) before its
    /// tone map and 8-bit encode, within ±32 (docs/semantics.md §9.1).
    /// Default 0.
    #[serde(default)]
    pub exposure: f64,
    /// The curve from exposed linear radiance to the 8-bit picture: `None`
    /// (clamped), `Reinhard` or `Aces` (docs/semantics.md §9.1). An
    /// OpenEXR output stays linear. Default None.
    #[serde(default)]
    pub tone_map: ToneMap,
}

/// How exposed linear radiance is shown in 8 bits (docs/semantics.md §9.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum ToneMap {
    /// Clamped to [0, 1].
    #[default]
    None,
    /// x / (1 + x).
    Reinhard,
    /// Narkowicz's fit of the ACES filmic curve.
    Aces,
}

fn default_threshold() -> f64 {
    0.1
}

/// How a procedural texture is sampled at a hit (docs/semantics.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum TextureFilter {
    /// Box-filtered over the footprint of the sample's ray cone.
    #[default]
    Box,
    /// At the hit point alone.
    Point,
}

impl Default for ImageSettings {
    fn default() -> Self {
        Self {
            width: default_width(),
            height: default_height(),
            samples: None,
            texture_filter: TextureFilter::Box,
            adaptive: None,
            threshold: default_threshold(),
            exposure: 0.0,
            tone_map: ToneMap::None,
        }
    }
}

fn default_width() -> u32 {
    640
}
fn default_height() -> u32 {
    480
}
/// The samples of a pixel when the scene names none: refined adaptively
/// where the picture needs them (docs/semantics.md §3.1), at every pixel
/// with a lens.
pub const DEFAULT_SAMPLES: u32 = 16;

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
    /// A point light shining in a cone about `direction`
    /// (docs/semantics.md §4.1).
    Spot {
        /// Where the light is.
        position: Vec3,
        /// The cone's axis, the way the light points; must not be zero.
        direction: Vec3,
        /// Half-angle of the cone in degrees, in (0, 90]: no light beyond it.
        cone: f64,
        /// Half-angle in degrees of the full-intensity core, in [0, cone];
        /// the light fades by a smoothstep from it to the cone's edge.
        /// Default: the cone (a hard edge).
        #[serde(default)]
        hotspot: Option<f64>,
        /// Default (1, 1, 1).
        #[serde(default = "white")]
        color: Vec3,
    },
    /// A rectangle of light, corner + u·edges.0 + v·edges.1 for u, v in
    /// [0, 1], cut into a grid of cells that each cast a shadow ray per hit,
    /// at a point each sample of the pixel moves (docs/semantics.md §4.5):
    /// soft shadows.
    Area {
        /// One corner of the rectangle.
        corner: Vec3,
        /// Its two sides from the corner; neither zero, not parallel.
        edges: (Vec3, Vec3),
        /// Cells along each side, each 1..=16. Default (1, 1): the pixel's
        /// samples alone spread the light's points.
        #[serde(default = "one_cell")]
        grid: (u32, u32),
        /// The whole light's colour, shared among its cells. Default (1, 1, 1).
        #[serde(default = "white")]
        color: Vec3,
    },
}

fn one_cell() -> (u32, u32) {
    (1, 1)
}

fn white() -> Vec3 {
    (1.0, 1.0, 1.0)
}
