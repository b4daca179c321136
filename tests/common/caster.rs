//! A primary-hit caster in f64 written from docs/semantics.md (§1–§3) alone:
//! its own shape polynomials and transforms, the tests' f64 roots
//! ([`super::roots64`]), nothing of quadray but the parsed scene. Each shape is kept about its own anchor (a centre, apex
//! or vertex) and the ray is carried into that frame, where the eye's offset
//! from the shape cancels in one subtraction, so that the caster stays exact
//! at any distance from the origin.

use super::Camera;
use quadray::scene::{Axis, Scene, Shape, Transform, Vec3};

type V = [f64; 3];
/// The symmetric 4×4 matrix A of a quadric: f(p) = p̂ᵀ A p̂.
type Sym = [[f64; 4]; 4];

fn v(t: Vec3) -> V {
    [t.0, t.1, t.2]
}

/// x ↦ m·x + t.
#[derive(Clone, Copy)]
struct Affine {
    m: [[f64; 3]; 3],
    t: V,
}

impl Affine {
    fn linear(m: [[f64; 3]; 3]) -> Self {
        Self { m, t: [0.0; 3] }
    }

    fn translation(t: V) -> Self {
        Self { m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], t }
    }

    fn apply_linear(&self, x: V) -> V {
        std::array::from_fn(|r| (0..3).map(|c| self.m[r][c] * x[c]).sum())
    }

    /// self ∘ other: other first.
    fn then_after(&self, other: &Affine) -> Affine {
        let m = std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| self.m[r][k] * other.m[k][c]).sum()));
        let moved = self.apply_linear(other.t);
        Affine { m, t: std::array::from_fn(|i| moved[i] + self.t[i]) }
    }

    /// The inverse of the linear part, by cofactors.
    fn inverse_linear(&self) -> [[f64; 3]; 3] {
        let a = self.m;
        let cof = |r: usize, c: usize| {
            let (r1, r2, c1, c2) = ((r + 1) % 3, (r + 2) % 3, (c + 1) % 3, (c + 2) % 3);
            a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]
        };
        let det: f64 = (0..3).map(|c| a[0][c] * cof(0, c)).sum();
        std::array::from_fn(|r| std::array::from_fn(|c| cof(c, r) / det))
    }
}

/// M = T · Rz · Ry · Rx · S, rotations right-handed, in degrees (§1.1).
fn transform(t: &Transform) -> Affine {
    let [sx, sy, sz] = v(t.scale);
    let [ax, ay, az] = v(t.rotate).map(f64::to_radians);
    let rx = [[1.0, 0.0, 0.0], [0.0, ax.cos(), -ax.sin()], [0.0, ax.sin(), ax.cos()]];
    let ry = [[ay.cos(), 0.0, ay.sin()], [0.0, 1.0, 0.0], [-ay.sin(), 0.0, ay.cos()]];
    let rz = [[az.cos(), -az.sin(), 0.0], [az.sin(), az.cos(), 0.0], [0.0, 0.0, 1.0]];
    let s = Affine::linear([[sx, 0.0, 0.0], [0.0, sy, 0.0], [0.0, 0.0, sz]]);
    let rotated = Affine::linear(rz).then_after(&Affine::linear(ry)).then_after(&Affine::linear(rx)).then_after(&s);
    Affine::translation(v(t.translate)).then_after(&rotated)
}

/// A from the ten coefficients of §1.
fn coefficients(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64, x: f64, y: f64, z: f64, c: f64) -> Sym {
    [
        [xx, xy / 2.0, xz / 2.0, x / 2.0],
        [xy / 2.0, yy, yz / 2.0, y / 2.0],
        [xz / 2.0, yz / 2.0, zz, z / 2.0],
        [x / 2.0, y / 2.0, z / 2.0, c],
    ]
}

/// Squared weights per axis plus a constant: Σ wᵢ pᵢ² + c.
fn diagonal(w: V, c: f64) -> Sym {
    coefficients(w[0], w[1], w[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, c)
}

fn axis(a: Axis) -> usize {
    match a {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    }
}

/// The shape's polynomial about its anchor (§1.2), and the anchor.
fn shape(s: &Shape) -> (Sym, V) {
    let radial = |k: usize, w: V, along: f64| std::array::from_fn(|i| if i == k { along } else { w[i] });
    match s {
        Shape::Sphere { center, radius, .. } => (diagonal([1.0; 3], -radius * radius), v(*center)),
        Shape::Ellipsoid { center, radii, .. } => (diagonal(v(*radii).map(|r| 1.0 / (r * r)), -1.0), v(*center)),
        Shape::Cylinder { axis: a, center, radius, .. } => {
            (diagonal(radial(axis(*a), [1.0; 3], 0.0), -radius * radius), v(*center))
        }
        Shape::Cone { axis: a, apex, half_angle, .. } => {
            let tan = half_angle.to_radians().tan();
            (diagonal(radial(axis(*a), [1.0; 3], -tan * tan), 0.0), v(*apex))
        }
        Shape::Paraboloid { axis: a, vertex, focal, .. } => {
            let k = axis(*a);
            let mut q = diagonal(radial(k, [1.0; 3], 0.0), 0.0);
            // ρ² − 4f·w: the linear term sits in the last row and column, halved.
            q[k][3] = -2.0 * focal;
            q[3][k] = -2.0 * focal;
            (q, v(*vertex))
        }
        Shape::Hyperboloid { axis: a, center, radii, sheets, .. } => {
            let k = axis(*a);
            let r = v(*radii);
            let w = std::array::from_fn(|i| if i == k { -1.0 / (r[i] * r[i]) } else { 1.0 / (r[i] * r[i]) });
            (diagonal(w, if *sheets == 1 { -1.0 } else { 1.0 }), v(*center))
        }
        Shape::Plane { normal, offset, .. } => {
            let [x, y, z] = v(*normal);
            (coefficients(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, x, y, z, -offset), [0.0; 3])
        }
        Shape::Slab { normal, min, max, .. } => {
            // About a point of the middle plane: (n·p)² − h², h the half-width.
            let n = v(*normal);
            let (middle, half) = ((min + max) / 2.0, (max - min) / 2.0);
            let nn: f64 = n.iter().map(|x| x * x).sum();
            let q = std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    if r < 3 && c < 3 {
                        n[r] * n[c]
                    } else if r == 3 && c == 3 {
                        -half * half
                    } else {
                        0.0
                    }
                })
            });
            (q, n.map(|x| x * middle / nn))
        }
        Shape::Quadric { xx, yy, zz, xy, xz, yz, x, y, z, c, .. } => {
            (coefficients(*xx, *yy, *zz, *xy, *xz, *yz, *x, *y, *z, *c), [0.0; 3])
        }
        Shape::Matrix(rows) => {
            (std::array::from_fn(|r| std::array::from_fn(|c| (rows[r][c] + rows[c][r]) / 2.0)), [0.0; 3])
        }
    }
}

/// One quadric along the ray: g(t) = a t² + 2b t + c.
struct Along {
    a: f64,
    b: f64,
    c: f64,
}

impl Along {
    fn new(q: &Sym, o: V, d: V) -> Self {
        let (oh, dh) = ([o[0], o[1], o[2], 1.0], [d[0], d[1], d[2], 0.0]);
        let form = |x: [f64; 4], y: [f64; 4]| -> f64 {
            (0..4).map(|r| (0..4).map(|c| x[r] * q[r][c] * y[c]).sum::<f64>()).sum()
        };
        Self { a: form(dh, dh), b: form(dh, oh), c: form(oh, oh) }
    }

    fn at(&self, t: f64) -> f64 {
        (self.a * t + 2.0 * self.b) * t + self.c
    }
}

/// Every object's quadrics: the polynomial and the map from the tracing
/// frame (world space less the eye) into the shape's own frame.
struct Placed {
    q: Sym,
    /// The eye in the shape's frame, and the inverse linear part for directions.
    eye: V,
    inverse: [[f64; 3]; 3],
}

fn placed(scene: &Scene) -> Vec<Vec<Placed>> {
    let eye = v(scene.camera.eye);
    scene
        .objects
        .iter()
        .map(|object| {
            let outer = transform(&object.transform);
            object
                .shape
                .iter()
                .map(|s| {
                    let (q, anchor) = shape(s);
                    let own = if let Shape::Matrix(_) = s { Transform::default() } else { s.transform() };
                    let m = outer.then_after(&transform(&own)).then_after(&Affine::translation(anchor));
                    let inverse = m.inverse_linear();
                    // The eye less the placement's offset first: one subtraction of near values.
                    let rel: V = std::array::from_fn(|i| eye[i] - m.t[i]);
                    let eye = Affine::linear(inverse).apply_linear(rel);
                    Placed { q, eye, inverse }
                })
                .collect()
        })
        .collect()
}

/// The first t > 0 at which the ray crosses the boundary of the object (§2.2).
fn object_hit(quadrics: &[Placed], d: V) -> Option<f64> {
    let along: Vec<Along> =
        quadrics.iter().map(|p| Along::new(&p.q, p.eye, Affine::linear(p.inverse).apply_linear(d))).collect();
    let mut best: Option<f64> = None;
    for (i, g) in along.iter().enumerate() {
        for t in super::roots64((g.a, g.b, g.c)) {
            let inside = along.iter().enumerate().all(|(j, h)| j == i || h.at(t) <= 0.0);
            if t > 0.0 && inside && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
    }
    best
}

/// The id image through every pixel centre: 0 where the ray misses, else
/// the object's index + 1, as `render --aov id` writes it.
pub fn id_image(scene: &Scene, width: u32, height: u32) -> Vec<u32> {
    let c = &scene.camera;
    let camera = Camera::new(v(c.eye), v(c.look_at), v(c.up), c.vertical_fov(width, height), width, height);
    let objects = placed(scene);
    let mut ids = Vec::with_capacity((width * height) as usize);
    for py in 0..height {
        for px in 0..width {
            let d = camera.ray(f64::from(px) + 0.5, f64::from(py) + 0.5);
            let mut nearest: Option<(f64, u32)> = None;
            for (k, quadrics) in objects.iter().enumerate() {
                if let Some(t) = object_hit(quadrics, d)
                    && nearest.is_none_or(|(best, _)| t < best)
                {
                    nearest = Some((t, k as u32 + 1));
                }
            }
            ids.push(nearest.map_or(0, |(_, id)| id));
        }
    }
    ids
}
