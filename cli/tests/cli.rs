//! The `quadray` binary: exit codes, files kept on failure, shaders that
//! round-trip through `compile` and `render`.

#[path = "../../tests/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn quadray(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadray")).current_dir(common::root()).args(args).output().expect("run quadray")
}

fn code(output: &Output) -> i32 {
    output.status.code().expect("quadray was killed by a signal")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadray-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn root(path: &str) -> String {
    common::root().join(path).display().to_string()
}

/// Every file in tests/bad/ is refused with exit code 2 (never a panic's
/// 101) and, without colour, exactly the library's report of it (which
/// tests/bad_input.rs snapshots).
#[test]
fn bad_scenes_exit_2_with_a_diagnostic() {
    let dir = common::root().join("tests/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    assert!(files.len() > 40, "{} bad scenes", files.len());
    for path in files {
        let output = quadray(&["check", path.to_str().unwrap()]);
        assert_eq!(code(&output), 2, "{}: {}", path.display(), stderr(&output));
        let message = stderr(&output).replace(&root(""), "");
        let name = format!("tests/bad/{}", path.file_name().unwrap().to_string_lossy());
        let source = std::fs::read_to_string(&path).unwrap();
        let report = match quadray::compile_source(&source, &name, &Default::default()) {
            Ok(_) => panic!("{name} compiled"),
            Err(err) => err.report(),
        };
        assert_eq!(message.trim_end(), report.trim_end(), "{name}");
    }
}

#[test]
fn every_catalogue_scene_checks() {
    let stress = std::fs::read_dir(root("scenes/stress")).unwrap();
    for entry in std::fs::read_dir(root("scenes")).unwrap().chain(stress) {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        // Every numerics variant the bench sweeps, each alone.
        for flags in [&[][..], &["--naive-roots"], &["--fixed-offset"], &["--world-frame"], &["--newton"]] {
            let mut args = vec!["check", path.to_str().unwrap()];
            args.extend_from_slice(flags);
            let output = quadray(&args);
            assert_eq!(code(&output), 0, "{} {flags:?}: {}", path.display(), stderr(&output));
        }
    }
}

#[test]
fn nonsense_flags_and_missing_folders_are_refused_before_work() {
    let showcase = root("scenes/showcase.ron");
    assert_eq!(code(&quadray(&["render", &showcase, "-o", "x.png", "--width", "wide"])), 2);
    let output = quadray(&["render", &showcase, "-o", "/no/such/folder/x.png"]);
    assert_eq!(code(&output), 2);
    assert!(stderr(&output).contains("does not exist"), "{}", stderr(&output));
    assert_eq!(code(&quadray(&["compile", "/no/such/scene.ron"])), 2);
}

/// An output that is an input is refused before any work, whether named
/// by the same path, through a symbolic link or as a hard link, and so is
/// one inside the `--templates` folder: exit 2, every file as it was.
#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = temp_dir("same");
    let scene = dir.join("a.ron");
    let text = std::fs::read_to_string(root("tests/scenes/tiny.ron")).unwrap();
    std::fs::write(&scene, &text).unwrap();
    let link = dir.join("link.ron");
    let hard = dir.join("hard.ron");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&scene, &link).unwrap();
    std::fs::hard_link(&scene, &hard).unwrap();
    let s = scene.to_str().unwrap();
    let mut outputs =
        vec![s.to_string(), dir.join(".").join("a.ron").display().to_string(), hard.display().to_string()];
    if link.exists() {
        outputs.push(link.display().to_string());
    }
    for out in &outputs {
        for command in [vec!["render", s, "-o", out], vec!["compile", s, "-o", out], vec!["inspect", s, "-o", out]] {
            let output = quadray(&command);
            assert_eq!(code(&output), 2, "{command:?}: {}", stderr(&output));
            assert!(stderr(&output).contains("is the input"), "{command:?}: {}", stderr(&output));
            assert!(!stderr(&output).contains("sample(s)"), "{command:?} rendered first: {}", stderr(&output));
        }
    }
    let output = quadray(&["diff", s, s, "-o", s]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), text, "the scene was touched");
    // Into the templates folder.
    let templates = dir.join("templates");
    std::fs::create_dir_all(&templates).unwrap();
    let inside = templates.join("entry.wgsl");
    let output = quadray(&["compile", s, "--templates", templates.to_str().unwrap(), "-o", inside.to_str().unwrap()]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert!(stderr(&output).contains("templates folder"), "{}", stderr(&output));
    assert!(!inside.exists());
}

/// An output folder that takes no new file is refused before the render,
/// and the summary line is printed only once the picture is written.
#[test]
#[cfg(target_os = "linux")]
fn an_unwritable_output_is_refused_before_the_work() {
    let scene = root("tests/scenes/tiny.ron");
    let output = quadray(&["render", &scene, "-o", "/proc/x.png", "--device", "cpu"]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert!(stderr(&output).contains("cannot write /proc/x.png"), "{}", stderr(&output));
    assert!(!stderr(&output).contains("sample(s)"), "rendered before refusing: {}", stderr(&output));
    let dir = temp_dir("summary");
    let out = dir.join("tiny.png");
    let output = quadray(&["render", &scene, "-o", out.to_str().unwrap(), "--device", "cpu"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(stderr(&output).contains("sample(s) on the CPU reference renderer"), "{}", stderr(&output));
    assert!(out.exists());
}

/// Flags that cannot apply together are refused before any work, and an
/// AOV render says it traced one ray per pixel, whatever the scene's samples.
#[test]
fn flags_that_cannot_apply_are_refused() {
    let dir = temp_dir("flags");
    let scene = root("tests/scenes/tiny.ron");
    let out = dir.join("x.png");
    let out = out.to_str().unwrap();
    for (args, says) in [
        (vec!["render", &scene, "-o", out, "--generic", "--device", "cpu"], "--generic"),
        (vec!["render", &scene, "-o", out, "--aov", "id", "--samples", "4"], "--samples does not apply to --aov"),
        (vec!["inspect", &scene, "--json", "--emit", "glsl"], "--json"),
    ] {
        let output = quadray(&args);
        assert_eq!(code(&output), 2, "{args:?}: {}", stderr(&output));
        assert!(stderr(&output).contains(says), "{args:?}: {}", stderr(&output));
    }
    assert!(!Path::new(out).exists());
    let output = quadray(&["render", &scene, "-o", out, "--aov", "shadow", "--device", "cpu"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(stderr(&output).contains("one primary ray per pixel"), "{}", stderr(&output));
}

/// The output's kind follows its extension: colour as .png (8-bit sRGB) or
/// .exr (linear float, unclamped: a light brighter than white keeps its
/// value), AOVs as the kinds that hold them; anything else is refused
/// before the render, naming what is accepted.
#[test]
fn outputs_are_what_their_names_say() {
    let dir = temp_dir("kinds");
    // One sphere lit by a light of intensity 4: its lit side is far past 1.
    let scene = dir.join("bright.ron");
    std::fs::write(
        &scene,
        r#"Scene(camera: (eye: (0.0, 0.0, 4.0), look_at: (0.0, 0.0, 0.0)), image: (samples: 1, width: 40, height: 40),
        lights: [Directional(direction: (0.0, 0.0, -1.0), color: (4.0, 4.0, 4.0))],
        materials: { "white": () },
        objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#,
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    for (out, aov) in
        [("x.jpg", None), ("x.webp", None), ("d.png", Some("depth")), ("n.png", Some("normal")), ("i.tiff", Some("id"))]
    {
        let path = dir.join(out);
        let mut args = vec!["render", s, "-o", path.to_str().unwrap(), "--device", "cpu"];
        if let Some(aov) = aov {
            args.extend(["--aov", aov]);
        }
        let output = quadray(&args);
        assert_eq!(code(&output), 2, "{out}: {}", stderr(&output));
        assert!(stderr(&output).contains(".exr"), "{out}: {}", stderr(&output));
        assert!(!stderr(&output).contains("CPU reference renderer ("), "{out} rendered first: {}", stderr(&output));
        assert!(!path.exists());
    }
    let exr = dir.join("bright.exr");
    let png = dir.join("bright.PNG");
    for out in [&exr, &png] {
        let output = quadray(&["render", s, "-o", out.to_str().unwrap(), "--device", "cpu"]);
        assert_eq!(code(&output), 0, "{}", stderr(&output));
    }
    assert_eq!(
        image::ImageReader::open(&exr).unwrap().with_guessed_format().unwrap().format(),
        Some(image::ImageFormat::OpenExr)
    );
    let hdr = image::open(&exr).unwrap().into_rgb32f();
    // The centre faces the light: diffuse 1 (the default) × 4.
    let centre = hdr.get_pixel(20, 20).0;
    assert!(centre.iter().all(|&v| v > 3.0), "unclamped radiance at the centre: {centre:?}");
    assert_eq!(image::open(&png).unwrap().color(), image::ColorType::Rgba8);
    let ids = dir.join("ids.exr");
    let output = quadray(&["render", s, "--aov", "id", "-o", ids.to_str().unwrap(), "--device", "cpu"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert_eq!(image::open(&ids).unwrap().into_rgb32f().get_pixel(20, 20).0, [1.0; 3], "object 0 has id 1");
}

/// `--exposure` and `--tone-map` change the PNG only: an ambient-lit wall
/// of radiance (2, 4, 1) shows x/(1+x) of half that, sRGB-encoded, on the
/// GPU and the CPU alike, while the OpenEXR keeps (2, 4, 1).
#[test]
fn exposure_and_tone_map_show_the_png_and_leave_the_exr_linear() {
    let dir = temp_dir("display");
    let scene = dir.join("wall.ron");
    std::fs::write(
        &scene,
        r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), image: (samples: 1, width: 8, height: 6),
        ambient: (4.0, 4.0, 4.0), materials: { "flat": (color: (0.5, 1.0, 0.25), diffuse: 0.0) },
        objects: [(name: "wall", material: "flat", shape: [Plane(normal: (0.0, 0.0, 1.0), offset: 0.0)])])"#,
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    // x/(1+x) of (1, 2, 0.5): 1/2, 2/3, 1/3, in sRGB.
    let want = [188u8, 213, 156];
    for device in ["cpu", "gpu"] {
        let png = dir.join(format!("{device}.png"));
        let exr = dir.join(format!("{device}.exr"));
        for out in [&png, &exr] {
            let output = quadray(&[
                "render",
                s,
                "-o",
                out.to_str().unwrap(),
                "--device",
                device,
                "--exposure",
                "-1",
                "--tone-map",
                "reinhard",
            ]);
            assert_eq!(code(&output), 0, "{}", stderr(&output));
        }
        let shown = image::open(&png).unwrap().to_rgb8();
        assert!(shown.pixels().all(|p| p.0 == want), "{device}: {:?}", shown.get_pixel(3, 3));
        let linear = image::open(&exr).unwrap().into_rgb32f();
        assert!(linear.pixels().all(|p| p.0 == [2.0, 4.0, 1.0]), "{device}: {:?}", linear.get_pixel(3, 3));
    }
    let output = quadray(&["render", s, "-o", dir.join("bad.png").to_str().unwrap(), "--exposure", "100"]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert!(stderr(&output).contains("--exposure") || stderr(&output).contains("exposure"), "{}", stderr(&output));
}

/// `diff` compares images at their own depth: two different 16-bit id
/// images are not "0 % differ" without `--id`, and with it `-o` shows the
/// differing pixels; `--id` on colour images, `--max-id-mismatch` without
/// `--id` and a scene file are refused, naming what is accepted.
#[test]
fn diff_reads_ids_at_their_depth() {
    let dir = temp_dir("diff-ids");
    let ids = |values: &[u16]| image::ImageBuffer::<image::Luma<u16>, _>::from_raw(4, 1, values.to_vec()).unwrap();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    ids(&[0, 1, 2, 6]).save(&a).unwrap();
    ids(&[0, 1, 3, 5]).save(&b).unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let plain = quadray(&["diff", a, b]);
    assert_eq!(code(&plain), 0, "{}", stderr(&plain));
    let text = String::from_utf8_lossy(&plain.stdout).into_owned();
    assert!(text.contains("50.0000% of pixels differ"), "{text}");
    assert!(stderr(&plain).contains("--id"), "no hint: {}", stderr(&plain));
    let shown = dir.join("d.png");
    let with_id = quadray(&["diff", a, b, "--id", "-o", shown.to_str().unwrap()]);
    assert_eq!(code(&with_id), 0, "{}", stderr(&with_id));
    assert!(String::from_utf8_lossy(&with_id.stdout).contains("id mismatch: 50.0000%"));
    let picture = image::open(&shown).unwrap().to_luma8();
    assert_eq!(picture.as_raw(), &vec![0, 0, 255, 255], "white where the ids differ");
    // Colour images are not id images.
    let colour = dir.join("c.png");
    image::RgbImage::from_pixel(4, 1, image::Rgb([10, 200, 30])).save(&colour).unwrap();
    let c = colour.to_str().unwrap();
    for args in [vec!["diff", c, c, "--id"], vec!["diff", a, b, "--max-id-mismatch", "0.1"]] {
        let output = quadray(&args);
        assert_eq!(code(&output), 2, "{args:?}: {}", stderr(&output));
        assert!(stderr(&output).contains("--id"), "{args:?}: {}", stderr(&output));
    }
    let scene = root("tests/scenes/tiny.ron");
    let output = quadray(&["diff", &scene, a]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert!(stderr(&output).contains("diff reads PNG"), "{}", stderr(&output));
}

/// `inspect` prints a scene's warning once, as `check` and `render` do,
/// although it compiles the scene twice (with and without the passes).
#[test]
fn inspect_warns_once() {
    let dir = temp_dir("warn-once");
    let scene = dir.join("unused.ron");
    std::fs::write(
        &scene,
        r#"Scene(camera: (eye: (0.0, 0.0, 4.0), look_at: (0.0, 0.0, 0.0)),
        materials: { "white": (), "spare": (mirror: 0.5) },
        objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#,
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    let check = quadray(&["check", s]);
    let warnings = |o: &Output| stderr(o).matches("warning").count();
    assert!(warnings(&check) >= 1, "no warning for the unused material: {}", stderr(&check));
    let inspect = quadray(&["inspect", s]);
    assert_eq!(code(&inspect), 0, "{}", stderr(&inspect));
    assert_eq!(warnings(&inspect), warnings(&check), "{}", stderr(&inspect));
}

/// A wrong flag is named as the flag, with the range it really takes.
#[test]
fn wrong_flags_are_named_with_their_real_ranges() {
    let scene = root("tests/scenes/tiny.ron");
    for (args, says) in [
        (vec!["--width", "0"], "1..=16384"),
        (vec!["--height=-3"], "1..=16384"),
        (vec!["--samples=-4"], "-4 is outside 1..=256"),
        (vec!["--samples", "-4"], "-4 is outside 1..=256"),
        (vec!["--samples", "0"], "0 is outside 1..=256"),
        (vec!["--samples", "1024"], "1024 is outside 1..=256"),
    ] {
        let mut all = vec!["check", scene.as_str()];
        all.extend(&args);
        let output = quadray(&all);
        assert_eq!(code(&output), 2, "{args:?}: {}", stderr(&output));
        let err = stderr(&output);
        let flag = args[0].split('=').next().unwrap();
        assert!(err.contains(flag) && err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("image.") && !err.contains("'-- "), "{args:?} points elsewhere: {err}");
    }
    assert_eq!(code(&quadray(&["check", &scene, "--samples", "16", "--width", "64"])), 0);
}

/// `check` and `inspect` take a shader file as `render` does: `check`
/// validates it and reads its ABI, `inspect` prints what the ABI says and
/// the shader's size; a broken shader is a diagnostic and exit 2.
#[test]
fn check_and_inspect_read_a_shader_file() {
    let dir = temp_dir("shader-file");
    let shader = dir.join("tiny.wgsl");
    let compiled = quadray(&["compile", &root("tests/scenes/tiny.ron"), "-o", shader.to_str().unwrap()]);
    assert_eq!(code(&compiled), 0, "{}", stderr(&compiled));
    let s = shader.to_str().unwrap();
    let check = quadray(&["check", s]);
    assert_eq!(code(&check), 0, "{}", stderr(&check));
    let text = String::from_utf8_lossy(&check.stdout).into_owned();
    assert!(text.contains("a shader: 32×24, 1 sample(s), output colour"), "{text}");
    let inspect = quadray(&["inspect", s, "--json"]);
    assert_eq!(code(&inspect), 0, "{}", stderr(&inspect));
    let report: serde_json::Value = serde_json::from_slice(&inspect.stdout).expect("JSON");
    assert_eq!(report["image"], serde_json::json!([32, 24, 1]));
    assert_eq!(report["entry_point"], "qr_main");
    assert!(report["size"]["naga_expressions"].as_u64().unwrap() > 100);
    let text = String::from_utf8_lossy(&quadray(&["inspect", s]).stdout).into_owned();
    assert!(text.contains("entry point: qr_main") && text.contains("table: none"), "{text}");
    let broken = dir.join("broken.wgsl");
    std::fs::write(&broken, std::fs::read_to_string(&shader).unwrap().replacen("fn ", "fn fn ", 1)).unwrap();
    for command in ["check", "inspect"] {
        let output = quadray(&[command, broken.to_str().unwrap()]);
        assert_eq!(code(&output), 2, "{command}: {}", stderr(&output));
        assert!(stderr(&output).contains("broken.wgsl"), "{command}: {}", stderr(&output));
    }
}

/// A scene with no objects, or a camera that sees none of them, renders
/// (the scene says so) but with a warning pointing at `objects` or `camera`.
#[test]
fn an_empty_picture_is_warned_about() {
    let dir = temp_dir("empty-view");
    let scene = |name: &str, look_at: &str, objects: &str| {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!(
                r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: {look_at}), image: (samples: 1, width: 16, height: 12),
                materials: {{ "m": () }}, objects: [{objects}])"#
            ),
        )
        .unwrap();
        path
    };
    let ball = r#"(name: "ball", material: "m", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])"#;
    for (path, says) in [
        (scene("none.ron", "(0.0, 0.0, 0.0)", ""), "no objects"),
        (scene("away.ron", "(0.0, 0.0, 10.0)", ball), "the camera sees no object"),
    ] {
        let out = dir.join("x.png");
        let output = quadray(&["render", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--device", "cpu"]);
        assert_eq!(code(&output), 0, "{}", stderr(&output));
        assert!(stderr(&output).contains(says), "{}: {}", path.display(), stderr(&output));
    }
    let seen = scene("seen.ron", "(0.0, 0.0, 0.0)", ball);
    let output = quadray(&["check", seen.to_str().unwrap()]);
    assert!(!stderr(&output).contains("warning"), "{}", stderr(&output));
    assert!(stdout(&output).contains("(1 object, 1 quadric, 1 material, 0 lights;"), "{}", stdout(&output));
}

/// `check` counts the materials the scene declares, and says how many are
/// used, where the lowered module keeps only those.
#[test]
fn check_counts_declared_materials() {
    let dir = temp_dir("declared");
    let path = dir.join("five.ron");
    let materials: Vec<String> = (0..5).map(|i| format!("\"m{i}\": ()")).collect();
    std::fs::write(
        &path,
        format!(
            "Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), materials: {{ {} }}, objects: [])",
            materials.join(", ")
        ),
    )
    .unwrap();
    let output = quadray(&["check", path.to_str().unwrap()]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(stdout(&output).contains("0 objects, 0 quadrics, 5 materials (0 used)"), "{}", stdout(&output));
}

/// `inspect` shows boxes in world space (and labels the eye's frame the
/// shader tests them in); the compiled shader says which frame its numbers
/// are in and where the eye is.
#[test]
fn frames_are_labelled() {
    let dir = temp_dir("frames");
    let path = dir.join("egg.ron");
    std::fs::write(
        &path,
        r#"Scene(camera: (eye: (0.0, 1.5, 6.0), look_at: (1.0, 2.0, -3.0)), image: (samples: 1, width: 16, height: 12),
        materials: { "m": () },
        objects: [(name: "egg", material: "m", shape: [Ellipsoid(center: (1.0, 2.0, -3.0), radii: (1.0, 0.5, 0.25))])])"#,
    )
    .unwrap();
    let s = path.to_str().unwrap();
    let inspect = stdout(&quadray(&["inspect", s]));
    // The world box is the centre ± the radii; the eye's frame subtracts (0, 1.5, 6).
    let line = inspect.lines().find(|l| l.contains("bounds") && l.contains("\"egg\"")).expect("a bounds line");
    assert!(line.contains("(0.000, 1.500, -3.250) .. (2.000, 2.500, -2.750) in world space"), "{line}");
    assert!(line.contains("(0.000, 0.000, -9.250) .. (2.000, 1.000, -8.750) in the eye's frame"), "{line}");
    assert!(inspect.contains("objects (coefficients in world space)"), "{inspect}");
    let wgsl = stdout(&quadray(&["compile", s]));
    assert!(
        wgsl.contains(
            "in the eye's frame:\n// world space moved so that the eye, at world (0, 1.5, 6), is the origin."
        ),
        "{}",
        &wgsl[..600]
    );
}

/// A failed compile leaves the previous shader in place.
#[test]
fn failed_compile_keeps_the_old_output() {
    let dir = temp_dir("keep");
    let out = dir.join("scene.wgsl");
    std::fs::write(&out, "previous shader").unwrap();
    let output = quadray(&["compile", &root("tests/bad/negative_radius.ron"), "-o", out.to_str().unwrap()]);
    assert_eq!(code(&output), 2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous shader");
    let output = quadray(&["compile", &root("scenes/sphere.ron"), "-o", out.to_str().unwrap()]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(std::fs::read_to_string(&out).unwrap().contains("fn qr_main"));
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "temporary files left behind: {leftovers:?}");
}

/// `compile` to stdout and to a file write the same bytes.
#[test]
fn compile_to_stdout_matches_the_file() {
    let dir = temp_dir("stdout");
    let out = dir.join("s.wgsl");
    let scene = root("scenes/showcase.ron");
    let printed = quadray(&["compile", &scene]);
    assert_eq!(code(&printed), 0);
    assert_eq!(code(&quadray(&["compile", &scene, "-o", out.to_str().unwrap()])), 0);
    assert_eq!(printed.stdout, std::fs::read(&out).unwrap());
}

/// Rendering the scene and rendering the shader `compile` wrote for it give
/// the same PNG, byte for byte; an edited shader renders its edit.
#[test]
fn a_compiled_shader_renders_like_its_scene() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("roundtrip");
    let (shader, from_scene, from_shader, edited) =
        (dir.join("s.wgsl"), dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
    let scene = root("scenes/showcase.ron");
    let size = ["--width", "160", "--height", "120"];
    let ok = |o: Output| assert_eq!(code(&o), 0, "{}", stderr(&o));
    ok(quadray(&[&["compile", &scene, "-o", shader.to_str().unwrap()], &size[..]].concat()));
    ok(quadray(&[&["render", &scene, "-o", from_scene.to_str().unwrap()], &size[..]].concat()));
    ok(quadray(&["render", shader.to_str().unwrap(), "-o", from_shader.to_str().unwrap()]));
    assert_eq!(std::fs::read(&from_scene).unwrap(), std::fs::read(&from_shader).unwrap());

    // Change the background by hand: the picture changes.
    let text = std::fs::read_to_string(&shader).unwrap();
    let background = "color += ray.w * vec3f(0.02f, 0.02f, 0.05f);";
    assert!(text.contains(background));
    std::fs::write(&shader, text.replace(background, "color += ray.w * vec3f(1.0f, 0.0f, 0.0f);")).unwrap();
    ok(quadray(&["render", shader.to_str().unwrap(), "-o", edited.to_str().unwrap()]));
    let top_left = image::open(&edited).unwrap().to_rgba8().get_pixel(0, 0).0;
    assert_eq!(top_left, [255, 0, 0, 255]);
}

/// A broken hand-edited shader is the user's error: naga's diagnostic
/// against the file's own lines, exit 2.
#[test]
fn an_invalid_shader_file_is_reported_against_its_lines() {
    let dir = temp_dir("broken");
    let shader = dir.join("s.wgsl");
    let scene = root("scenes/sphere.ron");
    assert_eq!(code(&quadray(&["compile", &scene, "-o", shader.to_str().unwrap()])), 0);
    let text = std::fs::read_to_string(&shader).unwrap();
    let line = text.lines().position(|l| l.contains("fn qr_main")).unwrap() + 1;
    std::fs::write(&shader, text.replace("fn qr_main", "fn qr_main oops")).unwrap();
    let output = quadray(&["render", shader.to_str().unwrap(), "-o", dir.join("x.png").to_str().unwrap()]);
    assert_eq!(code(&output), 2);
    assert!(stderr(&output).contains(&format!("s.wgsl:{line}:")), "{}", stderr(&output));
    assert!(!dir.join("x.png").exists());
    // Valid WGSL without the renderer's constants: which one is missing.
    std::fs::write(&shader, text.replace("const QR_SAMPLES: u32 = 1u;", "")).unwrap();
    let output = quadray(&["render", shader.to_str().unwrap(), "-o", dir.join("x.png").to_str().unwrap()]);
    assert_eq!(code(&output), 2);
    assert!(stderr(&output).contains("QR_SAMPLES"), "{}", stderr(&output));
}

/// A user's template that produces invalid WGSL is the user's error (exit
/// 2) and the report names the template.
#[test]
fn user_templates_own_their_errors() {
    let dir = temp_dir("templates");
    std::fs::write(dir.join("entry.wgsl"), "fn broken( {\n").unwrap();
    let output = quadray(&["check", &root("scenes/sphere.ron"), "--templates", dir.to_str().unwrap()]);
    assert_eq!(code(&output), 2, "{}", stderr(&output));
    assert!(stderr(&output).contains("entry.wgsl"), "{}", stderr(&output));
    let output = quadray(&["check", &root("scenes/sphere.ron"), "--templates", "/no/such/dir"]);
    assert_eq!(code(&output), 2);
}

/// Names never reach the shader as code: hostile names compile to valid
/// WGSL and render exactly what plain names render.
#[test]
fn hostile_names_change_nothing() {
    let plain = std::fs::read_to_string(root("scenes/showcase.ron")).unwrap();
    let hostile = plain
        .replace("\"lens\"", "\"lens */ } fn x() {\\n `tick` {{ var }} {% if %} ✨ ünïcode\u{2028}\"")
        .replace("\"red\"", "\"red\\n}\\nfn evil() {\"");
    assert_ne!(plain, hostile);
    let options = quadray::CompileOptions { width: Some(160), height: Some(120), ..Default::default() };
    let a = quadray::compile_source(&plain, "plain.ron", &options).unwrap();
    let b = quadray::compile_source(&hostile, "hostile.ron", &options).unwrap_or_else(|e| panic!("{}", e.report()));
    let functions = |c: &quadray::Compiled| -> Vec<Option<String>> {
        c.validated.module.functions.iter().map(|(_, f)| f.name.clone()).collect()
    };
    assert_eq!(functions(&a), functions(&b));
    assert_eq!(a.shader.wgsl.lines().count(), b.shader.wgsl.lines().count());
    let Some(gpu) = common::gpu() else { return };
    let render = |c: &quadray::Compiled| quadray::render(gpu, c, Default::default()).unwrap();
    assert_eq!(render(&a).pixels, render(&b).pixels);
}

/// `inspect` reports, as text and JSON, what it compiled, and writes the
/// shader in every language naga can; the SPIR-V passes spirv-val.
#[test]
fn inspect_reports_and_translates() {
    let dir = temp_dir("inspect");
    let scene = root("scenes/showcase.ron");
    let text = quadray(&["inspect", &scene]);
    assert_eq!(code(&text), 0, "{}", stderr(&text));
    let text = String::from_utf8(text.stdout).unwrap();
    for needle in ["\"lens\"", "q1", "Sphere", "trace levels: 6", "left out:", "naga expressions"] {
        assert!(text.contains(needle), "no {needle} in\n{text}");
    }
    let json = quadray(&["inspect", &scene, "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).expect("valid JSON");
    assert_eq!(report["objects"].as_array().unwrap().len(), 5);
    assert_eq!(report["trace_levels"], 6);
    assert!(report["shader"]["naga_expressions"].as_u64().unwrap() > 100);

    for language in ["wgsl", "spv", "glsl", "msl", "hlsl", "ir"] {
        let out = dir.join(format!("showcase.{language}"));
        let output = quadray(&["inspect", &scene, "--emit", language, "-o", out.to_str().unwrap()]);
        assert_eq!(code(&output), 0, "{language}: {}", stderr(&output));
        assert!(std::fs::metadata(&out).unwrap().len() > 1000, "{language} output is tiny");
    }
    let spv = dir.join("showcase.spv");
    match Command::new("spirv-val").arg(&spv).output() {
        Ok(result) => assert!(result.status.success(), "spirv-val: {}", String::from_utf8_lossy(&result.stderr)),
        Err(_) if std::env::var_os("CI").is_some() => panic!("CI is set but spirv-val is not installed"),
        Err(_) => eprintln!("spirv-val not installed: SPIR-V not checked"),
    }
}

/// `inspect --measure` creates the pipeline in an empty shader cache and
/// reports the time beside the prediction; it cannot go with `--emit`.
#[test]
fn inspect_measures_the_cold_pipeline() {
    if common::gpu().is_none() {
        return;
    }
    let scene = root("tests/scenes/tiny.ron");
    let output = quadray(&["inspect", &scene, "--measure", "--json"]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).expect("valid JSON");
    let measured = report["measured_pipeline_s"].as_f64().expect("a measured time");
    assert!(measured > 0.0 && measured < 60.0, "{measured}");
    let text = quadray(&["inspect", &scene, "--measure"]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("predicted") && text.contains("measured"), "{text}");
    let both = quadray(&["inspect", &scene, "--measure", "--emit", "wgsl"]);
    assert_eq!(code(&both), 2, "{}", stderr(&both));
}

/// `bench --quick` on a tiny scene writes one CSV row per setting of the
/// sweep, under the machine header, and a plot that is a valid PNG.
/// A setting a scene refuses (adaptive sampling with a lens) is named and
/// skipped; the bench goes on with the rest.
#[test]
fn bench_skips_a_setting_the_scene_refuses() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("bench-lens");
    let tiny = std::fs::read_to_string(common::root().join("tests/scenes/tiny.ron")).unwrap();
    let lens = tiny.replace("look_at: (0.0, 0.5, 0.0))", "look_at: (0.0, 0.5, 0.0), aperture: 0.1)");
    assert_ne!(lens, tiny, "tiny.ron's camera changed");
    let scene = dir.join("lens.ron");
    std::fs::write(&scene, lens).unwrap();
    let out = dir.join("out");
    let output = quadray(&["bench", scene.to_str().unwrap(), "--quick", "-o", out.to_str().unwrap()]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    assert!(stderr(&output).contains("adaptive=16 threshold=0.1: not measured"), "{}", stderr(&output));
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    assert_eq!(csv.lines().count() - 1, quadray::bench::sweep(true).len() - 1, "{csv}");
}

#[test]
fn bench_writes_rows_and_a_plot() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("bench");
    let scene = root("tests/scenes/tiny.ron");
    let output = quadray(&["bench", &scene, "--quick", "--width", "32", "--height", "24", "-o", dir.to_str().unwrap()]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    let csv = std::fs::read_to_string(dir.join("bench.csv")).unwrap();
    // Plain CSV: the column names, then rows; the machine is in bench.md.
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], quadray::bench::CSV_HEADER);
    let md = std::fs::read_to_string(dir.join("bench.md")).unwrap();
    assert!(md.starts_with("adapter: "), "no machine header:\n{md}");
    let settings = quadray::bench::sweep(true);
    assert_eq!(lines.len() - 1, settings.len(), "one row per setting:\n{csv}");
    let column = |name: &str| lines[0].split(',').position(|c| c == name).unwrap();
    for (line, setting) in lines[1..].iter().zip(&settings) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), lines[0].split(',').count(), "{line}");
        assert_eq!(fields[1], setting.label);
        let median: f64 = fields[column("gpu_median_s")].parse().unwrap();
        assert!(median > 0.0, "no time measured: {line}");
        let flip: f64 = fields[column("flip_mean")].parse().unwrap();
        assert!((0.0..=1.0).contains(&flip), "mean FLIP out of range: {line}");
        // The generic shader has no id AOV: its mismatch is left empty, not borrowed.
        assert_eq!(
            fields[column("id_mismatch_fraction")].is_empty(),
            fields[column("renderer")] == "generic",
            "{line}"
        );
        // Each row says which kernel form it ran.
        let kernel = fields[column("kernel")];
        match setting.label.as_str() {
            "kernel=unrolled" => assert_eq!(kernel, "unrolled"),
            "kernel=looped" => assert_eq!(kernel, "looped"),
            "--generic" => assert_eq!(kernel, "generic"),
            _ => assert!(kernel == "unrolled" || kernel == "looped", "{line}"),
        }
    }
    // The setting that forces the form auto chose builds base's shader
    // again: that row's pipeline is warm. Shaders no other row has are cold.
    let rows: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    let base_kernel = rows[0][column("kernel")];
    for row in &rows {
        let expected = match row[1] {
            "base" | "--no-specialize" | "--generic" | "all naive" => "cold",
            label if label == format!("kernel={base_kernel}") => "warm",
            _ => continue,
        };
        assert_eq!(row[column("pipeline")], expected, "{row:?}");
    }
    assert!(!dir.join("bench.csv.partial").exists());
    let plot = image::open(dir.join("bench.png")).expect("the plot is a PNG");
    assert!(plot.width() >= 800 && plot.height() >= 600);
}

/// `stress` prints one row per scene and variant, writes the same table,
/// and refuses a missing scene with exit 2 before any work.
#[test]
fn stress_writes_its_table() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("stress");
    let table = dir.join("table.md");
    let scene = root("scenes/stress/cone_wide.ron");
    let output = quadray(&["stress", "--quick", &scene, "-o", table.to_str().unwrap()]);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    let written = std::fs::read_to_string(&table).unwrap();
    assert_eq!(String::from_utf8_lossy(&output.stdout), written);
    assert!(written.starts_with("adapter: "), "no machine header:\n{written}");
    let rows: Vec<&str> = written.lines().filter(|l| l.starts_with("| cone_wide.ron |")).collect();
    let labels: Vec<&str> = quadray::stress::variants().iter().map(|v| v.label).collect();
    assert_eq!(rows.len(), labels.len(), "{written}");
    for (row, label) in rows.iter().zip(&labels) {
        assert_eq!(row.split('|').nth(2).map(str::trim), Some(*label), "{row}");
        // Each row links its picture beside the table: three panels of the
        // image's size (161×121 with --quick).
        let link = row.split("](").nth(1).and_then(|l| l.split(')').next()).expect("a picture link");
        let picture = image::open(dir.join(link)).unwrap_or_else(|e| panic!("{link}: {e}"));
        assert_eq!((picture.width(), picture.height()), (3 * 161, 121), "{link}");
    }
    assert!(dir.join("table-pictures/cone_wide.robust-newton.png").exists());

    let missing = quadray(&["stress", &root("scenes/stress/no_such_scene.ron")]);
    assert_eq!(code(&missing), 2, "{}", stderr(&missing));
    assert!(stderr(&missing).contains("no_such_scene.ron"), "{}", stderr(&missing));
}

/// Lights of 3e38 each (valid numbers) overflow f32 where two of them add
/// up: `stress` counts the infinite values in its table, names them, still
/// writes the table, and exits 1.
#[test]
fn stress_exits_1_on_non_finite_output() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("stress-nan");
    let scene = dir.join("hot.ron");
    std::fs::write(
        &scene,
        r#"Scene(
            camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
            lights: [
                Directional(direction: (0.0, 0.0, -1.0), color: (3.0e38, 3.0e38, 3.0e38)),
                Directional(direction: (0.0, 0.1, -1.0), color: (3.0e38, 3.0e38, 3.0e38)),
            ],
            materials: { "white": () },
            objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
        )"#,
    )
    .unwrap();
    let table = dir.join("table.md");
    let output = quadray(&["stress", "--quick", scene.to_str().unwrap(), "-o", table.to_str().unwrap()]);
    assert_eq!(code(&output), 1, "{}", stderr(&output));
    assert!(stderr(&output).contains("non-finite values in the output: hot.ron (robust)"), "{}", stderr(&output));
    let written = std::fs::read_to_string(&table).unwrap();
    let robust = written.lines().find(|l| l.starts_with("| hot.ron | robust |")).expect("a robust row");
    let non_finite: usize = robust.split('|').nth(6).unwrap().trim().parse().unwrap();
    assert!(non_finite > 0, "{robust}");
}

/// Ctrl-C during `bench` keeps the rows written so far under a name of their
/// own, exits 130, and leaves the previous complete bench.csv as it was.
#[test]
fn an_interrupted_bench_keeps_its_rows_and_the_old_csv() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("bench-interrupted");
    let previous = "scene,setting\ntiny.ron,base\n";
    std::fs::write(dir.join("bench.csv"), previous).unwrap();
    let scene = root("tests/scenes/tiny.ron");
    // The full sweep at 1000 frames a setting is far from done when its first row lands.
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadray"))
        .current_dir(common::root())
        .args(["bench", &scene, "--width", "32", "--height", "24", "--runs", "1000", "-o", dir.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.join("bench.csv.partial");
    let data_rows = |text: &str| text.lines().count().saturating_sub(1);
    loop {
        if child.try_wait().unwrap().is_some() {
            let output = child.wait_with_output().unwrap();
            panic!("bench ended ({}) before it was interrupted: {}", output.status, stderr(&output));
        }
        let text = std::fs::read_to_string(&partial).unwrap_or_default();
        if data_rows(&text) >= 1 && text.ends_with('\n') {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}: {}", output.status, stderr(&output));
    assert_eq!(std::fs::read_to_string(dir.join("bench.csv")).unwrap(), previous, "the previous bench.csv changed");
    let kept = std::fs::read_to_string(dir.join("bench.interrupted.csv")).expect("the rows are kept");
    let lines: Vec<&str> = kept.lines().collect();
    assert_eq!(lines[0], quadray::bench::CSV_HEADER);
    assert!(lines.len() >= 2, "no row kept:\n{kept}");
    assert!(lines[1..].iter().all(|l| l.split(',').count() == lines[0].split(',').count()), "a partial row:\n{kept}");
    let note = std::fs::read_to_string(dir.join("bench.interrupted.md")).expect("the run's metadata is kept");
    assert!(note.starts_with("adapter: "), "{note}");
    assert_eq!(
        note.lines().last(),
        Some(format!("interrupted after {} row{}", lines.len() - 1, if lines.len() == 2 { "" } else { "s" }).as_str()),
        "{note}"
    );
    assert!(!partial.exists());
    assert!(stderr(&output).contains("bench.interrupted.csv"), "{}", stderr(&output));
}

/// A render killed at any moment leaves the previous picture intact (or,
/// had it finished, a complete new one): files are renamed into place.
#[test]
fn a_killed_render_leaves_the_old_file_intact() {
    if common::gpu().is_none() {
        return;
    }
    let dir = temp_dir("killed");
    let out = dir.join("picture.png");
    let scene = root("scenes/showcase.ron");
    for delay_ms in [50u64, 300, 700, 1200] {
        std::fs::write(&out, b"the previous picture").unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_quadray"))
            .current_dir(common::root())
            .args(["render", &scene, "-o", out.to_str().unwrap(), "--width", "800", "--height", "600"])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        let bytes = std::fs::read(&out).unwrap();
        let intact = bytes == b"the previous picture";
        let complete = image::load_from_memory(&bytes).is_ok_and(|i| i.width() == 800 && i.height() == 600);
        assert!(
            intact || complete,
            "killed after {delay_ms} ms: the output is neither the old file nor a whole new one"
        );
    }
}

/// `diff` reports and exits 0 for identical images, and exits 3 past a
/// threshold; the difference image is written.
#[test]
fn diff_exits_3_past_a_threshold() {
    let dir = temp_dir("diff");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    image::RgbaImage::from_pixel(8, 8, image::Rgba([10, 20, 30, 255])).save(&a).unwrap();
    let mut other = image::RgbaImage::from_pixel(8, 8, image::Rgba([10, 20, 30, 255]));
    other.put_pixel(3, 3, image::Rgba([200, 20, 30, 255]));
    other.save(&b).unwrap();
    let same = quadray(&["diff", a.to_str().unwrap(), a.to_str().unwrap(), "--max-rmse", "0"]);
    assert_eq!(code(&same), 0, "{}", stderr(&same));
    let out = dir.join("d.png");
    let differ =
        quadray(&["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--max-rmse", "0.01", "-o", out.to_str().unwrap()]);
    assert_eq!(code(&differ), 3);
    let report = String::from_utf8_lossy(&differ.stdout);
    // One channel of one pixel of 64 off by 190 levels: RMSE = 190/255/sqrt(192).
    let expected = 190.0 / 255.0 / (192.0f64).sqrt();
    assert!(report.contains(&format!("RMSE {expected:.6}")), "{report}");
    assert!(image::open(&out).is_ok());
    let loose = quadray(&["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--max-rmse", "0.5"]);
    assert_eq!(code(&loose), 0);
}

/// `--kernel` picks the form `inspect` reports and the shader contains;
/// `--min-weight` reaches the shader; an unrolled kernel that could not
/// report a cut ray tree is refused with exit 2 before any file is written.
#[test]
fn kernel_and_min_weight_flags() {
    let scene = root("scenes/glass.ron");
    let form = |extra: &[&str]| {
        let out = quadray(&[&["inspect", &scene, "--json"], extra].concat());
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        report["kernel"]["form"].as_str().unwrap().to_string()
    };
    assert_eq!(form(&["--kernel", "unrolled"]), "unrolled");
    assert_eq!(form(&["--kernel", "looped"]), "looped");
    assert_eq!(form(&["--bounces", "32"]), "looped", "auto loops deep trees");

    let wgsl = quadray(&["compile", &scene, "--kernel", "looped", "--min-weight", "0.25"]);
    assert_eq!(code(&wgsl), 0, "{}", stderr(&wgsl));
    let text = String::from_utf8_lossy(&wgsl.stdout);
    assert!(text.contains("fn trace(") && !text.contains("fn trace_1("), "not the looped form");
    assert!(text.contains("const MIN_WEIGHT: f32 = 0.25f;"), "min_weight not baked in");

    let dir = temp_dir("kernel-refused");
    let png = dir.join("out.png");
    let refused = quadray(&[
        "render",
        &scene,
        "--kernel",
        "unrolled",
        "--bounces",
        "22",
        "--min-weight",
        "0",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&refused), 2, "{}", stderr(&refused));
    assert!(stderr(&refused).contains("--kernel looped"), "{}", stderr(&refused));
    assert!(!png.exists());
    let bad = quadray(&["check", &scene, "--min-weight", "-1"]);
    assert_eq!(code(&bad), 2, "{}", stderr(&bad));
}

/// Outputs are written to what the path names: a symlink's target (the link
/// stays), a FIFO and a character device directly (never replaced), `-` to
/// standard output; a write error (ENOSPC from /dev/full) is exit 1.
#[cfg(unix)]
#[test]
fn outputs_respect_what_the_path_is() {
    use std::os::unix::fs::FileTypeExt;
    let dir = temp_dir("special-outputs");
    let scene = root("tests/scenes/tiny.ron");

    let real = dir.join("real.wgsl");
    let link = dir.join("link.wgsl");
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink("real.wgsl", &link).unwrap();
    let out = quadray(&["compile", &scene, "-o", link.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced");
    assert!(std::fs::read_to_string(&real).unwrap().contains("fn qr_main"), "the target was not written");

    let fifo = dir.join("pipe.wgsl");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = quadray(&["compile", &scene, "-o", fifo.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(reader.join().unwrap().contains("fn qr_main"), "the reader got no shader");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");

    let full = quadray(&["compile", &scene, "-o", "/dev/full"]);
    assert_eq!(code(&full), 1, "{}", stderr(&full));
    assert!(stderr(&full).contains("/dev/full"), "{}", stderr(&full));
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());

    let stdout = quadray(&["compile", &scene, "-o", "-"]);
    assert_eq!(code(&stdout), 0, "{}", stderr(&stdout));
    assert!(String::from_utf8_lossy(&stdout.stdout).contains("fn qr_main"));
}

/// `--table` decides whether crowd.ron's repeated shapes share routines
/// through the table; a compiled shader file carries its table, and
/// `render SHADER.wgsl` draws the same picture as the scene.
#[test]
fn table_flag_and_shader_files_with_a_table() {
    let scene = root("scenes/crowd.ron");
    let wgsl = |extra: &[&str]| {
        let out = quadray(&[&["compile", &scene, "--width", "32", "--height", "24"], extra].concat());
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let tabulated = wgsl(&[]);
    assert!(tabulated.contains("const QR_TABLE = array<vec4f,") && tabulated.contains("fn table_search("));
    let literal = wgsl(&["--table", "never"]);
    assert!(!literal.contains("QR_TABLE") && literal.contains("fn o36_hit("), "every object literal");

    let dir = temp_dir("table-file");
    let shader = dir.join("crowd.wgsl");
    std::fs::write(&shader, &tabulated).unwrap();
    let (from_file, from_scene) = (dir.join("file.png"), dir.join("scene.png"));
    let out = quadray(&["render", shader.to_str().unwrap(), "-o", from_file.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let out = quadray(&["render", &scene, "--width", "32", "--height", "24", "-o", from_scene.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let (a, b) = (image::open(&from_file).unwrap().to_rgba8(), image::open(&from_scene).unwrap().to_rgba8());
    assert_eq!(a.as_raw(), b.as_raw(), "the file's table is the compiler's");
}

/// A unit sphere at the origin seen from (0, 0, 4), lit from the eye's side:
/// the pixel centre of a 41×41 image looks straight at its nearest point.
const FACING_SPHERE: &str = r#"Scene(
    camera: (eye: (0.0, 0.0, 4.0), look_at: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0),
    image: (width: 41, height: 41, samples: 1),
    ambient: (0.1, 0.1, 0.1),
    lights: [Directional(direction: (0.0, 0.0, -1.0), color: (1.0, 1.0, 1.0))],
    materials: { "white": (color: (0.9, 0.9, 0.9), diffuse: 0.8) },
    objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
)"#;

/// Every AOV through the command line: the file kind each is written as,
/// and the value at the centre pixel, from the scene's geometry: id 1 (the
/// first object), depth 3 (from z = 4 to the sphere's front at z = 1),
/// normal (0, 0, 1), shadow share 1 (the one light reaches it); a corner
/// pixel misses (0 in every AOV).
#[test]
fn render_writes_every_aov_with_its_values() {
    let dir = temp_dir("aov");
    let scene = dir.join("ball.ron");
    std::fs::write(&scene, FACING_SPHERE).unwrap();
    let at = |path: &Path, x: u32, y: u32| -> Vec<f32> {
        match image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
            image::DynamicImage::ImageLuma16(img) => vec![f32::from(img.get_pixel(x, y)[0])],
            image::DynamicImage::ImageLuma8(img) => vec![f32::from(img.get_pixel(x, y)[0]) / 255.0],
            image::DynamicImage::ImageRgb32F(img) => img.get_pixel(x, y).0.to_vec(),
            image::DynamicImage::ImageRgba32F(img) => img.get_pixel(x, y).0[..3].to_vec(),
            other => panic!("{}: unexpected pixel type {:?}", path.display(), other.color()),
        }
    };
    let cases: [(&str, &str, &[f32]); 4] = [
        ("id", "png", &[1.0]),
        ("depth", "exr", &[3.0, 3.0, 3.0]),
        ("normal", "exr", &[0.0, 0.0, 1.0]),
        ("shadow", "png", &[1.0]),
    ];
    for (aov, ext, centre) in cases {
        let out = dir.join(format!("{aov}.{ext}"));
        let run = quadray(&["render", scene.to_str().unwrap(), "--aov", aov, "-o", out.to_str().unwrap()]);
        assert_eq!(code(&run), 0, "{aov}: {}", stderr(&run));
        let got = at(&out, 20, 20);
        assert_eq!(got.len(), centre.len(), "{aov}");
        for (g, e) in got.iter().zip(centre) {
            assert!((g - e).abs() < 1e-4, "{aov} at the centre: {got:?}, expected {centre:?}");
        }
        assert!(at(&out, 0, 0).iter().all(|v| *v == 0.0), "{aov} at a corner: {:?}", at(&out, 0, 0));
    }
    let kinds = [("id", image::ColorType::L16), ("shadow", image::ColorType::L8)];
    for (aov, kind) in kinds {
        assert_eq!(image::open(dir.join(format!("{aov}.png"))).unwrap().color(), kind, "{aov}");
    }
}

/// `--device cpu` renders with the f64 reference, `--generic` with the
/// generic shader, an adapter that is not there falls back to the CPU under
/// `--device auto` (with a notice) and fails under `--device gpu`; all
/// pictures of the scene agree.
#[test]
fn devices_and_the_generic_shader_render_the_same_picture() {
    let dir = temp_dir("devices");
    let scene = dir.join("ball.ron");
    std::fs::write(&scene, FACING_SPHERE).unwrap();
    let render = |name: &str, flags: &[&str]| -> (PathBuf, Output) {
        let out = dir.join(format!("{name}.png"));
        let mut args = vec!["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend_from_slice(flags);
        let run = quadray(&args);
        (out, run)
    };
    let (gpu, run) = render("gpu", &[]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    let rmse = |a: &Path, b: &Path| -> f64 {
        let run = quadray(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
        assert_eq!(code(&run), 0, "{}", stderr(&run));
        String::from_utf8_lossy(&run.stdout).split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    let (cpu, run) = render("cpu", &["--device", "cpu"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert!(rmse(&gpu, &cpu) < 1.0 / 255.0, "cpu: {}", rmse(&gpu, &cpu));
    let (generic, run) = render("generic", &["--generic"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert!(rmse(&gpu, &generic) < 1.0 / 255.0, "generic: {}", rmse(&gpu, &generic));
    let (fallback, run) = render("fallback", &["--adapter", "no adapter has this name"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert!(stderr(&run).contains("rendering with the CPU reference renderer instead"), "{}", stderr(&run));
    assert!(rmse(&cpu, &fallback) == 0.0);
    let (refused, run) = render("refused", &["--device", "gpu", "--adapter", "no adapter has this name"]);
    assert_eq!(code(&run), 1, "{}", stderr(&run));
    assert!(!refused.exists());
}

/// `--samples` and `--bounces` replace the scene's values: the report line
/// says the samples, and a mirror scene without bounces loses its
/// reflections (and gets them back with them).
#[test]
fn samples_and_bounces_override_the_scene() {
    let dir = temp_dir("overrides");
    let scene = root("scenes/mirrors.ron");
    let render = |name: &str, flags: &[&str]| -> (PathBuf, Output) {
        let out = dir.join(format!("{name}.png"));
        let mut args = vec!["render", scene.as_str(), "--width", "80", "--height", "60", "-o", out.to_str().unwrap()];
        args.extend_from_slice(flags);
        (out.clone(), quadray(&args))
    };
    let (four, run) = render("four", &["--samples", "4"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert!(stderr(&run).contains("80×60, 4 sample(s)"), "{}", stderr(&run));
    let (flat, run) = render("flat", &["--bounces", "0"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    let (deep, run) = render("deep", &["--bounces", "8"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    let differ = quadray(&["diff", flat.to_str().unwrap(), deep.to_str().unwrap(), "--max-rmse", "0.01"]);
    assert_eq!(code(&differ), 3, "the mirrors show something only with bounces");
    let (default, _) = render("default", &[]);
    let same = quadray(&["diff", default.to_str().unwrap(), deep.to_str().unwrap(), "--max-rmse", "0.002"]);
    assert_eq!(code(&same), 0, "mirrors.ron's own max_bounces is 8: {}", String::from_utf8_lossy(&same.stdout));
    assert!(four.exists());
    let (three, run) = render("three", &["--samples", "3"]);
    assert_eq!(code(&run), 0, "any count of samples: {}", stderr(&run));
    assert!(three.exists());
    let bad = quadray(&["render", scene.as_str(), "--samples", "300", "-o", dir.join("bad.png").to_str().unwrap()]);
    assert_eq!(code(&bad), 2, "300 samples is past the limit: {}", stderr(&bad));
}

/// `--templates DIR` with a real folder: its files replace the built-in
/// templates of the same name, and the others stay.
#[test]
fn a_templates_folder_replaces_its_templates_only() {
    let dir = temp_dir("templates");
    let entry = std::fs::read_to_string(root("templates/entry.wgsl")).unwrap();
    std::fs::write(dir.join("entry.wgsl"), format!("// laid out by my own entry template\n{entry}")).unwrap();
    let scene = root("scenes/sphere.ron");
    let mine = quadray(&["compile", scene.as_str(), "--templates", dir.to_str().unwrap()]);
    assert_eq!(code(&mine), 0, "{}", stderr(&mine));
    let builtin = quadray(&["compile", scene.as_str()]);
    let (mine, builtin) = (String::from_utf8_lossy(&mine.stdout), String::from_utf8_lossy(&builtin.stdout));
    assert!(mine.contains("// laid out by my own entry template"));
    assert_eq!(mine.replace("// laid out by my own entry template\n", ""), builtin.as_ref());
}

/// `diff --id` compares object ids: the share of pixels whose id differs.
#[test]
fn diff_id_counts_differing_ids() {
    let dir = temp_dir("diff-id");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let mut ids = image::ImageBuffer::<image::Luma<u16>, _>::from_pixel(10, 10, image::Luma([2u16]));
    ids.save(&a).unwrap();
    for x in 0..3 {
        ids.put_pixel(x, 0, image::Luma([7u16]));
    }
    ids.save(&b).unwrap();
    let same = quadray(&["diff", "--id", a.to_str().unwrap(), a.to_str().unwrap(), "--max-id-mismatch", "0"]);
    assert_eq!(code(&same), 0, "{}", stderr(&same));
    // 3 of 100 pixels: a share of 0.03.
    let differ = quadray(&["diff", "--id", a.to_str().unwrap(), b.to_str().unwrap(), "--max-id-mismatch", "0.02"]);
    assert_eq!(code(&differ), 3, "{}", String::from_utf8_lossy(&differ.stdout));
    assert!(String::from_utf8_lossy(&differ.stdout).contains("3.0000%"), "{}", String::from_utf8_lossy(&differ.stdout));
    let loose = quadray(&["diff", "--id", a.to_str().unwrap(), b.to_str().unwrap(), "--max-id-mismatch", "0.03"]);
    assert_eq!(code(&loose), 0);
}

/// Each numerics and pass flag reaches the shader in its own form, and
/// `render` takes it: the textbook roots, the fixed offset, tracing from the
/// world-space eye, the Newton step, and no specialised routines.
#[test]
fn numerics_and_pass_flags_reach_the_shader() {
    let dir = temp_dir("numerics");
    let compile = |scene: &str, flag: &str| -> String {
        let mut args = vec!["compile", scene];
        if !flag.is_empty() {
            args.push(flag);
        }
        let run = quadray(&args);
        assert_eq!(code(&run), 0, "{flag}: {}", stderr(&run));
        String::from_utf8_lossy(&run.stdout).into_owned()
    };
    let (sphere, quadric) = (root("scenes/sphere.ron"), root("scenes/quadric.ron"));
    // (flag, scene, text only the flag's shader has, text only the default's has)
    let cases = [
        ("--naive-roots", &quadric, "let disc = b * b - 4.0 * a * c;", "let disc = half_b * half_b - a * c;"),
        ("--fixed-offset", &sphere, "a fixed 1e-3 off the surface", "proportional to\n// the magnitudes"),
        // sphere.ron's eye is (0, 1.6, 5.5); the camera frame puts it at the origin.
        (
            "--world-frame",
            &sphere,
            "trace(vec3f(0.0f, 1.6f, 5.5f), primary_direction",
            "trace(vec3f(0.0f, 0.0f, 0.0f), primary_direction",
        ),
        ("--newton", &quadric, "fn surface_value(", "\u{0}"),
        ("--no-specialize", &sphere, "\u{0}", "span_sphere("),
    ];
    for (flag, scene, only_flag, only_default) in cases {
        let (with, without) = (compile(scene, flag), compile(scene, ""));
        if only_flag != "\u{0}" {
            assert!(with.contains(only_flag) && !without.contains(only_flag), "{flag}: {only_flag:?}");
        }
        if only_default != "\u{0}" {
            assert!(!with.contains(only_default) && without.contains(only_default), "{flag}: {only_default:?}");
        }
        let out = dir.join("out.png");
        let run = quadray(&["render", scene, flag, "--width", "32", "--height", "24", "-o", out.to_str().unwrap()]);
        assert_eq!(code(&run), 0, "render {flag}: {}", stderr(&run));
    }
}

/// Where the cost model predicts the compiled shader's cold pipeline alone
/// slower than the generic shader's whole picture, `render` says so and
/// renders with the generic shader: the same image as `--generic`; a kernel
/// form asked for keeps the compiled shader, and `inspect` shows the
/// decision. 200 glass spheres (nested dielectrics, which the table cannot
/// take) at 320×240.
#[test]
fn render_takes_the_generic_shader_where_it_is_predicted_faster() {
    let dir = temp_dir("fallback");
    let spheres: Vec<String> = (0..200)
        .map(|i| {
            let (x, y) = ((i % 20) as f64 * 1.5 - 15.0, (i / 20) as f64 * 1.5 - 7.5);
            format!(r#"(name: "g{i}", material: "g", shape: [Sphere(center: ({x}, {y}, -20.0), radius: 0.5)])"#)
        })
        .collect();
    let scene = dir.join("glass.ron");
    std::fs::write(
        &scene,
        format!(
            r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), max_bounces: 1, ambient: (0.2, 0.2, 0.2),
            image: (samples: 1, width: 320, height: 240), lights: [Point(position: (0.0, 10.0, 10.0), color: (1.0, 1.0, 1.0))],
            materials: {{ "g": (color: (0.8, 0.3, 0.2), diffuse: 0.6, ior: Some(1.5)) }}, objects: [{}])"#,
            spheres.join(", ")
        ),
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let inspect = quadray(&["inspect", scene]);
    assert_eq!(code(&inspect), 0, "{}", stderr(&inspect));
    assert!(
        stdout(&inspect).contains("first picture                the generic shader: predicted"),
        "{}",
        stdout(&inspect)
    );
    if common::gpu().is_none() {
        return;
    }
    let (auto, generic) = (dir.join("auto.png"), dir.join("generic.png"));
    let run = quadray(&["render", scene, "-o", auto.to_str().unwrap()]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert!(stderr(&run).contains("rendering with the generic shader, predicted faster"), "{}", stderr(&run));
    assert!(stderr(&run).contains("(generic shader)"), "{}", stderr(&run));
    let run = quadray(&["render", scene, "-o", generic.to_str().unwrap(), "--generic"]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    assert_eq!(std::fs::read(&auto).unwrap(), std::fs::read(&generic).unwrap());
    let inspect = quadray(&["inspect", scene, "--kernel", "looped"]);
    assert!(stdout(&inspect).contains("first picture                this shader"), "{}", stdout(&inspect));
}
