//! Every scene's IR and generated WGSL, snapshotted. Snapshots only flag
//! change for review; correctness is tested elsewhere.

use std::path::Path;

fn compile(path: &Path) -> quadray::Compiled {
    let source = std::fs::read_to_string(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let options = quadray::CompileOptions { scene_name: name, ..Default::default() };
    // compile_source validates with naga before anything is snapshotted.
    quadray::compile_source(&source, &path.display().to_string(), &options).unwrap_or_else(|e| panic!("{}", e.report()))
}

#[test]
fn generated_wgsl() {
    insta::glob!("../scenes", "*.ron", |path| {
        let compiled = compile(path);
        insta::assert_snapshot!(compiled.shader.wgsl);
    });
}

#[test]
fn lowered_ir() {
    insta::glob!("../scenes", "*.ron", |path| {
        insta::assert_snapshot!(format!("{:#?}", compile(path).ir));
    });
}

/// The same scene gives byte-identical WGSL every time.
#[test]
fn output_is_deterministic() {
    insta::glob!("../scenes", "*.ron", |path| {
        assert_eq!(compile(path).shader.wgsl, compile(path).shader.wgsl);
    });
}
