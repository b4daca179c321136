//! Every catalogue scene on the GPU (f32) against the f64 CPU reference:
//! object ids of the primary hits and the 8-bit colour image must agree.
//! The thresholds sit just above what the renderers achieve (see
//! docs/accuracy.md, made by `cargo run --release --example accuracy`).

mod common;

use quadray::{Aov, CompileOptions};

/// Largest share of pixels whose primary-hit object differs.
const MAX_ID_MISMATCH: f64 = common::ID_MISMATCH;

#[test]
fn gpu_agrees_with_the_reference_on_every_scene() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let options = CompileOptions { width: Some(160), height: Some(120), ..Default::default() };
        let color = quadray::compile_source(&source, &name, &options).unwrap();
        let ids = quadray::compile_source(&source, &name, &CompileOptions { aov: Some(Aov::Id), ..options }).unwrap();

        let gpu_color = quadray::render(gpu, &color, Default::default()).unwrap();
        let gpu_ids: Vec<f32> =
            quadray::render(gpu, &ids, Default::default()).unwrap().pixels.chunks(4).map(|p| p[0]).collect();
        let cpu_color = quadray::reference::render(&color.ir, &Default::default());
        let cpu_ids = quadray::reference::render_aov(&color.ir, Aov::Id).data;

        assert_eq!(gpu_color.non_finite(), 0, "{name}: non-finite values on the GPU");
        assert_eq!(cpu_color.non_finite(), 0, "{name}: non-finite values in the reference");
        let mismatch = quadray::metrics::id_mismatch(&gpu_ids, &cpu_ids);
        let c = quadray::metrics::compare_rgba8(&gpu_color.to_srgb8(), &cpu_color.to_srgb8()).unwrap();
        eprintln!(
            "{name:<20} id mismatch {:>7.4}%  RMSE {:.3}/255  max {:>3.0}/255  >1/255 {:>6.3}%",
            mismatch * 100.0,
            c.rmse * 255.0,
            c.max_abs,
            c.over_one_level * 100.0
        );
        if mismatch > MAX_ID_MISMATCH {
            failures.push(format!("{name}: id mismatch {:.4}%", mismatch * 100.0));
        }
        if let Err(e) = common::check_colour(&name, &gpu_color.to_srgb8(), &cpu_color.to_srgb8(), true) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "above the thresholds:\n{}", failures.join("\n"));
}

/// At 640×480 and 16 samples the colour agrees within half a level (RMSE)
/// on every catalogue scene: the far floor at the horizon, where the
/// primary ray's small component used to cancel, included. Measured on
/// lavapipe: at most 0.31/255 (mirrors.ron), transformed.ron 0.065/255;
/// 0.56/255 and 0.69/255 before the components were written about their
/// zero lines. The release tier (the reference takes minutes).
#[test]
#[ignore]
fn sixteen_samples_agree_within_half_a_level() {
    let Some(gpu) = common::gpu() else { return };
    let mut failures = Vec::new();
    for (name, source) in common::scenes() {
        let options = CompileOptions { width: Some(640), height: Some(480), samples: Some(16), ..Default::default() };
        let color = quadray::compile_source(&source, &name, &options).unwrap();
        let gpu_color = quadray::render(gpu, &color, Default::default()).unwrap().to_srgb8();
        let cpu_color = quadray::reference::render(&color.ir, &Default::default()).to_srgb8();
        let rmse = quadray::metrics::compare_rgba8(&gpu_color, &cpu_color).unwrap().rmse * 255.0;
        eprintln!("{name:<20} 16 samples: RMSE {rmse:.3}/255");
        if rmse > 0.5 {
            failures.push(format!("{name}: RMSE {rmse:.3}/255 at 16 samples"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
