//! The `quadray` command. Exit codes: 0 ok, 1 runtime failure (no adapter,
//! device lost, I/O, a compiler bug), 2 bad input (scene, shader file,
//! flags, a user's templates).

mod commands;
mod plot;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_mesa();
    let args = commands::Args::parse();
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprint!("{}", failure.report);
            if !failure.report.ends_with('\n') {
                eprintln!();
            }
            ExitCode::from(failure.code)
        }
    }
}

/// Mesa's EGL probe prints "XDG_RUNTIME_DIR is invalid or not set" twice
/// from a plain shell, which reads like quadray failing. Give it the
/// temporary folder when the variable names no folder; real errors stay.
fn quiet_mesa() {
    let valid = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if !valid {
        // Safety: the first thing the process does, before any thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}
