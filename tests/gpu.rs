//! Rendering on a real adapter (lavapipe where there is no GPU), checked
//! against geometry computed here from the definitions, not by the renderer.

mod common;

use common::{Camera, gpu, render, render_tiled, scene_files};

/// The silhouette of a sphere has the radius its projection predicts.
#[test]
fn sphere_silhouette_matches_its_projection() {
    let Some(gpu) = gpu() else { return };
    let (w, h, fov, distance, radius) = (200u32, 150u32, 30.0f64, 10.0f64, 1.5f64);
    let scene = format!(
        r#"Scene(
            camera: (eye: (0.0, 0.0, {distance:?}), look_at: (0.0, 0.0, 0.0), fov_y: {fov:?}),
            image: (samples: 1, width: {w}, height: {h}),
            ambient: (1.0, 1.0, 1.0),
            background: (0.0, 0.0, 1.0),
            materials: {{ "red": (color: (1.0, 0.0, 0.0)) }},
            objects: [(name: "ball", material: "red", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: {radius:?})])],
        )"#
    );
    let image = render(gpu, &scene);
    let red = |x: u32, y: u32| image.rgb(x, y)[0] > 0.5;
    // The cone of rays tangent to the sphere has half-angle asin(R/D).
    let expected = (radius / distance).asin().tan() / (fov.to_radians() / 2.0).tan() * h as f64 / 2.0;
    let row = (0..w).filter(|&x| red(x, h / 2)).count() as f64;
    let column = (0..h).filter(|&y| red(w / 2, y)).count() as f64;
    let area = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| red(x, y)).count() as f64;
    let expected_area = std::f64::consts::PI * expected * expected;
    eprintln!("radius {expected:.2} px: row {row}, column {column}, area {area} vs {expected_area:.1}");
    assert!((row - 2.0 * expected).abs() <= 2.0, "row width {row}, expected {:.2}", 2.0 * expected);
    assert!((column - 2.0 * expected).abs() <= 2.0, "column height {column}, expected {:.2}", 2.0 * expected);
    assert!((area / expected_area - 1.0).abs() < 0.03, "area {area}, expected {expected_area:.1}");
}

/// Seen from straight above, the floor's squares are where the camera model puts them.
#[test]
fn checker_squares_are_where_the_camera_puts_them() {
    let Some(gpu) = gpu() else { return };
    let (w, h, size) = (160u32, 120u32, 0.7f64);
    let (eye, look_at, up, fov) = ([0.3, 10.0, 0.2], [0.3, 0.0, 0.2], [0.0, 0.0, -1.0], 50.0);
    let scene = format!(
        r#"Scene(
            camera: (eye: (0.3, 10.0, 0.2), look_at: (0.3, 0.0, 0.2), up: (0.0, 0.0, -1.0), fov_y: {fov:?}),
            image: (samples: 1, width: {w}, height: {h}),
            ambient: (1.0, 1.0, 1.0),
            materials: {{ "floor": (texture: Checker(a: (1.0, 1.0, 1.0), b: (0.0, 0.0, 0.0), size: {size:?})) }},
            objects: [(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)])],
        )"#
    );
    let image = render(gpu, &scene);
    let camera = Camera::new(eye, look_at, up, fov, w, h);
    let mut mismatched = 0;
    for y in 0..h {
        for x in 0..w {
            let d = camera.ray(x as f64 + 0.5, y as f64 + 0.5);
            let t = -camera.eye[1] / d[1];
            let p = [camera.eye[0] + t * d[0], 0.0, camera.eye[2] + t * d[2]];
            // Evaluated size·1e-3 below the surface, so floor(y/size) = -1.
            let parity = (p[0] / size).floor() + (p[2] / size).floor() - 1.0;
            let white = parity.rem_euclid(2.0) == 0.0;
            if (image.rgb(x, y)[0] > 0.5) != white {
                mismatched += 1;
            }
        }
    }
    let share = mismatched as f64 / (w * h) as f64;
    eprintln!("checker: {mismatched} of {} pixels differ from the camera model", w * h);
    assert!(share < 0.005, "{:.3}% of pixels differ", share * 100.0);
}

/// A sphere lit from straight above shades the floor beneath it, out to the
/// radius of its shadow cone, and nowhere far from it.
#[test]
fn shadow_lies_under_an_object_lit_from_above() {
    let Some(gpu) = gpu() else { return };
    let (w, h) = (200u32, 150u32);
    let (light_y, center_y, radius) = (6.0f64, 2.0f64, 0.5f64);
    let scene = format!(
        r#"Scene(
            camera: (eye: (0.0, 3.0, 6.0), look_at: (0.0, 0.0, 0.0), fov_y: 45.0),
            image: (samples: 1, width: {w}, height: {h}),
            ambient: (0.1, 0.1, 0.1),
            lights: [Point(position: (0.0, {light_y:?}, 0.0))],
            materials: {{ "white": (color: (1.0, 1.0, 1.0)) }},
            objects: [
                (name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
                (name: "ball", material: "white", shape: [Sphere(center: (0.0, {center_y:?}, 0.0), radius: {radius:?})]),
            ],
        )"#
    );
    let image = render(gpu, &scene);
    let camera = Camera::new([0.0, 3.0, 6.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 45.0, w, h);
    // The shadow is the floor disc inside the cone from the light tangent to the sphere.
    let shadow_radius = light_y * (radius / (light_y - center_y)).asin().tan();
    let brightness = |p: [f64; 3]| {
        let (x, y) = camera.project(p);
        image.rgb(x as u32, y as u32)[0]
    };
    for r in [0.0, 0.5 * shadow_radius, 0.85 * shadow_radius] {
        for (dx, dz) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let v = brightness([r * dx, 0.0, r * dz]);
            assert!(v < 0.11, "floor at radius {r:.2} should be in shadow, brightness {v}");
        }
    }
    for r in [1.2 * shadow_radius, 2.0] {
        for (dx, dz) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let v = brightness([r * dx, 0.0, r * dz]);
            assert!(v > 0.5, "floor at radius {r:.2} should be lit, brightness {v}");
        }
    }
}

/// A glass ball acts as a lens: the wall behind it shows through flipped.
#[test]
fn glass_shows_what_is_behind_it_flipped() {
    let Some(gpu) = gpu() else { return };
    let (w, h) = (160u32, 120u32);
    let scene = format!(
        r#"Scene(
            camera: (eye: (0.0, 0.0, 8.0), look_at: (0.0, 0.0, 0.0), fov_y: 30.0),
            image: (samples: 1, width: {w}, height: {h}),
            max_bounces: 4,
            ambient: (1.0, 1.0, 1.0),
            materials: {{
                "red": (color: (1.0, 0.0, 0.0)),
                "blue": (color: (0.0, 0.0, 1.0)),
                "glass": (color: (0.0, 0.0, 0.0), diffuse: 0.0, ior: Some(1.5)),
            }},
            objects: [
                (name: "left wall", material: "red", shape: [
                    Slab(normal: (0.0, 0.0, 1.0), min: -5.5, max: -5.0), Plane(normal: (1.0, 0.0, 0.0), offset: 0.0)]),
                (name: "right wall", material: "blue", shape: [
                    Slab(normal: (0.0, 0.0, 1.0), min: -5.5, max: -5.0), Plane(normal: (-1.0, 0.0, 0.0), offset: 0.0)]),
                (name: "ball", material: "glass", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)]),
            ],
        )"#
    );
    let image = render(gpu, &scene);
    let camera = Camera::new([0.0, 0.0, 8.0], [0.0; 3], [0.0, 1.0, 0.0], 30.0, w, h);
    let (cx, cy) = camera.project([0.0, 0.0, 0.0]);
    let (edge, _) = camera.project([1.0, 0.0, 0.0]);
    let ball = edge - cx;
    let at = |dx: f64| image.rgb((cx + dx) as u32, cy as u32);
    for f in [0.3, 0.6] {
        let (left, right) = (at(-f * ball), at(f * ball));
        assert!(left[2] > 2.0 * left[0], "left inside the ball should show the blue right wall: {left:?}");
        assert!(right[0] > 2.0 * right[2], "right inside the ball should show the red left wall: {right:?}");
    }
    let (left, right) = (at(-1.5 * ball), at(1.5 * ball));
    assert!(left[0] > 0.9 && left[2] < 0.1, "left of the ball is the red wall: {left:?}");
    assert!(right[2] > 0.9 && right[0] < 0.1, "right of the ball is the blue wall: {right:?}");
}

/// No scene of the catalogue produces a NaN or infinity in the float output.
#[test]
fn every_scene_renders_finite() {
    let Some(gpu) = gpu() else { return };
    for path in scene_files() {
        let source = std::fs::read_to_string(&path).unwrap();
        let options = quadray::CompileOptions { width: Some(160), height: Some(120), ..Default::default() };
        let compiled = quadray::compile_source(&source, &path.display().to_string(), &options).unwrap();
        let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
        let distinct = image.pixels.chunks(4).map(|p| p[0].to_bits()).collect::<std::collections::BTreeSet<_>>().len();
        eprintln!("{}: {} non-finite, {distinct} distinct red values", path.display(), image.non_finite());
        assert_eq!(image.non_finite(), 0, "{}", path.display());
        assert!(distinct > 1, "{} rendered a single flat colour", path.display());
    }
}

/// Tiles are an implementation detail: two tile sizes, one not dividing the
/// width, give identical float images.
#[test]
fn tile_size_does_not_change_the_image() {
    let Some(gpu) = gpu() else { return };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/showcase.ron");
    let source = std::fs::read_to_string(path).unwrap().replace("width: 640, height: 480", "width: 160, height: 120");
    let a = render_tiled(gpu, &source, 64);
    let b = render_tiled(gpu, &source, 50);
    let whole = render_tiled(gpu, &source, 1024);
    assert_eq!(a.pixels.len(), 160 * 120 * 4);
    assert!(a.pixels == b.pixels && a.pixels == whole.pixels, "tiled renders differ");
}

/// The largest image the compiler accepts renders in tiles within the
/// adapter's limits. Heavy: run by .ci/run in release (`-- --ignored`).
#[test]
#[ignore = "renders 16384×16384: run in release with --ignored"]
fn the_largest_image_renders() {
    let Some(gpu) = gpu() else { return };
    let side = quadray::lower::MAX_IMAGE_SIDE;
    let source = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/tiny.ron")).unwrap();
    let options =
        quadray::CompileOptions { width: Some(side), height: Some(side), bounces: Some(0), ..Default::default() };
    let compiled = quadray::compile_source(&source, "tiny.ron", &options).unwrap();
    let image = quadray::render(gpu, &compiled, quadray::gpu::RenderSettings { tile: Some(1024) }).unwrap();
    assert_eq!((image.width, image.height), (side, side));
    assert_eq!(image.non_finite(), 0);
    // The camera looks at the ball's centre: the middle pixel is the ball, the
    // top row is sky (black background), the bottom row is floor.
    let camera = Camera::new([0.0, 1.0, 4.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], 40.0, side, side);
    let (cx, cy) = camera.project([0.0, 0.5, 0.0]);
    let centre = image.rgb(cx as u32, cy as u32);
    assert!(centre.iter().any(|v| *v > 0.05), "the ball is missing at the centre: {centre:?}");
    assert_eq!(image.rgb(side / 2, 0), [0.0, 0.0, 0.0]);
    assert!(image.rgb(side / 2, side - 1)[0] > 0.05, "the floor is missing at the bottom");
}
