//! The compiler's intermediate representation: the scene resolved to
//! world-space quadric coefficients, material indices and unit vectors.
//!
//! Plain data, in f64, in scene order. `lower` builds it and checks every
//! invariant stated here; codegen and the renderers only read it.
//! `Debug` output is the printed form that snapshots record.

use glam::{DMat4, DVec3, DVec4};

/// A lowered scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    pub camera: Camera,
    pub image: Image,
    pub max_bounces: u32,
    pub ambient: DVec3,
    pub background: DVec3,
    pub lights: Vec<Light>,
    /// Only materials some object uses, in file order.
    pub materials: Vec<Material>,
    pub objects: Vec<Object>,
}

/// The pinhole camera as an orthonormal frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    /// Unit vector toward `look_at`.
    pub forward: DVec3,
    /// Unit vector, forward × up.
    pub right: DVec3,
    /// Unit vector, right × forward.
    pub up: DVec3,
    /// tan(fov_y / 2).
    pub tan_half_fov: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// k of the k×k sample grid.
    pub samples_per_axis: u32,
}

impl Image {
    pub fn samples(&self) -> u32 {
        self.samples_per_axis * self.samples_per_axis
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    Point { position: DVec3, color: DVec3 },
    /// `to_light` is the unit vector −normalize(direction).
    Directional { to_light: DVec3, color: DVec3 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    pub surface: Surface,
    pub diffuse: f64,
    pub specular: f64,
    pub shininess: f64,
    pub mirror: f64,
    pub ior: Option<f64>,
}

impl Material {
    /// Whether a hit on this material spawns a reflected ray.
    pub fn reflects(&self) -> bool {
        self.mirror > 0.0 || self.ior.is_some()
    }
}

/// Where a material's colour comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    Solid(DVec3),
    Checker { a: DVec3, b: DVec3, size: f64 },
    Stripes { a: DVec3, b: DVec3, width: f64, axis: usize },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub name: String,
    /// Index into `Module::materials`.
    pub material: usize,
    /// Never empty.
    pub quadrics: Vec<Quadric>,
    pub shadows: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Quadric {
    /// The scene shape it came from (`Sphere`, `Slab`, ...).
    pub source: &'static str,
    /// World-space coefficients; every one finite and representable in f32.
    pub coeffs: Coeffs,
}

/// f(p) = xx·x² + yy·y² + zz·z² + xy·xy + xz·xz + yz·yz + x·x + y·y + z·z + c.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coeffs {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub c: f64,
}

impl Coeffs {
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
        let qd = self.half_gradient(d) - 0.5 * DVec3::new(self.x, self.y, self.z);
        let a = qd.dot(d);
        let half_b = self.half_gradient(o).dot(d);
        (a, half_b, self.eval(o))
    }

    /// True when f has no quadratic terms (a plane).
    pub fn is_linear(&self) -> bool {
        [self.xx, self.yy, self.zz, self.xy, self.xz, self.yz].iter().all(|v| *v == 0.0)
    }
}

/// What a scene needs from the shader; codegen emits nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Features {
    pub point_lights: bool,
    pub directional_lights: bool,
    /// Some light exists, so shadow rays are traced.
    pub shadows: bool,
    pub specular: bool,
    pub mirror: bool,
    pub dielectric: bool,
    /// More than one dielectric: the ior outside a surface depends on position.
    pub nested_dielectrics: bool,
    pub checker: bool,
    pub stripes: bool,
    /// Number of trace levels emitted: 1 + max_bounces when rays bounce, else 1.
    pub trace_levels: u32,
}

impl Module {
    /// The features the scene's materials and lights use.
    pub fn features(&self) -> Features {
        let used = |f: &dyn Fn(&Material) -> bool| self.materials.iter().any(f);
        let point_lights = self.lights.iter().any(|l| matches!(l, Light::Point { .. }));
        let directional_lights = self.lights.iter().any(|l| matches!(l, Light::Directional { .. }));
        let lit = !self.lights.is_empty();
        let mirror = used(&|m| m.mirror > 0.0);
        let dielectrics = self.materials.iter().filter(|m| m.ior.is_some()).count();
        let dielectric_objects =
            self.objects.iter().filter(|o| self.materials[o.material].ior.is_some()).count();
        let bounces = (mirror || dielectrics > 0) && self.max_bounces > 0;
        Features {
            point_lights,
            directional_lights,
            shadows: lit,
            specular: lit && used(&|m| m.specular > 0.0),
            mirror: mirror && self.max_bounces > 0,
            dielectric: dielectrics > 0 && self.max_bounces > 0,
            nested_dielectrics: dielectric_objects > 1 && self.max_bounces > 0,
            checker: used(&|m| matches!(m.surface, Surface::Checker { .. })),
            stripes: used(&|m| matches!(m.surface, Surface::Stripes { .. })),
            trace_levels: if bounces { self.max_bounces + 1 } else { 1 },
        }
    }
}
