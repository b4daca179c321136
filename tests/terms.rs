//! The one list of material terms (`quadray::terms`) against every renderer:
//! for each term, a material that uses it must change the picture of the
//! compiled shader, the generic shader and the f64 reference alike, and the
//! compiled picture must stay the reference's. A term added to the list but
//! not to one renderer's shading fails here, naming both.

mod common;

use quadray::CompileOptions;
use quadray::terms::Term;

/// A lit, reflective setting: a sphere of material "m" over a striped
/// floor, against a sky, so that a diffuse, specular, mirror or glass term
/// each changes what the sphere shows.
fn scene(material: &str) -> String {
    format!(
        r#"Scene(
    camera: (eye: (0.0, 1.5, 5.0), look_at: (0.0, 0.6, 0.0), fov_y: 40.0),
    image: (samples: 1, width: 64, height: 48),
    max_bounces: 3,
    ambient: (0.1, 0.1, 0.1),
    background: (0.2, 0.35, 0.8),
    lights: [Point(position: (-3.0, 6.0, 4.0), color: (1.0, 1.0, 1.0))],
    materials: {{
        "m": {material},
        "floor": (texture: Stripes(a: (0.9, 0.9, 0.9), b: (0.1, 0.1, 0.1), width: 0.5, axis: X)),
    }},
    objects: [
        (name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
        (name: "ball", material: "m", shape: [Sphere(center: (0.0, 1.0, 0.0), radius: 1.0)]),
    ],
)"#
    )
}

/// RMSE of two linear RGBA pictures, on a 0..1 scale.
fn rmse(a: &[f32], b: &[f32]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(x, y)| f64::from(x - y).powi(2)).sum();
    (sum / a.len() as f64).sqrt()
}

#[test]
fn every_term_changes_every_renderers_picture_alike() {
    let Some(gpu) = common::gpu() else { return };
    let render = |material: &str| {
        let ron = scene(material);
        let compiled = quadray::compile_source(&ron, "terms.ron", &CompileOptions::default())
            .unwrap_or_else(|e| panic!("{}", e.report()));
        let ours = quadray::render(gpu, &compiled, Default::default()).unwrap().pixels;
        let generic = quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap().pixels;
        let reference = quadray::reference::render(&compiled.ir, &Default::default()).pixels;
        (compiled, [ours, generic, reference])
    };
    let (_, without) = render("(color: (0.8, 0.3, 0.2))");
    let mut problems = Vec::new();
    for &term in Term::ALL {
        let material = format!("(color: (0.8, 0.3, 0.2), {})", term.example());
        let (compiled, with) = render(&material);
        assert!(compiled.spec.features.has(term), "{term:?}: the shader lacks the term its example uses");
        for ((renderer, a), b) in ["compiled", "generic", "reference"].iter().zip(&with).zip(&without) {
            let change = rmse(a, b);
            if change < 0.01 {
                problems.push(format!("{term:?} changes the {renderer} picture by only {change:.4}"));
            }
        }
        let off = rmse(&with[0], &with[2]);
        if off > 0.01 {
            problems.push(format!("{term:?}: the compiled picture is {off:.4} from the reference"));
        }
        let off = rmse(&with[1], &with[2]);
        if off > 0.01 {
            problems.push(format!("{term:?}: the generic picture is {off:.4} from the reference"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The list's examples parse as a material and give it exactly their term
/// (beside the diffuse term every material has by default, and the
/// dielectric absorption is inside).
#[test]
fn each_example_uses_its_own_term() {
    for &term in Term::ALL {
        let ron = scene(&format!("({})", term.example()));
        let module = quadray::lower::lower(&quadray::scene::parse(&ron, "terms.ron").unwrap()).unwrap();
        let m = &module.materials[0];
        assert!(m.terms.uses(term), "{term:?}: {}", term.example());
        let needed = |t: Term| t == Term::Diffuse || (term == Term::Absorption && t == Term::Dielectric);
        for &other in Term::ALL.iter().filter(|&&t| t != term && !needed(t)) {
            assert!(!m.terms.uses(other), "{term:?}'s example {} also uses {other:?}", term.example());
        }
    }
}
