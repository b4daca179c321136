use quadray::CompileOptions;
fn main() {
    let gpu = quadray::gpu::Gpu::new(&Default::default()).unwrap();
    let source = std::fs::read_to_string("scenes/glass.ron").unwrap();
    for bounces in [6, 8, 10, 12, 16, 20, 24, 32] {
        let options = CompileOptions { width: Some(64), height: Some(48), bounces: Some(bounces), ..Default::default() };
        let compiled = quadray::compile_source(&source, "glass.ron", &options).unwrap();
        let ours = quadray::render(&gpu, &compiled, Default::default()).unwrap();
        let generic = quadray::generic::render_generic(&gpu, &compiled.ir, Default::default()).unwrap();
        let cpu = quadray::reference::render(&compiled.ir, &Default::default());
        let a = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &generic.to_srgb8()).unwrap();
        let b = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &cpu.to_srgb8()).unwrap();
        let c = quadray::metrics::compare_rgba8(&generic.to_srgb8(), &cpu.to_srgb8()).unwrap();
        println!("bounces {bounces}: compiled-generic {:.3} compiled-cpu {:.3} generic-cpu {:.3}", a.rmse*255.0, b.rmse*255.0, c.rmse*255.0);
    }
}
