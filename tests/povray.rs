//! POV-Ray 3.7 as an anchor: the scenes of tests/povray/ (every shape kind,
//! cylinders and cones on each axis, shape and object transforms, objects
//! far from the origin) rendered flat by POV-Ray, which intersects
//! quadrics, planes and their intersections in double precision with its
//! own code, against quadray's id AOV on the GPU. The conversion to
//! POV-Ray's language (tests/common/povray.rs) writes each shape's
//! polynomial again from docs/semantics.md and leaves the transforms to
//! POV-Ray; it calls nothing of quadray's lowering.
//!
//! An area light's penumbra is compared as the share of the light each floor
//! pixel sees.
//!
//! `cargo test --test povray -- --nocapture` prints the agreement per
//! scene as the table of docs/accuracy.md. A failing scene leaves POV-Ray's
//! source and both id pictures in the temporary folder (it says where);
//! `QUADRAY_POVRAY_KEEP=1` keeps them for every scene.

mod common;

use common::povray;
use quadray::{Aov, CompileOptions};
use std::path::{Path, PathBuf};

/// Smallest share of pixels whose object (or background) must agree.
const MIN_AGREEMENT: f64 = 0.9999;

/// Fewest pixels each object must cover in POV-Ray's picture, so that no
/// object passes by being out of sight in both.
const MIN_OBJECT_PIXELS: usize = 500;

fn scenes() -> Vec<PathBuf> {
    quadray::scene::files(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/povray").as_ref()).unwrap()
}

/// This run's folder in the temporary folder.
fn work_root() -> PathBuf {
    std::env::temp_dir().join(format!("quadray-povray-{}", std::process::id()))
}

fn work_dir(name: &str) -> PathBuf {
    let dir = work_root().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Removes this run's folder when nothing was kept in it.
fn tidy() {
    let _ = std::fs::remove_dir(work_root());
}

/// Object ids as a picture, in POV-Ray's palette, for looking at a failure;
/// pixels where `highlight` differs are magenta.
fn write_ids(path: &Path, ids: &[u32], width: u32, height: u32, highlight: Option<&[u32]>) {
    let image = image::RgbImage::from_fn(width, height, |x, y| {
        let i = (y * width + x) as usize;
        if highlight.is_some_and(|other| other[i] != ids[i]) {
            return image::Rgb([255, 0, 255]);
        }
        image::Rgb(povray::rgb8(ids[i]))
    });
    image.save(path).unwrap();
}

#[test]
fn quadray_agrees_with_povray_on_every_scene() {
    let Some(gpu) = common::gpu() else { return };
    if !povray::available() {
        return;
    }
    // QUADRAY_POVRAY_KEEP keeps the pictures of every scene, to look at.
    let keep = std::env::var_os("QUADRAY_POVRAY_KEEP").is_some();
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for path in scenes() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let source = std::fs::read_to_string(&path).unwrap();
        let scene = quadray::scene::parse(&source, &name).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        let (width, height) = (scene.image.width, scene.image.height);
        let dir = work_dir(&name);
        let theirs = povray::render_ids(&dir, &name, &scene);

        let options = CompileOptions { aov: Some(Aov::Id), ..Default::default() };
        let compiled = quadray::compile_source(&source, &name, &options).unwrap_or_else(|e| panic!("{}", e.report()));
        let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
        let ours: Vec<u32> = image.pixels.chunks(4).map(|p| p[0] as u32).collect();

        let differing = ours.iter().zip(&theirs).filter(|(a, b)| a != b).count();
        let agreement = 1.0 - differing as f64 / ours.len() as f64;
        rows.push(format!(
            "| {name}.ron | {} | {width}×{height} | {differing} | {:.4} % |",
            scene.objects.len(),
            agreement * 100.0
        ));
        let hidden: Vec<_> = (0..scene.objects.len())
            .filter(|k| theirs.iter().filter(|&&id| id == *k as u32 + 1).count() < MIN_OBJECT_PIXELS)
            .map(|k| scene.objects[k].name.as_str())
            .collect();
        let failed = agreement < MIN_AGREEMENT || !hidden.is_empty();
        if failed || keep {
            write_ids(&dir.join("povray_ids.png"), &theirs, width, height, None);
            write_ids(&dir.join("quadray_ids.png"), &ours, width, height, Some(&theirs));
        }
        if failed {
            failures.push(format!(
                "{name}: {differing} pixels differ ({:.4} % agree), objects under {MIN_OBJECT_PIXELS} pixels: {hidden:?}; \
                 pictures in {}",
                agreement * 100.0,
                dir.display()
            ));
        } else if !keep {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    tidy();
    eprintln!("\n| scene | objects | size | pixels differing | agreement |\n|---|---|---|---|---|");
    for row in &rows {
        eprintln!("{row}");
    }
    assert!(failures.is_empty(), "quadray and POV-Ray disagree:\n{}", failures.join("\n"));
}

/// An orthographic camera (docs/semantics.md §3.2) against POV-Ray's
/// `orthographic`: the showcase and the transformed shapes seen with
/// parallel rays, from the front and from above at a slant.
#[test]
fn an_orthographic_view_agrees_with_povray() {
    let Some(gpu) = common::gpu() else { return };
    if !povray::available() {
        return;
    }
    let mut failures = Vec::new();
    for (file, camera) in [
        ("showcase", "eye: (0.0, 1.5, 6.0), look_at: (0.0, 0.8, 0.0), projection: Orthographic(height: 4.0)"),
        ("transformed", "eye: (3.0, 7.0, 5.0), look_at: (0.0, 0.0, 0.0), projection: Orthographic(height: 7.5)"),
    ] {
        let path = common::root().join(format!("scenes/{file}.ron"));
        let mut scene = quadray::scene::parse(&std::fs::read_to_string(&path).unwrap(), file).unwrap();
        scene.camera = quadray::scene::from_str(&format!("({camera})")).unwrap();
        scene.image.width = 320;
        scene.image.height = 240;
        let name = format!("{file}_orthographic");
        let dir = work_dir(&name);
        let theirs = povray::render_ids(&dir, &name, &scene);
        let options = CompileOptions { aov: Some(Aov::Id), ..Default::default() };
        let compiled = quadray::compile(&scene, &options).unwrap_or_else(|e| panic!("{}", e.report()));
        let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
        let ours: Vec<u32> = image.pixels.chunks(4).map(|p| p[0] as u32).collect();
        let differing = ours.iter().zip(&theirs).filter(|(a, b)| a != b).count();
        let agreement = 1.0 - differing as f64 / ours.len() as f64;
        let seen = (1..=scene.objects.len() as u32).filter(|id| theirs.contains(id)).count();
        eprintln!("{name}: {differing} pixels differ ({:.4} % agree), {seen} objects seen", agreement * 100.0);
        if agreement < MIN_AGREEMENT || seen < 2 {
            write_ids(&dir.join("povray_ids.png"), &theirs, 320, 240, None);
            write_ids(&dir.join("quadray_ids.png"), &ours, 320, 240, Some(&theirs));
            failures.push(format!("{name}: {differing} pixels differ; pictures in {}", dir.display()));
        } else {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    tidy();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The pixel-sampling assumption of tests/common/povray.rs, kept true: a
/// box's right and top edges put where a sample at the pixel centre, and
/// only there, gives a known count of covered columns and rows. With
/// `right` 4 wide over 20 columns and `up` 2 high over 10 rows, screen
/// position u = 0.2·(x + s) − 2 and v = 1 − 0.2·(y + s) for a sample at
/// offset s in the pixel, on the plane z = −1 the box's face lies on.
#[test]
fn povray_samples_pixel_centres() {
    if !povray::available() {
        return;
    }
    let dir = work_dir("centres");
    // Column x is covered when x + s <= edge, row y when y + s >= edge − 6.
    // Sampled at s = 0.5, edge 10.45 covers columns 0..=9 and rows 4..=9,
    // edge 10.55 columns 0..=10 and rows 5..=9; together they hold only for
    // 0.45 < s <= 0.55 in x and 0.45 <= s < 0.55 in y (a corner sample,
    // s = 0 or 1, fails one of them).
    for (edge, columns, rows) in [(10.45, 10, 6), (10.55, 11, 5)] {
        let (x, y) = (0.2 * edge - 2.0, 1.0 - 0.2 * (edge - 6.0));
        let source = format!(
            "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\nbackground {{ rgb 0 }}\n\
             camera {{ perspective location <0, 0, 0> direction <0, 0, -1> right <4, 0, 0> up <0, 2, 0> }}\n\
             box {{ <-10, -10, -2>, <{x}, {y}, -1> pigment {{ rgb 1 }} finish {{ ambient 1 diffuse 0 }} }}\n"
        );
        let picture = povray::render_source(&dir, "edge", &source, 20, 10);
        let lit = |x: u32, y: u32| picture.get_pixel(x, y).0[0] > 128;
        let covered_columns = (0..20).filter(|&x| lit(x, 9)).count();
        let covered_rows = (0..10).filter(|&y| lit(0, y)).count();
        assert_eq!(
            (covered_columns, covered_rows),
            (columns, rows),
            "edge at {edge}: POV-Ray no longer samples the pixel centres"
        );
        // Row 0 is the top of the picture (+up), column 0 its left (−right).
        assert!(lit(0, 9) && !lit(19, 0));
    }
    let _ = std::fs::remove_dir_all(&dir);
    tidy();
}

/// An area light's penumbra: a floating box over a white floor, lit from
/// above by a 2 × 1 rectangle, seen from straight above. POV-Ray's
/// `area_light` of 33 × 33 points (its diffuse term taken from the light's
/// centre, `area_illumination` off) gives each floor pixel's share of the
/// light the box leaves visible: its picture over the same picture without
/// the box. quadray's shadow AOV gives the share of its 16 × 16 cells whose
/// centres the point sees (§4.5). Both converge to the share of the
/// rectangle visible as their grids refine, and agree within their grids'
/// resolution.
#[test]
fn an_area_lights_penumbra_agrees_with_povray() {
    if !povray::available() {
        return;
    }
    let (w, h) = (160u32, 120u32);
    let tan = 20f64.to_radians().tan();
    let (right, up) = (2.0 * tan * f64::from(w) / f64::from(h), 2.0 * tan);
    let pov = |with_box: bool| {
        format!(
            "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\nbackground {{ rgb 0 }}\n\
             camera {{ perspective location <0, 10, 0> direction <0, -1, 0> right <{right}, 0, 0> up <0, 0, {}> }}\n\
             light_source {{ <0, 4, 0> color rgb 1 area_light <2, 0, 0>, <0, 0, 1>, 33, 33 }}\n\
             plane {{ y, 0 pigment {{ rgb 0.9 }} finish {{ ambient 0 diffuse 1 }} }}\n{}",
            -up,
            if with_box {
                "box { <-0.5, 1, -0.3>, <0.5, 2, 0.7> pigment { rgb 1 } finish { ambient 0 diffuse 0 } }\n"
            } else {
                ""
            }
        )
    };
    let dir = work_dir("area_light");
    let lit = povray::render_source(&dir, "with_box", &pov(true), w, h);
    let bare = povray::render_source(&dir, "bare", &pov(false), w, h);
    let source = format!(
        r#"Scene(
            camera: (eye: (0.0, 10.0, 0.0), look_at: (0.0, 0.0, 0.0), up: (0.0, 0.0, -1.0), fov_y: 40.0),
            image: (samples: 1, width: {w}, height: {h}),
            lights: [Area(corner: (-1.0, 4.0, -0.5), edges: ((2.0, 0.0, 0.0), (0.0, 0.0, 1.0)), grid: (16, 16))],
            materials: {{ "white": (color: (0.9, 0.9, 0.9)), "box": () }},
            objects: [
                (name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
                (name: "box", material: "box", shape: [
                    Slab(normal: (1.0, 0.0, 0.0), min: -0.5, max: 0.5),
                    Slab(normal: (0.0, 1.0, 0.0), min: 1.0, max: 2.0),
                    Slab(normal: (0.0, 0.0, 1.0), min: -0.3, max: 0.7),
                ]),
            ],
        )"#
    );
    let module = quadray::compile_source(&source, "area.ron", &Default::default()).unwrap().ir;
    let shares = quadray::reference::render_aov(&module, quadray::reference::Aov::Shadow);
    let ids = quadray::reference::render_aov(&module, quadray::reference::Aov::Id);
    let (mut sum, mut worst, mut floor, mut penumbra) = (0.0, 0.0f64, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let base = f64::from(bare.get_pixel(x, y).0[0]);
            if ids.data[i] != 1.0 || base < 100.0 {
                continue; // the box, or a floor pixel too dark to divide by
            }
            let theirs = (f64::from(lit.get_pixel(x, y).0[0]) / base).min(1.0);
            let ours = f64::from(shares.data[i]);
            floor += 1;
            penumbra += usize::from(ours > 0.02 && ours < 0.98);
            sum += (ours - theirs).abs();
            worst = worst.max((ours - theirs).abs());
        }
    }
    let mean = sum / f64::from(floor);
    eprintln!(
        "area light: {floor} floor pixels, {penumbra} in the penumbra; share differs by {mean:.4} on average, {worst:.4} at most"
    );
    assert!(penumbra > 1000, "the penumbra covers {penumbra} pixels");
    // Measured: 0.0017 on average, 0.026 at most.
    assert!(mean < 0.005 && worst < 0.05, "mean {mean:.4}, worst {worst:.4}: pictures in {}", dir.display());
    if let Some(gpu) = common::gpu() {
        let options = CompileOptions { aov: Some(Aov::Shadow), ..Default::default() };
        let compiled = quadray::compile_source(&source, "area.ron", &options).unwrap();
        let image = quadray::render(gpu, &compiled, Default::default()).unwrap();
        let differing = (image.pixels.chunks(4).zip(&shares.data)).filter(|(p, s)| (p[0] - **s).abs() > 1e-4).count();
        // A cell's centre seen past an edge of the box may flip in f32.
        assert!(differing * 1000 < (w * h) as usize, "{differing} pixels of the GPU's shadow AOV differ");
    }
    let _ = std::fs::remove_dir_all(&dir);
    tidy();
}

/// Textures in object space (§5): checkers on a box and a ball, each turned,
/// scaled unevenly and moved by its object's transform, and a world-space
/// checker on a floor moved under it, flat (ambient only), against POV-Ray's
/// `checker` declared inside each object before its transform (so that it
/// moves with the object) or after it (world space). The cells are sized
/// so that no face lies on a cell boundary. Every pixel's colour must be
/// POV-Ray's within a level, but for pixels straddling a cell edge (at
/// most 0.5 %).
#[test]
fn a_texture_moves_with_its_object_as_povrays_does() {
    if !povray::available() {
        return;
    }
    let (w, h) = (320u32, 240u32);
    let scene = format!(
        r#"Scene(
            camera: (eye: (0.0, 3.0, 6.0), look_at: (0.0, 0.6, 0.0), fov_y: 40.0),
            image: (samples: 1, width: {w}, height: {h}, texture_filter: Point),
            ambient: (1.0, 1.0, 1.0),
            materials: {{
                "block": (texture: Checker(a: (1.0, 0.0, 0.0), b: (0.0, 0.0, 1.0), size: 0.3), diffuse: 0.0),
                "ball": (texture: Checker(a: (0.0, 1.0, 0.0), b: (1.0, 1.0, 0.0), size: 0.35), diffuse: 0.0),
                "floor": (texture: Checker(a: (1.0, 1.0, 1.0), b: (0.0, 1.0, 1.0), size: 0.7, space: World), diffuse: 0.0),
            }},
            objects: [
                (name: "floor", material: "floor", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: -0.05)],
                 transform: (translate: (0.37, 0.0, 0.21))),
                (name: "block", material: "block", shape: [
                    Slab(normal: (1.0, 0.0, 0.0), min: -1.0, max: 1.0),
                    Slab(normal: (0.0, 1.0, 0.0), min: -1.0, max: 1.0),
                    Slab(normal: (0.0, 0.0, 1.0), min: -1.0, max: 1.0),
                ], transform: (translate: (-1.3, 0.9, 0.0), rotate: (25.0, 40.0, 10.0), scale: (0.9, 0.6, 0.7))),
                (name: "ball", material: "ball", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)],
                 transform: (translate: (1.4, 1.0, -0.4), rotate: (0.0, 20.0, 35.0), scale: (0.8, 1.1, 0.8))),
            ],
        )"#
    );
    let tan = 20f64.to_radians().tan();
    let camera = common::Camera::new([0.0, 3.0, 6.0], [0.0, 0.6, 0.0], [0.0, 1.0, 0.0], 40.0, w, h);
    let v = |a: [f64; 3], k: f64| format!("<{}, {}, {}>", a[0] * k, a[1] * k, a[2] * k);
    let checker = |a: &str, b: &str, size: f64| format!("pigment {{ checker rgb {a}, rgb {b} scale {size} }}");
    let flat = "finish { ambient 1 diffuse 0 }";
    let source = format!(
        "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\nbackground {{ rgb 0 }}\n\
         camera {{ perspective location <0, 3, 6> direction {} right {} up {} }}\n\
         plane {{ y, -0.05 translate <0.37, 0, 0.21> {} {flat} }}\n\
         box {{ <-1, -1, -1>, <1, 1, 1> {} {flat} scale <0.9, 0.6, 0.7> rotate <25, 40, 10> translate <-1.3, 0.9, 0> }}\n\
         sphere {{ <0, 0, 0>, 1 {} {flat} scale <0.8, 1.1, 0.8> rotate <0, 20, 35> translate <1.4, 1, -0.4> }}\n",
        v(camera.forward, 1.0),
        v(camera.right, 2.0 * tan * f64::from(w) / f64::from(h)),
        v(camera.up, 2.0 * tan),
        checker("<1, 1, 1>", "<0, 1, 1>", 0.7),
        checker("<1, 0, 0>", "<0, 0, 1>", 0.3),
        checker("<0, 1, 0>", "<1, 1, 0>", 0.35),
    );
    let dir = work_dir("object_space");
    let theirs = povray::render_source(&dir, "textured", &source, w, h);
    let module = quadray::compile_source(&scene, "textured.ron", &Default::default()).unwrap().ir;
    let mut pictures = vec![("reference", quadray::reference::render(&module, &Default::default()).to_srgb8())];
    if let Some(gpu) = common::gpu() {
        let compiled = quadray::compile_source(&scene, "textured.ron", &Default::default()).unwrap();
        pictures.push(("gpu", quadray::render(gpu, &compiled, Default::default()).unwrap().to_srgb8()));
        pictures.push((
            "generic",
            quadray::generic::render_generic(gpu, &compiled.ir, Default::default()).unwrap().to_srgb8(),
        ));
    }
    let mut failures = Vec::new();
    for (renderer, ours) in &pictures {
        let mut differing = 0;
        for y in 0..h {
            for x in 0..w {
                let (a, b) = (ours.get_pixel(x, y).0, theirs.get_pixel(x, y).0);
                if (0..3).any(|c| (i32::from(a[c]) - i32::from(b[c])).abs() > 1) {
                    differing += 1;
                }
            }
        }
        let share = f64::from(differing) / f64::from(w * h);
        eprintln!("object-space textures, {renderer}: {differing} pixels differ ({:.3} %)", share * 100.0);
        if share > 0.005 {
            failures.push(format!("{renderer}: {differing} pixels differ; POV-Ray's picture in {}", dir.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let _ = std::fs::remove_dir_all(&dir);
    tidy();
}
