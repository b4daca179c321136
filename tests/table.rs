//! The table (`--table`): objects of one shape share a routine, their
//! constants in a storage buffer, found through a bounding hierarchy. The
//! walk must find exactly what the flat search finds: on random scenes of
//! every tabulated kind, the id image through the hierarchy matches the
//! literal routines' and the f64 reference's, colour matches both, a
//! thousand objects render specialised, and a walk past its budget is
//! reported instead of drawn.

mod common;

use quadray::passes::{PassOptions, TableChoice};
use quadray::{Aov, CompileOptions, Compiled};

/// Colour RMSE between tabulated and literal routines, in [0, 1] units of
/// 8-bit sRGB: the same arithmetic, but a slab's constants are divided by
/// its half width, which moves its roots by an ulp.
const MAX_TABLE_RMSE: f64 = 0.1 / 255.0;

fn compile(source: &str, options: &CompileOptions) -> Compiled {
    quadray::compile_source(source, "random.ron", options).unwrap_or_else(|e| panic!("{}\n{source}", e.report()))
}

fn options(table: TableChoice, aov: Option<Aov>) -> CompileOptions {
    CompileOptions {
        width: Some(96),
        height: Some(72),
        aov,
        passes: PassOptions { table, ..Default::default() },
        ..Default::default()
    }
}

/// A small deterministic generator (64-bit LCG, Knuth's constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `n` bounded objects of every kind the table holds (sphere, sphere cut by
/// a slab or a plane, axis-aligned ellipsoid, capped cylinder, capped
/// cone), scattered and overlapping over a floor, some mirrors, some not
/// casting shadows.
fn random_scene(seed: u64, n: usize) -> String {
    let mut r = Lcg(seed);
    let mut objects =
        String::from(r#"(name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),"#);
    for i in 0..n {
        let (x, y, z) = (r.range(-3.0, 3.0), r.range(0.2, 1.6), r.range(-5.0, 0.5));
        let s = r.range(0.15, 0.6);
        let shape = match i % 6 {
            0 => format!("Sphere(center: ({x:.3}, {y:.3}, {z:.3}), radius: {s:.3})"),
            1 => format!(
                "Sphere(center: ({x:.3}, {y:.3}, {z:.3}), radius: {s:.3}), Slab(normal: (0.0, 1.0, 0.0), min: {:.3}, max: {:.3})",
                y - s,
                y + 0.4 * s
            ),
            2 => format!(
                "Ellipsoid(center: ({x:.3}, {y:.3}, {z:.3}), radii: ({s:.3}, {:.3}, {:.3}))",
                s * r.range(0.4, 1.5),
                s * r.range(0.4, 1.5)
            ),
            3 => format!(
                "Cylinder(axis: Y, center: ({x:.3}, 0.0, {z:.3}), radius: {s:.3}), Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: {:.3})",
                y + s
            ),
            4 => format!(
                "Cone(axis: Y, apex: ({x:.3}, {:.3}, {z:.3}), half_angle: {:.1}), Slab(normal: (0.0, 1.0, 0.0), min: 0.0, max: {:.3})",
                y + s,
                r.range(15.0, 40.0),
                y + s - 0.01
            ),
            _ => {
                // A plane through the centre, tilted: half a ball.
                let (a, b) = (r.range(-1.0, 1.0), r.range(-1.0, 1.0));
                let len = (a * a + 1.0 + b * b).sqrt();
                let (nx, ny, nz) = (a / len, 1.0 / len, b / len);
                format!(
                    "Sphere(center: ({x:.3}, {y:.3}, {z:.3}), radius: {s:.3}), Plane(normal: ({nx:.6}, {ny:.6}, {nz:.6}), offset: {:.6})",
                    nx * (x * 1e3).round() / 1e3 + ny * (y * 1e3).round() / 1e3 + nz * (z * 1e3).round() / 1e3
                )
            }
        };
        let material = ["red", "chrome", "blue"][i % 3];
        let shadows = if i % 7 == 3 { ", shadows: false" } else { "" };
        objects += &format!(r#"(name: "o{i}", material: "{material}", shape: [{shape}]{shadows}),"#);
    }
    format!(
        r#"Scene(
            camera: (eye: (0.3, 3.0, 4.5), look_at: (0.0, 0.5, -2.0), fov_y: 55.0),
            max_bounces: 2,
            {}
            objects: [{objects}],
        )"#,
        common::LIGHTS_AND_MATERIALS,
    )
}

fn ids(gpu: &quadray::gpu::Gpu, compiled: &Compiled) -> Vec<f32> {
    quadray::render(gpu, compiled, Default::default()).unwrap().pixels.chunks(4).map(|p| p[0]).collect()
}

/// The id image through the hierarchy against the literal routines' and
/// the f64 reference's, each within the id tolerance; returns the walked ids.
fn walk_matches_flat(gpu: &quadray::gpu::Gpu, seed: u64, walked: &Compiled, flat: &Compiled) -> Vec<f32> {
    let (a, b) = (ids(gpu, walked), ids(gpu, flat));
    let reference = quadray::reference::render_aov(&walked.ir, Aov::Id).data;
    let between = quadray::metrics::id_mismatch(&a, &b);
    let against = quadray::metrics::id_mismatch(&a, &reference);
    eprintln!(
        "seed {seed}: id mismatch {:.4}% against literal, {:.4}% against the reference",
        between * 100.0,
        against * 100.0
    );
    assert!(between <= common::ID_MISMATCH, "seed {seed}: walked against flat {:.4}%", between * 100.0);
    assert!(against <= common::ID_MISMATCH, "seed {seed}: walked against the reference {:.4}%", against * 100.0);
    a
}

#[test]
fn the_hierarchy_finds_what_the_flat_search_finds_on_random_scenes() {
    let Some(gpu) = common::gpu() else { return };
    for seed in 1..=4 {
        let source = random_scene(seed, 48);
        let walked = compile(&source, &options(TableChoice::Always, Some(Aov::Id)));
        let flat = compile(&source, &options(TableChoice::Never, Some(Aov::Id)));
        let table = walked.spec.table.as_ref().expect("every object but the floor is tabulated");
        assert_eq!(table.groups.iter().map(|g| g.members.len()).sum::<usize>(), 48, "seed {seed}");
        // Sphere, sphere ∩ slab, sphere ∩ plane, ellipsoid, and one group of
        // centred quadric ∩ slab for the capped cylinders and cones alike.
        assert_eq!(table.groups.len(), 5, "seed {seed}: one group per routine");
        assert!(flat.spec.table.is_none());
        let a = walk_matches_flat(gpu, seed, &walked, &flat);
        // Some pixels of every object are seen, so the ids are a real test.
        assert!(a.iter().any(|&id| id > 40.0));
    }
}

#[test]
fn tabulated_and_literal_groups_give_the_same_picture() {
    let Some(gpu) = common::gpu() else { return };
    for seed in [7, 8] {
        let source = random_scene(seed, 36);
        let walked = compile(&source, &options(TableChoice::Always, None));
        let flat = compile(&source, &options(TableChoice::Never, None));
        let a = quadray::render(gpu, &walked, Default::default()).unwrap().to_srgb8();
        let b = quadray::render(gpu, &flat, Default::default()).unwrap().to_srgb8();
        let reference = quadray::reference::render(&walked.ir, &Default::default()).to_srgb8();
        let between = quadray::metrics::compare_rgba8(&a, &b).unwrap().rmse;
        let against = quadray::metrics::compare_rgba8(&a, &reference).unwrap().rmse;
        eprintln!(
            "seed {seed}: RMSE {:.3}/255 against literal, {:.3}/255 against the reference",
            between * 255.0,
            against * 255.0
        );
        assert!(between <= MAX_TABLE_RMSE, "seed {seed}: {:.3}/255", between * 255.0);
        assert!(against <= 1.0 / 255.0, "seed {seed}: {:.3}/255", against * 255.0);
    }
}

/// Scenes of distinct objects (`quadray::bench::mixed_scene`: every shape
/// kind, each object with its own rotation and non-uniform scale, cut by
/// slabs and spheres): every object but the floor is tabulated, into one
/// group per routine, and the walk finds what the literal routines find,
/// pixel by pixel, in id and in colour.
#[test]
fn distinct_transformed_objects_are_tabulated_by_routine() {
    let Some(gpu) = common::gpu() else { return };
    for seed in [1, 2] {
        let source = quadray::bench::mixed_scene(24, seed);
        let walked = compile(&source, &options(TableChoice::Auto, Some(Aov::Id)));
        let flat = compile(&source, &options(TableChoice::Never, Some(Aov::Id)));
        let table = walked.spec.table.as_ref().expect("tabulated");
        assert_eq!(table.groups.iter().map(|g| g.members.len()).sum::<usize>(), 24, "seed {seed}");
        // Ellipsoid (centred), sphere ∩ slab, centred ∩ slab (cylinder,
        // cone, hyperboloid and paraboloid alike), sphere ∩ sphere, sphere.
        let mut shapes: Vec<Vec<&str>> =
            table.groups.iter().map(|g| g.kinds.iter().map(|k| k.name()).collect()).collect();
        shapes.sort();
        assert_eq!(
            shapes,
            [
                vec!["centred"],
                vec!["centred", "slab"],
                vec!["sphere"],
                vec!["sphere", "slab"],
                vec!["sphere", "sphere"],
            ],
            "seed {seed}"
        );
        let a = walk_matches_flat(gpu, seed, &walked, &flat);
        assert!(a.iter().filter(|&&id| id > 1.0).count() > a.len() / 20, "the objects are in view");
        let colour = |table| {
            let c = compile(&source, &options(table, None));
            quadray::render(gpu, &c, Default::default()).unwrap().to_srgb8()
        };
        let rmse =
            quadray::metrics::compare_rgba8(&colour(TableChoice::Auto), &colour(TableChoice::Never)).unwrap().rmse;
        eprintln!("seed {seed}: colour RMSE {:.3}/255 against literal", rmse * 255.0);
        assert!(rmse <= MAX_TABLE_RMSE, "seed {seed}: {:.3}/255", rmse * 255.0);
    }
}

/// The same distinct objects ten million units from the origin: the table's
/// constants are formed in f64 in the eye's frame, as the literals are, so
/// the walk still finds what the f64 reference finds.
#[test]
fn tabulated_objects_far_from_the_origin_agree_with_the_reference() {
    let Some(gpu) = common::gpu() else { return };
    let source = quadray::bench::mixed_scene_at(24, 4, [1.0e7, -3.0e6, -2.0e7]);
    let walked = compile(&source, &options(TableChoice::Auto, Some(Aov::Id)));
    assert_eq!(
        walked.spec.table.as_ref().expect("tabulated").groups.iter().map(|g| g.members.len()).sum::<usize>(),
        24
    );
    let reference = quadray::reference::render_aov(&walked.ir, Aov::Id).data;
    let mismatch = quadray::metrics::id_mismatch(&ids(gpu, &walked), &reference);
    assert!(mismatch <= common::ID_MISMATCH, "{:.4}%", mismatch * 100.0);
}

/// With naive roots (no principal frame) the quadrics keep all ten
/// coefficients, and still share one routine through the table.
#[test]
fn quadrics_without_a_principal_frame_are_tabulated_too() {
    let Some(gpu) = common::gpu() else { return };
    let source = quadray::bench::mixed_scene(16, 3);
    let naive = |table| CompileOptions {
        numerics: quadray::codegen::Numerics { roots: quadray::codegen::Roots::Naive, ..Default::default() },
        ..options(table, Some(Aov::Id))
    };
    let walked = compile(&source, &naive(TableChoice::Always));
    let table = walked.spec.table.as_ref().expect("tabulated");
    assert!(table.groups.iter().any(|g| g.kinds.contains(&quadray::passes::TableKind::General)));
    assert_eq!(table.groups.iter().map(|g| g.members.len()).sum::<usize>(), 16);
    let flat = compile(&source, &naive(TableChoice::Never));
    let between = quadray::metrics::id_mismatch(&ids(gpu, &walked), &ids(gpu, &flat));
    assert!(between <= common::ID_MISMATCH, "walked against flat {:.4}%", between * 100.0);
}

/// A thousand objects of every tabulated kind: one specialised shader, no
/// fallback, in agreement with the reference.
#[test]
fn a_thousand_objects_render_specialised() {
    let Some(gpu) = common::gpu() else { return };
    let source = random_scene(11, 1000);
    let options = |aov| CompileOptions { width: Some(64), height: Some(48), aov, ..Default::default() };
    let color = compile(&source, &options(None));
    let table = color.spec.table.as_ref().expect("tabulated");
    assert_eq!(table.groups.iter().map(|g| g.members.len()).sum::<usize>(), 1000);
    // Every object in exactly one leaf; leaves hold up to LEAF_MAX, so
    // fewer nodes than the 1999 of one object per leaf.
    let mut leaves: Vec<usize> = table.nodes.iter().flat_map(|n| n.items.iter().copied()).collect();
    leaves.sort();
    assert_eq!(leaves, (1..=1000).collect::<Vec<_>>());
    assert!(table.nodes.iter().all(|n| n.items.len() <= quadray::passes::bvh::LEAF_MAX));
    assert!(table.nodes.len() < 1999, "{} nodes", table.nodes.len());
    // More rows than a uniform buffer holds: the table is read from a texture.
    assert!(color.shader.table.len() > 4096, "{} rows", color.shader.table.len());
    assert_eq!(table.memory(), quadray::abi::TableMemory::Texture);
    assert!(color.shader.wgsl.contains("@group(0) @binding(2) var qr_table: texture_2d<f32>;"));
    assert!(color.ir.objects.len() == 1001);
    // The shader does not grow with the objects: one routine per shape.
    assert!(
        color.shader.wgsl.lines().count() < 1000 + color.shader.table.len(),
        "{} lines",
        color.shader.wgsl.lines().count()
    );
    let image = quadray::render(gpu, &color, Default::default()).unwrap();
    let reference = quadray::reference::render(&color.ir, &Default::default());
    let rmse = quadray::metrics::compare_rgba8(&image.to_srgb8(), &reference.to_srgb8()).unwrap().rmse;
    assert!(rmse <= 1.0 / 255.0, "{:.3}/255", rmse * 255.0);
    let id = compile(&source, &options(Some(Aov::Id)));
    let mismatch = quadray::metrics::id_mismatch(&ids(gpu, &id), &quadray::reference::render_aov(&id.ir, Aov::Id).data);
    assert!(mismatch <= common::ID_MISMATCH, "{:.4}%", mismatch * 100.0);
}

/// The written shader carries its table: the text's QR_TABLE reads back as
/// the rows the compiler uploads, and the file renders the same picture.
#[test]
fn the_shader_file_carries_its_table() {
    let source = random_scene(3, 20);
    let compiled = compile(&source, &options(TableChoice::Always, None));
    assert!(compiled.spec.table.is_some());
    let (validated, abi) = quadray::load_shader(&compiled.shader.wgsl, "random.wgsl").unwrap();
    let rows: Vec<u32> = compiled.shader.table.iter().flatten().map(|x| x.to_bits()).collect();
    // The pass's count, which compile checks against the f32-exact limit.
    assert_eq!(compiled.spec.table.as_ref().unwrap().rows(), compiled.shader.table.len());
    assert_eq!(abi.table.as_ref(), Some(&rows));
    assert_eq!(compiled.abi.table.as_ref(), Some(&rows));
    // A table of this size is read from a uniform buffer of exactly its rows.
    let rows_n = compiled.shader.table.len();
    assert!(rows_n <= 4096, "{rows_n} rows");
    assert_eq!(compiled.spec.table.as_ref().unwrap().memory(), quadray::abi::TableMemory::Uniform);
    let declared = format!("@group(0) @binding(2) var<uniform> qr_table: array<vec4f, {rows_n}>;");
    assert!(compiled.shader.wgsl.contains(&declared));
    // Without the binding, with another length, or in a storage buffer (an
    // older quadray's), the file is refused.
    for wrong in [
        format!("var<private> qr_table: array<vec4f, {rows_n}>;"),
        format!("@group(0) @binding(2) var<uniform> qr_table: array<vec4f, {}>;", rows_n + 1),
        "@group(0) @binding(2) var<storage, read> qr_table: array<vec4f>;".to_string(),
    ] {
        let error = quadray::load_shader(&compiled.shader.wgsl.replace(&declared, &wrong), "wrong.wgsl").unwrap_err();
        assert!(error.report().contains("QR_TABLE"), "{wrong}: {}", error.report());
    }
    let Some(gpu) = common::gpu() else { return };
    let from_file = quadray::render_module(gpu, &validated.module, &abi, Default::default()).unwrap().to_srgb8();
    let in_process = quadray::render(gpu, &compiled, Default::default()).unwrap().to_srgb8();
    assert_eq!(from_file.as_raw(), in_process.as_raw());
}

/// Every walk starts inside 300 nested spheres and so visits every node:
/// at one sample a pixel stays within the walks' budget and renders right;
/// at 16 samples it passes it, and the render is refused, not drawn.
#[test]
fn walks_past_their_budget_are_reported_not_rendered() {
    let Some(gpu) = common::gpu() else { return };
    let mut objects = String::new();
    for i in 0..300 {
        let r = 2.0 + f64::from(i) * 0.01;
        objects += &format!(
            r#"(name: "shell{i}", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: {r:.2})]),"#
        );
    }
    let source = format!(
        r#"Scene(camera: (eye: (0.0, 0.0, 0.0), look_at: (0.0, 0.0, -1.0)),
            lights: [Point(position: (0.5, 0.5, 0.5), color: (1.0, 1.0, 1.0))],
            materials: {{ "white": () }}, objects: [{objects}])"#
    );
    let at =
        |samples| CompileOptions { width: Some(16), height: Some(12), samples: Some(samples), ..Default::default() };
    let one = compile(&source, &at(1));
    let steps = one.spec.kernel.table_steps;
    assert!(steps > 0 && 2 * 599 < steps && 16 * 599 > steps, "budget {steps}");
    let image = quadray::render(gpu, &one, Default::default()).unwrap();
    let reference = quadray::reference::render(&one.ir, &Default::default());
    let rmse = quadray::metrics::compare_rgba8(&image.to_srgb8(), &reference.to_srgb8()).unwrap().rmse;
    assert!(rmse <= 1.0 / 255.0, "{:.3}/255", rmse * 255.0);
    let sixteen = compile(&source, &at(16));
    match quadray::render(gpu, &sixteen, Default::default()) {
        Err(quadray::Error::RaysCut { pixels }) => assert_eq!(pixels, 16 * 12),
        other => panic!("expected the cut to be reported, got {:?}", other.map(|_| ())),
    }
}
