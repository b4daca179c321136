//! Live values (docs/semantics.md §10): a shader compiled with the camera
//! live keeps its code when the eye moves, and the moved frame, drawn on
//! the first frame's pipeline with its own rows, is the picture of a still
//! render baked at that eye: ids within 0.01 % and colour within 1/255
//! RMSE, on the catalogue and on the far stress scenes (1e6 and 1e7 from
//! the origin), where only an eye-centred frame formed in f64 keeps the
//! digits.

mod common;

use quadray::passes::{Job, PassOptions};
use quadray::{Aov, CompileOptions, Frame};

/// The scene with its eye turned by `degrees` about the axis through
/// look_at along the camera's up (right-handed).
fn turned(scene: &quadray::scene::Scene, degrees: f64) -> quadray::scene::Scene {
    let c = &scene.camera;
    let v = |t: (f64, f64, f64)| glam::DVec3::new(t.0, t.1, t.2);
    let axis = v(c.up).normalize();
    let rotation = glam::DQuat::from_axis_angle(axis, degrees.to_radians());
    let eye = v(c.look_at) + rotation * (v(c.eye) - v(c.look_at));
    let mut moved = scene.clone();
    moved.camera.eye = (eye.x, eye.y, eye.z);
    moved
}

fn options(job: Job, aov: Option<Aov>) -> CompileOptions {
    CompileOptions {
        width: Some(160),
        height: Some(120),
        aov,
        passes: PassOptions { job, ..Default::default() },
        ..Default::default()
    }
}

/// What went wrong with one scene, if anything: the moved frame's code,
/// ids and colour against the still render baked at the moved eye.
fn check(gpu: &quadray::gpu::Gpu, name: &str, scene: &quadray::scene::Scene, degrees: f64) -> Result<(), String> {
    let moved = turned(scene, degrees);
    for aov in [None, Some(Aov::Id)] {
        let live = quadray::compile(scene, &options(Job::Camera, aov)).map_err(|e| e.to_string())?;
        let pipeline =
            quadray::gpu::Pipeline::new(gpu, &live.validated.module, &live.abi).map_err(|e| e.to_string())?;
        let frame = live.frame(&moved, &options(Job::Camera, aov)).map_err(|e| e.to_string())?;
        let Frame::Rows { abi, .. } = frame else {
            return Err(format!("{name}: the moved eye's code differs from the first frame's"));
        };
        let drawn = quadray::render_on(gpu, &pipeline, &abi, Default::default()).map_err(|e| e.to_string())?.image;
        let baked = quadray::compile(&moved, &options(Job::Still, aov)).map_err(|e| e.to_string())?;
        let still = quadray::render(gpu, &baked, Default::default()).map_err(|e| e.to_string())?;
        match aov {
            Some(_) => {
                let mismatch = quadray::metrics::id_mismatch(&drawn.pixels, &still.pixels);
                if mismatch > 1e-4 {
                    return Err(format!("{name}: ids differ on {:.4} % of pixels", mismatch * 100.0));
                }
            }
            None => {
                // Two f32 shaders of the same sums, one reading rows where the
                // other folds literals: an edge pixel may land on the other
                // side (one pixel of 160×120 is 0.7/255 of RMSE or more), so
                // the rule is the RMSE or, past it, at most 0.01 % of the
                // pixels off by more than a level.
                let display = &baked.abi.display;
                let (a, b) = (drawn.shown(display), still.shown(display));
                let rmse = quadray::metrics::compare_rgba8(&a, &b)?.rmse;
                if rmse > 1.0 / 255.0 {
                    common::check_same_picture(name, &a, &b, 1e-4)
                        .map_err(|e| format!("{e} (colour RMSE {:.3}/255)", rmse * 255.0))?;
                }
            }
        }
    }
    Ok(())
}

#[test]
fn a_moved_live_eye_draws_the_baked_picture_of_that_eye_on_the_catalogue() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let scene = quadray::scene::parse(&source, &name).unwrap();
        if let Err(e) = check(gpu, &name, &scene, 25.0) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_moved_live_eye_keeps_the_digits_far_from_the_origin() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for file in ["far_1e4.ron", "far_shapes_1e6.ron", "far_shapes_1e7.ron"] {
        let path = common::root().join("scenes/stress").join(file);
        let scene = quadray::scene::parse(&std::fs::read_to_string(&path).unwrap(), file).unwrap();
        for degrees in [10.0, 120.0] {
            if let Err(e) = check(gpu, file, &scene, degrees) {
                failures.push(format!("{e} (turned {degrees}°)"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// 300 capped spheres share one routine, their constants in the table: the
/// table's rows (and its hierarchy, built about the eye) are the frame's
/// too, formed again for the moved eye.
#[test]
fn a_moved_live_eye_reads_the_table_of_its_own_frame() {
    let Some(gpu) = common::gpu() else { return };
    let source = format!(
        r#"Scene(camera: (eye: (0.0, 3.0, 6.0), look_at: (0.0, 0.0, -6.0)), max_bounces: 2, {}
            objects: [(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]), {}])"#,
        common::LIGHTS_AND_MATERIALS,
        common::sphere_grid(300, Some(0.3)).replace("\"white\"", "\"chrome\"")
    );
    let scene = quadray::scene::parse(&source, "grid.ron").unwrap();
    let live = quadray::compile(&scene, &options(Job::Camera, None)).unwrap();
    assert!(live.spec.table.is_some(), "the grid is tabulated");
    check(gpu, "grid.ron", &scene, 40.0).unwrap();
}

/// A still bakes every value: its text has no live rows, and the binding
/// pass says why.
#[test]
fn a_still_shader_reads_no_live_values() {
    let source = std::fs::read_to_string(common::root().join("scenes/showcase.ron")).unwrap();
    let still = quadray::compile_source(&source, "showcase.ron", &options(Job::Still, None)).unwrap();
    assert!(still.shader.values.is_empty() && still.abi.values.is_none());
    assert!(!still.shader.wgsl.contains("qr_values"));
    let camera = quadray::compile_source(&source, "showcase.ron", &options(Job::Camera, None)).unwrap();
    assert!(camera.shader.wgsl.contains("const QR_VALUES"));
    assert_eq!(camera.abi.values.as_ref().map(|v| v.len() / 4), Some(camera.shader.values.len()));
    let logged = |c: &quadray::Compiled| {
        c.spec.log.iter().filter(|e| e.pass == "binding" && e.decision.starts_with("live")).count()
    };
    assert_eq!(logged(&still), 0);
    assert!(still.spec.log.iter().any(|e| e.pass == "binding" && e.subject == "every value"));
    assert_eq!(logged(&camera), 3, "camera axes, light positions and positions from the eye");
}
