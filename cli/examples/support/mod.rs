//! What the examples that time the `quadray` process share.

use std::path::{Path, PathBuf};

/// The `quadray` binary beside the running example
/// (target/release/examples/X → target/release/quadray).
pub fn quadray_binary() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let quadray = exe.parent().and_then(Path::parent).map(|d| d.join("quadray")).ok_or("no target directory")?;
    if !quadray.exists() {
        return Err(format!("{} is missing: run `cargo build --release` first", quadray.display()));
    }
    Ok(quadray)
}

/// The middle value (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
