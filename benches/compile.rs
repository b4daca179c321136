//! CPU-side stages of the compiler, for the showcase and for generated
//! scenes of 10, 100 and 1000 quadrics:
//! `cargo bench --features criterion --bench compile`.
//! Measures only; asserts nothing.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use quadray::codegen::CodegenOptions;

/// `n` quadrics: ellipsoids cut by slabs, spheres and cones, in a grid.
fn generated(n: usize) -> String {
    let objects: Vec<String> = (0..n / 2)
        .map(|i| {
            let (x, z) = ((i % 20) as f64 - 10.0, -((i / 20) as f64));
            format!(
                "(name: \"o{i}\", material: \"m\", shape: [Ellipsoid(center: ({x:?}, 1.0, {z:?}), radii: (0.4, 0.8, 0.3)), \
                 Slab(normal: (0.0, 1.0, 0.2), min: 0.5, max: 1.5)])"
            )
        })
        .collect();
    format!(
        "Scene(camera: (eye: (0.0, 3.0, 8.0), look_at: (0.0, 1.0, -5.0)), lights: [Point(position: (3.0, 8.0, 4.0))], \
         materials: {{ \"m\": (specular: 0.3, mirror: 0.2) }}, objects: [{}])",
        objects.join(", ")
    )
}

fn stages(c: &mut Criterion) {
    let showcase = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/showcase.ron")).unwrap();
    let scenes: Vec<(String, String)> = std::iter::once(("showcase".to_string(), showcase))
        .chain([10, 100, 1000].map(|n| (format!("{n} quadrics"), generated(n))))
        .collect();
    let mut group = c.benchmark_group("compile");
    for (name, source) in &scenes {
        let scene = quadray::scene::parse(source, "bench.ron").unwrap();
        let ir = quadray::lower::lower(&scene).unwrap();
        let spec = quadray::passes::run(&ir, Default::default(), Default::default());
        let shader = quadray::codegen::generate(&ir, &spec, &CodegenOptions::default()).unwrap();
        group.bench_with_input(BenchmarkId::new("parse", name), source, |b, s| {
            b.iter(|| quadray::scene::parse(s, "bench.ron").unwrap())
        });
        group.bench_with_input(BenchmarkId::new("lower", name), &scene, |b, s| {
            b.iter(|| quadray::lower::lower(s).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("passes+codegen", name), &ir, |b, ir| {
            b.iter(|| {
                let spec = quadray::passes::run(ir, Default::default(), Default::default());
                quadray::codegen::generate(ir, &spec, &CodegenOptions::default()).unwrap()
            })
        });
        // What `compile` hands naga: the text without QR_TABLE's rows.
        let text = shader.without_table_rows().into_owned();
        group.bench_with_input(BenchmarkId::new("naga", name), &text, |b, wgsl| {
            b.iter(|| quadray::validate::validate(wgsl, "bench.wgsl").unwrap())
        });
        group.bench_with_input(BenchmarkId::new("scene to validated WGSL", name), source, |b, s| {
            b.iter(|| quadray::compile_source(s, "bench.ron", &Default::default()).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
