use quadray::CompileOptions;
fn main() {
    let gpu = quadray::gpu::Gpu::new(&Default::default()).unwrap();
    let source = std::fs::read_to_string("scenes/showcase.ron").unwrap();
    let options = CompileOptions { width: Some(320), height: Some(240), ..Default::default() };
    let compiled = quadray::compile_source(&source, "s.ron", &options).unwrap();
    let packed = quadray::generic::pack(&compiled.ir);
    for k in 0..4 {
        let mut src = quadray::generic::GENERIC_WGSL.to_string();
        src = src.replace("var<uniform> header: Header;", "var<uniform> header: Header;\nvar<private> dbg: array<vec4f, 4>;\nvar<private> dbgi: u32;");
        src = src.replace("        let hit = intersect_scene(ray.o, ray.d);\n        var more = false;", "        let hit = intersect_scene(ray.o, ray.d);\n        var more = false;\n        if dbgi < 4u { dbg[dbgi] = vec4f(f32(hit.object), hit.t, f32(hit.quadric), ray.weight); dbgi++; }");
        src = src.replace("vec4f(sum * header.inv_samples, 1.0)", &format!("dbg[{k}]"));
        let v = quadray::validate::validate(&src, "x.wgsl").unwrap_or_else(|e| panic!("{}", e.rendered));
        let pipe = quadray::gpu::GenericPipeline::new(&gpu, &v.module).unwrap();
        let px = pipe.render(&gpu, &packed.scene(), Default::default()).unwrap();
        for (x, y) in [(54u32, 90u32), (60, 95), (67, 80)] {
            let i = ((y * 320 + x) * 4) as usize;
            println!("({x},{y}) ray {k}: object {} t {} quadric {} weight {}", px[i], px[i+1], px[i+2], px[i+3]);
        }
    }
}
