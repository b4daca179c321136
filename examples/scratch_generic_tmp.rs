use quadray::CompileOptions;
fn main() {
    let gpu = quadray::gpu::Gpu::new(&Default::default()).unwrap();
    let source = std::fs::read_to_string("scenes/glass.ron").unwrap();
    for (bounces, spec) in [(6, true), (6, false), (16, true), (16, false), (20, true), (20, false), (32, true), (32, false)] {
        let passes = if spec { quadray::passes::PassOptions::default() } else { quadray::passes::PassOptions::none() };
        let options = CompileOptions { width: Some(64), height: Some(48), bounces: Some(bounces), passes, ..Default::default() };
        let compiled = quadray::compile_source(&source, "glass.ron", &options).unwrap();
        let ours = quadray::render(&gpu, &compiled, Default::default()).unwrap();
        let generic = quadray::generic::render_generic(&gpu, &compiled.ir, Default::default()).unwrap();
        let cpu = quadray::reference::render(&compiled.ir, &Default::default());
        let a = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &generic.to_srgb8()).unwrap();
        let b = quadray::metrics::compare_rgba8(&ours.to_srgb8(), &cpu.to_srgb8()).unwrap();
        let c = quadray::metrics::compare_rgba8(&generic.to_srgb8(), &cpu.to_srgb8()).unwrap();
        println!("bounces {bounces} spec {spec}: compiled-generic {:.3} compiled-cpu {:.3} generic-cpu {:.3}", a.rmse*255.0, b.rmse*255.0, c.rmse*255.0);
    }
}
