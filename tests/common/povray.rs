//! POV-Ray 3.7 as an independent renderer: a quadray scene written out as
//! POV-Ray's scene language, rendered flat (one colour per object), read
//! back as object ids. Nothing here calls quadray's lowering: each shape's
//! polynomial is written out again from docs/semantics.md §1.2, and the
//! transforms are POV-Ray's own `scale`, `rotate` and `translate`, composed
//! by POV-Ray in double precision.
//!
//! Found by rendering (see `povray_samples_pixel_centres` in
//! tests/povray.rs, which keeps it true):
//!
//! - Pixels: POV-Ray 3.7's perspective camera without antialiasing sends
//!   the ray of pixel (x, y) through x0 = (x + 0.5)/W − 0.5 along `right`
//!   and y0 = 0.5 − (y + 0.5)/H along `up` (row 0 at the top), direction
//!   `direction + x0·right + y0·up`: the pixel centres of §3.
//! - Handedness: POV-Ray's left-handedness is a convention of its default
//!   camera (right = +x, up = +y, direction = +z) and of how its manual
//!   describes rotations; its arithmetic is the same as quadray's. Its
//!   `rotate <a, 0, 0>` takes y to y·cos a − z·sin a (a sphere at (1, 0, 0)
//!   under `rotate <0, 0, 90>` lands at (0, 1, 0), one at (0, 1, 0) under
//!   `rotate <90, 0, 0>` at (0, 0, 1)), and `rotate <a, b, c>` turns about
//!   x, then y, then z, as quadray does. So the scene is written in
//!   quadray's coordinates unchanged, and the mirror lives only in the
//!   camera: it is given `location`, `direction`, `right` and `up`
//!   explicitly (no `look_at`, which would recompute `right` as sky ×
//!   direction, POV-Ray's left-handed choice), `right` being quadray's
//!   right-handed forward × up.

use super::Camera;
use quadray::scene::{Object, Part, Scene, Shape, Transform, Vec3};
use std::fmt::Write;
use std::path::Path;
use std::process::Command;

/// Colour levels of the object palette; with `File_Gamma=1.0` they are
/// written as 0, 128 and 255.
const LEVELS: [f64; 3] = [0.0, 0.5, 1.0];

/// The most objects the palette tells apart: 3³ colours, black being the
/// background (id 0).
pub const MAX_OBJECTS: usize = 26;

/// Whether `povray` runs. When it is missing, a test fails with how to
/// install it, unless the person running the tests set
/// `QUADRAY_SKIP_POVRAY` (never under `CI`): then false, and the test is
/// skipped with a printed reason.
pub fn available() -> bool {
    match Command::new("povray").arg("--version").output() {
        Ok(_) => true,
        Err(e) if std::env::var_os("QUADRAY_SKIP_POVRAY").is_some() && std::env::var_os("CI").is_none() => {
            eprintln!("skipping the POV-Ray test (QUADRAY_SKIP_POVRAY is set): povray: {e}");
            false
        }
        Err(e) => panic!(
            "POV-Ray is needed for this test (povray: {e}): install it (apt-get install -y povray), \
             or set QUADRAY_SKIP_POVRAY=1 to skip it"
        ),
    }
}

/// Renders POV-Ray source in `dir` at width × height without antialiasing
/// and returns the picture as 8-bit RGB.
pub fn render_source(dir: &Path, name: &str, source: &str, width: u32, height: u32) -> image::RgbImage {
    std::fs::create_dir_all(dir).unwrap();
    let (pov, png) = (format!("{name}.pov"), format!("{name}.png"));
    std::fs::write(dir.join(&pov), source).unwrap();
    // Relative paths in the working directory: POV-Ray's file security
    // allows writing there.
    let output = Command::new("povray")
        .current_dir(dir)
        .args([format!("+I{pov}"), format!("+O{png}"), format!("+W{width}"), format!("+H{height}")])
        .args(["+FN8", "-A", "-D", "-P", "-V", "File_Gamma=1.0"])
        .output()
        .expect("run povray");
    let log = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "povray failed on {}:\n{log}", dir.join(&pov).display());
    image::open(dir.join(&png)).unwrap_or_else(|e| panic!("{}: {e}\n{log}", dir.join(&png).display())).to_rgb8()
}

/// The object id of each pixel of POV-Ray's picture of `scene` (row-major,
/// top row first): 0 for the background, k + 1 for the object of index k.
pub fn render_ids(dir: &Path, name: &str, scene: &Scene) -> Vec<u32> {
    let picture = render_source(dir, name, &source(scene), scene.image.width, scene.image.height);
    picture.pixels().map(|p| decode(p.0)).collect()
}

/// The scene in POV-Ray's language: the camera of §3 (pixel centres), every
/// object flat in its own colour (ambient 1, no lights), a black background.
pub fn source(scene: &Scene) -> String {
    assert!(scene.objects.len() <= MAX_OBJECTS, "at most {MAX_OBJECTS} objects have a colour of their own");
    let mut out = String::from("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\nbackground { rgb <0, 0, 0> }\n");
    out += &camera(scene);
    for (index, object) in scene.objects.iter().enumerate() {
        out += &self::object(object, index as u32 + 1);
    }
    out
}

/// The id's colour: its base-3 digits as levels of red, green and blue.
fn color(id: u32) -> Vec3 {
    (LEVELS[(id % 3) as usize], LEVELS[(id / 3 % 3) as usize], LEVELS[(id / 9 % 3) as usize])
}

/// The id's colour as POV-Ray writes it (8 bits, gamma 1).
pub fn rgb8(id: u32) -> [u8; 3] {
    let (r, g, b) = color(id);
    [r, g, b].map(|v| (v * 255.0).round() as u8)
}

/// The id of a written colour (each channel to its nearest level).
pub fn decode([r, g, b]: [u8; 3]) -> u32 {
    let level = |v: u8| ((v as f64 / 127.5).round()) as u32;
    level(r) + 3 * level(g) + 9 * level(b)
}

/// §3's camera: ray direction forward + x0·(2h·W/H)·right + y0·(2h)·up′
/// with x0, y0 ∈ [−½, ½] at the pixel centre, which is POV-Ray's
/// `direction + x0·right + y0·up`.
/// An orthographic camera (§3.2) is POV-Ray's `orthographic`, whose view
/// is `right` × `up` in world units about `location`.
fn camera(scene: &Scene) -> String {
    let c = &scene.camera;
    let (w, h) = (scene.image.width, scene.image.height);
    let cam = Camera::new(c.eye.into(), c.look_at.into(), c.up.into(), c.vertical_fov(w, h), w, h);
    let scale = |v: [f64; 3], k: f64| (v[0] * k, v[1] * k, v[2] * k);
    let (kind, half) = match c.projection {
        quadray::scene::Projection::Perspective => ("perspective", cam.tan),
        quadray::scene::Projection::Orthographic { height } => ("orthographic", height / 2.0),
    };
    let right = scale(cam.right, 2.0 * half * cam.width / cam.height);
    let up = scale(cam.up, 2.0 * half);
    format!(
        "camera {{\n  {kind}\n  location {}\n  direction {}\n  right {}\n  up {}\n}}\n",
        vector(c.eye),
        vector(scale(cam.forward, 1.0)),
        vector(right),
        vector(up)
    )
}

fn object(object: &Object, id: u32) -> String {
    if !object.minus.is_empty() || !object.union.is_empty() || !object.merge.is_empty() {
        return solid(object, id);
    }
    let shapes: String = object.shape.iter().map(|s| format!("  {}\n", shape(s))).collect();
    // One child is not an intersection in POV-Ray's terms (it warns).
    let kind = if object.shape.len() == 1 { "object" } else { "intersection" };
    format!(
        "// {}\n{kind} {{\n{shapes}  {}\n  pigment {{ rgb {} }}\n  finish {{ ambient 1 diffuse 0 }}\n}}\n",
        object.name,
        transform(&object.transform),
        vector(color(id))
    )
}

/// A difference, union or merge (docs/semantics.md §2.3) as POV-Ray's
/// `difference`, `union` or `merge` of `intersection`s, written from the
/// scene's lists alone: a part is the intersection of its shapes less each
/// cut, a cut the intersection of its shapes.
fn solid(object: &Object, id: u32) -> String {
    let parts = |kind: &str, parts: &[Part]| {
        let lines: String = parts.iter().map(|p| format!("    {}\n", part(&p.shape, &p.minus))).collect();
        format!("{kind} {{\n{lines}  }}")
    };
    let body = match (&object.union[..], &object.merge[..]) {
        ([], []) => part(&object.shape, &object.minus),
        (union, []) => parts("union", union),
        (_, merge) => parts("merge", merge),
    };
    format!(
        "// {}\nobject {{\n  {body}\n  {}\n  pigment {{ rgb {} }}\n  finish {{ ambient 1 diffuse 0 }}\n}}\n",
        object.name,
        transform(&object.transform),
        vector(color(id))
    )
}

/// The intersection of `shapes` (one shape alone as itself), less each of `minus`.
fn part(shapes: &[Shape], minus: &[Vec<Shape>]) -> String {
    let intersection = |shapes: &[Shape]| match shapes {
        [one] => shape(one),
        _ => format!("intersection {{ {} }}", shapes.iter().map(shape).collect::<Vec<_>>().join(" ")),
    };
    if minus.is_empty() {
        return intersection(shapes);
    }
    let cuts: Vec<String> = minus.iter().map(|cut| intersection(cut)).collect();
    format!("difference {{ {} {} }}", intersection(shapes), cuts.join(" "))
}

/// POV-Ray's transforms in quadray's order: scale, then rotate about x,
/// then y, then z (POV-Ray's `rotate <a, b, c>` turns in that order, with
/// the same formulas), then translate.
fn transform(t: &Transform) -> String {
    let mut out = String::new();
    if t.scale != (1.0, 1.0, 1.0) {
        write!(out, " scale {}", vector(t.scale)).unwrap();
    }
    if t.rotate != (0.0, 0.0, 0.0) {
        write!(out, " rotate {}", vector(t.rotate)).unwrap();
    }
    if t.translate != (0.0, 0.0, 0.0) {
        write!(out, " translate {}", vector(t.translate)).unwrap();
    }
    out
}

fn vector((x, y, z): Vec3) -> String {
    // + 0.0 writes −0 as 0.
    format!("<{}, {}, {}>", x + 0.0, y + 0.0, z + 0.0)
}

/// f(p) = Σ sq_i·p_i² + xy·xy + xz·xz + yz·yz + Σ lin_i·p_i + c, in the
/// order of POV-Ray's `quadric { <A,B,C>, <D,E,F>, <G,H,I>, J }`.
#[derive(Default)]
struct Poly {
    sq: [f64; 3],
    /// xy, xz, yz.
    mixed: [f64; 3],
    lin: [f64; 3],
    c: f64,
}

impl Poly {
    /// Σ w_i·(p_i − c_i)² + Σ l_i·(p_i − c_i) + k, expanded.
    fn centred(center: Vec3, w: [f64; 3], l: [f64; 3], k: f64) -> Poly {
        let c = [center.0, center.1, center.2];
        let mut p = Poly { sq: w, c: k, ..Default::default() };
        for i in 0..3 {
            p.lin[i] = l[i] - 2.0 * w[i] * c[i];
            p.c += w[i] * c[i] * c[i] - l[i] * c[i];
        }
        p
    }

    /// POV-Ray's `quadric`, or its `plane` when the quadratic part is zero
    /// (its quadric solver is poor there): lin·p + c <= 0.
    ///
    /// The quadric is wrapped in an intersection of its own. POV-Ray 3.7
    /// bounds a quadric that is a direct child of an intersection by the
    /// boxes of its siblings (`Quadric::Compute_BBox` with a clipping box),
    /// and there it moves an axis with a linear term but no square (a
    /// paraboloid's axis) the wrong way (T = J/2I where −J/2I is meant;
    /// later versions fixed it): the box is built about the vertex mirrored
    /// through the frame's origin (z = +0.5 for the horn's vertex at −0.5),
    /// and rays that miss the box skip the object. In curved.ron that hid
    /// 17 pixels of the horn near its vertex, which quadray and its f64
    /// reference drew; each of the 17 rays misses that box, their
    /// neighbours hit it. A child that is itself an intersection keeps its
    /// own box. POV-Ray warns that the wrapper has one object; harmless.
    fn pov(&self, t: &Transform) -> String {
        let t = transform(t);
        if self.sq.iter().chain(&self.mixed).all(|v| *v == 0.0) {
            let n = self.lin.iter().map(|v| v * v).sum::<f64>().sqrt();
            let [x, y, z] = self.lin.map(|v| v / n);
            return format!("plane {{ {}, {}{t} }}", vector((x, y, z)), -self.c / n + 0.0);
        }
        let v = |a: [f64; 3]| vector((a[0], a[1], a[2]));
        format!("intersection {{ quadric {{ {}, {}, {}, {}{t} }} }}", v(self.sq), v(self.mixed), v(self.lin), self.c)
    }
}

/// 1 on the two axes across `axis`, `along` on it.
fn across(axis: usize, along: f64) -> [f64; 3] {
    let mut w = [1.0; 3];
    w[axis] = along;
    w
}

/// The half-space n·p <= d as POV-Ray's plane (unit normal, so that the
/// distance means what it says whatever POV-Ray does with the length).
fn plane(n: Vec3, d: f64) -> String {
    let len = (n.0 * n.0 + n.1 * n.1 + n.2 * n.2).sqrt();
    format!("plane {{ {}, {} }}", vector((n.0 / len, n.1 / len, n.2 / len)), d / len + 0.0)
}

/// One shape as POV-Ray's primitive, its own transform after it. The
/// polynomials are docs/semantics.md §1.2, term by term.
fn shape(shape: &Shape) -> String {
    let sq = |v: f64| v * v;
    match shape {
        Shape::Sphere { center, radius, transform: t } => {
            format!("sphere {{ {}, {radius}{} }}", vector(*center), transform(t))
        }
        // Σ ((p_i − c_i)/r_i)² − 1
        Shape::Ellipsoid { center, radii: r, transform: t } => {
            Poly::centred(*center, [1.0 / sq(r.0), 1.0 / sq(r.1), 1.0 / sq(r.2)], [0.0; 3], -1.0).pov(t)
        }
        // ρ² − r², ρ² the squares of the two coordinates across the axis
        Shape::Cylinder { axis, center, radius, transform: t } => {
            Poly::centred(*center, across(axis.index(), 0.0), [0.0; 3], -sq(*radius)).pov(t)
        }
        // ρ² − tan²θ·w²
        Shape::Cone { axis, apex, half_angle, transform: t } => {
            let slope = half_angle.to_radians().tan();
            Poly::centred(*apex, across(axis.index(), -sq(slope)), [0.0; 3], 0.0).pov(t)
        }
        // ρ² − 4f·w
        Shape::Paraboloid { axis, vertex, focal, transform: t } => {
            let mut l = [0.0; 3];
            l[axis.index()] = -4.0 * focal;
            Poly::centred(*vertex, across(axis.index(), 0.0), l, 0.0).pov(t)
        }
        // Σ_radial (u_j/r_j)² − (w/r_e)² ∓ 1
        Shape::Hyperboloid { axis, center, radii: r, sheets, transform: t } => {
            let k = axis.index();
            let mut w = [1.0 / sq(r.0), 1.0 / sq(r.1), 1.0 / sq(r.2)];
            w[k] = -w[k];
            let constant = if *sheets == 1 { -1.0 } else { 1.0 };
            Poly::centred(*center, w, [0.0; 3], constant).pov(t)
        }
        Shape::Plane { normal, offset, transform: t } => {
            format!("object {{ {}{} }}", plane(*normal, *offset), transform(t))
        }
        // (n·p − a)(n·p − b) <= 0: a <= n·p <= b, two half-spaces
        Shape::Slab { normal: n, min, max, transform: t } => {
            format!("intersection {{ {} {}{} }}", plane(*n, *max), plane((-n.0, -n.1, -n.2), -min), transform(t))
        }
        &Shape::Quadric { xx, yy, zz, xy, xz, yz, x, y, z, c, transform: ref t } => {
            Poly { sq: [xx, yy, zz], mixed: [xy, xz, yz], lin: [x, y, z], c }.pov(t)
        }
        // p̂ᵀ A p̂ = Σ_ij A_ij p̂_i p̂_j: each cross term gets A_ij + A_ji.
        Shape::Matrix(a) => {
            let pair = |i: usize, j: usize| a[i][j] + a[j][i];
            let p = Poly {
                sq: [a[0][0], a[1][1], a[2][2]],
                mixed: [pair(0, 1), pair(0, 2), pair(1, 2)],
                lin: [pair(0, 3), pair(1, 3), pair(2, 3)],
                c: a[3][3],
            };
            p.pov(&Transform::default())
        }
    }
}

/// The scene shaded, in POV-Ray's language, for comparing pictures rather
/// than ids: §3's camera, its background, each point light as a
/// `light_source` (no fading, shadows on), `max_trace_level` one past
/// `max_bounces`, and each material's colour or checker, `diffuse`,
/// `specular` (POV-Ray's `specular` is Blinn's half-vector highlight,
/// (N·H)^(1/roughness), so roughness = 1/shininess) and `mirror` (an
/// untinted `reflection`). What the models leave apart: POV-Ray's checker
/// is not box-filtered, its ambient is the pigment times `ambient` (here
/// the scene's ambient colour), and its `specular` is scaled as quadray's
/// (POV-Ray 3.7 multiplies it by the light's colour alone). Only what the
/// anchors' sphere scenes use is written: other materials and lights panic.
pub fn shaded_source(scene: &Scene) -> String {
    use quadray::scene::{Light, Texture};
    let mut out = format!(
        "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 max_trace_level {} ambient_light rgb <1, 1, 1> }}\nbackground {{ rgb {} }}\n",
        scene.max_bounces + 1,
        vector(scene.background)
    );
    out += &camera(scene);
    for light in &scene.lights {
        match light {
            Light::Point { position, color } => {
                writeln!(out, "light_source {{ {} color rgb {} }}", vector(*position), vector(*color)).unwrap()
            }
            other => panic!("no POV-Ray light written for {other:?}"),
        }
    }
    for object in &scene.objects {
        let (_, m) = scene.materials.iter().find(|(name, _)| *name == object.material).expect("its material");
        assert!(m.ior.is_none() && m.metal == (0.0, 0.0, 0.0), "{}: only opaque, non-metal materials", object.name);
        let pigment = match (&m.texture, m.color) {
            (Some(Texture::Checker { a, b, size, .. }), _) => {
                format!("pigment {{ checker rgb {}, rgb {} scale {size} }}", vector(*a), vector(*b))
            }
            (None, color) => format!("pigment {{ rgb {} }}", vector(color.unwrap_or((1.0, 1.0, 1.0)))),
            (Some(other), _) => panic!("{}: no POV-Ray pigment written for {other:?}", object.name),
        };
        let mut finish = format!("ambient {} diffuse {}", vector(scene.ambient), m.diffuse);
        if m.specular > 0.0 {
            write!(finish, " specular {} roughness {}", m.specular, 1.0 / m.shininess).unwrap();
        }
        if m.mirror > 0.0 {
            write!(finish, " reflection {{ {} }}", m.mirror).unwrap();
        }
        let shapes: String = object.shape.iter().map(|s| format!("  {}\n", shape(s))).collect();
        let kind = if object.shape.len() == 1 { "object" } else { "intersection" };
        writeln!(
            out,
            "{kind} {{\n{shapes}  {}\n  {pigment}\n  finish {{ {finish} }}\n}}",
            transform(&object.transform)
        )
        .unwrap();
    }
    out
}

/// Renders POV-Ray source with extra command-line `flags` at width × height
/// as linear 16-bit RGB (`File_Gamma=1.0`), returning the linear picture
/// and the whole process's wall time in seconds.
pub fn render_linear(
    dir: &Path,
    name: &str,
    source: &str,
    width: u32,
    height: u32,
    flags: &[&str],
) -> (Vec<[f64; 3]>, f64) {
    std::fs::create_dir_all(dir).unwrap();
    let (pov, png) = (format!("{name}.pov"), format!("{name}.png"));
    std::fs::write(dir.join(&pov), source).unwrap();
    let started = std::time::Instant::now();
    let output = Command::new("povray")
        .current_dir(dir)
        .args([format!("+I{pov}"), format!("+O{png}"), format!("+W{width}"), format!("+H{height}")])
        .args(["+FN16", "-D", "-P", "-V", "File_Gamma=1.0"])
        .args(flags)
        .output()
        .expect("run povray");
    let seconds = started.elapsed().as_secs_f64();
    let log = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "povray failed on {}:\n{log}", dir.join(&pov).display());
    let picture = image::open(dir.join(&png)).unwrap().to_rgb16();
    (picture.pixels().map(|p| p.0.map(|v| f64::from(v) / 65535.0)).collect(), seconds)
}
