//! Bad input through the library: every file in tests/bad/ is an error the
//! user is blamed for, with a report that points into the file; warnings
//! point into the file too; valid random scenes compile; mangled files
//! never panic.

mod common;

use common::random::valid_scene;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use quadray::scene;

/// Every file in tests/bad/: `compile_source` fails, the input is to blame,
/// and the report (no colour) is snapshotted.
#[test]
fn every_bad_scene_is_reported_against_its_text() {
    insta::glob!("bad", "*.ron", |path| {
        let source = std::fs::read_to_string(path).unwrap();
        let name = format!("tests/bad/{}", path.file_name().unwrap().to_string_lossy());
        let err = match quadray::compile_source(&source, &name, &Default::default()) {
            Ok(_) => panic!("{name} compiled"),
            Err(err) => err,
        };
        assert!(err.is_bad_input(), "{name}: not blamed on the input: {}", err.report());
        let report = err.report();
        assert!(report.contains(&name), "{name}: the report does not point into the file:\n{report}");
        insta::assert_snapshot!(report);
    });
}

/// Warnings do not stop the compile and point at what they are about.
#[test]
fn warnings_point_into_the_file() {
    let cases = [
        (
            "unused_material",
            r#"Scene(
    camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.0, 0.0)),
    materials: { "white": (), "spare": (color: (1.0, 0.0, 0.0)) },
    objects: [(name: "ball", material: "white", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
)"#,
        ),
        (
            "disjoint_shapes",
            r#"Scene(
    camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.0, 0.0)),
    materials: { "white": () },
    objects: [(name: "lens", material: "white", shape: [
        Sphere(center: (0.0, 0.0, 0.0), radius: 1.0),
        Slab(normal: (0.0, 1.0, 0.0), min: 2.0, max: 3.0),
    ])],
)"#,
        ),
        (
            "positive_constant",
            r#"Scene(
    camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.0, 0.0)),
    materials: { "white": () },
    objects: [(name: "nothing", material: "white", shape: [Quadric(c: 1.0)])],
)"#,
        ),
    ];
    let mut all = String::new();
    for (name, source) in cases {
        let path = format!("{name}.ron");
        let compiled = quadray::compile_source(source, &path, &Default::default())
            .unwrap_or_else(|e| panic!("{name}: {}", e.report()));
        assert_eq!(compiled.warnings.len(), 1, "{name}: {:?}", compiled.warnings);
        let rendered = compiled.warnings[0].render(source, &path);
        assert!(rendered.starts_with("warning: ") && rendered.contains(&path), "{rendered}");
        all.push_str(&rendered);
        all.push('\n');
    }
    insta::assert_snapshot!(all);
}

/// A value a flag set is not in the file: its error does not point there.
#[test]
fn overridden_values_are_not_pointed_at_in_the_file() {
    let source = std::fs::read_to_string("scenes/sphere.ron").unwrap();
    let options = quadray::CompileOptions { samples: Some(257), ..Default::default() };
    let err = quadray::compile_source(&source, "sphere.ron", &options).expect_err("257 samples is refused");
    assert!(err.is_bad_input());
    assert_eq!(err.report(), "error: image.samples: 257 is outside 1..=256\n");
}

/// An empty scene is valid: it renders the background.
#[test]

fn an_empty_scene_compiles() {
    let source = "Scene(camera: (eye: (0.0, 1.0, 5.0), look_at: (0.0, 0.0, 0.0)))";
    if let Err(e) = quadray::compile_source(source, "empty.ron", &Default::default()) {
        panic!("{}", e.report());
    }
}

// ---- Random valid scenes compile ----------------------------------------

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, rng_seed: RngSeed::Fixed(0x7661_6c69_64), ..ProptestConfig::default() })]

    /// compile() validates the WGSL with naga, so Ok means valid WGSL. An
    /// object warned to be empty must have no point inside among many samples.
    #[test]
    fn random_valid_scenes_compile(scene in valid_scene()) {
        let compiled = match quadray::compile(&scene, &Default::default()) {
            Ok(compiled) => compiled,
            Err(e) => return Err(TestCaseError::fail(e.report())),
        };
        for w in &compiled.warnings {
            if let [scene::Step::Field("objects"), scene::Step::Index(i), ..] = w.at.path.0[..] {
                let object = &compiled.ir.objects[i];
                if let Some(p) = inside_sample(object) {
                    return Err(TestCaseError::fail(format!("{}: {}, yet {p} is inside", w.place, w.message)));
                }
            }
        }
    }
}

/// A sampled point inside every quadric of `object`, if one is found.
fn inside_sample(object: &quadray::ir::Object) -> Option<glam::DVec3> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 40.0 - 20.0
    };
    (0..20_000)
        .map(|_| glam::DVec3::new(next(), next(), next()))
        .find(|p| object.quadrics.iter().all(|q| q.coeffs.eval(*p) <= 0.0))
}

// ---- Mangled files never panic ------------------------------------------

#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    /// Replaces the number around the `n`-th digit with an awkward one.
    Number(usize, &'static str),
}

/// Numbers that parse but that lowering must refuse or handle.
const AWKWARD: [&str; 9] = ["NaN", "inf", "-inf", "-1.0", "0.0", "1e300", "1e-40", "4294967295", "-0.0"];

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), 1..=255u8).prop_map(|(at, bits)| Edit::Flip(at, bits)),
        (any::<usize>(), prop_oneof![any::<u8>(), prop::sample::select(b"()[]{},:\"-.0123456789eE/*".to_vec())])
            .prop_map(|(at, byte)| Edit::Insert(at, byte)),
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), prop::sample::select(AWKWARD.to_vec())).prop_map(|(n, text)| Edit::Number(n, text)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for edit in edits {
        match *edit {
            Edit::Flip(at, bits) if !bytes.is_empty() => {
                let n = bytes.len();
                bytes[at % n] ^= bits;
            }
            Edit::Insert(at, byte) => bytes.insert(at % (bytes.len() + 1), byte),
            Edit::Delete(at) if !bytes.is_empty() => {
                let n = bytes.len();
                bytes.remove(at % n);
            }
            Edit::Number(n, text) => {
                let digits: Vec<usize> = (0..bytes.len()).filter(|&i| bytes[i].is_ascii_digit()).collect();
                if let Some(&at) = digits.get(n % digits.len().max(1)) {
                    let numeric = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
                    let start = (0..at).rev().take_while(|&i| numeric(bytes[i])).last().unwrap_or(at);
                    let end = (at..bytes.len()).find(|&i| !numeric(bytes[i])).unwrap_or(bytes.len());
                    bytes.splice(start..end, text.bytes());
                }
            }
            _ => {}
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: RngSeed::Fixed(0x6279_7465_73), ..ProptestConfig::default() })]

    /// Whatever the bytes, parsing and compiling return (Ok or Err) and the
    /// report renders; nothing panics.
    #[test]
    fn mangled_showcase_never_panics(edits in edits()) {
        let showcase = include_bytes!("../scenes/showcase.ron").to_vec();
        let source = String::from_utf8_lossy(&apply(showcase, &edits)).into_owned();
        if let Err(e) = quadray::compile_source(&source, "showcase.ron", &Default::default()) {
            // A mangled scene is the user's mistake; anything else (a
            // generated shader naga refuses, an ABI the compiler got wrong)
            // is a compiler bug.
            prop_assert!(e.is_bad_input(), "an internal compiler error:\n{}", e.report());
            let _ = e.report();
        } else if let Ok(scene) = scene::parse(&source, "showcase.ron") {
            for w in quadray::lower::warnings(&scene) {
                let _ = w.render(&source, "showcase.ron");
            }
        }
    }
}
