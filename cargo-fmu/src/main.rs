//! `cargo fmu`: export a Rust model on `fmi-layer` as FMI 2.0 and 3.0 FMUs.
//!
//! - `cargo fmu new PATH [--name NAME]`: a model crate to start from;
//! - `cargo fmu build [--manifest-path PATH] [--package NAME] [--fmi 2|3|both]
//!   [--target TRIPLE]... [--out DIR]`: the model's cdylib, then its FMUs;
//! - `cargo fmu check FILE.fmu...`: a packed FMU's XML, binaries and token.

/// `println!` that ignores a closed standard output (`cargo fmu help | head`).
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod args;
mod build;
mod check;
mod exports;
mod new;
mod schema;
mod token;

use args::Args;

const USAGE: &str = "\
usage: cargo fmu new PATH [--name NAME]
       cargo fmu build [--manifest-path PATH] [--package NAME] [--fmi 2|3|both]
                       [--target TRIPLE]... [--out DIR] [--glibc VERSION]
                       [--binaries TRIPLE=DIR]... [--keep DIR]
       cargo fmu check FILE.fmu...
(`cargo fmu help` for what each does)";

const HELP: &str = "\
cargo fmu new PATH [--name NAME]
    Writes a model crate at PATH (a mass-spring-damper with Co-Simulation and
    Model Exchange, a test of its physics, the variable table's check as a test,
    a README), depending on the fmi-layer of the checkout this tool was built from.

cargo fmu build [options]
    Builds the model's cdylib (cargo build --release --lib) and packs its FMUs,
    FMI 2.0 and 3.0, into the out folder: <out>/<id>.fmu (FMI 2.0: linux64,
    win64), <out>/aarch64-linux/<id>.fmu (FMI 2.0 for aarch64 Linux) and
    <out>/fmi3/<id>.fmu (FMI 3.0, every platform built).
      --manifest-path PATH   the model crate's Cargo.toml (default: ./Cargo.toml)
      --package NAME         the cdylib package in a workspace of several
      --fmi 2|3|both         the versions to pack (default both)
      --target TRIPLE        a target to build for, repeatable (default: the host's);
                             x86_64-unknown-linux-gnu, aarch64-unknown-linux-gnu,
                             x86_64-pc-windows-gnu
      --out DIR              where the FMUs go (default: <target dir>/fmu)
      --glibc VERSION        link Linux targets with cargo-zigbuild against this
                             glibc's symbol versions (e.g. 2.17)
      --binaries TRIPLE=DIR  take that target's binary, built already, from DIR
                             (with its fmu-build.txt, if any) instead of building
      --keep DIR             also write the XML and documentation to DIR/<id>/, for
                             review in version control

cargo fmu check FILE.fmu...
    Checks each FMU: the archive, modelDescription.xml against the rules of the
    FMI schema, a binary for each declared platform, every FMI function exported,
    and that the binary for this machine accepts the XML's guid (instantiation
    token) and refuses another. Names every fault; exits 1 if there is one.";

fn main() {
    let mut argv: Vec<String> = std::env::args().skip(1).collect();
    // As a cargo subcommand, cargo passes "fmu" first.
    if argv.first().map(String::as_str) == Some("fmu") {
        argv.remove(0);
    }
    let code = match argv.first().map(String::as_str) {
        Some("new") => run(new::run(Args::new(&argv[1..]))),
        Some("build") => run(build::run(Args::new(&argv[1..]))),
        Some("check") => check::run(&argv[1..]),
        Some("help" | "--help" | "-h") => {
            crate::say!("{HELP}");
            0
        }
        _ => {
            eprintln!("{USAGE}");
            2
        }
    };
    std::process::exit(code);
}

fn run(r: Result<(), String>) -> i32 {
    match r {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("cargo fmu: error: {e}");
            1
        }
    }
}
