//! The math of lowering, against values worked out by hand.

use super::*;
use crate::ir::Coeffs;
use crate::scene::{Axis, Shape, Transform};
use glam::{DMat4, DVec3};

fn coeffs(ron: &str) -> Coeffs {
    let shape: Shape = crate::scene::from_str(ron).unwrap();
    shape_coeffs(&shape).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn sphere_is_distance_squared_minus_radius_squared() {
    let q = coeffs("Sphere(center: (1.0, 2.0, 3.0), radius: 2.0)");
    for p in [DVec3::new(1.0, 2.0, 3.0), DVec3::new(3.0, 2.0, 3.0), DVec3::new(-1.0, 0.5, 7.0)] {
        let expected = (p - DVec3::new(1.0, 2.0, 3.0)).length_squared() - 4.0;
        assert!(close(q.eval(p), expected), "{p}: {} vs {expected}", q.eval(p));
    }
}

#[test]
fn cone_is_zero_on_its_surface_and_negative_inside_both_nappes() {
    let q = coeffs("Cone(axis: Y, apex: (0.0, 1.0, 0.0), half_angle: 45.0)");
    // On the surface: radial distance equals axial distance at 45°.
    assert!(close(q.eval(DVec3::new(2.0, 3.0, 0.0)), 0.0));
    assert!(close(q.eval(DVec3::new(0.0, -1.0, 2.0)), 0.0));
    // Inside above and below the apex, outside beside it.
    assert!(q.eval(DVec3::new(0.1, 3.0, 0.0)) < 0.0);
    assert!(q.eval(DVec3::new(0.1, -2.0, 0.0)) < 0.0);
    assert!(q.eval(DVec3::new(2.0, 1.0, 0.0)) > 0.0);
}

#[test]
fn hyperboloids_of_one_and_two_sheets() {
    let one = coeffs("Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (1.0, 1.0, 1.0), sheets: 1)");
    // The waist circle of radius 1 lies on the surface; the axis is inside.
    assert!(close(one.eval(DVec3::new(1.0, 0.0, 0.0)), 0.0));
    assert!(one.eval(DVec3::new(0.0, 5.0, 0.0)) < 0.0);
    assert!(one.eval(DVec3::new(1.5, 0.0, 0.0)) > 0.0);
    let two = coeffs("Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: (1.0, 1.0, 1.0), sheets: 2)");
    // Vertices at y = ±1; the centre is between the sheets, outside.
    assert!(close(two.eval(DVec3::new(0.0, 1.0, 0.0)), 0.0));
    assert!(close(two.eval(DVec3::new(0.0, -1.0, 0.0)), 0.0));
    assert!(two.eval(DVec3::ZERO) > 0.0);
    assert!(two.eval(DVec3::new(0.0, 3.0, 0.0)) < 0.0);
}

#[test]
fn paraboloid_plane_and_slab() {
    let p = coeffs("Paraboloid(axis: Y, vertex: (0.0, 1.0, 0.0), focal: 0.25)");
    // x² + z² = 4f(y − 1) = y − 1.
    assert!(close(p.eval(DVec3::new(1.0, 2.0, 0.0)), 0.0));
    assert!(p.eval(DVec3::new(0.0, 2.0, 0.0)) < 0.0);
    assert!(p.eval(DVec3::new(0.0, 0.0, 0.0)) > 0.0);
    let plane = coeffs("Plane(normal: (0.0, 2.0, 0.0), offset: 1.0)");
    assert!(plane.is_linear());
    assert!(close(plane.eval(DVec3::new(5.0, 0.5, 5.0)), 0.0));
    let slab = coeffs("Slab(normal: (0.0, 0.0, 1.0), min: -0.5, max: 1.5)");
    assert!(close(slab.eval(DVec3::new(0.0, 0.0, -0.5)), 0.0));
    assert!(close(slab.eval(DVec3::new(0.0, 0.0, 1.5)), 0.0));
    assert!(slab.eval(DVec3::new(0.0, 0.0, 0.0)) < 0.0);
    assert!(slab.eval(DVec3::new(0.0, 0.0, 2.0)) > 0.0);
}

#[test]
fn raw_and_matrix_forms_agree() {
    let raw = coeffs("Quadric(xx: 1.0, zz: -1.0, y: -1.0, xy: 0.5, c: 0.25)");
    let matrix = coeffs(
        "Matrix([[1.0, 0.25, 0.0, 0.0], [0.25, 0.0, 0.0, -0.5], [0.0, 0.0, -1.0, 0.0], [0.0, -0.5, 0.0, 0.25]])",
    );
    assert_eq!(raw, matrix);
    // A non-symmetric matrix is symmetrised.
    let lopsided =
        coeffs("Matrix([[1.0, 0.5, 0.0, 0.0], [0.0, 0.0, 0.0, -1.0], [0.0, 0.0, -1.0, 0.0], [0.0, 0.0, 0.0, 0.25]])");
    assert_eq!(raw, lopsided);
}

#[test]
fn transforms_scale_then_rotate_then_translate() {
    let t = Transform { translate: (1.0, 0.0, 0.0), rotate: (0.0, 90.0, 0.0), scale: (2.0, 1.0, 1.0) };
    let m = transform_matrix(&t).unwrap();
    // (1,0,0) scaled to (2,0,0), rotated 90° about y to (0,0,-2), moved to (1,0,-2).
    let p = m.transform_point3(DVec3::X);
    assert!((p - DVec3::new(1.0, 0.0, -2.0)).length() < 1e-12, "{p}");
    // x, then y, then z: rotating (0,1,0) by 90° about x gives (0,0,1); then about z nothing moves it off z.
    let r = transform_matrix(&Transform { rotate: (90.0, 0.0, 90.0), ..Default::default() }).unwrap();
    let q = r.transform_point3(DVec3::Y);
    assert!((q - DVec3::Z).length() < 1e-12, "{q}");
}

#[test]
fn a_transformed_quadric_is_zero_where_the_moved_surface_is() {
    let sphere = coeffs("Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)");
    let t = Transform { translate: (3.0, -1.0, 2.0), rotate: (10.0, 20.0, 30.0), scale: (2.0, 0.5, 1.0) };
    let m = transform_matrix(&t).unwrap();
    let moved = sphere.transformed(&m);
    for p in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(0.6, 0.0, 0.8), DVec3::new(0.0, -0.6, 0.8)] {
        assert!(moved.eval(m.transform_point3(p)).abs() < 1e-9);
        assert!(moved.eval(m.transform_point3(p * 0.5)) < 0.0);
        assert!(moved.eval(m.transform_point3(p * 1.5)) > 0.0);
    }
}

#[test]
fn along_ray_matches_evaluation() {
    let q = coeffs("Hyperboloid(axis: Z, center: (0.5, 0.0, 1.0), radii: (1.0, 2.0, 0.5), sheets: 1)")
        .transformed(&DMat4::from_rotation_x(0.3));
    let (o, d) = (DVec3::new(0.3, -2.0, 4.0), DVec3::new(0.2, 0.5, -0.8));
    let (a, half_b, c) = q.along_ray(o, d);
    for t in [-1.0, 0.0, 0.7, 3.0] {
        assert!(close(a * t * t + 2.0 * half_b * t + c, q.eval(o + d * t)));
    }
}

#[test]
fn bad_values_name_the_field() {
    let shape = Shape::Sphere { center: (0.0, 0.0, 0.0), radius: -1.0, transform: Default::default() };
    assert_eq!(shape_coeffs(&shape).unwrap_err().place, "radius");
    let cone = Shape::Cone { axis: Axis::X, apex: (0.0, 0.0, 0.0), half_angle: 90.0, transform: Default::default() };
    assert_eq!(shape_coeffs(&cone).unwrap_err().place, "half_angle");
    let flat = Transform { scale: (1.0, 0.0, 1.0), ..Default::default() };
    assert!(transform_matrix(&flat).unwrap_err().message.contains("singular"));
}

/// No false alarms: the catalogue's objects all draw something (a rotated
/// box of slabs once passed for empty: rank-one forms whose minors round to
/// tiny non-zeros looked positive definite).
#[test]
fn catalogue_scenes_have_no_warnings() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let scene = crate::scene::parse(&std::fs::read_to_string(&path).unwrap(), "scene.ron").unwrap();
        assert_eq!(warnings(&scene), Vec::new(), "{}", path.display());
    }
}

/// Errors carry the path to the value, so `locate` can find its text.
#[test]
fn errors_carry_the_path_to_the_value() {
    use crate::scene::Step::{Field, Index};
    let scene: Scene = crate::scene::from_str(
        r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), materials: { "w": () },
           objects: [(name: "a", material: "w", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)]),
                     (name: "b", material: "w", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0),
                                                        Sphere(center: (0.0, inf, 0.0), radius: 1.0)])])"#,
    )
    .unwrap();
    let error = lower(&scene).unwrap_err();
    assert_eq!(error.place, r#"object "b", shape 2 (Sphere), center"#);
    let path = vec![Field("objects"), Index(1), Field("shape"), Index(1), Field("center"), Index(1)];
    assert_eq!(error.at.path.0, path);
    assert_eq!(error.at.path.to_string(), "objects[1].shape[1].center[1]");
}

/// An empty scene is valid: it renders the background, with one warning
/// saying so.
#[test]
fn an_empty_scene_lowers() {
    let module = lower(&Scene::default()).unwrap();
    assert!(module.objects.is_empty());
    let w = warnings(&Scene::default());
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].place, "objects");
    assert!(w[0].message.contains("no objects"), "{}", w[0].message);
}

/// The sampler a scene gets (docs/semantics.md §3): absent samples and
/// adaptive, 16 adaptive ones at threshold 0.1, fixed with a lens; either
/// alone as it says.
#[test]
fn the_default_sampler_is_adaptive_but_with_a_lens() {
    let image = |fields: &str, lens: bool| {
        let settings: crate::scene::ImageSettings = crate::scene::from_str(&format!("({fields})")).unwrap();
        settings::image(&settings, lens).map(|i| (i.samples, i.adaptive))
    };
    assert_eq!(image("", false).unwrap(), (16, Some(0.1)));
    assert_eq!(image("threshold: 0.2", false).unwrap(), (16, Some(0.2)));
    assert_eq!(image("", true).unwrap(), (16, None));
    assert_eq!(image("samples: 1", false).unwrap(), (1, None));
    assert_eq!(image("samples: 4", false).unwrap(), (4, None));
    assert_eq!(image("adaptive: true", false).unwrap(), (16, Some(0.1)));
    assert_eq!(image("adaptive: false", false).unwrap(), (1, None));
    assert_eq!(image("samples: 64, adaptive: true", false).unwrap(), (64, Some(0.1)));
    let error = image("samples: 1, adaptive: true", false).unwrap_err();
    assert!(error.to_string().contains("samples > 1"), "{error}");
}
