//! The stress suite (scenes/stress/*.ron) on the GPU against the f64
//! reference, with the robust numerics (the default) and the naive ones
//! (textbook roots, fixed 1e-3 offset, world frame, no Newton step). Prints
//! the table of docs/accuracy.md: `cargo test --test stress -- --nocapture`.
//! The thresholds sit just above what was measured (docs/accuracy.md).

mod common;

use quadray::codegen::Numerics;
use quadray::stress::{Reference, Variant, markdown_row, measure};

/// Odd, as in `quadray stress --quick`: a pixel centre lies on the optical axis.
const SIZE: (u32, u32) = (161, 121);
/// Largest share of pixels whose primary hit differs, robust numerics.
const MAX_ID_MISMATCH: f64 = 0.0001;
/// Largest colour RMSE (1/255) of the robust numerics, but for the scenes below.
const MAX_RMSE: f64 = 1.1;
/// Measured above MAX_RMSE, with their own limits: none since textures are
/// box-filtered. tangent_sphere.ron (grazing refraction at the glass ball's
/// rim, which no precision makes well-conditioned, seeing the checker floor
/// through it) was at most 2.5; its rim now sees the floor's average.
const KNOWN_RMSE: &[(&str, f64)] = &[];
/// Largest share of lit diffuse pixels wrongly in shadow, robust numerics.
const MAX_ACNE: f64 = 0.0002;

fn robust() -> Variant {
    Variant { label: "robust", numerics: Numerics::default() }
}

fn naive() -> Variant {
    Variant { label: "naive", numerics: Numerics::naive() }
}

fn scene(name: &str) -> String {
    std::fs::read_to_string(format!("{}/scenes/stress/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn every_stress_scene_holds_with_the_robust_numerics() {
    let Some(gpu) = common::gpu() else { return };
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/stress");
    let scenes = quadray::scene::files(dir.as_ref()).unwrap();
    assert!(scenes.len() >= 20, "the stress suite has {} scenes", scenes.len());
    eprint!("{}", quadray::stress::MARKDOWN_HEADER);
    let mut failures = Vec::new();
    for path in scenes {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path).unwrap();
        let reference = Reference::new(&source, &name, SIZE.0, SIZE.1).unwrap();
        let (good, _) = measure(gpu, &source, &name, robust(), &reference).unwrap();
        let (bad, _) = measure(gpu, &source, &name, naive(), &reference).unwrap();
        eprint!("{}{}", markdown_row(&good, "-"), markdown_row(&bad, "-"));
        let max_rmse = KNOWN_RMSE.iter().find(|(n, _)| *n == name).map_or(MAX_RMSE, |(_, limit)| *limit);
        for row in [&good, &bad] {
            if row.non_finite > 0 {
                failures.push(format!("{name} ({}): {} non-finite values", row.variant, row.non_finite));
            }
        }
        if good.id_mismatch > MAX_ID_MISMATCH {
            failures.push(format!("{name}: id mismatch {:.4}%", good.id_mismatch * 100.0));
        }
        if good.rmse > max_rmse {
            failures.push(format!("{name}: RMSE {:.3}/255 above {max_rmse}", good.rmse));
        }
        if max_rmse > MAX_RMSE && good.rmse <= MAX_RMSE {
            failures.push(format!("{name}: RMSE {:.3}/255 without its exemption: remove it", good.rmse));
        }
        if good.acne > MAX_ACNE {
            failures.push(format!("{name}: acne {:.4}%", good.acne * 100.0));
        }
        // Far from the origin the naive form must be measurably worse.
        let far = ["far_1e3", "far_1e4", "far_1e5"].iter().any(|f| name.starts_with(f));
        if far && bad.id_mismatch < 10.0 * MAX_ID_MISMATCH {
            failures.push(format!("{name}: the naive form mismatched only {:.4}%", bad.id_mismatch * 100.0));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A sphere of ior 1.0, black, without specular or shadows, changes nothing
/// when max_bounces grows by the two crossings of its surface.
#[test]
fn an_invisible_sphere_is_invisible() {
    let Some(gpu) = common::gpu() else { return };
    let source = scene("invisible_sphere.ron");
    let mut without = quadray::scene::parse(&source, "invisible_sphere.ron").unwrap();
    let before = without.objects.len();
    without.objects.retain(|o| o.name != "invisible");
    assert_eq!(without.objects.len(), before - 1);
    without.materials.0.retain(|(name, _)| name != "invisible");
    without.max_bounces -= 2;
    let options = quadray::CompileOptions { width: Some(SIZE.0), height: Some(SIZE.1), ..Default::default() };
    let with = quadray::compile_source(&source, "invisible_sphere.ron", &options).unwrap();
    let without = quadray::compile(&without, &options).unwrap();
    let a = quadray::render(gpu, &with, Default::default()).unwrap();
    let b = quadray::render(gpu, &without, Default::default()).unwrap();
    let comparison = quadray::metrics::compare_rgba8(&a.to_srgb8(), &b.to_srgb8()).unwrap();
    eprintln!("invisible sphere: RMSE {:.3}/255, max {}/255", comparison.rmse * 255.0, comparison.max_abs);
    assert_eq!(a.non_finite(), 0);
    assert!(comparison.rmse * 255.0 <= MAX_RMSE, "RMSE {:.3}/255", comparison.rmse * 255.0);
}

/// The showcase's floor and other diffuse surfaces: no pixel the reference
/// lights is put in shadow by the GPU.
#[test]
fn no_acne_on_the_showcase() {
    let Some(gpu) = common::gpu() else { return };
    let source = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/showcase.ron")).unwrap();
    let reference = Reference::new(&source, "showcase.ron", 320, 240).unwrap();
    let (row, _) = measure(gpu, &source, "showcase.ron", robust(), &reference).unwrap();
    eprint!("{}{}", quadray::stress::MARKDOWN_HEADER, markdown_row(&row, "-"));
    assert_eq!(row.acne, 0.0, "{:.4}% of lit diffuse pixels in shadow", row.acne * 100.0);
}

/// Every shape kind near the origin, at 1e6 and at 1e7 (the far scenes'
/// offset both in transforms and in shape centres): the GPU's id image and
/// the f64 reference's agree with an independent f64 caster
/// (tests/common/caster.rs), which carries each ray into the shape's own
/// frame, on all but MAX_ID_MISMATCH of the pixels. Measured: 0 pixels in
/// each. Before the tracing frame and the shapes' anchors were composed into
/// each placement, the GPU mismatched on 3.45% (1e6) and 3.97% (1e7) of the
/// pixels, the reference on 0.031% and 0.70%.
#[test]
fn far_scenes_agree_with_an_independent_caster() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for name in ["far_shapes_1e6.ron", "far_shapes_1e7.ron", "far_1e5.ron"] {
        let source = scene(name);
        let parsed = quadray::scene::parse(&source, name).unwrap();
        let cast = common::caster::id_image(&parsed, SIZE.0, SIZE.1);
        let objects = cast.iter().collect::<std::collections::BTreeSet<_>>().len() - 1;
        let truth: Vec<f32> = cast.into_iter().map(|id| id as f32).collect();
        let options = quadray::CompileOptions {
            width: Some(SIZE.0),
            height: Some(SIZE.1),
            aov: Some(quadray::Aov::Id),
            ..Default::default()
        };
        let compiled = quadray::compile(&parsed, &options).unwrap();
        let gpu_ids: Vec<f32> =
            quadray::render(gpu, &compiled, Default::default()).unwrap().pixels.chunks(4).map(|p| p[0]).collect();
        let cpu_ids = quadray::reference::render_aov(&compiled.ir, quadray::Aov::Id).data;
        let (gpu, cpu) =
            (quadray::metrics::id_mismatch(&gpu_ids, &truth), quadray::metrics::id_mismatch(&cpu_ids, &truth));
        eprintln!("{name}: {objects} objects seen; id mismatch GPU {:.4}%, reference {:.4}%", gpu * 100.0, cpu * 100.0);
        assert!(objects + 1 >= parsed.objects.len().min(12), "{name}: only {objects} objects in the picture");
        for (what, mismatch) in [("GPU", gpu), ("reference", cpu)] {
            if mismatch > MAX_ID_MISMATCH {
                failures.push(format!("{name}: {what} id mismatch {:.4}% against the caster", mismatch * 100.0));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
