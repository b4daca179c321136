//! The two kernel forms (`--kernel unrolled|looped`) render the same
//! picture, each agrees with the f64 reference on every catalogue scene, and
//! every catalogue scene at the deepest max_bounces (32) still agrees on the
//! GPU: the deep-tree failure on lavapipe (a loop cut at 65,535 iterations)
//! is kept out by min_weight and reported where it is not.

mod common;

use quadray::passes::{KernelChoice, KernelForm, PassOptions, TableChoice};
use quadray::{CompileOptions, Compiled};

/// Share of pixels allowed to differ by more than a level between the two
/// forms (common::check_same_picture), which compute the same sums in
/// another order: measured 0 on lavapipe and 1 pixel of 19,200 on GL
/// llvmpipe (matrix.ron, looped: an edge pixel 51 levels off).
const MAX_FORM_DIFFERING: f64 = 0.0001;

fn compile(source: &str, name: &str, options: &CompileOptions) -> Compiled {
    quadray::compile_source(source, name, options).unwrap_or_else(|e| panic!("{name}: {}", e.report()))
}

fn rmse_against_reference(gpu: &quadray::gpu::Gpu, compiled: &Compiled) -> f64 {
    let image = quadray::render(gpu, compiled, Default::default()).unwrap();
    let reference = quadray::reference::render(&compiled.ir, &Default::default());
    quadray::metrics::compare_rgba8(&image.to_srgb8(), &reference.to_srgb8()).unwrap().rmse
}

#[test]
fn both_forms_agree_with_each_other_and_the_reference_on_every_scene() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let options = |kernel| CompileOptions {
            width: Some(160),
            height: Some(120),
            passes: PassOptions { kernel, ..Default::default() },
            ..Default::default()
        };
        let unrolled = compile(&source, &name, &options(KernelChoice::Unrolled));
        let looped = compile(&source, &name, &options(KernelChoice::Looped));
        assert_eq!(unrolled.spec.kernel.form, KernelForm::Unrolled);
        assert_eq!(looped.spec.kernel.form, KernelForm::Looped);
        let a = quadray::render(gpu, &unrolled, Default::default()).unwrap();
        let b = quadray::render(gpu, &looped, Default::default()).unwrap();
        let between = quadray::metrics::compare_rgba8(&a.to_srgb8(), &b.to_srgb8()).unwrap().rmse;
        let reference = quadray::reference::render(&looped.ir, &Default::default()).to_srgb8();
        eprintln!("{name:<20} unrolled↔looped {:.3}/255", between * 255.0);
        if let Err(e) = common::check_same_picture(&name, &a.to_srgb8(), &b.to_srgb8(), MAX_FORM_DIFFERING) {
            failures.push(format!("unrolled↔looped: {e}"));
        }
        for (form, image) in [("unrolled", &a), ("looped", &b)] {
            if let Err(e) = common::check_colour(&name, &image.to_srgb8(), &reference, false) {
                failures.push(format!("{form}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_scene_at_32_bounces_agrees_with_the_reference() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let options = CompileOptions { width: Some(160), height: Some(120), bounces: Some(32), ..Default::default() };
        let compiled = compile(&source, &name, &options);
        let image = quadray::render(gpu, &compiled, Default::default()).unwrap().to_srgb8();
        let reference = quadray::reference::render(&compiled.ir, &Default::default()).to_srgb8();
        match common::check_colour(&name, &image, &reference, false) {
            Ok(rmse) => {
                eprintln!("{name:<20} 32 bounces, {}: {:.3}/255", compiled.spec.kernel.form.name(), rmse * 255.0)
            }
            Err(e) => failures.push(format!("32 bounces: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The glass core of glass.ron, seen through a narrow lens: with the whole
/// tree (min_weight 0) past 21 bounces a pixel needs more rays than lavapipe
/// runs in one loop. The looped kernel must say so rather than render it,
/// and the unrolled one, which could not tell, must be refused.
#[test]
fn trees_past_the_ray_budget_are_reported_not_rendered() {
    let Some(gpu) = common::gpu() else { return };
    let source = std::fs::read_to_string("scenes/glass.ron").unwrap().replace(
        "camera: (eye: (0.0, 1.7, 6.5), look_at: (0.2, 0.8, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0)",
        "camera: (eye: (0.0, 1.7, 6.5), look_at: (-1.3, 1.1, 0.0), fov_y: 1.0)",
    );
    let options = |kernel| CompileOptions {
        width: Some(2),
        height: Some(2),
        bounces: Some(24),
        min_weight: Some(0.0),
        passes: PassOptions { kernel, ..Default::default() },
        ..Default::default()
    };
    let looped = compile(&source, "core.ron", &options(KernelChoice::Auto));
    assert_eq!(looped.spec.kernel.form, KernelForm::Looped, "auto picks the form that can report");
    match quadray::render(gpu, &looped, Default::default()) {
        Err(quadray::Error::RaysCut { pixels }) => assert_eq!(pixels, 4),
        other => panic!("expected the cut to be reported, got {:?}", other.map(|i| i.pixels)),
    }
    let refused = quadray::compile_source(&source, "core.ron", &options(KernelChoice::Unrolled));
    assert!(matches!(refused, Err(quadray::Error::Kernel(_))), "the unrolled form cannot report a cut tree");
    // With the default min_weight the same view renders, and matches the reference.
    let fine = compile(&source, "core.ron", &CompileOptions { min_weight: None, ..options(KernelChoice::Auto) });
    assert!(rmse_against_reference(gpu, &fine) < common::MAX_RMSE);
}

/// Enough spheres that the looped kernel casts shadow rays as passes of its
/// loop (the cost model's choice, checked), mirrors and glass among them:
/// the picture still matches the unrolled kernel's and the reference's.
#[test]
fn shadow_rays_as_loop_passes_render_the_same_picture() {
    let Some(gpu) = common::gpu() else { return };
    let mut objects =
        String::from(r#"(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),"#);
    for i in 0..36 {
        let (x, z) = (f64::from(i % 6) - 2.5, -f64::from(i / 6) - 1.0);
        let material = ["red", "chrome", "blue", "glass"][i as usize % 4];
        objects += &format!(
            r#"(name: "s{i}", material: "{material}", shape: [Sphere(center: ({x:.2}, 0.4, {z:.2}), radius: 0.4)]),"#
        );
    }
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0137, 3.0, 4.0), look_at: (0.0, 0.0, -3.0)),
            max_bounces: 2,
            {}
            objects: [{objects}],
        )"#,
        common::LIGHTS_AND_MATERIALS,
    );
    let options = |kernel| CompileOptions {
        width: Some(160),
        height: Some(120),
        // Literal routines: a table would leave too little to save.
        passes: PassOptions { kernel, table: TableChoice::Never, ..Default::default() },
        ..Default::default()
    };
    let looped = compile(&source, "spheres.ron", &options(KernelChoice::Looped));
    assert!(looped.spec.kernel.shadow_passes, "the cost model kept a separate shadow test");
    assert!(looped.shader.wgsl.contains("fn cast_ray(") && !looped.shader.wgsl.contains("fn occluded("));
    let unrolled = compile(&source, "spheres.ron", &options(KernelChoice::Unrolled));
    let a = quadray::render(gpu, &looped, Default::default()).unwrap().to_srgb8();
    let b = quadray::render(gpu, &unrolled, Default::default()).unwrap().to_srgb8();
    if let Err(e) = common::check_same_picture("spheres.ron", &a, &b, MAX_FORM_DIFFERING) {
        panic!("looped against unrolled: {e}");
    }
    let rmse = rmse_against_reference(gpu, &looped);
    assert!(rmse <= common::MAX_RMSE, "looped against the reference: {:.3}/255", rmse * 255.0);
}

/// 90 spheres with a material each, every one a literal routine: the
/// normal and material switches pass 80 cases, where lavapipe shaded a
/// single switch wrong (black frames); split, they match the reference.
#[test]
fn kernels_past_80_switch_cases_render_right() {
    let Some(gpu) = common::gpu() else { return };
    let (mut objects, mut materials) = (String::new(), String::new());
    for i in 0..90 {
        let (x, z) = (f64::from(i % 10) - 4.5, -f64::from(i / 10) - 1.0);
        let c = f64::from(i) / 90.0;
        materials += &format!(r#""m{i}": (color: ({c:.3}, {:.3}, 0.5), specular: 0.3, shininess: 20.0),"#, 1.0 - c);
        objects += &format!(
            r#"(name: "s{i}", material: "m{i}", shape: [Sphere(center: ({x:.2}, 0.4, {z:.2}), radius: 0.4)]),"#
        );
    }
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0137, 4.0, 4.0), look_at: (0.0, 0.0, -5.0)),
            lights: [Point(position: (-4.0, 8.0, 4.0), color: (1.0, 1.0, 1.0))],
            materials: {{ "floor": (color: (0.5, 0.5, 0.5)), {materials} }},
            objects: [(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]), {objects}],
        )"#
    );
    let options = CompileOptions {
        width: Some(64),
        height: Some(48),
        passes: PassOptions { table: TableChoice::Never, ..Default::default() },
        ..Default::default()
    };
    let compiled = compile(&source, "many.ron", &options);
    assert!(compiled.spec.table.is_none());
    let rmse = rmse_against_reference(gpu, &compiled);
    assert!(rmse <= common::MAX_RMSE, "{:.3}/255", rmse * 255.0);
}
