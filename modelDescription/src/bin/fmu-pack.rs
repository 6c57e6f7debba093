//! What this workspace's build needs beyond the FMUs themselves (which
//! `cargo fmu build` packs, one model at a time):
//!
//! - `fmu-pack list` prints one line per FMU of the model list:
//!   `<cdylib package> <cdylib file> <model identifier>` (what the scripts read);
//! - `fmu-pack docs README.md HEADER.h` rewrites the README's variables tables
//!   between `<!-- variables:ID -->` and `<!-- /variables:ID -->` (a model
//!   without markers has no README table) and writes the value-reference
//!   constants of every model to the header.

use model_description::models::names;
use std::path::{Path, PathBuf};

fn fail(msg: String) -> ! {
    eprintln!("fmu-pack: error: {msg}");
    std::process::exit(1)
}

fn main() {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    match args.as_slice() {
        [cmd] if cmd == Path::new("list") => {
            for fmu in names() {
                println!("{} {} {}", fmu.package, fmu.cargo_lib, fmu.model_identifier);
            }
        }
        [cmd, readme, header] if cmd == Path::new("docs") => {
            let enums: Vec<String> = names().iter().map(|f| (f.vr_enum)()).collect();
            let text = model_description::header::value_references_h(&enums);
            std::fs::write(header, text)
                .unwrap_or_else(|e| fail(format!("{}: {e}", header.display())));
            for fmu in names() {
                splice_readme(readme, fmu.model_identifier, &(fmu.markdown)())
                    .unwrap_or_else(|e| fail(e));
            }
        }
        _ => fail("usage: fmu-pack list | fmu-pack docs README.md HEADER.h".into()),
    }
}

/// Replaces the text between the README's markers for `id`.
fn splice_readme(path: &Path, id: &str, table: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (open, close) = (
        format!("<!-- variables:{id} -->"),
        format!("<!-- /variables:{id} -->"),
    );
    let (a, b) = match (text.find(&open), text.find(&close)) {
        (Some(a), Some(b)) if a < b => (a, b),
        (None, None) => return Ok(()),
        _ => {
            return Err(format!(
                "{}: markers {open} … {close} incomplete or out of order",
                path.display()
            ));
        }
    };
    let new = format!("{}{open}\n{table}{}", &text[..a], &text[b..]);
    if new != text {
        std::fs::write(path, new).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}
