//! Random valid scenes for property tests: every shape kind with random
//! transforms, differences, unions and merges of them, materials
//! (textures, mirrors, dielectrics) and lights, seen
//! from z = 8 toward a point near the origin, at 64×48 with 4 samples.

use proptest::prelude::*;
use quadray::scene::{self, Axis, Light, Material, NamedMap, Object, Scene, Shape, Texture, TextureSpace, Transform};
use quadray::terms::{FIELDS, Kind};

fn number(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    lo..hi
}

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = scene::Vec3> {
    (number(lo, hi), number(lo, hi), number(lo, hi))
}

/// A vector at least `min` long in some component, so never zero.
fn direction() -> impl Strategy<Value = scene::Vec3> {
    (vec3(-1.0, 1.0), 0..3usize, prop::bool::ANY).prop_map(|(mut v, axis, negative)| {
        let big = if negative { -1.0 } else { 1.0 };
        match axis {
            0 => v.0 = big,
            1 => v.1 = big,
            _ => v.2 = big,
        }
        v
    })
}

fn color() -> impl Strategy<Value = scene::Vec3> {
    vec3(0.0, 1.0)
}

fn axis() -> impl Strategy<Value = Axis> {
    prop_oneof![Just(Axis::X), Just(Axis::Y), Just(Axis::Z)]
}

/// Scales of either sign, never near zero.
fn scale() -> impl Strategy<Value = f64> {
    (number(0.3, 3.0), prop::bool::ANY).prop_map(|(s, negative)| if negative { -s } else { s })
}

fn transform() -> impl Strategy<Value = Transform> {
    (vec3(-3.0, 3.0), vec3(-180.0, 180.0), (scale(), scale(), scale()))
        .prop_map(|(translate, rotate, scale)| Transform { translate, rotate, scale })
}

fn shape() -> impl Strategy<Value = Shape> {
    let p = || vec3(-2.0, 2.0);
    prop_oneof![
        (p(), number(0.1, 2.0), transform()).prop_map(|(center, radius, transform)| Shape::Sphere {
            center,
            radius,
            transform
        }),
        (p(), vec3(0.1, 2.0), transform()).prop_map(|(center, radii, transform)| Shape::Ellipsoid {
            center,
            radii,
            transform
        }),
        (axis(), p(), number(0.1, 2.0), transform()).prop_map(|(axis, center, radius, transform)| Shape::Cylinder {
            axis,
            center,
            radius,
            transform
        }),
        (axis(), p(), number(1.0, 89.0), transform()).prop_map(|(axis, apex, half_angle, transform)| Shape::Cone {
            axis,
            apex,
            half_angle,
            transform
        }),
        (axis(), p(), number(0.05, 2.0), transform()).prop_map(|(axis, vertex, focal, transform)| Shape::Paraboloid {
            axis,
            vertex,
            focal,
            transform
        }),
        (axis(), p(), vec3(0.1, 2.0), 1..=2u8, transform()).prop_map(|(axis, center, radii, sheets, transform)| {
            Shape::Hyperboloid { axis, center, radii, sheets, transform }
        }),
        (direction(), number(-2.0, 2.0), transform()).prop_map(|(normal, offset, transform)| Shape::Plane {
            normal,
            offset,
            transform
        }),
        (direction(), number(-2.0, 0.0), number(0.1, 2.0), transform())
            .prop_map(|(normal, min, width, transform)| Shape::Slab { normal, min, max: min + width, transform }),
        (vec3(0.5, 2.0), vec3(-1.0, 1.0), vec3(-1.0, 1.0), number(-2.0, 0.0), transform()).prop_map(
            |((xx, yy, zz), (xy, xz, yz), (x, y, z), c, transform)| Shape::Quadric {
                xx,
                yy,
                zz,
                xy,
                xz,
                yz,
                x,
                y,
                z,
                c,
                transform
            }
        ),
        prop::collection::vec(prop::collection::vec(number(-1.0, 1.0), 4), 4).prop_map(|mut rows| {
            rows[0][0] = 1.0; // never all zero
            Shape::Matrix(rows)
        }),
    ]
}

/// Object space three times in four (the default), else world space.
fn space() -> impl Strategy<Value = TextureSpace> {
    prop::bool::weighted(0.75).prop_map(|o| if o { TextureSpace::Object } else { TextureSpace::World })
}

/// A material: a colour or texture, and every field of the one list of
/// terms (`quadray::terms::FIELDS`) drawn from its range, an optional one
/// absent half the time; written as RON and parsed, as a user's would be.
fn material() -> impl Strategy<Value = Material> {
    let texture = prop_oneof![
        (color(), color(), number(0.1, 2.0), space()).prop_map(|(a, b, size, space)| Texture::Checker {
            a,
            b,
            size,
            space
        }),
        (color(), color(), number(0.1, 2.0), axis(), space())
            .prop_map(|(a, b, width, axis, space)| { Texture::Stripes { a, b, width, axis, space } }),
    ];
    let surface =
        prop_oneof![Just((None, None)), color().prop_map(|c| (Some(c), None)), texture.prop_map(|t| (None, Some(t)))];
    let fields = FIELDS.len();
    (surface, prop::collection::vec(0.0f64..1.0, 3 * fields), prop::collection::vec(prop::bool::ANY, fields)).prop_map(
        |((color, texture), draws, present)| {
            let mut ron = Vec::new();
            for (k, field) in FIELDS.iter().enumerate() {
                let (lo, hi) = field.random;
                let at = |i: usize| lo + draws[3 * k + i] * (hi - lo);
                ron.push(match field.kind {
                    Kind::Scalar => format!("{}: {}", field.name, at(0)),
                    Kind::Optional if present[k] => format!("{}: Some({})", field.name, at(0)),
                    Kind::Optional => continue,
                    Kind::Colour if present[k] => format!("{}: ({}, {}, {})", field.name, at(0), at(1), at(2)),
                    Kind::Colour => continue,
                });
            }
            let terms: Material =
                scene::from_str(&format!("({})", ron.join(", "))).expect("the list's ranges are valid");
            let mut material = Material { color, texture, ..terms };
            // What the lowering refuses (src/lower/settings.rs): a metal has
            // no mirror and no ior; absorption is inside a dielectric only.
            if material.metal != (0.0, 0.0, 0.0) {
                (material.mirror, material.ior) = (0.0, None);
            }
            if material.ior.is_none() {
                material.absorption = (0.0, 0.0, 0.0);
            }
            material
        },
    )
}

fn light() -> impl Strategy<Value = Light> {
    prop_oneof![
        (vec3(-5.0, 5.0), color()).prop_map(|(position, color)| Light::Point { position, color }),
        (direction(), color()).prop_map(|(direction, color)| Light::Directional { direction, color }),
        (vec3(-5.0, 5.0), direction(), number(5.0, 90.0), number(0.0, 1.0), color()).prop_map(
            |(position, direction, cone, share, color)| Light::Spot {
                position,
                direction,
                cone,
                hotspot: Some(cone * share),
                color
            }
        ),
        // Edges along x and z of their own lengths: never parallel.
        (vec3(-5.0, 5.0), number(0.1, 3.0), number(0.1, 3.0), 1..4u32, 1..4u32, color()).prop_map(
            |(corner, a, b, m, n, color)| Light::Area {
                corner,
                edges: ((a, 0.0, 0.0), (0.0, 0.0, b)),
                grid: (m, n),
                color
            }
        ),
    ]
}

/// How an object's shapes make it (docs/semantics.md §2.3): their
/// intersection, less cuts, or a union or merge of parts.
#[derive(Debug, Clone)]
enum Build {
    Intersection,
    Difference(Vec<Vec<Shape>>),
    Union(Vec<scene::Part>),
    Merge(Vec<scene::Part>),
}

fn cuts(most: usize) -> impl Strategy<Value = Vec<Vec<Shape>>> {
    prop::collection::vec(prop::collection::vec(shape(), 1..3), 1..most)
}

fn parts() -> impl Strategy<Value = Vec<scene::Part>> {
    let part = (prop::collection::vec(shape(), 1..3), prop::bool::weighted(0.3), cuts(2))
        .prop_map(|(shape, cut, minus)| scene::Part { shape, minus: if cut { minus } else { Vec::new() } });
    prop::collection::vec(part, 2..4)
}

/// One object in two an intersection, the rest differences, unions and merges.
fn build() -> impl Strategy<Value = Build> {
    prop_oneof![
        4 => Just(Build::Intersection),
        2 => cuts(3).prop_map(Build::Difference),
        1 => parts().prop_map(Build::Union),
        1 => parts().prop_map(Build::Merge),
    ]
}

pub fn valid_scene() -> impl Strategy<Value = Scene> {
    let objects =
        prop::collection::vec((prop::collection::vec(shape(), 1..4), transform(), prop::bool::ANY, build()), 1..4);
    (
        vec3(-2.0, 2.0),
        number(10.0, 90.0),
        prop::collection::vec(material(), 1..4),
        prop::collection::vec(light(), 0..3),
        objects,
        0..6u32,
        color(),
        // One scene in four orthographic (docs/semantics.md §3.2), as tall as
        // the perspective view is at the look_at point.
        prop::bool::weighted(0.25),
    )
        .prop_map(|(look_at, fov_y, materials, lights, objects, max_bounces, ambient, orthographic)| {
            let names: Vec<String> = (0..materials.len()).map(|i| format!("m{i}")).collect();
            let glass: Vec<bool> = materials.iter().map(|m| m.ior.is_some()).collect();
            Scene {
                // The view runs along −z, never along the up axis y.
                camera: scene::Camera {
                    eye: (look_at.0, look_at.1, 8.0),
                    look_at,
                    up: (0.0, 1.0, 0.0),
                    fov_y: (!orthographic).then_some(fov_y),
                    fov_x: None,
                    projection: if orthographic {
                        scene::Projection::Orthographic { height: 16.0 * (fov_y.to_radians() / 2.0).tan() }
                    } else {
                        scene::Projection::Perspective
                    },
                    ..Default::default()
                },
                image: scene::ImageSettings { width: 64, height: 48, samples: Some(4), ..Default::default() },
                max_bounces,
                min_weight: scene::DEFAULT_MIN_WEIGHT,
                ambient,
                background: (0.1, 0.1, 0.1),
                lights,
                materials: NamedMap(names.iter().cloned().zip(materials).collect()),
                objects: objects
                    .into_iter()
                    .enumerate()
                    .map(|(i, (shape, transform, shadows, build))| {
                        let object = Object {
                            transform,
                            shadows,
                            ..Object::new(format!("o{i}"), names[i % names.len()].clone(), shape)
                        };
                        match build {
                            Build::Intersection => object,
                            Build::Difference(minus) => Object { minus, ..object },
                            // A union of glass is an error (§2.3): glass merges.
                            Build::Union(parts) | Build::Merge(parts) if glass[i % names.len()] => {
                                Object { shape: Vec::new(), merge: parts, ..object }
                            }
                            Build::Union(parts) => Object { shape: Vec::new(), union: parts, ..object },
                            Build::Merge(parts) => Object { shape: Vec::new(), merge: parts, ..object },
                        }
                    })
                    .collect(),
            }
        })
}
