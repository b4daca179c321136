//! Builds a scene in code, compiles it to WGSL and renders it:
//! `cargo run --release --example library -- out.png`.

use quadray::scene::{Camera, ImageSettings, Light, Material, NamedMap, Object, Scene, Shape};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "library.png".into());
    let mut materials = NamedMap::default();
    materials.insert("gold", Material { color: Some((1.0, 0.75, 0.3)), specular: 0.6, ..Material::default() });
    let ball = Shape::Sphere { center: (0.0, 1.0, 0.0), radius: 1.0, transform: Default::default() };
    let floor = Shape::Plane { normal: (0.0, 1.0, 0.0), offset: 0.0, transform: Default::default() };
    let scene = Scene {
        camera: Camera { eye: (0.0, 2.0, 5.0), look_at: (0.0, 0.8, 0.0), ..Camera::default() },
        image: ImageSettings { width: 320, height: 240, samples: Some(4), ..Default::default() },
        ambient: (0.1, 0.1, 0.1),
        lights: vec![Light::Point { position: (3.0, 5.0, 4.0), color: (1.0, 1.0, 1.0) }],
        materials,
        objects: vec![Object::new("ball", "gold", vec![ball]), Object::new("floor", "gold", vec![floor])],
        ..Scene::default()
    };

    let options = quadray::CompileOptions { bounces: Some(2), ..Default::default() };
    let compiled = quadray::compile(&scene, &options)?;
    println!("{} lines of WGSL, entry point {}", compiled.shader.wgsl.lines().count(), compiled.abi.entry_point);

    let gpu = quadray::gpu::Gpu::new(&Default::default())?;
    let image = quadray::render(&gpu, &compiled, Default::default())?;
    quadray::image_io::write_png(out.as_ref(), &image, &compiled.ir.image.display)?;
    println!("wrote {out} on {}", gpu.describe());
    Ok(())
}
