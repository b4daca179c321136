//! Shared by the integration tests: one GPU per test binary, and the
//! camera model of docs/semantics.md written out again independently.
#![allow(dead_code)]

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
        Gpu::new(&Default::default()).map_err(|e| e.to_string()).inspect(|gpu| eprintln!("GPU tests on {}", gpu.describe()))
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
    let compiled = quadray::compile_source(ron, "test.ron", &Default::default()).unwrap_or_else(|e| panic!("{}", e.report()));
    quadray::render(gpu, &compiled, quadray::gpu::RenderSettings { tile }).unwrap()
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
        Self { eye, forward, right, up, tan: (fov_y.to_radians() / 2.0).tan(), width: width as f64, height: height as f64 }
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

/// The catalogue: every scene in scenes/, in name order.
pub fn scene_files() -> Vec<std::path::PathBuf> {
    quadray::scene::files(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes").as_ref()).unwrap()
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

/// Scenes measured above the thresholds: (scene, id mismatch limit, RMSE
/// limit). docs/accuracy.md lists them. Silhouette and shadow edges, and
/// (transformed.ron) the far floor at the horizon, where f32 hit points pick
/// the neighbouring checker cell. diffuse_only.ron (1.10/255) left the list
/// with the texture phase and origin-aware offsets; cylinder.ron went from
/// 1.36/255 to 1.02/255 with those and the principal-frame routine.
pub const KNOWN_EXCEEDANCES: &[(&str, f64, f64)] = &[
    ("cylinder.ron", ID_MISMATCH, 1.1 / 255.0),
    ("transformed.ron", ID_MISMATCH, 5.0 / 255.0),
];

