//! Times scene pages in headless Chromium (WebGPU on SwiftShader): for each
//! scene, `quadray compile` to HTML with the given flags, then the page's
//! pipeline and frame times and the whole load-to-done time.
//!
//!     cargo run --release --example browser -- [--screenshot OUT.png] SCENE.ron|PAGE.html... [-- FLAGS...]
//!
//! With `--edit SCENE.ron`, edit-to-picture in `quadray watch` instead: the
//! page loaded once, then five saves that each change the scene's ambient
//! light, each timed from the save to the page's `quadray: done`; beside
//! them `quadray render` of the same scene, whole process, with the Mesa
//! shader cache cold and warm.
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
    if let Some(i) = scenes.iter().position(|a| a == "--edit") {
        // Without and with the draft, one after the other in one run.
        for draft in [false, true, false, true] {
            let mut flags = flags.clone();
            if !draft {
                flags.push("--no-draft".into());
            }
            edit_to_picture(&quadray, &scenes[i + 1], &flags);
        }
        return;
    }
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
            let out = std::process::Command::new(&quadray)
                .arg("compile")
                .arg(scene)
                .args(&flags)
                .arg("-o")
                .arg(&html)
                .output()
                .unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        }
        let compile = started.elapsed().as_secs_f64();
        let started = Instant::now();
        browser.open(&format!("file://{}", html.display()));
        let timeout = std::env::var("QUADRAY_PAGE_TIMEOUT").ok().and_then(|s| s.parse().ok()).unwrap_or(300);
        let title = browser.wait_title(&["quadray: done", "quadray: error"], Duration::from_secs(timeout));
        let load = started.elapsed().as_secs_f64();
        let times = browser.eval("window.quadray.times()").unwrap_or_default();
        let ms = |k: &str| times[k].as_f64().map_or("-".into(), |v| format!("{v:.0}"));
        match title {
            Ok(t) if t == "quadray: done" => {
                println!(
                    "| {stem} | {} | {compile:.2} | {} | {} | {load:.2} |",
                    flags.join(" "),
                    ms("pipeline_ms"),
                    ms("frame_ms")
                )
            }
            Ok(t) => println!("| {stem} | {} | {compile:.2} | {t} | | |", flags.join(" ")),
            Err(e) => {
                // Where the page stands: compiling the shader, or how many rows it drew.
                let status = browser.eval("document.getElementById('status').textContent").unwrap_or_default();
                println!("| {stem} | {} | {compile:.2} | {e} (status: {status}) | | |", flags.join(" "))
            }
        }
        if let Some(path) = &screenshot {
            // With the object under the picture's centre named.
            let size = browser
                .eval("[document.getElementById('quadray').width, document.getElementById('quadray').height]")
                .unwrap();
            let (w, h) = (size[0].as_u64().unwrap() as u32, size[1].as_u64().unwrap() as u32);
            browser.click_canvas(w / 2, h / 2);
            let picked = format!("document.getElementById('picked').textContent.startsWith('({}, {})')", w / 2, h / 2);
            let started = Instant::now();
            while browser.eval(&picked).unwrap() != serde_json::json!(true)
                && started.elapsed() < Duration::from_secs(30)
            {
                std::thread::sleep(Duration::from_millis(20));
            }
            std::fs::write(path, browser.screenshot()).unwrap();
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Edit-to-picture in `watch`, and `render`'s time for the same scene.
fn edit_to_picture(quadray: &std::path::Path, scene: &str, flags: &[String]) {
    use std::io::BufRead;
    let dir = std::env::temp_dir().join(format!("quadray-edit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let original = std::fs::read_to_string(scene).unwrap();
    let copy = dir.join(std::path::Path::new(scene).file_name().unwrap());
    std::fs::write(&copy, &original).unwrap();
    let mut watch = std::process::Command::new(quadray)
        .arg("watch")
        .arg(&copy)
        .args(["--port", "0"])
        .args(flags)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(watch.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
    let url = line.split_whitespace().find(|w| w.starts_with("http://")).expect("the URL").to_owned();
    let mut browser = chromium::Chromium::launch();
    let started = Instant::now();
    browser.open(&url);
    browser.wait_title(&["quadray: done"], Duration::from_secs(300)).unwrap();
    println!("{scene} {}: first page load to done {:.2} s", flags.join(" "), started.elapsed().as_secs_f64());
    let at = original.find("ambient: (").expect("an ambient line") + "ambient: (".len();
    let end = at + original[at..].find(',').unwrap();
    let (mut times, mut finals) = (Vec::new(), Vec::new());
    for i in 1..=5u32 {
        let version = browser.eval("window.quadray.version()").unwrap().as_u64().unwrap();
        let edited = format!("{}{:.3}{}", &original[..at], 0.05 + 0.01 * f64::from(i), &original[end..]);
        let temp = copy.with_extension("tmp");
        std::fs::write(&temp, edited).unwrap();
        let saved = Instant::now();
        std::fs::rename(&temp, &copy).unwrap();
        let drafts = browser.eval("window.quadray.drafts()").unwrap();
        let wanted = format!("document.title === 'quadray: done' && window.quadray.version() > {version}");
        let mut draft = None;
        while browser.eval(&wanted).unwrap() != serde_json::json!(true) {
            assert!(saved.elapsed() < Duration::from_secs(300), "no new picture");
            if draft.is_none() && browser.eval("window.quadray.drafts()").unwrap() != drafts {
                draft = Some(saved.elapsed().as_secs_f64());
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let t = saved.elapsed().as_secs_f64();
        let page = browser.eval("window.quadray.times()").unwrap();
        println!(
            "edit {i}: save to draft {}, to done {t:.2} s (page: pipeline {:.0} ms, frame {:.0} ms)",
            draft.map_or("-".into(), |d| format!("{d:.2} s")),
            page["pipeline_ms"].as_f64().unwrap_or(0.0),
            page["frame_ms"].as_f64().unwrap_or(0.0)
        );
        times.push(draft.unwrap_or(t));
        finals.push(t);
    }
    let _ = watch.kill();
    let _ = watch.wait();
    for (what, times) in
        [("first picture (the draft where there is one)", &mut times), ("fully baked picture", &mut finals)]
    {
        times.sort_by(f64::total_cmp);
        println!(
            "edit to {what}: median {:.2} s, {:.2}–{:.2} s over {} edits",
            times[times.len() / 2],
            times[0],
            times[times.len() - 1],
            times.len()
        );
    }
    for (label, cold) in [("cold", true), ("warm", false), ("warm", false)] {
        if cold {
            let _ = std::fs::remove_dir_all(dir.join("cache"));
        }
        let started = Instant::now();
        let status = std::process::Command::new(quadray)
            .arg("render")
            .arg(&copy)
            .args(flags.iter().filter(|f| *f != "--no-draft"))
            .arg("-o")
            .arg(dir.join("render.png"))
            .env("MESA_SHADER_CACHE_DIR", dir.join("cache"))
            .status()
            .unwrap();
        assert!(status.success());
        println!("render (Mesa shader cache {label}): {:.2} s", started.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
