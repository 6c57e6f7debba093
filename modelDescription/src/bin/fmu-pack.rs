//! Packs the FMUs: `fmu-pack <target-dir> <dist-dir> <generated-dir> [README.md [HEADER.h]]`;
//! `fmu-pack list` prints one line per FMU of the model list:
//! `<cdylib package> <cdylib file> <model identifier>` (what the scripts read).
//!
//! For each model it generates modelDescription.xml and the documentation
//! from the variable table, writes a copy under `<generated-dir>/<id>/` (kept
//! in git, so a change to the table shows in review), and zips
//! `<dist-dir>/<id>.fmu` with entries in a fixed order and fixed timestamps,
//! so two builds give the same bytes. Its `generationDateAndTime` is
//! `SOURCE_DATE_EPOCH`, else the commit date of `HEAD`, else 1980-01-01
//! (`model_description::date`); the copy kept in git carries the fixed
//! 1980-01-01, so it changes only when the table does. `documentation/licenses/` holds the
//! project's licences and those of the crates linked into the binary, listed
//! from `cargo metadata`. Given a README, it also rewrites the variables
//! tables between `<!-- variables:ID -->` and `<!-- /variables:ID -->` (a
//! model without markers has no README table), and given a header path it
//! writes the value-reference constants of every model there.

use model_description::models::{Fmu, all};
use model_description::{date, licenses};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

const TOOL: &str = concat!("hydraulic-servo-fmu fmu-pack ", env!("CARGO_PKG_VERSION"));

fn fail(msg: String) -> ! {
    eprintln!("fmu-pack: error: {msg}");
    std::process::exit(1)
}

fn files(
    fmu: &Fmu,
    lib: &Path,
    meta: &serde_json::Value,
    generated: &str,
) -> Result<Vec<(String, Vec<u8>, u32)>, String> {
    let xml = (fmu.xml)(TOOL, generated).map_err(|e| format!("{}: {e}", fmu.key))?;
    let binary = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let crates = licenses::linked_crates(meta, fmu.package)?;
    let licences = licenses::entries(fmu.model_identifier, &crates);
    let names: Vec<String> = licences.iter().map(|(n, _)| n.clone()).collect();
    let html = (fmu.html)(&fmu.doc, &names).map_err(|e| format!("{}: {e}", fmu.key))?;
    let licence_files = licences
        .into_iter()
        .map(|(name, data)| (format!("documentation/licenses/{name}"), data, 0o644));
    let mut entries = vec![
        ("modelDescription.xml".into(), xml.into_bytes(), 0o644),
        (
            format!("binaries/linux64/{}.so", fmu.model_identifier),
            binary,
            0o755,
        ),
        ("documentation/index.html".into(), html.into_bytes(), 0o644),
        (
            "documentation/variables.md".into(),
            (fmu.markdown)().into_bytes(),
            0o644,
        ),
        (
            "documentation/model.md".into(),
            fmu.notes().as_bytes().to_vec(),
            0o644,
        ),
    ];
    entries.extend(
        fmu.doc
            .attachments
            .iter()
            .map(|(name, data)| (format!("documentation/{name}"), data.to_vec(), 0o644)),
    );
    entries.extend(licence_files);
    Ok(entries)
}

/// Whether a packed entry also goes to the generated copy kept in git: all
/// but the binary, the attachments (kept in git in the model's crate) and
/// the licence texts (their list, licenses/README.md, does).
fn kept_in_git(name: &str) -> bool {
    !name.starts_with("binaries/")
        && !name.starts_with("documentation/figures/")
        && !name.starts_with("documentation/reference/")
        && (!name.starts_with("documentation/licenses/")
            || name == "documentation/licenses/README.md")
}

fn zip_to(path: &Path, entries: &[(String, Vec<u8>, u32)]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut z = ZipWriter::new(file);
    for (name, data, mode) in entries {
        let opts = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(*mode);
        z.start_file(name.as_str(), opts)
            .map_err(|e| e.to_string())?;
        z.write_all(data).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(())
}

fn main() {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    if args.len() == 1 && args[0] == Path::new("list") {
        for fmu in all() {
            println!("{} {} {}", fmu.package, fmu.cargo_lib, fmu.model_identifier);
        }
        return;
    }
    let (target, dist, generated, readme, header) = match args.as_slice() {
        [t, d, g] => (t, d, g, None, None),
        [t, d, g, r] => (t, d, g, Some(r), None),
        [t, d, g, r, h] => (t, d, g, Some(r), Some(h)),
        _ => fail(
            "usage: fmu-pack list | fmu-pack <target-dir> <dist-dir> <generated-dir> \
             [README.md [HEADER.h]]"
                .into(),
        ),
    };
    if let Some(h) = header {
        let enums: Vec<String> = all().iter().map(|f| (f.vr_enum)()).collect();
        let text = model_description::header::value_references_h(&enums);
        std::fs::write(h, text).unwrap_or_else(|e| fail(format!("{}: {e}", h.display())));
    }
    std::fs::create_dir_all(dist).unwrap_or_else(|e| fail(format!("{}: {e}", dist.display())));
    let meta = licenses::metadata().unwrap_or_else(|e| fail(e));
    let generated_at = date::generation_date().unwrap_or_else(|e| fail(e));
    for fmu in all() {
        let lib = target.join(&fmu.cargo_lib);
        if !lib.is_file() {
            fail(format!(
                "{} is missing: build it first (cargo build --release)",
                lib.display()
            ));
        }
        let entries = files(&fmu, &lib, &meta, &generated_at).unwrap_or_else(|e| fail(e));
        let out = dist.join(format!("{}.fmu", fmu.model_identifier));
        zip_to(&out, &entries).unwrap_or_else(|e| fail(e));
        let dir = generated.join(fmu.model_identifier);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| fail(e.to_string()));
        for (name, data, _) in entries.iter().filter(|(n, ..)| kept_in_git(n)) {
            let p = dir.join(name.trim_start_matches("documentation/"));
            let fixed_date;
            let data = if name == "modelDescription.xml" {
                fixed_date = (fmu.xml)(TOOL, date::FALLBACK).unwrap_or_else(|e| fail(e));
                fixed_date.as_bytes()
            } else {
                data.as_slice()
            };
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent).unwrap_or_else(|e| fail(e.to_string()));
            }
            std::fs::write(&p, data).unwrap_or_else(|e| fail(format!("{}: {e}", p.display())));
        }
        println!("fmu-pack: wrote {}", out.display());
        if let Some(readme) = readme {
            splice_readme(readme, fmu.model_identifier, &(fmu.markdown)())
                .unwrap_or_else(|e| fail(e));
        }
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
