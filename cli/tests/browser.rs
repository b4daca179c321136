//! The compiled shaders in a second WGSL implementation: every catalogue
//! scene's page run in headless Chromium (Tint and Dawn on SwiftShader)
//! against `quadray render`, and `quadray watch` driven through edits.

mod chromium;
#[path = "../../tests/common/mod.rs"]
mod common;

use chromium::Chromium;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn quadray() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_quadray"));
    command.current_dir(common::root());
    command.env("XDG_RUNTIME_DIR", std::env::var_os("XDG_RUNTIME_DIR").unwrap_or_else(|| "/tmp".into()));
    command
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadray-browser-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run_ok(command: &mut Command) {
    let out = command.output().unwrap();
    assert!(out.status.success(), "{command:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// Size every catalogue page is compared at.
const W: u32 = 160;
const H: u32 = 120;

fn size_args() -> [String; 4] {
    ["--width".into(), W.to_string(), "--height".into(), H.to_string()]
}

fn read_rgba(path: &Path) -> Vec<u8> {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8().into_raw()
}

fn read_ids(path: &Path) -> Vec<u32> {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_luma16();
    image.into_raw().into_iter().map(u32::from).collect()
}

/// RMSE over the RGB channels, in 8-bit codes.
fn rmse(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (mut sum, mut n) = (0.0, 0.0);
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in 0..3 {
            sum += (f64::from(pa[c]) - f64::from(pb[c])).powi(2);
            n += 1.0;
        }
    }
    (sum / n).sqrt()
}

/// Every scene of scenes/ as a page in headless Chromium: done, no message
/// from the browser's WGSL compiler, the picture within RMSE 1/255 of
/// `quadray render`'s PNG and the id view within 0.01 % of `render --aov id`.
#[test]
fn every_catalogue_page_matches_render() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("catalogue");
    let mut browser = Chromium::launch();
    let mut failures = Vec::new();
    for scene in common::scene_files() {
        failures.extend(compare_page(&mut browser, &scene, &dir));
    }
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The page of `scene` in the browser against `quadray render` of it, at
/// [`W`]×[`H`]: what differs, in words (nothing when all agrees).
fn compare_page(browser: &mut Chromium, scene: &Path, dir: &Path) -> Vec<String> {
    compare_page_with(browser, scene, dir, &[])
}

/// [`compare_page`] with flags of its own for compile and render.
fn compare_page_with(browser: &mut Chromium, scene: &Path, dir: &Path, flags: &[&str]) -> Vec<String> {
    let mut failures = Vec::new();
    let stem = scene.file_stem().unwrap().to_string_lossy().into_owned();
    let (html, png, ids) =
        (dir.join(format!("{stem}.html")), dir.join(format!("{stem}.png")), dir.join(format!("{stem}_id.png")));
    run_ok(quadray().arg("compile").arg(scene).args(size_args()).args(flags).arg("-o").arg(&html));
    run_ok(quadray().arg("render").arg(scene).args(size_args()).args(flags).arg("-o").arg(&png));
    run_ok(quadray().arg("render").arg(scene).args(size_args()).args(["--aov", "id", "-o"]).arg(&ids));

    let started = Instant::now();
    browser.open(&format!("file://{}", html.display()));
    let title = browser.wait_title(&["quadray: done", "quadray: error"], Duration::from_secs(120)).unwrap();
    let seconds = started.elapsed().as_secs_f64();
    if title != "quadray: done" {
        return vec![format!("{stem}: {title}")];
    }
    let messages = browser.eval("window.quadray.messages()").unwrap();
    let colour = rmse(&browser.pixels(), &read_rgba(&png));
    let expected = read_ids(&ids);
    let got = browser.ids();
    let mismatched = got.iter().zip(&expected).filter(|(a, b)| a != b).count();
    let share = mismatched as f64 / expected.len() as f64;
    eprintln!(
        "{stem}: done in {seconds:.2} s, RMSE {colour:.3}/255, id mismatch {mismatched} px ({:.4} %)",
        share * 100.0
    );
    if messages.as_array().is_none_or(|m| !m.is_empty()) {
        failures.push(format!("{stem}: the browser's WGSL compiler said {messages}"));
    }
    if colour > 1.0 {
        failures.push(format!("{stem}: RMSE {colour:.3}/255 against render's PNG"));
    }
    if share > 1e-4 {
        failures.push(format!("{stem}: id view differs on {mismatched} pixels"));
    }
    failures
}

/// An adaptive showcase (docs/semantics.md §3.1): the page runs both
/// passes, deciding which pixels to refine in its own script, and draws
/// what `render` draws, exposed and tone mapped as `render` shows it.
#[test]
fn an_adaptive_page_matches_render() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("adaptive");
    let mut browser = Chromium::launch();
    let scene = common::root().join("scenes/showcase.ron");
    // Shown exposed and tone mapped (docs/semantics.md §9.1): the page must
    // show, and refine by, the same levels.
    let args = ["--samples", "32", "--adaptive", "0.05", "--exposure", "0.5", "--tone-map", "aces"];
    let failures = compare_page_with(&mut browser, &scene, &dir, &args);
    let status = browser.eval("document.getElementById('frame-time').textContent").unwrap();
    assert!(status.as_str().is_some_and(|s| s.contains("refined pixels")), "the page says {status}");
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// An orthographic showcase (docs/semantics.md §3.2): its rays start across
/// the view's plane, in the browser's WGSL compiler as in `render`.
#[test]
fn an_orthographic_page_matches_render() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("orthographic");
    let source = std::fs::read_to_string(common::root().join("scenes/showcase.ron")).unwrap();
    let orthographic = source.replace(" fov_y: 40.0)", " projection: Orthographic(height: 4.0))");
    assert_ne!(orthographic, source, "showcase.ron's camera changed");
    let scene = dir.join("orthographic.ron");
    std::fs::write(&scene, orthographic).unwrap();
    let mut browser = Chromium::launch();
    let failures = compare_page_with(&mut browser, &scene, &dir, &["--samples", "4"]);
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// 1600 spheres: more table rows than a uniform buffer holds, so the page
/// uploads the table as a texture (the catalogue's crowd.ron has a uniform
/// one); the browser must draw what `render` draws.
#[test]
fn a_table_in_a_texture_matches_render() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("texture");
    let objects = common::sphere_grid(1600, None);
    let scene = dir.join("spheres_1600.ron");
    std::fs::write(
        &scene,
        format!(
            r#"Scene(camera: (eye: (0.0, 4.0, 4.0), look_at: (0.0, 0.0, -6.0)),
                lights: [Point(position: (-4.0, 9.0, 4.0), color: (1.0, 1.0, 1.0))],
                materials: {{ "red": (color: (0.8, 0.1, 0.1)), "white": () }},
                objects: [(name: "floor", material: "white", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: 0.0)]),
                          {objects}])"#
        ),
    )
    .unwrap();
    let inspect = quadray().args(["inspect"]).arg(&scene).output().unwrap();
    assert!(String::from_utf8_lossy(&inspect.stdout).contains("in a texture"), "the table must be a texture");
    let mut browser = Chromium::launch();
    let failures = compare_page(&mut browser, &scene, &dir);
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A name that would run script if scene text reached the page as markup.
const INJECTION: &str =
    "</script><script>window.qrInjected = 1; alert(1)</script><img src=x onerror=\"window.qrInjected = 2\">";

/// A scene with one sphere named [`INJECTION`] and the given colour.
fn watched_scene(red: f64) -> String {
    let name = INJECTION.replace('"', "\\\"");
    format!(
        r#"Scene(
    camera: (eye: (0.0, 0.0, 4.0), look_at: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0), fov_y: 40.0),
    image: (width: 96, height: 72, samples: 1),
    ambient: (0.2, 0.2, 0.2),
    lights: [Directional(direction: (-1.0, -1.0, -1.0), color: (1.0, 1.0, 1.0))],
    materials: {{ "paint": (color: ({red}, 0.3, 0.2), diffuse: 0.8) }},
    objects: [(name: "{name}", material: "paint", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])],
)
"#
    )
}

/// `quadray watch`, ended when dropped.
struct Watch {
    child: std::process::Child,
    url: String,
}

impl Watch {
    fn start(scene: &Path) -> Self {
        Self::start_with(scene, &[])
    }

    fn start_with(scene: &Path, flags: &[&std::ffi::OsStr]) -> Self {
        use std::io::BufRead;
        let mut child = quadray()
            .arg("watch")
            .arg(scene)
            .args(["--port", "0"])
            .args(flags)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
        out.read_line(&mut line).unwrap();
        // The rest of its output, drained so that it never blocks.
        std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
        let url = line.split_whitespace().find(|w| w.starts_with("http://127.0.0.1:")).unwrap_or_else(|| {
            let _ = child.kill();
            panic!("watch printed {line:?}")
        });
        Self { url: url.to_owned(), child }
    }

    /// One raw request to the server; the status line of the answer.
    fn request(&self, text: &str) -> String {
        use std::io::{Read, Write};
        let address = self.url.trim_start_matches("http://").trim_end_matches('/');
        let mut stream = std::net::TcpStream::connect(address).unwrap();
        stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        stream.write_all(text.as_bytes()).unwrap();
        let mut answer = Vec::new();
        let mut buffer = [0u8; 4096];
        while let Ok(n) = stream.read(&mut buffer) {
            if n == 0 {
                break;
            }
            answer.extend_from_slice(&buffer[..n]);
            if answer.windows(4).any(|w| w == b"\r\n\r\n") {
                break;
            }
        }
        String::from_utf8_lossy(&answer).lines().next().unwrap_or("").to_owned()
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Waits until a JavaScript expression is true in the page.
fn wait_until(browser: &mut Chromium, expression: &str, timeout: Duration) {
    let deadline = Instant::now() + timeout;
    while browser.eval(expression).unwrap() != serde_json::json!(true) {
        let title = browser.eval("[document.title, document.getElementById('status').textContent, document.getElementById('picked').textContent]").unwrap();
        assert!(
            Instant::now() < deadline,
            "still not {expression} after {timeout:?}; title {title}\n{}",
            browser.log()
        );
        std::thread::sleep(Duration::from_millis(25));
    }
}

/// Saves a file the way editors do: a new file renamed over the old.
fn save(path: &Path, text: &str) {
    let temp = path.with_extension("ron.tmp");
    std::fs::write(&temp, text).unwrap();
    std::fs::rename(&temp, path).unwrap();
}

#[test]
fn watch_follows_edits_and_keeps_the_last_good_picture() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("watch");
    let scene = dir.join("scene.ron");
    save(&scene, &watched_scene(0.8));
    let watch = Watch::start(&scene);
    let mut browser = Chromium::launch();
    browser.open(&watch.url);
    assert_eq!(
        browser.wait_title(&["quadray: done", "quadray: error"], Duration::from_secs(60)).unwrap(),
        "quadray: done"
    );
    let first = browser.pixels();
    // The centre pixel names the sphere by its whole name, which ran nowhere;
    // so does a click there, and a click on the background names none.
    assert_eq!(browser.eval("window.quadray.objectAt(48, 36)").unwrap(), serde_json::json!(INJECTION));
    for (x, y, name) in [(48, 36, INJECTION), (2, 2, "background (no object)")] {
        browser.click_canvas(x, y);
        let picked = format!(
            "document.getElementById('picked').textContent === {}",
            serde_json::json!(format!("({x}, {y}): {name}"))
        );
        wait_until(&mut browser, &picked, Duration::from_secs(20));
    }
    let done = |v: u64| format!("document.title === 'quadray: done' && window.quadray.version() > {v}");

    // A good edit: the new picture, the one `render` makes of the new scene.
    save(&scene, &watched_scene(0.2));
    wait_until(&mut browser, &done(1), Duration::from_secs(20));
    let second = browser.pixels();
    let png = dir.join("second.png");
    run_ok(quadray().arg("render").arg(&scene).arg("-o").arg(&png));
    assert!(rmse(&second, &read_rgba(&png)) <= 1.0);
    assert!(rmse(&second, &first) > 10.0, "the edit changed the picture");
    // Only a colour changed, so the draft pipeline drew it first, and the
    // draft is the baked picture.
    assert_eq!(browser.eval("window.quadray.drafts()").unwrap(), serde_json::json!(1));
    let draft = browser.eval("Array.from(window.quadray.draftPixels())").unwrap();
    let draft: Vec<u8> = draft.as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect();
    assert!(rmse(&draft, &second) <= 0.5, "draft against baked: {}", rmse(&draft, &second));
    let version = browser.eval("window.quadray.version()").unwrap().as_u64().unwrap();

    // A broken edit: check's diagnostic on the page, the last picture kept.
    let broken = watched_scene(0.2).replace("material: \"paint\"", "material: \"<b>paint</b>\"");
    save(&scene, &broken);
    wait_until(&mut browser, "document.title.startsWith('quadray: error')", Duration::from_secs(60));
    let check = quadray().arg("check").arg(&scene).output().unwrap();
    assert_eq!(check.status.code(), Some(2));
    let shown = browser.eval("document.getElementById('diagnostic').textContent").unwrap();
    assert_eq!(shown.as_str().unwrap(), String::from_utf8_lossy(&check.stderr));
    assert_eq!(browser.pixels(), second);

    // Good again: the diagnostic goes, the first picture comes back.
    save(&scene, &watched_scene(0.8));
    wait_until(&mut browser, &done(version + 1), Duration::from_secs(60));
    assert_eq!(browser.eval("document.getElementById('diagnostic').textContent").unwrap(), serde_json::json!(""));
    assert!(rmse(&browser.pixels(), &first) <= 0.0);

    // No script from the scene ran, and the page threw nothing.
    assert_eq!(browser.eval("window.qrInjected === undefined").unwrap(), serde_json::json!(true));
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
}

#[test]
fn watch_answers_only_get_of_its_own_paths() {
    let dir = scratch("server");
    let scene = dir.join("scene.ron");
    save(&scene, &watched_scene(0.5));
    let watch = Watch::start(&scene);
    let get = |path: &str| watch.request(&format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n"));
    assert_eq!(get("/"), "HTTP/1.1 200 OK");
    assert_eq!(get("/?reload=1"), "HTTP/1.1 200 OK");
    for outside in
        ["/scene.ron", "/../scene.ron", "/%2e%2e/scene.ron", "//etc/passwd", "/events/../scene.ron", "/index.html/x"]
    {
        assert_eq!(get(outside), "HTTP/1.1 404 Not Found", "{outside}");
    }
    assert_eq!(
        watch.request("POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n"),
        "HTTP/1.1 405 Method Not Allowed"
    );
    assert_eq!(
        watch.request("PUT /scene.ron HTTP/1.1\r\nHost: x\r\nContent-Length: 1\r\n\r\nx"),
        "HTTP/1.1 405 Method Not Allowed"
    );
    assert_eq!(
        watch.request("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello"),
        "HTTP/1.1 413 Payload Too Large"
    );
    let long = format!("/{}", "a".repeat(5000));
    assert_eq!(get(&long), "HTTP/1.1 414 URI Too Long");
    // The event stream starts with the scene's compiled shader.
    assert_eq!(get("/events"), "HTTP/1.1 200 OK");
}

/// Reads server-sent events until one whose text contains `needle`.
fn next_event_with(stream: &mut std::io::BufReader<std::net::TcpStream>, needle: &str) -> String {
    use std::io::BufRead;
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut event = String::new();
    loop {
        assert!(Instant::now() < deadline, "no event with {needle:?}");
        let mut line = String::new();
        if stream.read_line(&mut line).unwrap() == 0 {
            panic!("the stream ended");
        }
        if line == "\n" {
            if event.contains(needle) {
                return event;
            }
            event.clear();
        } else {
            event.push_str(&line);
        }
    }
}

/// A save of a template in `--templates DIR` is an edit too.
#[test]
fn watch_recompiles_when_a_template_changes() {
    use std::io::Write;
    let dir = scratch("templates");
    let scene = dir.join("scene.ron");
    save(&scene, &watched_scene(0.5));
    let templates = dir.join("templates");
    std::fs::create_dir_all(&templates).unwrap();
    let entry = std::fs::read_to_string(common::root().join("templates/entry.wgsl")).unwrap();
    std::fs::write(templates.join("entry.wgsl"), format!("// first layout\n{entry}")).unwrap();
    let watch = Watch::start_with(&scene, &["--templates".as_ref(), templates.as_os_str()]);
    let address = watch.url.trim_start_matches("http://").trim_end_matches('/').to_owned();
    let mut stream = std::net::TcpStream::connect(&address).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    stream.write_all(b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let mut events = std::io::BufReader::new(stream);
    next_event_with(&mut events, "// first layout");
    std::fs::write(templates.join("entry.wgsl"), format!("// second layout\n{entry}")).unwrap();
    let event = next_event_with(&mut events, "// second layout");
    assert!(event.starts_with("event: scene\n"), "{event}");
}

/// Without WebGPU the page says so, in its title and on the page.
#[test]
fn without_webgpu_the_page_says_so() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("no-webgpu");
    let html = dir.join("sphere.html");
    run_ok(quadray().args(["compile", "scenes/sphere.ron", "-o"]).arg(&html));
    let out = Command::new(chromium::executable())
        .args(["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-features=WebGPU", "--no-first-run"])
        .args(["--disable-background-networking", "--virtual-time-budget=5000", "--dump-dom"])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .arg(format!("file://{}", html.display()))
        .stderr(std::process::Stdio::null())
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(dom.contains("<title>quadray: error: this browser has WebGPU but gave no adapter"), "{dom}");
    assert!(dom.contains("<div id=\"status\" class=\"error\">this browser has WebGPU but gave no adapter"), "{dom}");
}

/// [`watched_scene`] with a material that does not exist, named as markup.
fn broken_scene() -> String {
    watched_scene(0.8).replace("material: \"paint\"", "material: \"<b>paint</b>\"")
}

/// What `quadray check` prints for a scene (it must fail with 2).
fn check_text(scene: &Path) -> String {
    let check = quadray().arg("check").arg(scene).output().unwrap();
    assert_eq!(check.status.code(), Some(2));
    String::from_utf8(check.stderr).unwrap()
}

/// A scene broken from the start: watch serves anyway, says why on stderr,
/// and streams the diagnostic; the page carries it as JSON, never markup.
#[test]
fn watch_starts_on_a_broken_scene_and_says_why() {
    use std::io::{BufRead, Read};
    let dir = scratch("broken-server");
    let scene = dir.join("scene.ron");
    save(&scene, &broken_scene());
    let text = check_text(&scene);
    let mut child = quadray()
        .arg("watch")
        .arg(&scene)
        .args(["--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let watch = {
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.split_whitespace().find(|w| w.starts_with("http://127.0.0.1:"));
        Watch { url: url.unwrap_or_else(|| panic!("watch printed {line:?}")).to_owned(), child }
    };
    assert_eq!(watch.request("GET / HTTP/1.1\r\nHost: x\r\n\r\n"), "HTTP/1.1 200 OK");
    let address = watch.url.trim_start_matches("http://").trim_end_matches('/').to_owned();
    let mut stream = std::net::TcpStream::connect(&address).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    std::io::Write::write_all(&mut stream, b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let event = next_event_with(&mut std::io::BufReader::new(stream), "event: diagnostic");
    let data: serde_json::Value =
        serde_json::from_str(event.lines().find_map(|l| l.strip_prefix("data: ")).unwrap()).unwrap();
    assert_eq!(data["text"], serde_json::json!(text));
    // The page: the diagnostic inside the JSON block, with no markup of the scene's.
    let page = {
        let mut stream = std::net::TcpStream::connect(&address).unwrap();
        std::io::Write::write_all(&mut stream, b"GET / HTTP/1.0\r\n\r\n").unwrap();
        let mut page = String::new();
        stream.read_to_string(&mut page).unwrap();
        page
    };
    assert!(page.contains("\\u003cb\\u003epaint\\u003c/b\\u003e"), "{page}");
    assert!(!page.contains("<b>paint"), "{page}");
    // stderr: the version and check's text. Ending watch ends stderr.
    let mut watch = watch;
    let mut stderr = watch.child.stderr.take().unwrap();
    let _ = watch.child.kill();
    let mut said = String::new();
    stderr.read_to_string(&mut said).unwrap();
    assert_eq!(said, format!("version 1: {text}"));
}

/// Input that is not a scene being fixed still fails at once: a missing
/// scene with 2, a port in use with 1.
#[test]
fn watch_refuses_a_missing_scene_and_a_taken_port() {
    let dir = scratch("refusals");
    let scene = dir.join("scene.ron");
    let run = |scene: &Path, port: u16| {
        let out = quadray().arg("watch").arg(scene).args(["--port", &port.to_string()]).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, stdout, stderr) = run(&scene, 0);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stdout.is_empty() && stderr.starts_with("error: cannot read"), "{stdout}{stderr}");
    save(&scene, &broken_scene());
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let (code, stdout, stderr) = run(&scene, taken.local_addr().unwrap().port());
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stdout.is_empty() && stderr.starts_with("error: cannot serve on 127.0.0.1:"), "{stdout}{stderr}");
}

/// A scene broken from the start in the browser: the diagnostic shown as
/// text, then the first save that compiles drawn without a reload.
#[test]
fn watch_on_a_broken_scene_shows_the_diagnostic_then_draws_the_first_good_save() {
    if !chromium::available_or_skip() {
        return;
    }
    let dir = scratch("broken-start");
    let scene = dir.join("scene.ron");
    save(&scene, &broken_scene());
    let text = check_text(&scene);
    let watch = Watch::start(&scene);
    let mut browser = Chromium::launch();
    browser.open(&watch.url);
    let title = browser.wait_title(&["quadray: error", "quadray: done"], Duration::from_secs(60)).unwrap();
    assert_eq!(title, "quadray: error: the scene does not compile (the page draws the first save that does)");
    let shown = browser.eval("document.getElementById('diagnostic').textContent").unwrap();
    assert_eq!(shown.as_str().unwrap(), text);
    assert_eq!(browser.eval("window.quadray.version()").unwrap(), serde_json::json!(0));

    save(&scene, &watched_scene(0.8));
    wait_until(
        &mut browser,
        "document.title === 'quadray: done' && window.quadray.version() > 1",
        Duration::from_secs(60),
    );
    assert_eq!(browser.eval("document.getElementById('diagnostic').textContent").unwrap(), serde_json::json!(""));
    let png = dir.join("good.png");
    run_ok(quadray().arg("render").arg(&scene).arg("-o").arg(&png));
    assert!(rmse(&browser.pixels(), &read_rgba(&png)) <= 1.0);
    assert_eq!(browser.eval("window.qrInjected === undefined").unwrap(), serde_json::json!(true));
    assert!(browser.exceptions().is_empty(), "{:?}", browser.exceptions());
}

/// Event streams at most, as `quadray watch` serves them.
const MAX_STREAMS: usize = 32;

/// An `/events` request on a new connection: the connection and the status
/// line; a 200's first event is read whole, so the page's side has nothing
/// unread when it closes.
fn open_events(address: &str) -> (std::net::TcpStream, String) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    stream.write_all(b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let mut answer = Vec::new();
    let mut buffer = [0u8; 65536];
    let whole = |answer: &[u8]| {
        let text = String::from_utf8_lossy(answer);
        match text.split_once("\r\n\r\n") {
            Some((head, rest)) => !head.starts_with("HTTP/1.1 200") || rest.contains("\n\n"),
            None => false,
        }
    };
    while !whole(&answer) {
        match stream.read(&mut buffer) {
            Ok(0) | Err(_) => break,
            Ok(n) => answer.extend_from_slice(&buffer[..n]),
        }
    }
    let status = String::from_utf8_lossy(&answer).lines().next().unwrap_or("").to_owned();
    (stream, status)
}

/// `n` `/events` requests, one after another: the connections and how many
/// were answered 200 and 503.
fn open_many(address: &str, n: usize) -> (Vec<std::net::TcpStream>, usize, usize) {
    let answers: Vec<_> = (0..n).map(|_| open_events(address)).collect();
    let count = |code: &str| answers.iter().filter(|(_, s)| s.starts_with(&format!("HTTP/1.1 {code}"))).count();
    let (ok, full) = (count("200"), count("503"));
    (answers.into_iter().map(|(s, _)| s).collect(), ok, full)
}

/// Closed pages give their slots back: 40 streams on a server of 32 get 32
/// 200s and 8 503s; once all are closed, with no save between, a new one
/// gets 200 within 2 s, and so do 32 fresh ones (and a 33rd gets 503).
#[test]
fn watch_frees_the_slots_of_closed_event_streams() {
    let dir = scratch("slots");
    let scene = dir.join("scene.ron");
    save(&scene, &watched_scene(0.5));
    let watch = Watch::start(&scene);
    let address = watch.url.trim_start_matches("http://").trim_end_matches('/').to_owned();
    let (streams, ok, full) = open_many(&address, MAX_STREAMS + 8);
    assert_eq!((ok, full), (MAX_STREAMS, 8));
    drop(streams);

    let started = Instant::now();
    let (first, status) = open_events(&address);
    let waited = started.elapsed();
    assert_eq!(status, "HTTP/1.1 200 OK");
    assert!(waited < Duration::from_secs(2), "a slot came free after {waited:?}");
    eprintln!("a new stream after 40 closed: 200 in {:.1} ms", waited.as_secs_f64() * 1e3);
    drop(first);

    let (streams, ok, full) = open_many(&address, MAX_STREAMS + 1);
    assert_eq!((ok, full), (MAX_STREAMS, 1), "32 fresh streams, then one too many");
    drop(streams);
}

/// The thread count and VmRSS of a process, from /proc.
fn threads_and_rss(pid: u32) -> (u64, u64) {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let field = |name: &str| {
        let line = status.lines().find(|l| l.starts_with(name)).unwrap();
        line.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap()
    };
    (field("Threads:"), field("VmRSS:"))
}

/// The server's threads and memory around the load of
/// [`watch_frees_the_slots_of_closed_event_streams`], printed (Linux):
/// `cargo test --release --test browser watch_threads_and_memory -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement, printed"]
fn watch_threads_and_memory_after_a_load() {
    let dir = scratch("load");
    let scene = dir.join("scene.ron");
    save(&scene, &watched_scene(0.5));
    let watch = Watch::start(&scene);
    let pid = watch.child.id();
    let address = watch.url.trim_start_matches("http://").trim_end_matches('/').to_owned();
    let report = |when: &str| {
        let (threads, rss) = threads_and_rss(pid);
        eprintln!("{when}: {threads} threads, VmRSS {rss} kB");
    };
    report("started");
    let (streams, _, _) = open_many(&address, MAX_STREAMS + 8);
    report("40 streams open (32 served)");
    drop(streams);
    std::thread::sleep(Duration::from_millis(200));
    report("all closed, 200 ms later");
    let (first, _) = open_events(&address);
    std::thread::sleep(Duration::from_millis(200));
    report("one new stream (the closed ones probed)");
    drop(first);
    for round in 1..=5 {
        let (streams, _, _) = open_many(&address, MAX_STREAMS + 8);
        drop(streams);
        let (first, _) = open_events(&address);
        drop(first);
        report(&format!("after round {round} more of 40"));
    }
    std::thread::sleep(Duration::from_secs(12));
    report("12 s idle");
}
