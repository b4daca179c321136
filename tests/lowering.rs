//! Each shape kind lowered through the whole pipeline (scene text →
//! `lower::lower` → world-space coefficients) at values where the common
//! mistakes do not cancel (a 30° cone, a focal length of 0.7, radii
//! (1, 2, 3), cylinders on each axis, off-origin centres), checked against
//! points worked out by hand from the README's table of shapes: on the
//! surface f = 0, inside f < 0, outside f > 0. A quadric is fixed by nine
//! points, so a wrong formula cannot pass them all; the expected values come
//! from the comments, not from quadray's code.

use glam::DVec3;
use quadray::ir::Coeffs;

/// The world-space quadric of a one-shape object, with an optional object
/// transform.
fn lowered(shape: &str, object_transform: &str) -> Coeffs {
    let source = format!(
        r#"Scene(
    camera: (eye: (0.0, 0.0, 50.0), look_at: (0.0, 0.0, 0.0)),
    materials: {{ "m": () }},
    objects: [(name: "o", material: "m", shape: [{shape}]{object_transform})],
)"#
    );
    let scene = quadray::scene::parse(&source, "test.ron").unwrap_or_else(|e| panic!("{e:?}"));
    let module = quadray::lower::lower(&scene).unwrap_or_else(|e| panic!("{e:?}"));
    module.objects[0].quadrics[0].coeffs.clone()
}

/// Checks f = 0 at `on`, f < 0 at `inside`, f > 0 at `outside`, relative to
/// the size of the coefficients (a quadric is defined up to a positive factor).
fn check(what: &str, q: &Coeffs, on: &[DVec3], inside: &[DVec3], outside: &[DVec3]) {
    let scale = q.to_array().iter().fold(0.0f64, |m, c| m.max(c.abs()));
    for p in on {
        let f = q.eval(*p) / scale;
        assert!(f.abs() < 1e-9 * (1.0 + p.length_squared()), "{what}: f({p}) = {f:e}, expected 0 (on the surface)");
    }
    for p in inside {
        assert!(q.eval(*p) / scale < -1e-9, "{what}: f({p}) = {:e}, expected < 0 (inside)", q.eval(*p) / scale);
    }
    for p in outside {
        assert!(q.eval(*p) / scale > 1e-9, "{what}: f({p}) = {:e}, expected > 0 (outside)", q.eval(*p) / scale);
    }
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

#[test]
fn ellipsoid_with_radii_1_2_3() {
    // Σ((p − c)ᵢ/rᵢ)² = 1 at c ± rᵢ·eᵢ and at c + (1, 2, 3)/√3 (each term 1/3).
    let c = v(1.0, -2.0, 0.5);
    let q = lowered("Ellipsoid(center: (1.0, -2.0, 0.5), radii: (1.0, 2.0, 3.0))", "");
    let s = 1.0 / 3.0f64.sqrt();
    check(
        "ellipsoid",
        &q,
        &[c + v(1.0, 0.0, 0.0), c - v(0.0, 2.0, 0.0), c + v(0.0, 0.0, 3.0), c + v(s, 2.0 * s, 3.0 * s)],
        &[c, c + v(0.9, 0.0, 0.0), c + v(0.0, 1.9, 0.0), c + v(0.0, 0.0, -2.9)],
        &[c + v(1.1, 0.0, 0.0), c + v(0.0, 2.1, 0.0), c + v(0.0, 0.0, 3.1), c + v(0.0, 3.0, 0.0)],
    );
}

#[test]
fn cylinders_on_each_axis() {
    // Radius 0.8 about a line through (0.5, 1, 2) along the axis: the
    // distance to that line is 0.8, at any height.
    let (r, c) = (0.8, v(0.5, 1.0, 2.0));
    let (cos, sin) = (40f64.to_radians().cos(), 40f64.to_radians().sin());
    for (axis, along, u, w) in
        [("X", DVec3::X, DVec3::Y, DVec3::Z), ("Y", DVec3::Y, DVec3::Z, DVec3::X), ("Z", DVec3::Z, DVec3::X, DVec3::Y)]
    {
        let q = lowered(&format!("Cylinder(axis: {axis}, center: (0.5, 1.0, 2.0), radius: 0.8)"), "");
        check(
            &format!("cylinder along {axis}"),
            &q,
            &[c + u * r, c - w * r + along * 7.0, c + (u * cos + w * sin) * r - along * 3.0],
            &[c, c + along * 100.0 + u * 0.7, c - w * 0.79],
            &[c + u * 0.81, c + (u + w) * 0.6 + along * 5.0, c + w * 2.0],
        );
    }
}

#[test]
fn cones_at_30_degrees_on_each_axis() {
    // At axial distance h from the apex the surface is at radius
    // h·tan 30° = h/√3, on both nappes.
    let apex = v(1.0, 2.0, 3.0);
    let t = 1.0 / 3.0f64.sqrt();
    for (axis, along, u, w) in
        [("X", DVec3::X, DVec3::Y, DVec3::Z), ("Y", DVec3::Y, DVec3::Z, DVec3::X), ("Z", DVec3::Z, DVec3::X, DVec3::Y)]
    {
        let q = lowered(&format!("Cone(axis: {axis}, apex: (1.0, 2.0, 3.0), half_angle: 30.0)"), "");
        check(
            &format!("cone along {axis}"),
            &q,
            &[
                apex + along * 2.0 + u * 2.0 * t,
                apex - along * 3.0 + w * 3.0 * t,
                apex + along * 1.5 - (u + w).normalize() * 1.5 * t,
            ],
            &[apex + along * 2.0 + u * 0.5, apex - along * 4.0 - w * 2.0],
            &[apex + along * 2.0 + u * 1.5, apex + u * 0.5, apex - along * 1.0 + w * 0.7],
        );
    }
}

#[test]
fn paraboloids_with_focal_length_0_7() {
    // radial² = 4·0.7·(axial − vertex) = 2.8·(axial − vertex).
    let vertex = v(0.5, -1.0, 2.0);
    for (axis, along, u, w) in
        [("X", DVec3::X, DVec3::Y, DVec3::Z), ("Y", DVec3::Y, DVec3::Z, DVec3::X), ("Z", DVec3::Z, DVec3::X, DVec3::Y)]
    {
        let q = lowered(&format!("Paraboloid(axis: {axis}, vertex: (0.5, -1.0, 2.0), focal: 0.7)"), "");
        check(
            &format!("paraboloid along {axis}"),
            &q,
            &[
                vertex,
                vertex + along + u * 2.8f64.sqrt(),
                vertex + along * 0.5 - w * 1.4f64.sqrt(),
                vertex + along * 10.0 + (u + w) * 14.0f64.sqrt(),
            ],
            &[vertex + along * 0.5, vertex + along + u * 1.6],
            &[vertex - along * 0.1, vertex + along + u * 1.7, vertex + w * 0.1],
        );
    }
}

#[test]
fn hyperboloids_with_radii_1_2_3() {
    // One sheet about Y: x² + (z/3)² − (y/2)² = 1; waist radius 1 along x
    // and 3 along z; at y = 2 the radius along x is √2.
    let one = lowered("Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (1.0, 2.0, 3.0), sheets: 1)", "");
    check(
        "one sheet about Y",
        &one,
        &[v(1.0, 0.0, 0.0), v(0.0, 0.0, -3.0), v(2f64.sqrt(), 2.0, 0.0), v(0.0, -2.0, 3.0 * 2f64.sqrt())],
        &[v(0.0, 0.0, 0.0), v(0.0, 10.0, 0.0), v(1.3, 2.0, 0.0)],
        &[v(1.1, 0.0, 0.0), v(0.0, 0.0, 3.1), v(1.5, 2.0, 0.0)],
    );
    // Two sheets about X: (y/2)² + (z/3)² − x² = −1; vertices at x = ±1; at
    // y = 2 the sheet is at x = ±√2.
    let two = lowered("Hyperboloid(axis: X, center: (0.0, 1.0, 0.0), radii: (1.0, 2.0, 3.0), sheets: 2)", "");
    check(
        "two sheets about X",
        &two,
        &[v(1.0, 1.0, 0.0), v(-1.0, 1.0, 0.0), v(2f64.sqrt(), 3.0, 0.0), v(-(2f64.sqrt()), 1.0, 3.0)],
        &[v(3.0, 1.0, 0.0), v(-3.0, 1.0, 0.0), v(1.5, 3.0, 0.0)],
        &[v(0.0, 1.0, 0.0), v(0.9, 1.0, 0.0), v(1.3, 3.0, 0.0)],
    );
}

#[test]
fn the_shape_transform_applies_before_the_objects() {
    // The unit sphere scaled by 2 along x (an ellipsoid with its long axis
    // on x), then by the object: rotated 90° about z (x goes to y) and moved
    // to z = 5. The long axis ends up along y: (0, ±2, 5) are on it, (±2, 0, 5)
    // are not (the other order would put the long axis on x).
    let q = lowered(
        "Sphere(center: (0.0, 0.0, 0.0), radius: 1.0, transform: (scale: (2.0, 1.0, 1.0)))",
        ", transform: (translate: (0.0, 0.0, 5.0), rotate: (0.0, 0.0, 90.0))",
    );
    check(
        "shape then object",
        &q,
        &[v(0.0, 2.0, 5.0), v(0.0, -2.0, 5.0), v(1.0, 0.0, 5.0), v(-1.0, 0.0, 5.0), v(0.0, 0.0, 6.0), v(0.0, 0.0, 4.0)],
        &[v(0.0, 1.9, 5.0), v(0.0, 0.0, 5.0)],
        &[v(2.0, 0.0, 5.0), v(1.1, 0.0, 5.0), v(0.0, 0.0, 6.1)],
    );
    // A shape turned about two axes, then moved by its object: a cylinder
    // along y, rotated 90° about x (y goes to z), then 90° about y (z goes
    // to x): an axis along x, through the object's offset (3, 0, −1). The
    // other order of rotations would leave the axis along z.
    let cylinder = lowered(
        "Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: 0.5, transform: (rotate: (90.0, 90.0, 0.0)))",
        ", transform: (translate: (3.0, 0.0, -1.0))",
    );
    check(
        "turned cylinder",
        &cylinder,
        &[v(3.0, 0.5, -1.0), v(7.0, 0.0, -0.5), v(-4.0, -0.5, -1.0)],
        &[v(100.0, 0.0, -1.0), v(3.0, 0.2, -0.8)],
        &[v(3.0, 0.0, -1.6), v(3.0, 0.6, -1.0), v(3.0, 0.0, 0.0)],
    );
}

/// `fov_x` sets the horizontal field of view: tan(fov_y/2) =
/// tan(fov_x/2)·height/width, so a 90° fov_x at 800×400 is the camera of
/// fov_y = 2·atan(1/2) ≈ 53.13°, and a picture's left and right edges are
/// 45° off the view direction.
#[test]
fn fov_x_sets_the_horizontal_field_of_view() {
    let lower = |fov: &str| {
        let source = format!(
            "Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0), {fov}), image: (samples: 1, width: 800, height: 400))"
        );
        quadray::lower::lower(&quadray::scene::parse(&source, "fov.ron").unwrap()).unwrap().camera
    };
    let wide = lower("fov_x: 90.0");
    assert!((wide.half_height - 0.5).abs() < 1e-15, "{}", wide.half_height);
    // The edge ray: forward + half_height·(w/h)·right, at 45°.
    let edge = wide.forward + wide.right * (wide.half_height * 2.0);
    assert!((edge.angle_between(wide.forward).to_degrees() - 45.0).abs() < 1e-12);
    let tall = lower(&format!("fov_y: {:?}", 2.0 * 0.5f64.atan().to_degrees()));
    assert!((tall.half_height - wide.half_height).abs() < 1e-15);
}
