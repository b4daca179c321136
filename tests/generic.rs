//! The generic baseline shader (`quadray::generic`) against the compiled
//! one: every catalogue scene at 160×120 must give the same 8-bit picture
//! within the accuracy thresholds. Both are f32 renderers of the same math,
//! so they differ only by rounding (constant folding, operation order).

mod common;

use quadray::CompileOptions;

/// Share of pixels allowed to differ by more than a level between the two
/// shaders (common::check_same_picture), but for transformed.ron's horizon
/// row: at most 0.031% measured (6 of 19,200: mirrors.ron and
/// paraboloid.ron, on lavapipe and on GL llvmpipe alike), where the generic
/// shader's ten-coefficient routine and the compiled shader's centred ones
/// put an edge or a cone tip on different sides of a pixel centre.
const MAX_DIFFERING: f64 = 0.0005;

#[test]
fn generic_agrees_with_the_compiled_shader_on_every_scene() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let options = CompileOptions { width: Some(160), height: Some(120), ..Default::default() };
        let mut compiled =
            quadray::compile_source(&source, &name, &options).unwrap_or_else(|e| panic!("{}", e.report()));
        // The generic shader counts its shadow rays' crossings of glass and
        // says where a pixel would pass lavapipe's loop limit: allowed only
        // where the cost model's bound is past it too (so it is never chosen
        // there); the scene is then compared at 4 samples.
        let generic = match quadray::generic::render_generic(gpu, &compiled.ir, Default::default()) {
            Err(quadray::Error::RaysCut { pixels }) => {
                let bound = compiled.spec.kernel.first_picture.generic_iterations;
                assert!(
                    bound > f64::from(quadray::passes::LOOP_ITERATIONS),
                    "{name}: {pixels} pixels cut, bound {bound}"
                );
                eprintln!(
                    "{name}: the generic shader cuts {pixels} pixels (bound {bound:.0} iterations); at 4 samples"
                );
                let options = CompileOptions { samples: Some(4), ..options };
                compiled = quadray::compile_source(&source, &name, &options).unwrap();
                quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap()
            }
            other => other.unwrap(),
        };
        let ours = quadray::render(gpu, &compiled, Default::default()).unwrap();

        assert_eq!((generic.width, generic.height), (160, 120), "{name}");
        assert_eq!(generic.non_finite(), 0, "{name}: non-finite values from the generic shader");
        assert_eq!(ours.non_finite(), 0, "{name}: non-finite values from the compiled shader");
        let c = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &generic.to_srgb8()).unwrap();
        let linear_max = ours.pixels.iter().zip(&generic.pixels).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        eprintln!(
            "{name:<20} RMSE {:.3}/255  max {:>3.0}/255  >1/255 {:>6.3}%  max linear diff {:.2e}",
            c.rmse * 255.0,
            c.max_abs,
            c.over_one_level * 100.0,
            linear_max
        );
        if let Err(e) = common::check_same_picture(&name, &generic.to_srgb8(), &ours.to_srgb8(), MAX_DIFFERING) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "above the thresholds:\n{}", failures.join("\n"));
}

/// Keys of pixels of an adaptive first pass (alpha 1 + key) that two
/// shaders may disagree on, as a share: at most 0.2 % (measured: 0 to 0.031
/// % over the scenes below, the pixels whose centre ray rounds to the other
/// side of an edge in the two shaders, as their fixed pictures differ).
const MAX_KEYS_DIFFERING: f64 = 0.002;

/// An adaptive picture (docs/semantics.md §3.1) in the generic shader is
/// the compiled shader's: the same first-pass keys (the reflected subtree
/// before the refracted one, blocked lights, lights through glass), the
/// same pixels refined, the same picture. Scenes with glass, mirrors, area
/// lights (the cells' jitter), an orthographic camera (the first pass's
/// cone) and solids, at 160×120, 32 samples (8, then 24 where they
/// disagree), threshold 0.05.
#[test]
fn generic_adaptive_pictures_are_the_compiled_shaders() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for name in ["showcase.ron", "glass.ron", "mirrors.ron", "soft_shadows.ron", "csg.ron", "textured.ron"] {
        let mut source = std::fs::read_to_string(common::root().join("scenes").join(name)).unwrap();
        if name == "textured.ron" {
            source = source.replacen("fov_y: 40.0", "projection: Orthographic(height: 6.0)", 1);
        }
        let options = CompileOptions {
            width: Some(160),
            height: Some(120),
            samples: Some(32),
            adaptive: Some(0.05),
            ..Default::default()
        };
        let compiled = quadray::compile_source(&source, name, &options).unwrap_or_else(|e| panic!("{}", e.report()));
        let plan = quadray::adaptive::Plan::of(&compiled.ir.image).expect("adaptive");
        let mut next = |first: &[f32], traced: &[quadray::adaptive::Traced]| plan.next(first, traced);
        let settings = Default::default();
        let ours =
            quadray::gpu::render_adaptive(gpu, &compiled.validated.module, &compiled.abi, settings, &mut next).unwrap();
        let module = quadray::generic::generic_module(&compiled.ir).unwrap();
        let pipeline = quadray::gpu::GenericPipeline::new(gpu, module).unwrap();
        assert!(pipeline.is_adaptive(), "{name}: the generic module is not the adaptive one");
        let packed = quadray::generic::pack(&compiled.ir);
        let theirs = pipeline.render_adaptive(gpu, &packed.scene(), settings, &mut next).unwrap();

        let keys = |first: &[f32]| -> Vec<u32> { first.chunks_exact(4).map(|p| p[3] as u32).collect() };
        let (a, b) = (keys(&ours.first), keys(&theirs.first));
        let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count() as f64 / a.len() as f64;
        let only = |x: &[u32], y: &[u32]| x.iter().filter(|i| !y.contains(i)).count();
        let pass =
            |p: &quadray::adaptive::Passes, k: usize| p.traced.get(k).map_or(Vec::new(), |t| t.batch.pixels.clone());
        let (refined, apart) =
            (pass(&ours, 0).len(), only(&pass(&ours, 0), &pass(&theirs, 0)) + only(&pass(&theirs, 0), &pass(&ours, 0)));
        let (all, all_apart) =
            (pass(&ours, 1).len(), only(&pass(&ours, 1), &pass(&theirs, 1)) + only(&pass(&theirs, 1), &pass(&ours, 1)));
        let ours = quadray::adaptive_rendered(&plan, ours).unwrap().image.pixels;
        let theirs = quadray::adaptive_rendered(&plan, theirs).unwrap().image.pixels;
        let (w, h) = (160, 120);
        let to8 = |p: Vec<f32>| quadray::image_io::FloatImage { width: w, height: h, pixels: p }.to_srgb8();
        let c = quadray::metrics::compare_rgba8(&to8(ours), &to8(theirs)).unwrap();
        eprintln!(
            "{name:<18} keys differing {:.3}%, refined {refined}, by one only {apart}, all samples {all}, by one only {all_apart}, RMSE {:.3}/255",
            differing * 100.0,
            c.rmse * 255.0
        );
        if differing > MAX_KEYS_DIFFERING {
            failures.push(format!("{name}: {:.3}% of the keys differ", differing * 100.0));
        }
        // Each differing key moves the refinement of its pixel and its four neighbours at most.
        if apart as f64 > 5.0 * differing * a.len() as f64 + 0.01 * refined as f64 {
            failures.push(format!("{name}: {apart} of {refined} refined pixels refined by one shader only"));
        }
        // The third pass decides from f32 samples near the threshold: a few apart.
        if all_apart as f64 > 5.0 * differing * a.len() as f64 + 0.02 * all as f64 {
            failures.push(format!("{name}: {all_apart} of {all} pixels given all samples by one shader only"));
        }
        if c.rmse > 1.0 / 255.0 {
            failures.push(format!("{name}: RMSE {:.3}/255", c.rmse * 255.0));
        }
    }
    assert!(failures.is_empty(), "the generic shader's adaptive pictures differ:\n{}", failures.join("\n"));
}

/// Tiles smaller than the image, and not dividing it, give the same image.
#[test]
fn generic_tiles_do_not_change_the_picture() {
    let Some(gpu) = common::gpu() else { return };
    let source = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/showcase.ron")).unwrap();
    let options = CompileOptions { width: Some(100), height: Some(70), ..Default::default() };
    let compiled = quadray::compile_source(&source, "showcase.ron", &options).unwrap();
    let whole = quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap();
    let tiled =
        quadray::generic::render_generic(gpu, &compiled.ir, quadray::gpu::RenderSettings { tile: Some(24) }).unwrap();
    assert_eq!(whole, tiled);
}

/// Sample grids and depth limits follow the scene, not the shader: glass
/// with several samples and few bounces, the showcase at the deepest limit.
/// (lavapipe ends any invocation's loops after 65535 iterations in all, so
/// the generic shader's deep glass ray trees, thousands of rays per pixel at
/// 30 bounces, are cut short there; these settings stay well below that.)
#[test]
fn generic_follows_samples_and_bounces() {
    let Some(gpu) = common::gpu() else { return };
    for (scene, samples, bounces) in [("glass.ron", 4, 0), ("glass.ron", 9, 2), ("showcase.ron", 1, 32)] {
        let source = std::fs::read_to_string(format!("{}/scenes/{scene}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let options = CompileOptions {
            width: Some(64),
            height: Some(48),
            samples: Some(samples),
            bounces: Some(bounces),
            // The generic shader's own routine for every quadric: the general
            // form, as the compiled shader without classify. With it, deep
            // chains of reflections amplify the principal-frame routine's
            // different rounding (measured 1.2/255 at 32 bounces).
            passes: quadray::passes::PassOptions { classify: false, ..Default::default() },
            ..Default::default()
        };
        let compiled = quadray::compile_source(&source, scene, &options).unwrap();
        let ours = quadray::render(gpu, &compiled, Default::default()).unwrap();
        let generic = quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap();
        let c = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &generic.to_srgb8()).unwrap();
        eprintln!(
            "{scene} samples {samples} bounces {bounces}: RMSE {:.3}/255 max {:.0}/255",
            c.rmse * 255.0,
            c.max_abs
        );
        assert!(
            c.rmse <= common::MAX_RMSE,
            "{scene}, samples {samples}, bounces {bounces}: RMSE {:.3}/255",
            c.rmse * 255.0
        );
    }
}

/// Both homes of the generic shader's scene arrays: 1,100 quadrics are
/// more than a uniform binding holds (64 KiB of 64-byte quadrics: 1,024),
/// 1,000 are not; each renders what the f64 reference renders. Two
/// quadrics an object (spheres with a flat top), so that the object count
/// stays small: on GL llvmpipe the generic shader draws a few wrong pixels
/// past about 850 objects, in either variant, which Vulkan does not.
#[test]
fn generic_scene_arrays_in_uniform_and_in_storage_buffers() {
    let Some(gpu) = common::gpu() else { return };
    for (n, uniform) in [(500, true), (550, false)] {
        let objects = common::sphere_grid(n, Some(0.3));
        let source = format!(
            r#"Scene(camera: (eye: (0.0, 4.0, 4.0), look_at: (0.0, 0.0, -6.0)), image: (samples: 1, width: 96, height: 72),
                lights: [Point(position: (-4.0, 9.0, 4.0), color: (1.0, 1.0, 1.0))],
                materials: {{ "red": (color: (0.8, 0.1, 0.1)), "white": () }},
                objects: [{objects}])"#
        );
        let compiled = quadray::compile_source(&source, "spheres.ron", &Default::default()).unwrap();
        assert_eq!(compiled.ir.objects.iter().map(|o| o.quadrics.len()).sum::<usize>(), 2 * n as usize);
        assert_eq!(quadray::generic::fits_uniform(&compiled.ir), uniform, "{n} objects");
        let generic = quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap();
        let reference = quadray::reference::render(&compiled.ir, &Default::default());
        let rmse = quadray::metrics::compare_rgba8(&generic.to_srgb8(), &reference.to_srgb8()).unwrap().rmse;
        eprintln!("{} quadrics: RMSE {:.3}/255 against the reference", 2 * n, rmse * 255.0);
        assert!(rmse <= 1.0 / 255.0, "{} quadrics: {:.3}/255", 2 * n, rmse * 255.0);
    }
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config {
        cases: 12,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x736f_6c69_6473),
        ..Default::default()
    })]

    /// Random scenes with a difference, union or merge (docs/semantics.md
    /// §2.3; tests/common/random.rs) in the generic shader against the f64
    /// reference at 48×36 with 4 samples: within tests/differential.rs's
    /// colour bound (4/255 RMSE) for the compiled shader. The catalogue has
    /// one solid scene; these walk cuts of several shapes and parts with
    /// cuts of their own, which it does not.
    #[test]
    fn generic_solids_agree_with_the_reference(scene in common::random::valid_scene()) {
        proptest::prop_assume!(scene.objects.iter().any(|o| !o.minus.is_empty() || !o.union.is_empty() || !o.merge.is_empty()));
        let Some(gpu) = common::gpu() else { return Ok(()) };
        let options = CompileOptions { width: Some(48), height: Some(36), samples: Some(4), ..Default::default() };
        let compiled = quadray::compile(&scene, &options).map_err(|e| proptest::test_runner::TestCaseError::fail(e.report()))?;
        let ids = quadray::reference::render_aov(&compiled.ir, quadray::Aov::Id).data;
        let hits = ids.iter().filter(|id| **id != 0.0).count() as f64 / ids.len() as f64;
        proptest::prop_assume!(hits >= 0.05, "{:.1}% of the pixels hit an object", hits * 100.0);
        let generic = match quadray::generic::render_generic(gpu, &compiled.ir, Default::default()) {
            Ok(image) => image,
            // A tree past the driver's budget is reported, not drawn.
            Err(quadray::Error::RaysCut { .. }) => return Ok(()),
            Err(e) => return Err(proptest::test_runner::TestCaseError::fail(e.report())),
        };
        let reference = quadray::reference::render(&compiled.ir, &Default::default());
        let c = quadray::metrics::compare_rgba8(&generic.to_srgb8(), &reference.to_srgb8())
            .map_err(proptest::test_runner::TestCaseError::fail)?;
        proptest::prop_assert!(c.rmse <= 4.0 / 255.0, "RMSE {:.2}/255", c.rmse * 255.0);
    }
}
