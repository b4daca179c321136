//! The compiler's intermediate representation: the scene resolved to
//! world-space quadric coefficients, material indices and unit vectors.
//!
//! Plain data, in f64, in scene order. `lower` builds it and checks every
//! invariant stated here; codegen and the renderers only read it.
//! `Debug` output is the printed form that snapshots record.

use crate::terms::Terms;
use glam::{DMat4, DVec3, DVec4};

pub use crate::display::{Display, ToneMap};

/// A lowered scene.
///
/// ```
/// let source = r#"Scene(
///     camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
///     materials: { "white": (), "unused": (mirror: 0.5) },
///     objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
/// )"#;
/// let scene = quadray::scene::parse(source, "ball.ron").unwrap();
/// let module = quadray::lower::lower(&scene).unwrap();
/// assert_eq!(module.materials.len(), 1); // "unused" is dropped
/// let sphere = &module.objects[0].quadrics[0];
/// assert_eq!(sphere.source, "Sphere");
/// assert_eq!(sphere.coeffs.eval(glam::DVec3::ZERO), -1.0); // inside
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Where the picture is taken from.
    pub camera: Camera,
    /// Image size and sample grid.
    pub image: Image,
    /// Deepest reflected or refracted ray traced; the primary ray is depth 0 (§7).
    pub max_bounces: u32,
    /// A reflected or refracted ray is traced only when its path weight is
    /// positive and at least this (§7).
    pub min_weight: f64,
    /// Linear RGB ambient light, multiplied by each hit's surface colour.
    pub ambient: DVec3,
    /// Linear RGB radiance of a ray that hits nothing.
    pub background: DVec3,
    /// The lights, in scene order.
    pub lights: Vec<Light>,
    /// Only materials some object uses, in file order.
    pub materials: Vec<Material>,
    /// The objects, in scene order (object k has id k + 1 in the id AOV).
    pub objects: Vec<Object>,
    /// Where this module's origin lies in world space: zero as lowered, the
    /// eye after [`Module::centred_on_eye`]. Textures are defined in world
    /// space, so they are looked up at p + origin.
    pub origin: DVec3,
}

/// The camera as an orthonormal frame, its view and its lens (§3, §3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// World-space position of the eye: the pinhole, the lens's centre, or
    /// the centre of an orthographic view.
    pub eye: DVec3,
    /// Unit vector toward `look_at`.
    pub forward: DVec3,
    /// Unit vector, forward × up.
    pub right: DVec3,
    /// Unit vector, right × forward.
    pub up: DVec3,
    /// Half the view's height: at unit distance along `forward` for a
    /// perspective camera (tan(fov_y / 2)), in world units for an
    /// orthographic one.
    pub half_height: f64,
    /// How the view maps to rays.
    pub projection: Projection,
    /// A thin lens (depth of field); None: a pinhole.
    pub lens: Option<Lens>,
}

/// How pixels map to primary rays (§3, §3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    /// Every ray through the eye (or the lens), spreading with the view.
    Perspective,
    /// Parallel rays along `forward`, starting on the plane through the eye.
    Orthographic,
}

/// A thin lens: the perspective camera's rays start on a disk about the eye
/// and meet again on the plane in focus (§3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lens {
    /// The disk's radius, half the scene's `aperture`.
    pub radius: f64,
    /// Distance along `forward` from the eye to the plane in focus.
    pub focal_distance: f64,
}

impl Camera {
    /// Whether every primary ray starts at the eye (a pinhole).
    pub fn is_pinhole(&self) -> bool {
        self.projection == Projection::Perspective && self.lens.is_none()
    }

    /// The primary ray of the view point (u, v), in units of the view's half
    /// height across and up from its centre, and of the lens point (lx, ly)
    /// on the unit disk (§3.2): its origin and unit direction, in f64.
    pub fn ray(&self, (u, v): (f64, f64), (lx, ly): (f64, f64)) -> (DVec3, DVec3) {
        let offset = self.right * (u * self.half_height) + self.up * (v * self.half_height);
        match (self.projection, self.lens) {
            (Projection::Orthographic, _) => (self.eye + offset, self.forward),
            (Projection::Perspective, None) => (self.eye, (self.forward + offset).normalize()),
            (Projection::Perspective, Some(lens)) => {
                let start = (self.right * lx + self.up * ly) * lens.radius;
                let d = (self.forward + offset) * lens.focal_distance - start;
                (self.eye + start, d.normalize())
            }
        }
    }
}

/// Shirley and Chiu's concentric map of the unit square onto the unit disk
/// (§3.2): rings of the square to rings of the disk, so that stratified
/// points stay stratified.
pub fn concentric_disk((x, y): (f64, f64)) -> (f64, f64) {
    let (a, b) = (2.0 * x - 1.0, 2.0 * y - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = std::f64::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() { (a, quarter * (b / a)) } else { (b, 2.0 * quarter - quarter * (a / b)) };
    (r * phi.cos(), r * phi.sin())
}

/// Output size and the samples per pixel (§3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Image {
    /// Pixels per row.
    pub width: u32,
    /// Rows of pixels.
    pub height: u32,
    /// Samples per pixel, in 1..=MAX_SAMPLES.
    pub samples: u32,
    /// How procedural textures are sampled (§5).
    pub texture_filter: TextureFilter,
    /// Adaptive anti-aliasing (§3.1): the colour threshold past which a
    /// pixel first traced at its centre is refined with `samples`; None:
    /// every pixel takes `samples`.
    pub adaptive: Option<f64>,
    /// How the linear picture is shown in 8 bits (§9).
    pub display: Display,
}

/// The discontinuity key of a primary ray (§3.1): an FNV-1a style hash
/// over what its tree met, in the order traced: each hit's 1-based object
/// id, then each light found blocked at it (i + 2³¹), then its reflected and
/// refracted subtrees. Kept to 24 bits, exact in an f32.
pub const KEY_BITS: u32 = 24;

/// The key's multiplier, FNV's 32-bit prime.
pub const KEY_PRIME: u32 = 16_777_619;

/// `key` after meeting `value` (an object id, or a blocked light's i + 2³¹).
pub fn key_step(key: u32, value: u32) -> u32 {
    (key ^ value).wrapping_mul(KEY_PRIME)
}

/// The most boxes a filtered texture's footprint is split into along the
/// ray (§5.1); library.wgsl's `footprint` writes it as 8.0.
pub const MAX_TEXTURE_TAPS: u32 = 8;

/// The most samples of an adaptive picture whose colour test reads the flat
/// picture (§3.1). Measured at 320×240 (docs/performance.md): at 16 samples
/// one filtered sample is nearer a textured pixel's average than 16 narrow
/// ones (textured.ron 1.47 against 1.65/255 for fixed 16), at 64 it is not
/// (adaptive 64 on the flat picture 1.30, on the colour 0.76, fixed 64
/// 0.65); counts between are not measured, so they read the colour.
pub const FLAT_MAX_SAMPLES: u32 = 16;

/// How a procedural texture is sampled at a hit (§5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum TextureFilter {
    /// Box-filtered over the footprint of the sample's ray cone.
    Box,
    /// At the hit point alone.
    Point,
}

/// The step of the R2 sequence in 32-bit fixed point: round(2³² / φ) and
/// round(2³² / φ²) for the plastic number φ ≈ 1.3247179572 (§3).
pub const R2_STEP: [u32; 2] = [3_242_174_889, 2_447_445_414];

/// The step of the lens's sequence in 32-bit fixed point (§3.2):
/// round(2³² / ψ³) and round(2³² / ψ⁴) for ψ ≈ 1.1673039783, the root of
/// x⁵ = x + 1 (the last two axes of Roberts' R4 sequence, independent of
/// R2's over the rationals, so pixel and lens points do not correlate).
pub const LENS_STEP: [u32; 2] = [2_700_274_806, 2_313_257_605];

/// The steps of the sequence of light jitters (§4.5): round(2³²/ψ) and
/// round(2³²/ψ²), the first two axes of R4, independent over the rationals
/// of R2's and the lens's.
pub const LIGHT_STEP: [u32; 2] = [3_679_390_609, 3_152_041_523];

/// The 32-bit PCG hash (PCG-RXS-M-XS) that shifts each pixel's samples (§3).
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

impl Image {
    /// The spread of each sample's ray cone when a pixel has `samples`
    /// samples (§5): its width grows by this per unit of path length. A
    /// pixel's side at unit distance along the view is 2·tan(fov_y/2)/H;
    /// each of n samples covers 1/√n of it. 0 when textures are point
    /// sampled.
    pub fn cone_spread(&self, camera: &Camera, samples: u32) -> f64 {
        match camera.projection {
            Projection::Perspective => self.cone_size(camera, samples),
            Projection::Orthographic => 0.0,
        }
    }

    /// The width of each sample's ray cone where its primary ray starts
    /// (§5): 0 for a perspective camera, whose cone starts at the eye (a
    /// lens's blur is in its samples, not its cones); an orthographic
    /// camera's cones keep a sample's share of a pixel, 2·half_height/H/√n.
    pub fn cone_start(&self, camera: &Camera, samples: u32) -> f64 {
        match camera.projection {
            Projection::Perspective => 0.0,
            Projection::Orthographic => self.cone_size(camera, samples),
        }
    }

    /// A sample's share of a pixel's side, 2·half_height/H/√n, at unit
    /// distance or in world units; 0 when textures are point sampled.
    fn cone_size(&self, camera: &Camera, samples: u32) -> f64 {
        match self.texture_filter {
            TextureFilter::Point => 0.0,
            TextureFilter::Box => 2.0 * camera.half_height / f64::from(self.height) / f64::from(samples.max(1)).sqrt(),
        }
    }

    /// Where the sample at offset (sx, sy) of pixel (px, py) lies on the
    /// view, in units of its half height from the centre (§3): u across,
    /// v up.
    pub fn view_point(&self, px: u32, py: u32, (sx, sy): (f64, f64)) -> (f64, f64) {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        (((f64::from(px) + sx) / w * 2.0 - 1.0) * (w / h), 1.0 - (f64::from(py) + sy) / h * 2.0)
    }

    /// The lens point of sample `i` of pixel (px, py) on the unit square
    /// (§3.2): its centre for one sample, else a second additive sequence,
    /// steps [`LENS_STEP`], shifted by the next two hashes of the pixel's
    /// seed chain.
    pub fn lens_offset(&self, px: u32, py: u32, i: u32) -> (f64, f64) {
        if self.samples <= 1 {
            return (0.5, 0.5);
        }
        let h2 = pcg(pcg(pcg(px ^ pcg(py))));
        let seed = [h2, pcg(h2)];
        let [x, y] = [0, 1].map(|k| f64::from(seed[k].wrapping_add(i.wrapping_mul(LENS_STEP[k])) >> 8) / 16_777_216.0);
        (x, y)
    }

    /// Sample `i` of pixel (px, py)'s point in each area light's cells
    /// (§4.5): the cells' centres at one sample a pixel, else an additive
    /// sequence of steps [`LIGHT_STEP`] shifted by the two hashes after the
    /// lens's in the pixel's seed chain.
    pub fn light_jitter(&self, px: u32, py: u32, i: u32) -> (f64, f64) {
        if self.samples <= 1 {
            return (0.5, 0.5);
        }
        let h3 = pcg(pcg(pcg(pcg(pcg(px ^ pcg(py))))));
        let seed = [h3, pcg(h3)];
        let [x, y] = [0, 1].map(|k| f64::from(seed[k].wrapping_add(i.wrapping_mul(LIGHT_STEP[k])) >> 8) / 16_777_216.0);
        (x, y)
    }

    /// The offset in [0, 1)² of sample `i` of pixel (px, py) (§3): the pixel
    /// centre when the pixel has one sample, else the R2 sequence shifted
    /// by a hash of the pixel, in wrapping 32-bit integers, so that every
    /// renderer takes the same offsets exactly.
    pub fn sample_offset(&self, px: u32, py: u32, i: u32) -> (f64, f64) {
        if self.samples <= 1 {
            return (0.5, 0.5);
        }
        let hx = pcg(px ^ pcg(py));
        let seed = [hx, pcg(hx)];
        let [x, y] = [0, 1].map(|k| f64::from(seed[k].wrapping_add(i.wrapping_mul(R2_STEP[k])) >> 8) / 16_777_216.0);
        (x, y)
    }
}

/// A light source in world space; its light does not fall off with distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Light from a point; shadow rays toward it end at the point.
    Point {
        /// World-space position.
        position: DVec3,
        /// Linear RGB intensity.
        color: DVec3,
    },
    /// Light from infinitely far away, arriving along one direction.
    Directional {
        /// Unit vector toward the light: −normalize(direction).
        to_light: DVec3,
        /// Linear RGB intensity.
        color: DVec3,
    },
    /// A point light shining in a cone (§4.1).
    Spot {
        /// World-space position.
        position: DVec3,
        /// Unit vector along the cone's axis, the way the light points.
        axis: DVec3,
        /// cos of the cone's half-angle: no light where cos α is below it.
        cos_cone: f64,
        /// cos of the hotspot's half-angle, >= cos_cone: full light above it.
        cos_hotspot: f64,
        /// Linear RGB intensity.
        color: DVec3,
    },
    /// One cell of an area light (§4.5): a point light at corner + ξ.x·edges[0]
    /// + ξ.y·edges[1], ξ the sample's light jitter ([`Image::light_jitter`]).
    /// An area light's cells are consecutive in [`Module::lights`], row by
    /// row.
    Cell {
        /// The cell's corner, world space.
        corner: DVec3,
        /// Its two sides.
        edges: [DVec3; 2],
        /// The area light's colour over its cells' count.
        color: DVec3,
        /// How many cells its area light has (1/cells of a light, in the
        /// shadow AOV's share).
        cells: u32,
    },
}

impl Light {
    /// The share of one scene light this light is: 1/cells for a cell of an
    /// area light, else 1.
    pub fn share(&self) -> f64 {
        match *self {
            Light::Cell { cells, .. } => 1.0 / f64::from(cells.max(1)),
            _ => 1.0,
        }
    }

    /// Where a point, spot or cell light shines from for light jitter ξ;
    /// None for a directional light.
    pub fn position(&self, jitter: (f64, f64)) -> Option<DVec3> {
        match *self {
            Light::Point { position, .. } | Light::Spot { position, .. } => Some(position),
            Light::Cell { corner, edges, .. } => Some(corner + jitter.0 * edges[0] + jitter.1 * edges[1]),
            Light::Directional { .. } => None,
        }
    }

    /// The share of a spot light's colour that reaches a point c = cos α
    /// off its axis (§4.1): 1 in the hotspot, 0 outside the cone, a
    /// smoothstep in c between.
    pub fn spot_factor(cos_cone: f64, cos_hotspot: f64, c: f64) -> f64 {
        if c >= cos_hotspot {
            1.0
        } else if c <= cos_cone {
            0.0
        } else {
            let t = (c - cos_cone) / (cos_hotspot - cos_cone);
            t * t * (3.0 - 2.0 * t)
        }
    }
}

/// A material with its defaults filled in and its ranges checked (§4).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Its name in the scene's `materials` map.
    pub name: String,
    /// Where the surface colour C comes from.
    pub surface: Surface,
    /// Its terms (diffuse, specular, mirror, dielectric: the one list,
    /// [`crate::terms`]).
    pub terms: Terms,
}

impl Material {
    /// Whether a hit on this material spawns a reflected ray: it uses a
    /// term that bounces (a mirror, a dielectric).
    pub fn reflects(&self) -> bool {
        (crate::terms::Term::ALL.iter()).any(|&t| t.needs() == crate::terms::Needs::Bounces && self.terms.uses(t))
    }
}

/// How far inside the surface a procedural texture is evaluated, as a
/// share of its cell (a checker's size, a stripe's width): q = p − ε·n
/// with ε = size·TEXTURE_INSET (docs/semantics.md §5), so that a texture
/// on a plane at a cell boundary does not flicker with rounding there. The
/// compiled shader, the generic shader and the reference all read it here: it is part of what a
/// scene means.
pub const TEXTURE_INSET: f64 = 1e-3;

/// Where a material's colour comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// One linear RGB colour everywhere.
    Solid(DVec3),
    /// A 3D checkerboard of cubes (§5).
    Checker {
        /// Colour where ⌊x/size⌋ + ⌊y/size⌋ + ⌊z/size⌋ is even.
        a: DVec3,
        /// Colour where that sum is odd.
        b: DVec3,
        /// Side of a cube, > 0, in the units of its space.
        size: f64,
        /// The object's own space or world space.
        space: TextureSpace,
    },
    /// Layers across one axis (§5).
    Stripes {
        /// Colour where ⌊q_axis/width⌋ is even.
        a: DVec3,
        /// Colour where it is odd.
        b: DVec3,
        /// Thickness of a layer, > 0, in the units of its space.
        width: f64,
        /// 0, 1 or 2 for x, y or z.
        axis: usize,
        /// The object's own space or world space.
        space: TextureSpace,
    },
}

/// Where a texture is evaluated (§5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextureSpace {
    /// The object's own space: world points mapped by [`Object::frame`].
    Object,
    /// World space.
    World,
}

impl Surface {
    /// The colour averaged over the whole texture: a checker's or stripes'
    /// two colours half and half (§5). What the colour test of an adaptive
    /// picture takes for a filtered texture (§3.1).
    pub fn mean(&self) -> DVec3 {
        match *self {
            Surface::Solid(c) => c,
            Surface::Checker { a, b, .. } | Surface::Stripes { a, b, .. } => 0.5 * (a + b),
        }
    }

    /// Whether this surface's texture lies in its object's own space.
    pub fn in_object_space(&self) -> bool {
        matches!(
            self,
            Surface::Checker { space: TextureSpace::Object, .. } | Surface::Stripes { space: TextureSpace::Object, .. }
        )
    }
}

/// World space to an object's own space: q = linear·p + offset, the
/// inverse of the object's transform (§1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The linear part.
    pub linear: glam::DMat3,
    /// The translation.
    pub offset: DVec3,
}

impl Frame {
    /// The point p in the object's space.
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.linear * p + self.offset
    }
}

/// A scene object: the points inside all of its quadrics (§2), or its
/// solid's interior (§2.3).
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Its name in the scene; no two objects share one.
    pub name: String,
    /// Index into `Module::materials`.
    pub material: usize,
    /// Never empty.
    pub quadrics: Vec<Quadric>,
    /// Whether the object blocks shadow rays.
    pub shadows: bool,
    /// World space to the object's own space, where its texture lies
    /// (§5); None for an object without a transform (its space is the
    /// world's).
    pub frame: Option<Frame>,
    /// How its quadrics make its interior where that is more than their
    /// intersection: a difference, union or merge (§2.3). None: the
    /// intersection of every quadric.
    pub solid: Option<Solid>,
}

/// An interior built from the object's quadrics (§2.3): the union of its
/// bodies. A union keeps each body's surfaces where it lies inside another
/// (POV-Ray's `union`); the parts of one body merge (POV-Ray's `merge`).
///
/// The quadrics of a cut are complemented when lowered (their coefficients
/// negated), so every quadric's inside lies toward the interior and its
/// gradient points out of it, and the interior is monotone in the insides:
/// a part holds a point inside all of its kept quadrics and, for each cut,
/// inside one of the cut's quadrics at least.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// At least one; bodies are disjoint in their quadrics.
    pub bodies: Vec<Body>,
}

/// A body of a [`Solid`]: the union of its parts, without surfaces inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// At least one.
    pub parts: Vec<Part>,
}

/// A part of a [`Body`]: the intersection of `keep`, less each cut.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Indices into the object's quadrics; at least one.
    pub keep: Vec<usize>,
    /// Each a cut's quadrics (complemented): a point of the part is inside
    /// one of them at least.
    pub cuts: Vec<Vec<usize>>,
}

impl Part {
    /// Whether the point whose insides `inside(j)` gives is in the part.
    pub fn contains(&self, inside: &impl Fn(usize) -> bool) -> bool {
        self.keep.iter().all(|&j| inside(j)) && self.cuts.iter().all(|cut| cut.iter().any(|&j| inside(j)))
    }

    /// The object's quadrics the part names.
    pub fn quadrics(&self) -> impl Iterator<Item = usize> + '_ {
        self.keep.iter().chain(self.cuts.iter().flatten()).copied()
    }
}

impl Body {
    /// Whether the point whose insides `inside(j)` gives is in the body.
    pub fn contains(&self, inside: &impl Fn(usize) -> bool) -> bool {
        self.parts.iter().any(|part| part.contains(inside))
    }

    /// Whether the body names quadric `i`.
    pub fn names(&self, i: usize) -> bool {
        self.parts.iter().any(|part| part.quadrics().any(|j| j == i))
    }
}

impl Solid {
    /// Whether the point whose insides `inside(j)` gives is in the interior.
    pub fn contains(&self, inside: &impl Fn(usize) -> bool) -> bool {
        self.bodies.iter().any(|body| body.contains(inside))
    }

    /// Whether a point on quadric `i`, inside the others where `inside(j)`
    /// says so, is on the surface (§2.3): its body holds the point on one
    /// side of quadric `i` and not on the other. `inside(i)` is not asked.
    pub fn crosses(&self, i: usize, inside: &impl Fn(usize) -> bool) -> bool {
        self.bodies.iter().filter(|body| body.names(i)).any(|body| {
            let within = body.contains(&|j| j == i || inside(j));
            let without = body.contains(&|j| j != i && inside(j));
            within && !without
        })
    }
}

impl Object {
    /// The frame its material's texture is evaluated in: its own, where the
    /// texture lies in object space and the object has a transform.
    pub fn texture_frame(&self, material: &Material) -> Option<&Frame> {
        self.frame.as_ref().filter(|_| material.surface.in_object_space())
    }

    /// Whether the point whose insides of the object's quadrics `inside(j)`
    /// gives is in the interior: inside every quadric, or its solid's rule.
    pub fn contains(&self, inside: impl Fn(usize) -> bool) -> bool {
        match &self.solid {
            None => (0..self.quadrics.len()).all(inside),
            Some(solid) => solid.contains(&inside),
        }
    }

    /// Whether a point on quadric `i` is on the object's surface, given the
    /// insides of its other quadrics there (§2.2, §2.3).
    pub fn crosses(&self, i: usize, inside: impl Fn(usize) -> bool) -> bool {
        match &self.solid {
            None => (0..self.quadrics.len()).all(|j| j == i || inside(j)),
            Some(solid) => solid.crosses(i, &inside),
        }
    }
}

/// One surface of an object, after its shape's and object's transforms.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadric {
    /// The scene shape it came from (`Sphere`, `Slab`, ...).
    pub source: &'static str,
    /// Coefficients in the module's frame (world space as lowered); every
    /// one finite and representable in f32. Always `shape.transformed(&placement)`.
    pub coeffs: Coeffs,
    /// The shape about its own anchor (a sphere's centre, a cone's apex), so
    /// that no offset of the scene is squared into its constant term.
    pub shape: Coeffs,
    /// Shape frame to the module's frame: object · shape transform · anchor.
    pub placement: DMat4,
}

impl Quadric {
    /// A quadric given by its coefficients in the module's frame.
    pub fn new(source: &'static str, coeffs: Coeffs) -> Self {
        Self { source, coeffs, shape: coeffs, placement: DMat4::IDENTITY }
    }

    /// Placed by `placement`: the coefficients are formed from the shape.
    pub fn placed(source: &'static str, shape: Coeffs, placement: DMat4) -> Self {
        Self { source, coeffs: shape.transformed(&placement), shape, placement }
    }

    /// The same surface in a frame `to` maps the current one into. The map
    /// is composed into the placement before the coefficients are formed
    /// again, so an offset shared by the scene and the frame cancels in the
    /// placement's translation (one subtraction) instead of in coefficients
    /// that hold its square.
    pub fn moved(&self, to: &DMat4) -> Self {
        Self::placed(self.source, self.shape, *to * self.placement)
    }

    /// The complement (§2.3): −f, whose inside is the shape's outside and
    /// whose gradient points into the shape.
    pub fn complement(&self) -> Self {
        Self { shape: self.shape.negated(), coeffs: self.coeffs.negated(), ..self.clone() }
    }
}

/// f(p) = xx·x² + yy·y² + zz·z² + xy·xy + xz·xz + yz·yz + x·x + y·y + z·z + c.
///
/// The inside is f(p) <= 0, the surface f(p) = 0 (§1).
///
/// ```
/// use glam::{DMat4, DVec3};
/// use quadray::ir::Coeffs;
///
/// // The unit sphere x² + y² + z² − 1, built from squares.
/// let mut sphere = Coeffs { c: -1.0, ..Default::default() };
/// for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
///     sphere.add_square(1.0, axis, 0.0);
/// }
/// assert!(sphere.eval(DVec3::ZERO) < 0.0);
/// assert_eq!(sphere.eval(DVec3::Y), 0.0);
///
/// // Moved to x = 2: the shape moves, not the space.
/// let moved = sphere.transformed(&DMat4::from_translation(DVec3::new(2.0, 0.0, 0.0)));
/// assert!(moved.eval(DVec3::new(3.0, 0.0, 0.0)).abs() < 1e-12);
/// assert_eq!(moved.half_gradient(DVec3::new(3.0, 0.0, 0.0)), DVec3::X);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coeffs {
    /// Coefficient of x².
    pub xx: f64,
    /// Coefficient of y².
    pub yy: f64,
    /// Coefficient of z².
    pub zz: f64,
    /// Coefficient of x·y (twice the matrix entry A₀₁).
    pub xy: f64,
    /// Coefficient of x·z (twice A₀₂).
    pub xz: f64,
    /// Coefficient of y·z (twice A₁₂).
    pub yz: f64,
    /// Coefficient of x (twice A₀₃).
    pub x: f64,
    /// Coefficient of y (twice A₁₃).
    pub y: f64,
    /// Coefficient of z (twice A₂₃).
    pub z: f64,
    /// Constant term.
    pub c: f64,
}

impl Coeffs {
    /// −f: the closure of the outside of f (§2.3's complement).
    pub fn negated(&self) -> Coeffs {
        let [xx, yy, zz, xy, xz, yz, x, y, z, c] = self.to_array().map(|v| -v);
        Coeffs { xx, yy, zz, xy, xz, yz, x, y, z, c }
    }

    /// The ten coefficients in declaration order.
    pub fn to_array(&self) -> [f64; 10] {
        [self.xx, self.yy, self.zz, self.xy, self.xz, self.yz, self.x, self.y, self.z, self.c]
    }

    /// Adds w·(l·p + k)².
    pub fn add_square(&mut self, w: f64, l: DVec3, k: f64) {
        self.xx += w * l.x * l.x;
        self.yy += w * l.y * l.y;
        self.zz += w * l.z * l.z;
        self.xy += 2.0 * w * l.x * l.y;
        self.xz += 2.0 * w * l.x * l.z;
        self.yz += 2.0 * w * l.y * l.z;
        self.x += 2.0 * w * k * l.x;
        self.y += 2.0 * w * k * l.y;
        self.z += 2.0 * w * k * l.z;
        self.c += w * k * k;
    }

    /// Adds l·p + k.
    pub fn add_linear(&mut self, l: DVec3, k: f64) {
        self.x += l.x;
        self.y += l.y;
        self.z += l.z;
        self.c += k;
    }

    /// The symmetric matrix A with f(p) = (p,1)ᵀ A (p,1).
    pub fn to_matrix(&self) -> DMat4 {
        let h = 0.5;
        DMat4::from_cols(
            DVec4::new(self.xx, h * self.xy, h * self.xz, h * self.x),
            DVec4::new(h * self.xy, self.yy, h * self.yz, h * self.y),
            DVec4::new(h * self.xz, h * self.yz, self.zz, h * self.z),
            DVec4::new(h * self.x, h * self.y, h * self.z, self.c),
        )
    }

    /// Reads a matrix, symmetrising it: (A + Aᵀ)/2.
    pub fn from_matrix(m: &DMat4) -> Self {
        let a = |r: usize, c: usize| m.col(c)[r];
        let off = |r: usize, c: usize| a(r, c) + a(c, r);
        Self {
            xx: a(0, 0),
            yy: a(1, 1),
            zz: a(2, 2),
            xy: off(0, 1),
            xz: off(0, 2),
            yz: off(1, 2),
            x: off(0, 3),
            y: off(1, 3),
            z: off(2, 3),
            c: a(3, 3),
        }
    }

    /// The quadric of the surface moved by `m`: A' = M⁻ᵀ A M⁻¹.
    pub fn transformed(&self, m: &DMat4) -> Self {
        let inv = m.inverse();
        Self::from_matrix(&(inv.transpose() * self.to_matrix() * inv))
    }

    /// f(p): <= 0 inside, 0 on the surface.
    pub fn eval(&self, p: DVec3) -> f64 {
        let Self { xx, yy, zz, xy, xz, yz, x, y, z, c } = *self;
        xx * p.x * p.x
            + yy * p.y * p.y
            + zz * p.z * p.z
            + xy * p.x * p.y
            + xz * p.x * p.z
            + yz * p.y * p.z
            + x * p.x
            + y * p.y
            + z * p.z
            + c
    }

    /// ∇f / 2 = Q p + l, which points outward.
    pub fn half_gradient(&self, p: DVec3) -> DVec3 {
        let h = 0.5;
        DVec3::new(
            self.xx * p.x + h * (self.xy * p.y + self.xz * p.z + self.x),
            self.yy * p.y + h * (self.xy * p.x + self.yz * p.z + self.y),
            self.zz * p.z + h * (self.xz * p.x + self.yz * p.y + self.z),
        )
    }

    /// f(o + t·d) = a·t² + 2·half_b·t + c, as (a, half_b, c).
    pub fn along_ray(&self, o: DVec3, d: DVec3) -> (f64, f64, f64) {
        // a = dᵀQd from the quadratic terms alone: subtracting the linear
        // part from the half-gradient would cancel when it dominates.
        let a = self.xx * d.x * d.x
            + self.yy * d.y * d.y
            + self.zz * d.z * d.z
            + self.xy * d.x * d.y
            + self.xz * d.x * d.z
            + self.yz * d.y * d.z;
        let half_b = self.half_gradient(o).dot(d);
        (a, half_b, self.eval(o))
    }

    /// True when f has no quadratic terms (a plane).
    pub fn is_linear(&self) -> bool {
        [self.xx, self.yy, self.zz, self.xy, self.xz, self.yz].iter().all(|v| *v == 0.0)
    }
}

impl Module {
    /// Whether some material has a procedural texture (§5).
    pub fn has_textures(&self) -> bool {
        self.materials.iter().any(|m| !matches!(m.surface, Surface::Solid(_)))
    }

    /// Whether textures are box-filtered over ray cones (§5.1): some
    /// material has one, and the image's filter is Box.
    pub fn filters_textures(&self) -> bool {
        self.image.texture_filter == TextureFilter::Box && self.has_textures()
    }

    /// Whether the colour test of this adaptive picture reads its flat
    /// picture (§3.1): the first pass's colour with its primary hit's
    /// filtered texture at its mean, up to [`FLAT_MAX_SAMPLES`] samples. A
    /// filtered texture's steps are already averaged over the pixel, so
    /// samples spent on them buy nothing.
    pub fn tests_flat_colour(&self) -> bool {
        self.image.adaptive.is_some() && self.filters_textures() && self.image.samples <= FLAT_MAX_SAMPLES
    }

    /// The shadow casters whose material is a dielectric, which dim a shadow
    /// ray instead of blocking it (§4.4).
    pub fn glass_casters(&self) -> impl Iterator<Item = usize> + '_ {
        (self.objects.iter().enumerate())
            .filter(|(_, o)| o.shadows && self.materials.get(o.material).is_some_and(|m| m.terms.ior.is_some()))
            .map(|(i, _)| i)
    }

    /// Whether some shadow caster is a dielectric ([`Self::glass_casters`]).
    pub fn casts_through_glass(&self) -> bool {
        self.glass_casters().next().is_some()
    }

    /// The most crossings a straight line can make with the boundaries of
    /// the [`Self::glass_casters`]: each crossing is a root of one of their
    /// quadrics, and a quadric has at most two along a line.
    pub fn glass_crossings(&self) -> u32 {
        self.glass_casters().map(|i| 2 * self.objects[i].quadrics.len() as u32).sum()
    }

    /// Per object, the numbers of its quadrics across the scene (q0, q1, ...
    /// in scene order): the one numbering the passes, the shader's
    /// functions, `hit.quadric` and `inspect` share.
    pub fn quadric_ids(&self) -> Vec<std::ops::Range<usize>> {
        let mut first = 0;
        (self.objects.iter())
            .map(|o| {
                first += o.quadrics.len();
                first - o.quadrics.len()..first
            })
            .collect()
    }

    /// The scene in the frame whose origin is the eye (the tracing frame of
    /// the compiled shader, the generic shader and the reference).
    ///
    /// The compiler knows the eye, so it moves every quadric and light (in
    /// f64) so that the eye is the origin before anything is rounded to an
    /// f32 literal. Far from the world origin this keeps the precision f32
    /// would otherwise lose in every coefficient. The move is composed into
    /// each quadric's placement before its coefficients are formed
    /// ([`Quadric::moved`]): moving world coefficients instead would
    /// subtract from a constant term of the order of the offset squared,
    /// whose low digits f64 has already lost (1e14 at 1e7 from the origin).
    pub fn centred_on_eye(&self) -> Module {
        let eye = self.camera.eye;
        let mut moved = self.clone();
        let to_eye = DMat4::from_translation(-eye);
        for object in &mut moved.objects {
            for quadric in &mut object.quadrics {
                *quadric = quadric.moved(&to_eye);
            }
        }
        for light in &mut moved.lights {
            if let Light::Point { position, .. } | Light::Spot { position, .. } | Light::Cell { corner: position, .. } =
                light
            {
                *position -= eye;
            }
        }
        moved.camera.eye = DVec3::ZERO;
        moved.origin = self.origin + eye;
        moved
    }
}
