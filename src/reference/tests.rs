//! The reference renderer against values worked out by hand (in comments).

use super::*;
use crate::ir::{Camera, Coeffs, Image, Light, Material, Module, Object, Projection, Quadric, Surface, TextureFilter};
use crate::terms::Terms;
use glam::DVec3;

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn ray(o: DVec3, d: DVec3) -> Ray {
    Ray { origin: o, dir: d }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

fn assert_span(s: Inside, expected: Inside) {
    let ok = match (s, expected) {
        (Inside::Between(a, b), Inside::Between(c, d)) | (Inside::Outside(a, b), Inside::Outside(c, d)) => {
            close(a, c) && close(b, d)
        }
        (Inside::Below(a), Inside::Below(b)) | (Inside::Above(a), Inside::Above(b)) => close(a, b),
        (s, e) => s == e,
    };
    assert!(ok, "{s:?}, expected {expected:?}");
}

/// x² + z² − y²: the double cone along Y, apex at the origin, 45°.
const CONE: Coeffs = Coeffs { xx: 1.0, yy: -1.0, zz: 1.0, xy: 0.0, xz: 0.0, yz: 0.0, x: 0.0, y: 0.0, z: 0.0, c: 0.0 };

fn sphere(center: DVec3, r: f64) -> Coeffs {
    let mut q = Coeffs::default();
    for (axis, c) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().zip(center.to_array()) {
        q.add_square(1.0, axis, -c);
    }
    q.c -= r * r;
    q
}

fn material(color: DVec3) -> Material {
    Material { name: "m".into(), surface: Surface::Solid(color), terms: Terms::default() }
}

fn object(material: usize, quadrics: &[Coeffs]) -> Object {
    Object {
        name: "o".into(),
        material,
        quadrics: quadrics.iter().map(|&coeffs| Quadric::new("Quadric", coeffs)).collect(),
        shadows: true,
        frame: None,
        solid: None,
    }
}

/// 1×1 image, camera at `eye` looking down −z, 90° field of view.
fn module(eye: DVec3, materials: Vec<Material>, objects: Vec<Object>) -> Module {
    Module {
        camera: Camera {
            eye,
            forward: -DVec3::Z,
            right: DVec3::X,
            up: DVec3::Y,
            half_height: 1.0,
            projection: Projection::Perspective,
            lens: None,
        },
        image: Image {
            width: 1,
            height: 1,
            samples: 1,
            texture_filter: TextureFilter::Point,
            adaptive: None,
            display: Default::default(),
        },
        max_bounces: 5,
        min_weight: 0.0,
        ambient: DVec3::ZERO,
        background: DVec3::ZERO,
        lights: vec![],
        materials,
        objects,
        origin: DVec3::ZERO,
    }
}

#[test]
fn ray_through_the_cone_apex_is_a_double_root_there() {
    // o = (−5,0,0), d = x: g(t) = (t − 5)²: a = 1, b′ = −5, c = 25, disc 0.
    let r = ray(v(-5.0, 0.0, 0.0), DVec3::X);
    assert_eq!(inside_along_ray(&CONE, &r), Inside::Between(5.0, 5.0));
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[CONE])]);
    let hit = intersect(&m, &r, 0.0).expect("hits the apex");
    assert_eq!((hit.t, hit.object, hit.quadric), (5.0, 0, 0));
    assert!(hit.normal.is_finite() && close(hit.normal.length(), 1.0));
}

#[test]
fn ray_along_the_cone_axis_is_inside_everywhere() {
    // o = (0,−5,0), d = y: g(t) = −(t − 5)²: a = −1, b′ = 5, c = −25, disc 0:
    // the complement of the empty interval (5, 5), every t.
    let s = inside_along_ray(&CONE, &ray(v(0.0, -5.0, 0.0), DVec3::Y));
    assert_eq!(s, Inside::Outside(5.0, 5.0));
    assert!([0.0, 5.0, 100.0, -3.0].iter().all(|&t| s.contains(t)));
}

#[test]
fn ray_crossing_both_nappes_is_inside_in_two_pieces() {
    // x = 1, y = t − 3: g(t) = 1 − (t − 3)²: a = −1, b′ = 3, c = −8, disc 1,
    // roots 2 and 4; inside where |y| >= 1, t <= 2 or t >= 4.
    let s = inside_along_ray(&CONE, &ray(v(1.0, -3.0, 0.0), DVec3::Y));
    assert_span(s, Inside::Outside(2.0, 4.0));
    assert!(s.contains(1.0) && s.contains(5.0) && !s.contains(3.0));
}

#[test]
fn ray_along_a_cylinder_axis_is_all_or_nothing() {
    // x² + z² − 1 with d = y: a = 0, b′ = 0, c = x² + z² − 1.
    let cylinder = Coeffs { xx: 1.0, zz: 1.0, c: -1.0, ..Default::default() };
    assert_eq!(inside_along_ray(&cylinder, &ray(v(0.5, -3.0, 0.0), DVec3::Y)), Inside::All);
    assert_eq!(inside_along_ray(&cylinder, &ray(v(2.0, -3.0, 0.0), -DVec3::Y)), Inside::Nothing);
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[cylinder])]);
    assert_eq!(intersect(&m, &ray(v(0.5, -3.0, 0.0), DVec3::Y), 0.0), None);
}

#[test]
fn ray_tangent_to_a_sphere_touches_at_a_double_root() {
    // Unit sphere, o = (−5,1,0), d = x: g(t) = (t − 5)² + 1 − 1, root 5 twice.
    let unit = sphere(DVec3::ZERO, 1.0);
    let r = ray(v(-5.0, 1.0, 0.0), DVec3::X);
    assert_eq!(inside_along_ray(&unit, &r), Inside::Between(5.0, 5.0));
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[unit])]);
    let hit = intersect(&m, &r, 0.0).expect("touches");
    assert_eq!(hit.t, 5.0);
    assert!((hit.normal - DVec3::Y).length() < 1e-15);
}

#[test]
fn slab_seen_face_on_from_outside_and_inside() {
    // Slab −1 <= z <= 2: (z + 1)(z − 2) = z² − z − 2.
    let slab = Coeffs { zz: 1.0, z: -1.0, c: -2.0, ..Default::default() };
    // From z = 10 down: g = (10 − t)² − (10 − t) − 2 = (t − 8)(t − 11).
    let down = ray(v(0.0, 0.0, 10.0), -DVec3::Z);
    assert_span(inside_along_ray(&slab, &down), Inside::Between(8.0, 11.0));
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[slab])]);
    let hit = intersect(&m, &down, 0.0).expect("front face");
    assert!(close(hit.t, 8.0) && (hit.normal - DVec3::Z).length() < 1e-15);
    // From the origin up: (t − 2)(t + 1): leaves through z = 2, normal +z.
    let hit = intersect(&m, &ray(DVec3::ZERO, DVec3::Z), 0.0).expect("back face");
    assert!(close(hit.t, 2.0) && (hit.normal - DVec3::Z).length() < 1e-15);
}

#[test]
fn one_sheet_hyperboloid_ray_through_both_pieces() {
    // x² + z² − y² − 1, o = (2,−5,0), d = y: g = 3 − (t − 5)²: a = −1, b′ = 5,
    // c = −22, disc 3; inside where |y| >= √3: t <= 5 − √3 or t >= 5 + √3.
    let hyperboloid = Coeffs { xx: 1.0, yy: -1.0, zz: 1.0, c: -1.0, ..Default::default() };
    let r = ray(v(2.0, -5.0, 0.0), DVec3::Y);
    let s3 = 3f64.sqrt();
    assert_span(inside_along_ray(&hyperboloid, &r), Inside::Outside(5.0 - s3, 5.0 + s3));
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[hyperboloid])]);
    let hit = intersect(&m, &r, 0.0).expect("leaves the lower piece");
    // At (2, −√3, 0) the half gradient is (2, √3, 0).
    assert!(close(hit.t, 5.0 - s3));
    assert!((hit.normal - v(2.0, s3, 0.0) / 7f64.sqrt()).length() < 1e-12);
}

#[test]
fn cone_cut_by_a_slab_is_hit_on_the_far_nappe() {
    // x = 0.5, y = t − 3: cone inside t <= 2.5 or t >= 3.5; slab 0 <= y <= 2
    // (y² − 2y) inside 3 <= t <= 5. Candidates: cone 2.5 (not in the slab),
    // cone 3.5 (in it), slab 3 (inside the gap between the nappes), slab 5.
    // The hit is 3.5 on the cone, not 3 as "between the roots" would give.
    let slab = Coeffs { yy: 1.0, y: -2.0, ..Default::default() };
    let r = ray(v(0.5, -3.0, 0.0), DVec3::Y);
    assert_eq!(inside_along_ray(&CONE, &r), Inside::Outside(2.5, 3.5));
    assert_eq!(inside_along_ray(&slab, &r), Inside::Between(3.0, 5.0));
    let m = module(DVec3::ZERO, vec![material(DVec3::ONE)], vec![object(0, &[CONE, slab])]);
    let hit = intersect(&m, &r, 0.0).expect("far nappe");
    assert_eq!((hit.t, hit.quadric), (3.5, 0));
    assert!((hit.normal - v(1.0, -1.0, 0.0) / 2f64.sqrt()).length() < 1e-15);
}

#[test]
fn planes_give_half_lines() {
    // y <= 0 (f = y): from y = 2 downward g = 2 − t, inside t >= 2.
    let floor = Coeffs { y: 1.0, ..Default::default() };
    assert_eq!(inside_along_ray(&floor, &ray(v(0.0, 2.0, 0.0), -DVec3::Y)), Inside::Above(2.0));
    assert_eq!(inside_along_ray(&floor, &ray(v(0.0, -2.0, 0.0), -DVec3::Y)), Inside::Above(-2.0));
    assert_eq!(inside_along_ray(&floor, &ray(v(0.0, -2.0, 0.0), DVec3::Y)), Inside::Below(2.0));
}

#[test]
fn camera_rays_follow_the_pixel_grid() {
    // 2×2, 90°: pixel (0,0)'s centre is at u = (0.25·2 − 1)·1·1 = −0.5, v = 0.5.
    let cam = Camera {
        eye: v(1.0, 2.0, 3.0),
        forward: -DVec3::Z,
        right: DVec3::X,
        up: DVec3::Y,
        half_height: 1.0,
        projection: Projection::Perspective,
        lens: None,
    };
    let image = Image {
        width: 2,
        height: 2,
        samples: 1,
        texture_filter: TextureFilter::Point,
        adaptive: None,
        display: Default::default(),
    };
    let r = primary_ray(&cam, &image, 0, 0, &Sample::CENTRE);
    assert_eq!(r.origin, cam.eye);
    assert!((r.dir - v(-0.5, 0.5, -1.0) / 1.5f64.sqrt()).length() < 1e-15);
    // Bottom-right corner of a 4×2 image: u = 2·2 = ... (1·2 − 1)·1·2 = 2, v = −1.
    let wide = Image {
        width: 4,
        height: 2,
        samples: 1,
        texture_filter: TextureFilter::Point,
        adaptive: None,
        display: Default::default(),
    };
    let r = primary_ray(&cam, &wide, 3, 1, &Sample { offset: (1.0, 1.0), lens: (0.5, 0.5), light: (0.5, 0.5) });
    assert!((r.dir - v(2.0, -1.0, -1.0) / 6f64.sqrt()).length() < 1e-15);
}

/// Unit sphere at the origin seen from (0,0,5): the centre ray hits (0,0,1), N = z.
fn lit_sphere() -> Module {
    let mut mat = material(v(0.5, 0.25, 1.0));
    mat.terms.diffuse = 0.8;
    mat.terms.specular = 0.5;
    mat.terms.shininess = 4.0;
    let mut m = module(v(0.0, 0.0, 5.0), vec![mat], vec![object(0, &[sphere(DVec3::ZERO, 1.0)])]);
    m.ambient = v(0.1, 0.2, 0.3);
    m.lights = vec![Light::Point { position: v(0.0, 4.0, 4.0), color: v(1.0, 0.5, 2.0) }];
    m
}

#[test]
fn sphere_colour_with_one_light() {
    // L = (0,4,3)/5, N·L = 0.6; H = normalize(L + z) = (0,1,2)/√5, (N·H)⁴ = 0.64.
    // ambient ⊙ C = (0.05, 0.05, 0.3); 0.8·0.6·C + 0.5·0.64 = (0.56, 0.44, 0.8),
    // ⊙ light (1, 0.5, 2) = (0.56, 0.22, 1.6); total (0.61, 0.27, 1.9).
    let image = render(&lit_sphere(), &ReferenceOptions::default());
    let expected = [0.61, 0.27, 1.9, 1.0];
    for (got, want) in image.pixels.iter().zip(expected) {
        assert!((f64::from(*got) - want).abs() < 1e-6, "{:?}", image.pixels);
    }
}

#[test]
fn a_blocker_casts_a_shadow_unless_it_opts_out() {
    // A small sphere on the segment from (0,0,1) to the light: only ambient remains.
    let mut m = lit_sphere();
    m.objects.push(object(0, &[sphere(v(0.0, 2.0, 2.5), 0.3)]));
    let shadowed = render(&m, &ReferenceOptions::default());
    assert!((f64::from(shadowed.pixels[2]) - 0.3).abs() < 1e-6, "{:?}", shadowed.pixels);
    assert_eq!(render_aov(&m, Aov::Shadow).data, vec![0.0]);
    m.objects[1].shadows = false;
    let lit = render(&m, &ReferenceOptions::default());
    assert!((f64::from(lit.pixels[2]) - 1.9).abs() < 1e-6);
    assert_eq!(render_aov(&m, Aov::Shadow).data, vec![1.0]);
}

#[test]
fn aovs_of_the_sphere() {
    let m = lit_sphere();
    assert_eq!(render_aov(&m, Aov::Id).data, vec![1.0]);
    assert_eq!(render_aov(&m, Aov::Depth).data, vec![4.0]);
    assert_eq!(render_aov(&m, Aov::Normal).data, vec![0.0, 0.0, 1.0]);
    let empty = module(DVec3::ZERO, vec![], vec![]);
    assert_eq!(render_aov(&empty, Aov::Normal).data, vec![0.0; 3]);
    assert_eq!(render_aov(&empty, Aov::Id).data, vec![0.0]);
}

#[test]
fn fresnel_at_normal_incidence_and_beyond_the_critical_angle() {
    // ((n1 − n2)/(n1 + n2))² = (0.5/2.5)² = 0.04 both ways.
    let (f, cos_t) = fresnel(1.0, 1.0, 1.5);
    assert!((f - 0.04).abs() < 1e-15 && cos_t == Some(1.0));
    assert!((fresnel(1.0, 1.5, 1.0).0 - 0.04).abs() < 1e-15);
    // Glass to air: critical angle asin(1/1.5) ≈ 41.8°; at 60°, sin²θt = 2.25·0.75 > 1.
    assert_eq!(fresnel(60f64.to_radians().cos(), 1.5, 1.0), (1.0, None));
    // At 30° from air into glass, with s and p worked out from Snell's law.
    let (ci, si) = (30f64.to_radians().cos(), 0.5);
    let ct = (1.0 - (si / 1.5f64).powi(2)).sqrt();
    let rs = (ci - 1.5 * ct) / (ci + 1.5 * ct);
    let rp = (ct - 1.5 * ci) / (ct + 1.5 * ci);
    assert!((fresnel(ci, 1.0, 1.5).0 - 0.5 * (rs * rs + rp * rp)).abs() < 1e-15);
}

/// A glass slab −1 <= z <= 1 (ior 1.5) seen face-on, lit only by the background.
fn glass_slab(max_bounces: u32) -> Module {
    let mut glass = material(DVec3::ONE);
    glass.terms.diffuse = 0.0;
    glass.terms.ior = Some(1.5);
    let slab = Coeffs { zz: 1.0, c: -1.0, ..Default::default() };
    let mut m = module(v(0.0, 0.0, 5.0), vec![glass], vec![object(0, &[slab])]);
    m.background = v(0.25, 0.5, 1.0);
    m.max_bounces = max_bounces;
    m
}

#[test]
fn depth_rule_on_a_glass_slab_at_normal_incidence() {
    // F = 0.04 at each face. Depth 0 enters: 0.04·bg + 0.96·trace(depth 1).
    // max 1: the depth-1 exit hit has no children: 0.04.
    // max 2: exit sends 0.96·bg out: 0.04 + 0.96² = 0.9616.
    // max 3: plus the inside reflection leaving through the front: + 0.96·0.04·0.96.
    for (bounces, share) in [(0, 0.0), (1, 0.04), (2, 0.9616), (3, 0.9616 + 0.036864)] {
        let image = render(&glass_slab(bounces), &ReferenceOptions::default());
        for (c, bg) in [0.25, 0.5, 1.0].into_iter().enumerate() {
            let got = f64::from(image.pixels[c]);
            assert!((got - share * bg).abs() < 1e-6, "bounces {bounces}: {got} vs {}", share * bg);
        }
    }
}

#[test]
fn min_weight_prunes_weak_rays() {
    // With min_weight 0.05, the 0.04 reflections are skipped: only 0.96² remains.
    let mut m = glass_slab(3);
    m.min_weight = 0.05;
    let got = f64::from(render(&m, &ReferenceOptions::default()).pixels[2]);
    assert!((got - 0.9216).abs() < 1e-6, "{got}");
}

#[test]
fn mirror_reflects_the_background_while_depth_allows() {
    // Floor y <= 0, perfect mirror, camera looking straight down.
    let mut chrome = material(DVec3::ONE);
    chrome.terms.diffuse = 0.0;
    chrome.terms.mirror = 1.0;
    let mut m = module(v(0.0, 3.0, 0.0), vec![chrome], vec![object(0, &[Coeffs { y: 1.0, ..Default::default() }])]);
    m.camera.forward = -DVec3::Y;
    m.camera.up = -DVec3::Z;
    m.background = v(0.2, 0.4, 0.6);
    assert_eq!(render_aov(&m, Aov::Depth).data, vec![3.0]);
    let got = render(&m, &ReferenceOptions::default()).pixels;
    assert!((f64::from(got[1]) - 0.4).abs() < 1e-7);
    m.max_bounces = 0;
    assert_eq!(render(&m, &ReferenceOptions::default()).pixels, vec![0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn checker_uses_the_floor_toward_minus_infinity_below_the_surface() {
    // On the plane y = 0 with n = y, q.y = −0.001: floor −1.
    let (a, b) = (DVec3::ONE, DVec3::ZERO);
    let checker = Surface::Checker { a, b, size: 1.0, space: crate::ir::TextureSpace::World };
    assert_eq!(surface_color(&checker, v(0.5, 0.0, 0.5), DVec3::Y, &Footprint::POINT), b); // 0 − 1 + 0
    assert_eq!(surface_color(&checker, v(1.5, 0.0, 0.5), DVec3::Y, &Footprint::POINT), a); // 1 − 1 + 0
    assert_eq!(surface_color(&checker, v(-0.5, 0.0, 0.5), DVec3::Y, &Footprint::POINT), a); // −1 − 1 + 0
    let stripes = Surface::Stripes { a, b, width: 2.0, axis: 0, space: crate::ir::TextureSpace::World };
    assert_eq!(surface_color(&stripes, v(-1.0, 0.0, 0.0), DVec3::Y, &Footprint::POINT), b); // ⌊−0.5⌋ = −1
    assert_eq!(surface_color(&stripes, v(-3.0, 0.0, 0.0), DVec3::Y, &Footprint::POINT), a); // ⌊−1.5⌋ = −2
}

#[test]
fn outside_ior_is_the_last_other_dielectric_containing_the_point() {
    // Water (1.33) and oil (1.4) both contain the origin; glass is object 2.
    let with_ior = |ior| Material { terms: Terms { ior: Some(ior), ..Terms::default() }, ..material(DVec3::ONE) };
    let big = sphere(DVec3::ZERO, 10.0);
    let objects = vec![object(0, &[big]), object(1, &[big]), object(2, &[sphere(DVec3::ZERO, 1.0)])];
    let m = module(DVec3::ZERO, vec![with_ior(1.33), with_ior(1.4), with_ior(1.5)], objects);
    assert_eq!(outside_ior(&m, 2, v(1.0, 0.0, 0.0)), 1.4);
    assert_eq!(outside_ior(&m, 1, v(10.0, 0.0, 0.0)), 1.33);
    assert_eq!(outside_ior(&m, 2, v(20.0, 0.0, 0.0)), 1.0);
}

fn load(file: &str, width: u32, height: u32) -> Module {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(file);
    let source = std::fs::read_to_string(&path).expect("scene file");
    let mut scene = crate::scene::parse(&source, file).expect("parses");
    scene.image.width = width;
    scene.image.height = height;
    crate::lower::lower(&scene).expect("lowers")
}

#[test]
fn showcase_renders_finite_values() {
    let image = render(&load("showcase.ron", 64, 48), &ReferenceOptions::default());
    assert_eq!((image.width, image.height, image.pixels.len()), (64, 48, 64 * 48 * 4));
    assert_eq!(image.non_finite(), 0);
    assert!(image.pixels.chunks_exact(4).all(|p| p[3] == 1.0));
}

#[test]
fn every_catalogue_scene_renders_finite_values() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for entry in std::fs::read_dir(dir).expect("scenes/") {
        let name = entry.expect("entry").file_name().to_string_lossy().into_owned();
        if name.ends_with(".ron") {
            let m = load(&name, 24, 18);
            assert_eq!(render(&m, &ReferenceOptions::default()).non_finite(), 0, "{name}");
            for aov in [Aov::Id, Aov::Depth, Aov::Normal, Aov::Shadow] {
                assert!(render_aov(&m, aov).data.iter().all(|x| x.is_finite()), "{name} {aov:?}");
            }
        }
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn coeffs() -> impl Strategy<Value = Coeffs> {
        prop::array::uniform10(-2.0f64..2.0).prop_map(|k| Coeffs {
            xx: k[0],
            yy: k[1],
            zz: k[2],
            xy: k[3],
            xz: k[4],
            yz: k[5],
            x: k[6],
            y: k[7],
            z: k[8],
            c: k[9],
        })
    }

    fn unit() -> impl Strategy<Value = DVec3> {
        prop::array::uniform3(-1.0f64..1.0)
            .prop_filter("not tiny", |d| DVec3::from(*d).length() > 0.1)
            .prop_map(|d| DVec3::from(d).normalize())
    }

    proptest! {
        /// S agrees with the sign of f(o + t·d) evaluated directly, away from the roots.
        #[test]
        fn inside_matches_the_sign_of_f(q in coeffs(), o in prop::array::uniform3(-3.0f64..3.0), d in unit(),
                                        ts in prop::collection::vec(-10.0f64..10.0, 16)) {
            let r = ray(DVec3::from(o), d);
            let s = inside_along_ray(&q, &r);
            for t in ts {
                let p = r.at(t);
                let f = q.eval(p);
                let scale = q.to_array().iter().map(|k| k.abs()).sum::<f64>() * (1.0 + p.abs().max_element()).powi(2);
                if f.abs() > 1e-9 * scale {
                    prop_assert_eq!(s.contains(t), f <= 0.0, "t {} f {} span {:?}", t, f, s);
                }
            }
        }
    }
}
