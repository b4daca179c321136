//! Headless Chromium driven over the DevTools protocol on a pipe
//! (`--remote-debugging-pipe`: commands on fd 3, replies on fd 4, each
//! message JSON ended by a NUL byte), so no WebSocket client is needed.
//! The browser and its profile folder go away when the value is dropped,
//! also when a test fails.
#![allow(dead_code)]

use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The browser: $CHROMIUM, or Debian's /usr/bin/chromium.
pub fn executable() -> std::path::PathBuf {
    std::env::var_os("CHROMIUM").map_or_else(|| "/usr/bin/chromium".into(), Into::into)
}

/// Whether browser tests may be skipped: only when the person asked to,
/// never under CI.
pub fn available_or_skip() -> bool {
    if executable().exists() {
        return true;
    }
    if std::env::var_os("CI").is_none() && std::env::var_os("QUADRAY_SKIP_BROWSER").is_some() {
        eprintln!("skipping browser test: QUADRAY_SKIP_BROWSER is set and {} is missing", executable().display());
        return false;
    }
    panic!(
        "{} is missing: install it (apt-get install -y chromium), or set QUADRAY_SKIP_BROWSER=1 to skip the browser tests",
        executable().display()
    );
}

pub struct Chromium {
    child: Child,
    commands: std::fs::File,
    replies: Receiver<Value>,
    /// Every event the browser sent (method and params), in order.
    pub events: Arc<Mutex<Vec<Value>>>,
    next_id: u64,
    session: Option<String>,
    profile: std::path::PathBuf,
}

fn pipe() -> (OwnedFd, OwnedFd) {
    let mut fds = [0; 2];
    // SAFETY: pipe2 writes two new descriptors into fds.
    let rc = unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) };
    assert_eq!(rc, 0, "pipe2: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors are new and owned by nobody else.
    unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) }
}

impl Chromium {
    /// Starts headless Chromium with WebGPU on SwiftShader and an empty
    /// profile; no network traffic of its own.
    pub fn launch() -> Self {
        use std::os::fd::AsRawFd;
        static COUNT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let profile = std::env::temp_dir().join(format!(
            "quadray-chromium-{}-{}",
            std::process::id(),
            COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        let (to_read, to_write) = pipe();
        let (from_read, from_write) = pipe();
        let (child_in, child_out) = (to_read.as_raw_fd(), from_write.as_raw_fd());
        let mut command = Command::new(executable());
        command
            .args([
                "--headless=new",
                "--no-sandbox",
                "--enable-unsafe-webgpu",
                "--use-webgpu-adapter=swiftshader",
                "--remote-debugging-pipe",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-quic",
                "--window-size=720,800",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        // SAFETY: only fcntl and dup2, which are async-signal-safe, between fork and exec.
        unsafe {
            command.pre_exec(move || {
                // Copies above 9 first: either end may itself be 3 or 4.
                let (a, b) = (libc::fcntl(child_in, libc::F_DUPFD, 10), libc::fcntl(child_out, libc::F_DUPFD, 10));
                if a < 0 || b < 0 || libc::dup2(a, 3) < 0 || libc::dup2(b, 4) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = command.spawn().unwrap_or_else(|e| panic!("cannot start {}: {e}", executable().display()));
        drop((to_read, from_write));
        let (sender, replies) = mpsc::channel();
        let events = Arc::new(Mutex::new(Vec::new()));
        let seen = Arc::clone(&events);
        let reader = std::fs::File::from(from_read);
        std::thread::spawn(move || {
            let mut reader = BufReader::new(reader);
            let mut message = Vec::new();
            while reader.read_until(0, &mut message).is_ok_and(|n| n > 0) {
                message.pop_if(|b| *b == 0);
                if let Ok(value) = serde_json::from_slice::<Value>(&message) {
                    if value.get("id").is_some() {
                        if sender.send(value).is_err() {
                            return;
                        }
                    } else if let Ok(mut seen) = seen.lock() {
                        seen.push(value);
                    }
                }
                message.clear();
            }
        });
        Self { child, commands: std::fs::File::from(to_write), replies, events, next_id: 1, session: None, profile }
    }

    /// Sends one command (to the attached page, once there is one) and
    /// waits for its reply's result.
    pub fn call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        let id = self.next_id;
        self.next_id += 1;
        let mut message = json!({ "id": id, "method": method, "params": params });
        if let Some(session) = &self.session {
            message["sessionId"] = json!(session);
        }
        let mut bytes = serde_json::to_vec(&message).map_err(|e| e.to_string())?;
        bytes.push(0);
        self.commands.write_all(&bytes).map_err(|e| format!("the browser's pipe: {e}"))?;
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let reply = self.replies.recv_timeout(left).map_err(|_| format!("no reply to {method}"))?;
            if reply["id"] == json!(id) {
                if let Some(error) = reply.get("error") {
                    return Err(format!("{method}: {error}"));
                }
                return Ok(reply["result"].clone());
            }
        }
    }

    /// Opens a URL in a new page and attaches to it.
    pub fn open(&mut self, url: &str) {
        self.session = None;
        let target = self.call("Target.createTarget", json!({ "url": url })).expect("a new page");
        let attached = self
            .call("Target.attachToTarget", json!({ "targetId": target["targetId"], "flatten": true }))
            .expect("attached to the page");
        self.session = attached["sessionId"].as_str().map(str::to_owned);
        self.call("Runtime.enable", json!({})).expect("runtime events");
        self.call("Log.enable", json!({})).expect("log events");
    }

    /// Evaluates a JavaScript expression in the page (awaiting a promise)
    /// and returns its value as JSON.
    pub fn eval(&mut self, expression: &str) -> Result<Value, String> {
        let result = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "awaitPromise": true, "returnByValue": true }),
        )?;
        if let Some(exception) = result.get("exceptionDetails") {
            return Err(format!("{expression}: {exception}"));
        }
        Ok(result["result"]["value"].clone())
    }

    /// Waits until the page's title starts with one of `prefixes`; the title.
    pub fn wait_title(&mut self, prefixes: &[&str], timeout: Duration) -> Result<String, String> {
        let deadline = Instant::now() + timeout;
        loop {
            let title = self.eval("document.title")?.as_str().unwrap_or("").to_owned();
            if prefixes.iter().any(|p| title.starts_with(p)) {
                return Ok(title);
            }
            if Instant::now() > deadline {
                return Err(format!("title still {title:?} after {timeout:?}"));
            }
            std::thread::sleep(Duration::from_millis(25));
        }
    }

    /// The page's `window.quadray.pixels()`: 8-bit RGBA, row-major.
    pub fn pixels(&mut self) -> Vec<u8> {
        let text = self
            .eval(
                "(() => { const p = window.quadray.pixels(); let s = ''; \
                 for (let i = 0; i < p.length; i += 8192) s += String.fromCharCode(...p.subarray(i, i + 8192)); \
                 return btoa(s); })()",
            )
            .expect("the page's pixels");
        base64_decode(text.as_str().expect("a string"))
    }

    /// The page's id view, `window.quadray.ids()`.
    pub fn ids(&mut self) -> Vec<u32> {
        let value = self.eval("window.quadray.ids().then((ids) => Array.from(ids))").expect("the page's ids");
        value.as_array().expect("an array").iter().map(|v| v.as_u64().expect("an id") as u32).collect()
    }

    /// A mouse click on pixel (x, y) of the page's canvas.
    pub fn click_canvas(&mut self, x: u32, y: u32) {
        // The canvas may be drawn scaled: find the pixel's centre on screen.
        let at = self
            .eval(&format!(
                "(() => {{ const c = document.getElementById('quadray'); const b = c.getBoundingClientRect();                  return [b.left + c.clientLeft + ({x} + 0.5) * c.clientWidth / c.width,                  b.top + c.clientTop + ({y} + 0.5) * c.clientHeight / c.height]; }})()"
            ))
            .expect("the canvas");
        let (px, py) = (at[0].as_f64().expect("x"), at[1].as_f64().expect("y"));
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": px, "y": py, "button": "left", "clickCount": 1 }),
            )
            .expect("a click");
        }
    }

    /// A PNG of the page as shown.
    pub fn screenshot(&mut self) -> Vec<u8> {
        let shot = self.call("Page.captureScreenshot", json!({ "format": "png" })).expect("a screenshot");
        base64_decode(shot["data"].as_str().expect("base64"))
    }

    /// The page's console and log lines so far, for a failure's message.
    pub fn log(&self) -> String {
        let events = self.events.lock().expect("events");
        let mut lines = Vec::new();
        for e in events.iter() {
            match e["method"].as_str() {
                Some("Runtime.consoleAPICalled") => lines.push(format!("console: {}", e["params"]["args"])),
                Some("Log.entryAdded") => lines.push(format!("log: {}", e["params"]["entry"]["text"])),
                Some("Runtime.exceptionThrown") => {
                    lines.push(format!("exception: {}", e["params"]["exceptionDetails"]))
                }
                _ => {}
            }
        }
        lines.join("\n")
    }

    /// Exceptions the page threw that nothing caught.
    pub fn exceptions(&self) -> Vec<Value> {
        let events = self.events.lock().expect("events");
        events.iter().filter(|e| e["method"] == "Runtime.exceptionThrown").cloned().collect()
    }
}

impl Drop for Chromium {
    fn drop(&mut self) {
        self.session = None;
        let _ = self.commands.write_all(b"{\"id\":0,\"method\":\"Browser.close\"}\0");
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// Standard base64 (with padding) to bytes.
pub fn base64_decode(text: &str) -> Vec<u8> {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.decode(text).expect("base64")
}
