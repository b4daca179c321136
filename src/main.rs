//! The `quadray` command. Exit codes: 0 ok, 1 runtime failure (no adapter,
//! device lost, I/O, a compiler bug), 2 bad input (scene, shader file,
//! flags, a user's templates).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Args::parse();
    match cli::run(args) {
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
