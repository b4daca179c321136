//! `quadray watch`: the scene's page on 127.0.0.1, recompiled on every save
//! and pushed to every open page as a server-sent event.
//!
//! The server answers GET for `/` (the page of the last good compile) and
//! `/events` (the event stream) and nothing else: no file is ever read
//! from a URL. A broken save is pushed as its diagnostic, the text `check`
//! prints, and the page keeps the last good picture; a scene broken from
//! the start is served as its diagnostic until a save compiles.
//!
//! Each open event stream holds one of [`MAX_CLIENTS`] slots, given up when
//! its thread ends: when a write to its page fails, or when a new page
//! finds every slot taken and the streams are probed for closed pages.

use super::compile::{page, page_data};
use super::{Failure, SceneOverrides, compile_scene_with};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct WatchArgs {
    /// The scene file (.ron).
    pub scene: PathBuf,
    /// The port on 127.0.0.1 to serve on; 0 picks a free one.
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Open the page in the system's browser.
    #[arg(long)]
    pub open: bool,
    /// Send no draft: every edit waits for its fully baked pipeline (by
    /// default an edit of colours, material factors, lights or the camera's
    /// direction is drawn first with a pipeline that reads them from a
    /// uniform, which the page has already).
    #[arg(long)]
    pub no_draft: bool,
    #[command(flatten)]
    pub overrides: SceneOverrides,
}

/// Rows of a draft's `qr_values` at most (16 bytes each, in WebGPU's
/// default 64 KiB uniform binding); a scene with more gets no draft.
const MAX_VALUES: usize = 4096;
/// Open event streams at most; another gets 503.
const MAX_CLIENTS: usize = 32;
/// The longest request target the server reads; a longer one gets 414.
const MAX_URL: usize = 2048;
/// Saves closer together than this are one edit (editors write in steps).
const SETTLE: Duration = Duration::from_millis(40);
/// A comment line on idle streams, so a closed page is noticed.
const KEEP_ALIVE: Duration = Duration::from_secs(15);
/// The comment a stream writes when probed; pages ignore it.
const PROBE: &str = ": probe\n\n";
/// Between a probe's two writes: the first write to a socket its peer has
/// closed succeeds, and the peer's reset fails the second.
const PROBE_GAP: Duration = Duration::from_millis(5);
/// The longest a new page waits for probed streams to answer before 503.
const PROBE_WAIT: Duration = Duration::from_millis(500);

/// What the pages are told: the last compile's event, and the page of the
/// last good one.
struct Current {
    /// `event: scene` (the page data) or `event: diagnostic`, as sent.
    event: String,
    /// The HTML served at `/`.
    page: String,
}

struct Shared {
    current: Mutex<Current>,
    clients: Mutex<Vec<Client>>,
}

impl Shared {
    /// The open streams, locked.
    fn clients(&self) -> Result<MutexGuard<'_, Vec<Client>>, Failure> {
        self.clients.lock().map_err(|_| Failure::runtime("watch state poisoned"))
    }
}

/// What a stream's thread is told.
enum Message {
    /// An event to send.
    Event(String),
    /// Write [`PROBE`] twice; the sender is dropped once that is done, or
    /// after the stream, its page gone, has given up its slot.
    Probe(Sender<()>),
}

/// An open event stream: its slot in [`Shared::clients`].
struct Client {
    id: u64,
    messages: Sender<Message>,
}

/// A stream thread's hold on its slot, given up when dropped.
struct Slot {
    shared: Arc<Shared>,
    id: u64,
}

impl Drop for Slot {
    fn drop(&mut self) {
        if let Ok(mut clients) = self.shared.clients.lock() {
            clients.retain(|client| client.id != self.id);
        }
    }
}

pub fn run(args: WatchArgs) -> Result<(), Failure> {
    // A scene or templates folder that cannot be read fails at once; a
    // scene that does not compile is served as its diagnostic, to be fixed.
    super::read_input(&args.scene)?;
    if let Some(dir) = &args.overrides.templates {
        quadray::codegen::Templates::from_dir(dir).map_err(Failure::bad_input)?;
    }
    let server = tiny_http::Server::http(("127.0.0.1", args.port))
        .map_err(|e| Failure::runtime(format!("cannot serve on 127.0.0.1:{}: {e}", args.port)))?;
    let port = server.server_addr().to_ip().map_or(args.port, |a| a.port());
    let url = format!("http://127.0.0.1:{port}/");

    let mut version = 1;
    let (event, page, broken) = match compiled_event(&args, version) {
        Ok((event, page)) => (event, page, None),
        Err(failure) => {
            let page = diagnostic_page(&args.scene, version, &failure.report)?;
            (diagnostic_event(&args.scene, version, &failure.report), page, Some(failure.report))
        }
    };
    let shared = Arc::new(Shared { current: Mutex::new(Current { event, page }), clients: Mutex::new(Vec::new()) });
    say(&format!("quadray watch: {} at {url} (Ctrl-C stops)", args.scene.display()));
    if let Some(report) = broken {
        let _ = write!(std::io::stderr(), "version {version}: {report}");
    }
    if args.open {
        open_browser(&url);
    }

    let (saves, saved) = mpsc::channel();
    let _watcher = watch_files(&args.scene, args.overrides.templates.as_deref(), saves)?;
    let serving = Arc::clone(&shared);
    std::thread::spawn(move || serve(&server, &serving));

    loop {
        // One edit: the first change, then until changes settle.
        if saved.recv().is_err() {
            return Ok(());
        }
        while saved.recv_timeout(SETTLE).is_ok() {}
        version += 1;
        let started = Instant::now();
        let event = match compiled_event(&args, version) {
            Ok((event, page)) => {
                say(&format!("version {version}: compiled in {:.0} ms", started.elapsed().as_secs_f64() * 1e3));
                shared.current.lock().map_err(|_| Failure::runtime("watch state poisoned"))?.page = page;
                event
            }
            Err(failure) => {
                let _ = write!(std::io::stderr(), "version {version}: {}", failure.report);
                diagnostic_event(&args.scene, version, &failure.report)
            }
        };
        shared.current.lock().map_err(|_| Failure::runtime("watch state poisoned"))?.event = event.clone();
        // A stream whose page is gone has given up its slot (its Slot guard).
        for client in shared.clients()?.iter() {
            let _ = client.messages.send(Message::Event(event.clone()));
        }
    }
}

/// A line on stdout, flushed; a closed stdout does not stop the server.
fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}").and_then(|()| out.flush());
}

/// The scene compiled: its `scene` event and its page.
fn compiled_event(args: &WatchArgs, version: u64) -> Result<(String, String), Failure> {
    let mut data = page_data(&args.scene, &args.overrides)?;
    data.version = version;
    data.watch = true;
    if !args.no_draft {
        let draft = compile_scene_with(&args.scene, &args.overrides, None, false, quadray::passes::Job::Draft)?;
        if draft.shader.values.len() <= MAX_VALUES {
            data.draft = Some(quadray::page::PageShader::new(&draft));
        }
    }
    let json = serde_json::to_string(&data).map_err(Failure::runtime)?;
    Ok((format!("event: scene\ndata: {json}\n\n"), page(&data)?))
}

/// A failed compile's `diagnostic` event: the text `check` prints.
fn diagnostic_event(scene: &Path, version: u64, report: &str) -> String {
    let json = serde_json::json!({ "version": version, "scene": file_name(scene), "text": report });
    format!("event: diagnostic\ndata: {json}\n\n")
}

/// The page of a scene that has not compiled yet: its diagnostic, and the
/// first save that compiles drawn when it comes.
fn diagnostic_page(scene: &Path, version: u64, report: &str) -> Result<String, Failure> {
    let diagnostic =
        quadray::page::PageDiagnostic { scene: file_name(scene), version, text: report.to_owned(), watch: true };
    quadray::page::build_diagnostic(&diagnostic).map_err(Failure::runtime)
}

/// The scene's file name, as the page shows it.
fn file_name(scene: &Path) -> String {
    scene.file_name().map_or_else(|| scene.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// Watches the scene's folder (editors often save by renaming a new file
/// over the old) and the templates folder; sends () for every change to
/// either.
fn watch_files(
    scene: &Path,
    templates: Option<&Path>,
    saves: Sender<()>,
) -> Result<notify::RecommendedWatcher, Failure> {
    use notify::{RecursiveMode, Watcher};
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let scene = absolute(scene);
    let folder = scene.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    let templates = templates.map(absolute);
    let wanted = {
        let (scene, templates) = (scene.clone(), templates.clone());
        move |path: &Path| path == scene || templates.as_ref().is_some_and(|t| path.starts_with(t))
    };
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event
            && !event.kind.is_access()
            && event.paths.iter().any(|p| wanted(p))
        {
            let _ = saves.send(());
        }
    })
    .map_err(|e| Failure::runtime(format!("cannot watch files: {e}")))?;
    let fail = |what: &Path, e: notify::Error| Failure::runtime(format!("cannot watch {}: {e}", what.display()));
    watcher.watch(&folder, RecursiveMode::NonRecursive).map_err(|e| fail(&folder, e))?;
    if let Some(t) = &templates {
        watcher.watch(t, RecursiveMode::Recursive).map_err(|e| fail(t, e))?;
    }
    Ok(watcher)
}

/// Answers requests until the server closes: the page, the event stream,
/// and a refusal for everything else.
fn serve(server: &tiny_http::Server, shared: &Arc<Shared>) {
    for (id, request) in (0u64..).zip(server.incoming_requests()) {
        let refuse = |request: tiny_http::Request, code: u16, why: &str| {
            let _ = request.respond(text_response(code, why));
        };
        if *request.method() != tiny_http::Method::Get {
            let allow = tiny_http::Header::from_bytes("Allow", "GET").expect("a valid header");
            let _ = request.respond(text_response(405, "only GET").with_header(allow));
            continue;
        }
        if request.body_length().is_some_and(|n| n > 0)
            || request.headers().iter().any(|h| h.field.equiv("Transfer-Encoding"))
        {
            refuse(request, 413, "a GET has no body");
            continue;
        }
        if request.url().len() > MAX_URL {
            refuse(request, 414, "request target too long");
            continue;
        }
        let path = request.url().split(['?', '#']).next().unwrap_or("").to_owned();
        match path.as_str() {
            "/" | "/index.html" => {
                let page = match shared.current.lock() {
                    Ok(current) => current.page.clone(),
                    Err(_) => return,
                };
                let response = tiny_http::Response::from_string(page)
                    .with_header(header("Content-Type", "text/html; charset=utf-8"))
                    .with_header(header("Cache-Control", "no-store"));
                let _ = request.respond(response);
            }
            "/events" => match admit(shared, id) {
                Some((slot, first, messages)) => {
                    std::thread::spawn(move || stream(request, first, messages, slot));
                }
                None => refuse(request, 503, "too many open pages"),
            },
            _ => refuse(request, 404, "not found: this server answers / and /events only"),
        }
    }
}

/// A slot for a new event stream (slot `id`), the event it starts with,
/// and where its messages come; None when every slot is held by a live
/// page. A full server first probes its streams, so that those whose pages
/// have closed give up their slots.
fn admit(shared: &Arc<Shared>, id: u64) -> Option<(Slot, String, Receiver<Message>)> {
    if shared.clients.lock().ok()?.len() >= MAX_CLIENTS {
        probe_streams(shared);
    }
    let current = shared.current.lock().ok()?;
    let mut clients = shared.clients.lock().ok()?;
    if clients.len() >= MAX_CLIENTS {
        return None;
    }
    let (messages, received) = mpsc::channel();
    clients.push(Client { id, messages });
    Some((Slot { shared: Arc::clone(shared), id }, current.event.clone(), received))
}

/// Has every stream write a probe, and waits ([`PROBE_WAIT`] at most) until
/// each has written it or given up its slot.
fn probe_streams(shared: &Shared) {
    let (done, all_done) = mpsc::channel::<()>();
    if let Ok(clients) = shared.clients.lock() {
        for client in clients.iter() {
            let _ = client.messages.send(Message::Probe(done.clone()));
        }
    }
    drop(done);
    // Nothing is sent: the wait ends when the last sender is dropped.
    let _ = all_done.recv_timeout(PROBE_WAIT);
}

/// One page's event stream: the current event, then every new one; the
/// slot is given up when the page is gone.
fn stream(request: tiny_http::Request, first: String, messages: Receiver<Message>, slot: Slot) {
    let mut writer = request.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: keep-alive\r\n\r\n";
    let mut send = |text: &str| writer.write_all(text.as_bytes()).and_then(|()| writer.flush()).is_ok();
    if !send(head) || !send(&first) {
        return;
    }
    loop {
        let ok = match messages.recv_timeout(KEEP_ALIVE) {
            Ok(Message::Event(event)) => send(&event),
            Ok(Message::Probe(done)) => {
                let alive = send(PROBE) && {
                    std::thread::sleep(PROBE_GAP);
                    send(PROBE)
                };
                if !alive {
                    // The slot goes before the prober hears that this is done.
                    drop(slot);
                    drop(done);
                    return;
                }
                true
            }
            Err(RecvTimeoutError::Timeout) => send(": keep-alive\n\n"),
            Err(RecvTimeoutError::Disconnected) => return,
        };
        if !ok {
            return;
        }
    }
}

fn header(name: &str, value: &str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name, value).expect("a valid header")
}

fn text_response(code: u16, text: &str) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    tiny_http::Response::from_string(format!("{text}\n"))
        .with_status_code(code)
        .with_header(header("Content-Type", "text/plain; charset=utf-8"))
}

/// Opens a URL in the system's browser; a failure is reported, not fatal.
fn open_browser(url: &str) {
    let program = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(program).arg(url).spawn() {
        eprintln!("warning: could not open a browser ({program}: {e}); open {url} yourself");
    }
}
