//! The terms a material can have beside its colour, listed once.
//!
//! `material_terms!` is the list. Each stage expands it into its own part:
//! the scene's fields and defaults (`scene::Material`), their checks
//! (`lower`), and here the [`Term`]s with what prune, codegen, the generic
//! shader and `inspect` read of them, and [`Terms`], the checked values the
//! IR carries. What a term does to light is the one thing written per
//! renderer: the WGSL shading (the templates and the generic shader) and
//! the reference's `shade.rs`; tests/terms.rs fails, naming the term and
//! the renderer, where one of them ignores a term.
//!
//! A new term is one entry here, its shading in those renderers (for a term
//! that spawns rays, both trace templates and the kernel's ray bound too),
//! its definition in docs/semantics.md §4 and its row in the README's field
//! table (cli/tests/readme.rs names a missing one). The random test scenes
//! draw every field from the list.

/// The list. Per term: the feature as prune's notes and `inspect` name it;
/// what it needs to show at all (`Always`, `Use`, `Lights`, `Bounces`); when a
/// material uses it; how `inspect` describes it; the reason a shader
/// without it gives when no material uses it; a material that uses it, as
/// RON fields (tests/terms.rs); and its fields: name, kind, default, check,
/// whether a watch draft may change it live (`Live`) or the shader bakes it
/// (`Literal`, it shapes the code), a comment for the WGSL struct, and the
/// range random test scenes draw it from.
macro_rules! material_terms {
    ($($then:ident)::+ $([$($args:tt)*])?) => {
        $($then)::+! { $([$($args)*])?
            Diffuse {
                feature: "diffuse term",
                needs: Always,
                used: |t| t.diffuse > 0.0,
                shown: |t| format!("diffuse {}", t.diffuse),
                absent: "no material has diffuse > 0",
                example: "diffuse: 0.2",
                fields: {
                    /// Weight of the diffuse term (C·N·L), >= 0. Default 1.
                    diffuse: Scalar = 1.0, NonNegative, Live, "", 0.0..1.0;
                },
            },
            Specular {
                feature: "specular term",
                needs: Lights,
                used: |t| t.specular > 0.0,
                shown: |t| format!("specular {} (shininess {})", t.specular, t.shininess),
                absent: "no material has specular > 0",
                example: "specular: 0.8, shininess: 20.0",
                fields: {
                    /// Weight of the highlight (N·H)^shininess, >= 0; not tinted by the colour. Default 0.
                    specular: Scalar = 0.0, NonNegative, Live, "", 0.0..1.0;
                    /// Phong-Blinn exponent, >= 0. Default 32.
                    shininess: Scalar = 32.0, NonNegative, Live, "", 0.0..300.0;
                },
            },
            Mirror {
                feature: "mirror reflection",
                needs: Bounces,
                used: |t| t.mirror > 0.0,
                shown: |t| format!("mirror {}", t.mirror),
                absent: "no material has mirror > 0",
                example: "mirror: 0.8",
                fields: {
                    /// Reflectance of the mirror term, 0..1; not tinted by the colour. Default 0.
                    mirror: Scalar = 0.0, Unit, Literal, "", 0.0..1.0;
                },
            },
            Dielectric {
                feature: "refraction and Fresnel",
                needs: Bounces,
                used: |t| t.ior.is_some(),
                shown: |t| format!("dielectric, ior {} (Fresnel)", t.ior.unwrap_or(1.0)),
                absent: "no dielectric material",
                example: "diffuse: 0.0, ior: Some(1.5)",
                fields: {
                    /// Index of refraction, > 0; present means the material is a dielectric. Default None.
                    ior: Optional = None, Positive, Literal, "0 for opaque materials.", 1.0..2.5;
                },
            },
            Metal {
                feature: "metal reflection",
                needs: Bounces,
                used: |t| t.metal != glam::DVec3::ZERO,
                shown: |t| format!(
                    "metal, reflectance ({}, {}, {}) at normal incidence (Schlick)",
                    t.metal.x, t.metal.y, t.metal.z
                ),
                absent: "no material has a metal colour",
                example: "metal: (0.95, 0.64, 0.54)",
                fields: {
                    /// A conductor's reflectance at normal incidence per channel, 0..1: it reflects F0 + (1 − F0)(1 − cos θ)⁵ of each (Schlick), tinting what it mirrors; not with mirror or ior. Default (0, 0, 0).
                    metal: Colour = (0.0, 0.0, 0.0), Unit, Literal, "", 0.0..1.0;
                },
            },
            Absorption {
                feature: "absorption (Beer-Lambert)",
                needs: Use,
                used: |t| t.absorption != glam::DVec3::ZERO && t.ior.is_some(),
                shown: |t| format!(
                    "absorbs ({}, {}, {}) per unit length inside (Beer-Lambert)",
                    t.absorption.x, t.absorption.y, t.absorption.z
                ),
                absent: "no dielectric absorbs",
                example: "diffuse: 0.0, ior: Some(1.5), absorption: (0.2, 1.5, 2.5)",
                fields: {
                    /// A dielectric's absorption per unit length per channel, >= 0: light crossing a length L inside it keeps exp(−absorption·L). Needs ior. Default (0, 0, 0).
                    absorption: Colour = (0.0, 0.0, 0.0), NonNegative, Literal, "", 0.0..2.0;
                },
            },
        }
    };
}
pub(crate) use material_terms;

/// A field's type in the scene (`scene::Material`), by its kind.
macro_rules! scene_type {
    (Scalar) => { f64 };
    (Optional) => { Option<f64> };
    (Colour) => { (f64, f64, f64) };
}
pub(crate) use scene_type;

/// A field's type in the IR ([`Terms`]), by its kind.
macro_rules! ir_type {
    (Scalar) => { f64 };
    (Optional) => { Option<f64> };
    (Colour) => { glam::DVec3 };
}

/// The list's fields alone, in order, for the stages that need only them
/// (the scene's struct, the lowering's checks):
/// `material_terms!(crate::terms::fields_of [callback])` calls
/// `callback! { $(#[doc])* name: Kind = default, Check; ... }`.
macro_rules! fields_of {
    ([$($then:ident)::+] $(
        $term:ident {
            feature: $feature:literal,
            needs: $needs:ident,
            used: |$u:ident| $used:expr,
            shown: |$s:ident| $shown:expr,
            absent: $absent:literal,
            example: $example:literal,
            fields: { $( $(#[$doc:meta])* $field:ident : $kind:ident = $default:expr, $check:ident, $live:ident, $note:literal, $lo:literal..$hi:literal; )+ },
        },
    )+) => {
        $($then)::+! { $($( $(#[$doc])* $field: $kind = $default, $check; )+)+ }
    };
}
pub(crate) use fields_of;

macro_rules! define_terms {
    ($(
        $term:ident {
            feature: $feature:literal,
            needs: $needs:ident,
            used: |$u:ident| $used:expr,
            shown: |$s:ident| $shown:expr,
            absent: $absent:literal,
            example: $example:literal,
            fields: { $( $(#[$doc:meta])* $field:ident : $kind:ident = $default:expr, $check:ident, $live:ident, $note:literal, $lo:literal..$hi:literal; )+ },
        },
    )+) => {
        /// A term a material can have beside its colour, in the order the
        /// WGSL `Surface` struct lists their fields.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Term {
            $(
                #[doc = $feature]
                $term,
            )+
        }

        /// Every term's fields, in the list's order.
        pub const FIELDS: &[Field] = &[$($(Field {
            name: stringify!($field),
            kind: Kind::$kind,
            live: Live::$live,
            note: $note,
            random: ($lo, $hi),
        }),+),+];

        impl Term {
            /// Every term, in the list's order.
            pub const ALL: &'static [Term] = &[$(Term::$term),+];

            /// The feature as prune's notes and `inspect` name it.
            pub fn feature(self) -> &'static str {
                match self { $(Term::$term => $feature,)+ }
            }

            /// What the term needs to show in a picture at all.
            pub fn needs(self) -> Needs {
                match self { $(Term::$term => Needs::$needs,)+ }
            }

            /// Why a shader leaves the term out when no material uses it.
            pub fn absent(self) -> &'static str {
                match self { $(Term::$term => $absent,)+ }
            }

            /// RON fields of a material that uses the term (tests/terms.rs).
            pub fn example(self) -> &'static str {
                match self { $(Term::$term => $example,)+ }
            }

            /// The term's fields, in the order of the WGSL struct.
            pub fn fields(self) -> &'static [Field] {
                match self {
                    $(Term::$term => &[$(Field {
                        name: stringify!($field),
                        kind: Kind::$kind,
                        live: Live::$live,
                        note: $note,
                        random: ($lo, $hi),
                    }),+],)+
                }
            }
        }

        /// A material's terms, checked: what the IR carries.
        #[derive(Debug, Clone, PartialEq)]
        pub struct Terms {
            $($(
                $(#[$doc])*
                pub $field: ir_type!($kind),
            )+)+
        }

        impl Default for Terms {
            /// Each term at its default: fully diffuse, nothing else.
            fn default() -> Self {
                Self { $($($field: <ir_type!($kind)>::from($default),)+)+ }
            }
        }

        impl Terms {
            /// Whether a material with these values uses `term`.
            pub fn uses(&self, term: Term) -> bool {
                match term { $(Term::$term => { let $u = self; $used })+ }
            }

            /// How `inspect` describes `term` of these values.
            pub fn show(&self, term: Term) -> String {
                match term { $(Term::$term => { let $s = self; $shown })+ }
            }

            /// The values of `term`'s fields, in [`Term::fields`] order.
            pub fn values(&self, term: Term) -> Vec<Value> {
                match term { $(Term::$term => vec![$(Value::from(self.$field)),+],)+ }
            }
        }
    };
}

material_terms!(define_terms);

/// What a term needs, beside a material that uses it, to show in a picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    /// Nothing: every shader has it.
    Always,
    /// Nothing beyond a material that uses it.
    Use,
    /// Some light: it is a term of the light a surface reflects.
    Lights,
    /// max_bounces > 0: it spawns secondary rays.
    Bounces,
}

/// One field of a term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// Its name: the same in the scene, the IR and the WGSL structs.
    pub name: &'static str,
    /// Its kind, which gives its types.
    pub kind: Kind,
    /// Whether a watch draft changes it without a new pipeline.
    pub live: Live,
    /// A comment for the WGSL struct's field; empty for none.
    pub note: &'static str,
    /// The values random scenes draw it from (tests/common/random.rs), each
    /// component of a colour alike.
    pub random: (f64, f64),
}

/// The kind of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number (WGSL f32).
    Scalar,
    /// A number or none (WGSL f32, 0 for none).
    Optional,
    /// A linear RGB colour (WGSL vec3f).
    Colour,
}

impl Kind {
    /// Its WGSL type.
    pub fn wgsl(self) -> &'static str {
        match self {
            Kind::Scalar | Kind::Optional => "f32",
            Kind::Colour => "vec3f",
        }
    }
}

/// Whether a watch draft may change a field in place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Live {
    /// A draft's value of it lives in a uniform buffer.
    Live,
    /// The shader bakes it: a change needs a new pipeline.
    Literal,
}

/// A field's value as the shaders see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number; an absent optional one is 0.
    Scalar(f64),
    /// A colour.
    Colour(glam::DVec3),
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Scalar(v)
    }
}

impl From<Option<f64>> for Value {
    fn from(v: Option<f64>) -> Self {
        Value::Scalar(v.unwrap_or(0.0))
    }
}

impl From<glam::DVec3> for Value {
    fn from(v: glam::DVec3) -> Self {
        Value::Colour(v)
    }
}

/// The checks a field's value passes in the lowering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// >= 0 (each component of a colour).
    NonNegative,
    /// In 0..1.
    Unit,
    /// > 0.
    Positive,
}
