//! The stress suite (scenes/stress/*.ron) on the GPU against the f64
//! reference, with the robust numerics (the default) and the naive ones
//! (textbook roots, fixed 1e-3 offset, world frame). Prints the table of
//! docs/accuracy.md: `cargo test --test stress -- --nocapture`.

mod common;

use quadray::codegen::Numerics;
use quadray::{Aov, CompileOptions};

/// Largest share of pixels whose primary hit differs, robust numerics.
const MAX_ID_MISMATCH: f64 = 0.0001;

#[test]
fn robust_numerics_hold_far_from_the_origin() {
    let Some(gpu) = common::gpu() else { return };
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/stress");
    let mut scenes: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    scenes.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    scenes.sort();
    assert!(!scenes.is_empty());
    for path in scenes {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path).unwrap();
        let base = CompileOptions { width: Some(160), height: Some(120), ..Default::default() };
        let ids = |numerics: Numerics| -> Vec<f32> {
            let options = CompileOptions { aov: Some(Aov::Id), numerics, ..base.clone() };
            let compiled = quadray::compile_source(&source, &name, &options).unwrap();
            quadray::render(gpu, &compiled, Default::default()).unwrap().pixels.chunks(4).map(|p| p[0]).collect()
        };
        let color = quadray::compile_source(&source, &name, &base).unwrap();
        let truth = quadray::reference::render_aov(&color.ir, Aov::Id).data;
        let robust = quadray::metrics::id_mismatch(&ids(Numerics::default()), &truth);
        let naive = quadray::metrics::id_mismatch(&ids(Numerics::naive()), &truth);
        let image = quadray::render(gpu, &color, Default::default()).unwrap();
        eprintln!("{name:<16} id mismatch: robust {:.4}%, naive {:.4}%; non-finite {}", robust * 100.0, naive * 100.0, image.non_finite());
        assert_eq!(image.non_finite(), 0, "{name}");
        assert!(robust <= MAX_ID_MISMATCH, "{name}: robust numerics mismatch {:.4}%", robust * 100.0);
        assert!(naive >= robust, "{name}: the naive form did better");
    }
}
