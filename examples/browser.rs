//! Times scene pages in headless Chromium (WebGPU on SwiftShader): for each
//! scene, `quadray compile` to HTML with the given flags, then the page's
//! pipeline and frame times and the whole load-to-done time.
//!
//!     cargo run --release --example browser -- [--screenshot OUT.png] SCENE.ron... [-- FLAGS...]
//!
//! Needs the release binary (`cargo build --release`) and /usr/bin/chromium
//! (or $CHROMIUM).

#[path = "../tests/chromium/mod.rs"]
mod chromium;

use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let split = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let (mut scenes, flags) = (args[..split].to_vec(), args.get(split + 1..).unwrap_or(&[]).to_vec());
    let mut screenshot = None;
    if let Some(i) = scenes.iter().position(|a| a == "--screenshot") {
        screenshot = Some(scenes.remove(i + 1));
        scenes.remove(i);
    }
    let quadray = std::env::current_exe().unwrap().parent().unwrap().parent().unwrap().join("quadray");
    let dir = std::env::temp_dir().join(format!("quadray-browser-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut browser = chromium::Chromium::launch();
    println!("| scene | flags | compile s | pipeline ms | frame ms | load to done s |");
    println!("|---|---|---:|---:|---:|---:|");
    for scene in &scenes {
        let stem = std::path::Path::new(scene).file_stem().unwrap().to_string_lossy().into_owned();
        let mut html = dir.join(format!("{stem}.html"));
        let started = Instant::now();
        if scene.ends_with(".html") {
            // A page made already: timed as it is.
            html = std::path::absolute(scene).unwrap();
        } else {
            let out = std::process::Command::new(&quadray).arg("compile").arg(scene).args(&flags).arg("-o").arg(&html).output().unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        }
        let compile = started.elapsed().as_secs_f64();
        let started = Instant::now();
        browser.open(&format!("file://{}", html.display()));
        let title = browser.wait_title(&["quadray: done", "quadray: error"], Duration::from_secs(300));
        let load = started.elapsed().as_secs_f64();
        let times = browser.eval("window.quadray.times()").unwrap_or_default();
        let ms = |k: &str| times[k].as_f64().map_or("-".into(), |v| format!("{v:.0}"));
        match title {
            Ok(t) if t == "quadray: done" => {
                println!("| {stem} | {} | {compile:.2} | {} | {} | {load:.2} |", flags.join(" "), ms("pipeline_ms"), ms("frame_ms"))
            }
            Ok(t) => println!("| {stem} | {} | {compile:.2} | {t} | | |", flags.join(" ")),
            Err(e) => println!("| {stem} | {} | {compile:.2} | {e} | | |", flags.join(" ")),
        }
        if let Some(path) = &screenshot {
            std::fs::write(path, browser.screenshot()).unwrap();
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
