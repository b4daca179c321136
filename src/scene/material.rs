//! Materials and their procedural textures.

use super::{Axis, Vec3};
use serde::Deserialize;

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
