//! `isorig`: extract a named human skeleton from an OBJ file, or score the
//! methods on a bench folder. Errors go to stderr as one line.

// Tests may unwrap: a failed unwrap is a failed test.
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

mod args;
mod eval;
mod extract;
mod files;
mod materials;
mod rig;
mod score;
mod table;

use std::process::ExitCode;

/// A failed command: its exit code and the one-line message (without the
/// `isorig: ` prefix).
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub message: String,
}

fn main() -> ExitCode {
    files::install_panic_hook();
    let argv: Vec<_> = std::env::args_os().skip(1).collect();
    let result = match args::parse(argv) {
        Err(args::UsageError(msg)) => Err(Failure {
            code: 2,
            message: msg,
        }),
        Ok(args::Command::Help(text)) => {
            print!("{text}");
            Ok(())
        }
        Ok(args::Command::Version) => {
            println!("isorig {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Ok(args::Command::Extract(a)) => extract::run(&a),
        Ok(args::Command::Eval(a)) => eval::run(&a),
        Ok(args::Command::Rig(a)) => rig::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("isorig: {}", f.message.replace('\n', " "));
            ExitCode::from(f.code)
        }
    }
}
