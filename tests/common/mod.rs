//! Shared by the integration tests: one GPU per test binary, and the
//! camera model of docs/semantics.md written out again independently.
#![allow(dead_code)]

pub mod caster;
pub mod povray;
pub mod random;

use quadray::gpu::Gpu;
use quadray::image_io::FloatImage;
use std::sync::OnceLock;

/// The GPU. Without an adapter a GPU test fails, with how to get one,
/// unless the person running the tests set `QUADRAY_SKIP_GPU` (never under
/// `CI`): then None, and the test is skipped with a printed reason.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    let found = GPU.get_or_init(|| {
        Gpu::new(&Default::default())
            .map_err(|e| e.to_string())
            .inspect(|gpu| eprintln!("GPU tests on {}", gpu.describe()))
    });
    match found {
        Ok(gpu) => Some(gpu),
        Err(e) if std::env::var_os("QUADRAY_SKIP_GPU").is_some() && std::env::var_os("CI").is_none() => {
            eprintln!("skipping GPU test (QUADRAY_SKIP_GPU is set): {e}");
            None
        }
        Err(e) => panic!(
            "no GPU adapter ({e}): install Mesa's lavapipe (apt-get install -y mesa-vulkan-drivers libvulkan1), \
             or set QUADRAY_SKIP_GPU=1 to skip the GPU tests"
        ),
    }
}

/// Compiles RON and renders it on the GPU with the given tile size.
pub fn render_tiled(gpu: &Gpu, ron: &str, tile: u32) -> FloatImage {
    let compiled =
        quadray::compile_source(ron, "test.ron", &Default::default()).unwrap_or_else(|e| panic!("{}", e.report()));
    quadray::render(gpu, &compiled, quadray::gpu::RenderSettings { tile: Some(tile) }).unwrap()
}

pub fn render(gpu: &Gpu, ron: &str) -> FloatImage {
    render_tiled(gpu, ron, 256)
}

type V = [f64; 3];
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn unit(a: V) -> V {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// The f64 roots of a·t² + 2·half_b·t + c, ascending (empty when complex
/// or when the equation is constant).
pub fn roots64((a, half_b, c): (f64, f64, f64)) -> Vec<f64> {
    if a == 0.0 {
        return if half_b == 0.0 { vec![] } else { vec![-c / (2.0 * half_b)] };
    }
    let disc = half_b * half_b - a * c;
    if disc < 0.0 {
        return vec![];
    }
    let q = -(half_b + half_b.signum() * disc.sqrt());
    let mut r = if q == 0.0 { vec![0.0, 0.0] } else { vec![q / a, c / q] };
    r.sort_by(f64::total_cmp);
    r
}

/// A pinhole camera as docs/semantics.md defines it.
pub struct Camera {
    pub eye: V,
    pub forward: V,
    pub right: V,
    pub up: V,
    pub tan: f64,
    pub width: f64,
    pub height: f64,
}

impl Camera {
    pub fn new(eye: V, look_at: V, up: V, fov_y: f64, width: u32, height: u32) -> Self {
        let forward = unit(sub(look_at, eye));
        let right = unit(cross(forward, up));
        let up = cross(right, forward);
        Self {
            eye,
            forward,
            right,
            up,
            tan: (fov_y.to_radians() / 2.0).tan(),
            width: width as f64,
            height: height as f64,
        }
    }

    /// The direction through image position (x, y) in pixels (pixel centres at +0.5).
    pub fn ray(&self, x: f64, y: f64) -> V {
        let u = (x / self.width * 2.0 - 1.0) * self.tan * self.width / self.height;
        let v = (1.0 - y / self.height * 2.0) * self.tan;
        unit([
            self.forward[0] + u * self.right[0] + v * self.up[0],
            self.forward[1] + u * self.right[1] + v * self.up[1],
            self.forward[2] + u * self.right[2] + v * self.up[2],
        ])
    }

    /// The pixel (fractional) where world point p appears.
    pub fn project(&self, p: V) -> (f64, f64) {
        let d = sub(p, self.eye);
        let z = dot(d, self.forward);
        let u = dot(d, self.right) / z / (self.tan * self.width / self.height);
        let v = dot(d, self.up) / z / self.tan;
        ((u + 1.0) / 2.0 * self.width, (1.0 - v) / 2.0 * self.height)
    }
}

/// A white wall at z = 0 seen face-on from z = 5 (fov_y 50°), cut away
/// right of x = `cut`: ambient-only white (radiance 1) against a black sky.
/// `image` is the image settings' fields.
pub fn cut_wall(cut: f64, image: &str) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), fov_y: 50.0),
    image: ({image}),
    max_bounces: 0,
    ambient: (1.0, 1.0, 1.0),
    background: (0.0, 0.0, 0.0),
    materials: {{ "white": (diffuse: 0.0) }},
    objects: [(name: "wall", material: "white", shape: [
        Plane(normal: (0.0, 0.0, 1.0), offset: 0.0),
        Plane(normal: (1.0, 0.0, 0.0), offset: {cut}),
    ])],
)"#
    )
}

/// The workspace's root (the folder of Cargo.lock): scenes/, tests/ and
/// templates/ are there for the core crate's tests and the CLI's alike.
pub fn root() -> &'static std::path::Path {
    let package = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    package.ancestors().find(|dir| dir.join("Cargo.lock").is_file()).unwrap_or(package)
}

/// The catalogue: every scene in scenes/, in name order.
pub fn scene_files() -> Vec<std::path::PathBuf> {
    quadray::scene::files(&root().join("scenes")).unwrap()
}

/// The catalogue as (file name, source text), in name order: what the
/// every-scene tests loop over.
pub fn scenes() -> Vec<(String, String)> {
    (scene_files().into_iter())
        .map(|path| {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&path).unwrap())
        })
        .collect()
}

/// The accuracy suite's bound on the share of pixels whose primary-hit
/// object differs from the reference's.
pub const ID_MISMATCH: f64 = 0.001;

/// Two lights and the materials of the many-object test scenes (a
/// checkered floor, plain red and blue, chrome), as RON fields.
pub const LIGHTS_AND_MATERIALS: &str = r#"lights: [Point(position: (-4.0, 8.0, 4.0), color: (1.0, 1.0, 1.0)), Directional(direction: (1.0, -1.0, -0.5), color: (0.3, 0.3, 0.3))],
            materials: {
                "floor": (texture: Checker(a: (0.9, 0.9, 0.9), b: (0.2, 0.2, 0.2), size: 1.0)),
                "red": (color: (0.8, 0.1, 0.1), specular: 0.3, shininess: 30.0),
                "chrome": (color: (0.9, 0.9, 0.9), diffuse: 0.1, specular: 0.8, shininess: 200.0, mirror: 0.8),
                "blue": (color: (0.1, 0.2, 0.8)),
                "glass": (diffuse: 0.0, specular: 0.5, shininess: 200.0, ior: Some(1.5)),
            },"#;

/// The accuracy suite's bound on the colour RMSE, in [0, 1] units of 8-bit sRGB.
pub const MAX_RMSE: f64 = 1.0 / 255.0;

/// A catalogue scene measured above MAX_RMSE at 160×120, and the pixels that
/// put it there: one row where the far floor meets the horizon, whose
/// checker cells are a fraction of a pixel across, so that an f32 hit point
/// picks the neighbouring cell. docs/accuracy.md lists them.
pub struct Exemption {
    pub scene: &'static str,
    /// The image row (of 120) the excess lies in.
    pub row: u32,
    /// Most pixels of that row allowed to differ by more than one level.
    pub pixels: usize,
}

/// None since textures are box-filtered (docs/semantics.md §5.1): the far
/// floor at the horizon is the cells' average there, which rounding does
/// not move. transformed.ron (88 pixels of row 24, whose centres lie 0.006
/// pixels below the horizon, the floor hit 1e5 and more away) left the list
/// then; cylinder.ron (3 pixels of its horizon row 8) when the primary
/// ray's components were written about their zero lines.
pub const EXEMPTIONS: &[Exemption] = &[];

/// Checks a GPU picture of a catalogue scene against the reference's with
/// the accuracy suite's rule: RMSE at most MAX_RMSE, but for an exempted
/// scene's row, where at most its share of pixels may differ by more than
/// a level. With `owner` (the accuracy suite, which the list is measured
/// by) an exemption the scene no longer needs (the whole picture within
/// MAX_RMSE) fails, so that the list stays true. Returns the whole
/// picture's RMSE.
pub fn check_colour(
    name: &str,
    gpu: &image::RgbaImage,
    reference: &image::RgbaImage,
    owner: bool,
) -> Result<f64, String> {
    let whole = quadray::metrics::compare_rgba8(gpu, reference)?.rmse;
    let Some(exemption) = EXEMPTIONS.iter().find(|e| e.scene == name) else {
        return if whole <= MAX_RMSE { Ok(whole) } else { Err(format!("{name}: RMSE {:.3}/255", whole * 255.0)) };
    };
    if whole <= MAX_RMSE {
        if !owner {
            return Ok(whole);
        }
        return Err(format!(
            "{name}: RMSE {:.3}/255 without its exemption (row {}): remove it",
            whole * 255.0,
            exemption.row
        ));
    }
    let (mut outside, mut outside_n, mut off_row) = (0.0f64, 0usize, 0usize);
    for (x, y, a) in gpu.enumerate_pixels() {
        let b = reference.get_pixel(x, y);
        let diffs = [0, 1, 2].map(|c| a.0[c].abs_diff(b.0[c]));
        if y == exemption.row {
            off_row += usize::from(diffs.iter().any(|d| *d > 1));
        } else {
            outside += diffs.iter().map(|d| (f64::from(*d) / 255.0).powi(2)).sum::<f64>();
            outside_n += 3;
        }
    }
    let outside = (outside / outside_n.max(1) as f64).sqrt();
    if outside > MAX_RMSE {
        return Err(format!("{name}: RMSE {:.3}/255 outside its exempted row {}", outside * 255.0, exemption.row));
    }
    if off_row > exemption.pixels {
        return Err(format!(
            "{name}: {off_row} pixels of row {} off by more than a level (at most {})",
            exemption.row, exemption.pixels
        ));
    }
    Ok(whole)
}

/// Two f32 GPU pictures of one scene that compute the same sums (two
/// kernel forms, two shaders) agree up to pixels whose rounding lands an
/// edge or a far checker cell on the other side: at most `max_share` of the
/// pixels may differ by more than one level, not counting an exempted row
/// (where at most its own number may). A count, not an RMSE: at 160×120 one
/// pixel 175 levels off is an RMSE of 0.7/255. Returns the count.
pub fn check_same_picture(
    name: &str,
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    max_share: f64,
) -> Result<usize, String> {
    let exemption = EXEMPTIONS.iter().find(|e| e.scene == name);
    let (mut off, mut in_row) = (0usize, 0usize);
    for (x, y, pa) in a.enumerate_pixels() {
        let pb = b.get_pixel(x, y);
        if (0..3).any(|c| pa.0[c].abs_diff(pb.0[c]) > 1) {
            match exemption {
                Some(e) if e.row == y => in_row += 1,
                _ => off += 1,
            }
        }
    }
    let limit = (max_share * f64::from(a.width() * a.height())).floor() as usize;
    if off > limit {
        return Err(format!("{name}: {off} pixels off by more than a level (at most {limit})"));
    }
    if let Some(e) = exemption.filter(|e| in_row > e.pixels) {
        return Err(format!(
            "{name}: {in_row} pixels of row {} off by more than a level (at most {})",
            e.row, e.pixels
        ));
    }
    Ok(off)
}

/// A row-major grid of `n` spheres of radius 0.2 on the floor plane, 40 to
/// a row 0.5 apart, receding from z = -2, alternately "red" and "white";
/// with `cap`, each is cut flat at that height by a slab. Objects only: the
/// caller writes the scene around them.
pub fn sphere_grid(n: u32, cap: Option<f64>) -> String {
    let mut objects = String::new();
    for i in 0..n {
        let (x, z) = (f64::from(i % 40) * 0.5 - 10.0, -f64::from(i / 40) * 0.5 - 2.0);
        let slab = cap.map_or(String::new(), |top| format!(", Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: {top})"));
        objects += &format!(
            r#"(name: "s{i}", material: "{}", shape: [Sphere(center: ({x:.2}, 0.2, {z:.2}), radius: 0.2){slab}]),"#,
            ["red", "white"][i as usize % 2]
        );
    }
    objects
}
