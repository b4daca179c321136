//! The README and the binary agree. The README's command table is the one
//! place a user reads the CLI from, so it is checked against clap's own
//! `--help`: every flag a command takes is named in its rows (or in the
//! common flags), and every flag a row names is one the command takes. The
//! defaults the README gives are the ones the parser fills in, and the
//! numbers it states about the bench's sweep are the sweep's.

#[path = "../../tests/common/mod.rs"]
mod common;

use std::collections::BTreeSet;
use std::process::Command;

const COMMANDS: [&str; 8] = ["compile", "watch", "render", "check", "inspect", "bench", "stress", "diff"];

fn readme() -> String {
    std::fs::read_to_string(common::root().join("README.md")).unwrap()
}

/// The README's text from the heading `## {title}` to the next `## `.
fn section(readme: &str, title: &str) -> String {
    let start = readme.find(&format!("\n## {title}\n")).unwrap_or_else(|| panic!("no section {title:?}"));
    let rest = &readme[start + 4..];
    rest[..rest.find("\n## ").unwrap_or(rest.len())].to_string()
}

/// Every `--long-flag` in a text.
fn flags(text: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let bytes = text.as_bytes();
    for (i, _) in text.match_indices("--") {
        let before = i.checked_sub(1).map(|j| bytes[j]);
        if before.is_some_and(|b| b == b'-' || b.is_ascii_alphanumeric()) {
            continue;
        }
        let name: String =
            text[i + 2..].chars().take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-').collect();
        if name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
            found.insert(format!("--{}", name.trim_end_matches('-')));
        }
    }
    found
}

fn help(command: &str) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_quadray"))
        .current_dir(common::root())
        .args([command, "--help"])
        .output()
        .unwrap();
    assert!(output.status.success(), "{command} --help");
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn readme_command_table_and_help_agree() {
    let readme = readme();
    let cli = section(&readme, "The command line");
    let common_start = cli.find("Common flags:").expect("a common flags paragraph");
    let common_text = &cli[common_start..];
    let common = flags(&common_text[..common_text.find("\n\n").unwrap_or(common_text.len())]);
    let mut problems = Vec::new();
    let mut common_used = BTreeSet::new();
    for command in COMMANDS {
        let rows: String = cli
            .lines()
            .filter(|l| {
                l.starts_with(&format!("| `quadray {command} ")) || l.starts_with(&format!("| `quadray {command}`"))
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert!(!rows.is_empty(), "the command table has no row for `quadray {command}`");
        let named = flags(&rows);
        let takes: BTreeSet<String> = flags(&help(command)).into_iter().filter(|f| f != "--help").collect();
        for flag in &takes {
            // `-o`/`--output` is written `-o` in the table.
            let written = named.contains(flag) || (flag == "--output" && rows.contains("-o "));
            if common.contains(flag) {
                common_used.insert(flag.clone());
            } else if !written {
                problems.push(format!("`quadray {command}` takes {flag}, which its README rows do not name"));
            }
        }
        // The bench's rows name the settings it sweeps, two of which are
        // labelled by the render flag they stand for.
        let labels: BTreeSet<String> = if command == "bench" {
            quadray::bench::sweep(false).into_iter().map(|s| s.label).filter(|l| l.starts_with("--")).collect()
        } else {
            BTreeSet::new()
        };
        for flag in &named {
            if !takes.contains(flag) && !labels.contains(flag) {
                problems
                    .push(format!("the README's `quadray {command}` rows name {flag}, which `{command} --help` lacks"));
            }
        }
    }
    for flag in common.difference(&common_used) {
        problems.push(format!("the README's common flags name {flag}, which no command takes"));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The README's scene-field table and material paragraph give the
/// defaults the parser fills in.
#[test]
fn readme_defaults_are_the_parsers() {
    let readme = readme();
    let format = section(&readme, "The scene format");
    let minimal = "Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)))";
    let scene = quadray::scene::parse(minimal, "min.ron").expect("a minimal scene parses");
    let lowered =
        quadray::compile_source(minimal, "min.ron", &Default::default()).expect("a minimal scene compiles").ir;
    let v3 = |(a, b, c): (f64, f64, f64)| format!("({a}, {b}, {c})");
    let expected: Vec<(&str, String)> = vec![
        ("camera.up", v3(scene.camera.up)),
        ("camera.fov_y", scene.camera.vertical_fov(640, 480).to_string()),
        ("image.width", scene.image.width.to_string()),
        ("image.height", scene.image.height.to_string()),
        // The sampler is settled at lowering (absent samples: adaptive ones).
        ("image.samples", lowered.image.samples.to_string()),
        ("image.adaptive", lowered.image.adaptive.is_some().to_string()),
        ("image.threshold", lowered.image.adaptive.map_or("-".into(), |t| t.to_string())),
        ("max_bounces", scene.max_bounces.to_string()),
        ("min_weight", format!("1/{}", 1.0 / scene.min_weight)),
        ("ambient", v3(scene.ambient)),
        ("background", v3(scene.background)),
        ("lights", if scene.lights.is_empty() { "[]".into() } else { "lights".into() }),
        ("materials", if scene.materials.is_empty() { "{}".into() } else { "materials".into() }),
        ("objects", if scene.objects.is_empty() { "[]".into() } else { "objects".into() }),
    ];
    // Rows of the table: | `a`, `b` | meaning | `x`, `y` |
    let mut table = std::collections::BTreeMap::new();
    for line in format.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        let ticked = |cell: &str| cell.split('`').skip(1).step_by(2).map(str::to_owned).collect::<Vec<_>>();
        let (fields, defaults) = (ticked(cells[0]), ticked(cells[cells.len() - 1]));
        for (i, field) in fields.iter().enumerate() {
            // One default for several fields applies to each of them.
            let default = defaults.get(i).or(defaults.last()).cloned().unwrap_or_else(|| cells[cells.len() - 1].into());
            table.insert(field.clone(), default);
        }
    }
    let mut problems = Vec::new();
    for (field, value) in &expected {
        match table.get(*field) {
            Some(said) if said == value => {}
            Some(said) => problems.push(format!("README says {field} defaults to {said}; the parser gives {value}")),
            None => problems.push(format!("README's field table has no row for {field}")),
        }
    }
    let material = quadray::scene::Material::default();
    for said in [
        format!("`diffuse` (default {})", material.diffuse),
        format!("`specular` ({})", material.specular),
        format!("`shininess` ({})", material.shininess),
        format!("default {}), `ior` (default `None`", material.mirror),
    ] {
        if !format.contains(&said) {
            problems.push(format!("README's material paragraph does not say {said:?}"));
        }
    }
    assert!(material.ior.is_none());
    // The example block is a scene, not a list of defaults: it must not
    // be introduced as the defaults.
    assert!(!format.contains("Optional fields\nand their defaults:\n\n```"), "the example is not the defaults");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The number of `--quick` settings the README and `bench --help` state is
/// the sweep's.
#[test]
fn readme_and_help_count_the_quick_sweep() {
    let count = quadray::bench::sweep(true).len();
    let words =
        ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve"];
    let word = words[count];
    let readme = readme();
    assert!(readme.contains(&format!("`--quick`: 160×120 and {word} settings")), "README must say {word} settings");
    let help = help("bench");
    let capital = format!("{}{}", word[..1].to_uppercase(), &word[1..]);
    assert!(help.contains(&format!("{capital} settings")), "bench --help must say {capital} settings:\n{help}");
}
