//! Materials and their procedural textures.

use super::{Axis, Vec3};
use serde::Deserialize;

// The scene's material type, expanded from the one list of terms.
macro_rules! scene_material {
    ($( $(#[$doc:meta])* $field:ident : $kind:ident = $default:expr, $check:ident; )+) => {
        /// A Phong-Blinn material with optional mirror and dielectric terms:
        /// a colour or a texture, and the terms of the one list
        /// (`crate::terms`), each defaulting as its doc says.
        ///
        /// ```
        /// let m: quadray::scene::Material = quadray::scene::from_str(
        ///     "(color: (0.9, 0.9, 0.9), diffuse: 0.05, specular: 0.8, shininess: 200.0, mirror: 0.9)").unwrap();
        /// assert_eq!(m.ior, None);
        /// let glass: quadray::scene::Material = quadray::scene::from_str("(diffuse: 0.0, ior: Some(1.5))").unwrap();
        /// assert_eq!(glass.ior, Some(1.5));
        /// ```
        #[derive(Debug, Clone, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct Material {
            /// Surface colour; give this or `texture`, not both. Default (1, 1, 1).
            pub color: Option<Vec3>,
            /// A procedural colour, evaluated in world space.
            pub texture: Option<Texture>,
            $(
                $(#[$doc])*
                pub $field: crate::terms::scene_type!($kind),
            )+
        }

        impl Default for Material {
            /// White, and each term at its default: fully diffuse, no
            /// specular, mirror or dielectric term.
            fn default() -> Self {
                Self { color: None, texture: None, $($field: $default,)+ }
            }
        }
    };
}

crate::terms::material_terms!(crate::terms::fields_of[scene_material]);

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
        /// Where the cells lie: in the object's own space (default), moving
        /// with its transform, or in world space.
        #[serde(default)]
        space: TextureSpace,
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
        /// Where the stripes lie: in the object's own space (default) or in
        /// world space.
        #[serde(default)]
        space: TextureSpace,
    },
}

/// The space a texture is evaluated in (docs/semantics.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum TextureSpace {
    /// The object's own space, before its `transform`: the texture moves,
    /// turns and scales with the object.
    #[default]
    Object,
    /// World space: the object moves through a fixed pattern.
    World,
}
