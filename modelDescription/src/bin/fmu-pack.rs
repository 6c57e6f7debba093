//! Packs the FMUs: `fmu-pack <target-dir> <dist-dir> <generated-dir> [README.md [HEADER.h]]`;
//! `fmu-pack list` prints one line per FMU of the model list:
//! `<cdylib package> <cdylib file> <model identifier>` (what the scripts read).
//!
//! For each model it generates modelDescription.xml and the documentation
//! from the variable table, writes a copy under `<generated-dir>/<id>/` (kept
//! in git, so a change to the table shows in review), and zips
//! `<dist-dir>/<id>.fmu` (FMI 2.0, `binaries/linux64/`) and
//! `<dist-dir>/fmi3/<id>.fmu` (FMI 3.0, `binaries/x86_64-linux/`, the same
//! binary and documentation; its XML is kept as `modelDescription-fmi3.xml`)
//! with entries in a fixed order and fixed timestamps, so two builds give
//! the same bytes. Its `generationDateAndTime` is
//! `SOURCE_DATE_EPOCH`, else the commit date of `HEAD`, else 1980-01-01
//! (`model_description::date`); the copy kept in git carries the fixed
//! 1980-01-01, so it changes only when the table does. `documentation/licenses/` holds the
//! project's licences and those of the crates linked into the binary, listed
//! from `cargo metadata`. Given a README, it also rewrites the variables
//! tables between `<!-- variables:ID -->` and `<!-- /variables:ID -->` (a
//! model without markers has no README table), and given a header path it
//! writes the value-reference constants of every model there.

use model_description::models::{Fmu, all};
use model_description::{Fmi, date, licenses};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

const TOOL: &str = concat!("hydraulic-servo-fmu fmu-pack ", env!("CARGO_PKG_VERSION"));

fn fail(msg: String) -> ! {
    eprintln!("fmu-pack: error: {msg}");
    std::process::exit(1)
}

/// What differs between a model's FMI 2.0 and FMI 3.0 archive.
struct Version {
    /// The archive's directory below the dist directory.
    dir: &'static str,
    /// The binary's directory in the archive: the platform, as the version names it.
    binaries: &'static str,
    fmi: Fmi,
    /// The name of the XML's copy kept in git, in `<generated-dir>/<id>/`.
    kept_xml: &'static str,
    /// Whether the rest of the generated copy is written (FMI 3.0's
    /// documentation is FMI 2.0's but for the binary's path in the licence list).
    kept_docs: bool,
    /// Whether `documentation/licenses/` starts with the entry point
    /// `license.txt` (FMI 3.0, section 2.5).
    licence_entry_point: bool,
}

const VERSIONS: [Version; 2] = [
    Version {
        dir: "",
        binaries: "binaries/linux64",
        fmi: Fmi::V2,
        kept_xml: "modelDescription.xml",
        kept_docs: true,
        licence_entry_point: false,
    },
    Version {
        dir: "fmi3",
        binaries: "binaries/x86_64-linux",
        fmi: Fmi::V3,
        kept_xml: "modelDescription-fmi3.xml",
        kept_docs: false,
        licence_entry_point: true,
    },
];

/// The archive's entries, in order: (name, bytes, Unix mode).
fn files(
    fmu: &Fmu,
    version: &Version,
    binary: &[u8],
    crates: &[licenses::Crate],
    generated: &str,
) -> Result<Vec<(String, Vec<u8>, u32)>, String> {
    let xml = (fmu.xml)(version.fmi, TOOL, generated).map_err(|e| format!("{}: {e}", fmu.key))?;
    let so = format!("{}/{}.so", version.binaries, fmu.model_identifier);
    let mut licences = licenses::entries(fmu.model_identifier, &so, crates);
    if version.licence_entry_point {
        licences.insert(0, licenses::entry_point(fmu.model_identifier, &so));
    }
    let names: Vec<String> = licences.iter().map(|(n, _)| n.clone()).collect();
    let html = (fmu.html)(&fmu.doc, &names).map_err(|e| format!("{}: {e}", fmu.key))?;
    let licence_files = licences
        .into_iter()
        .map(|(name, data)| (format!("documentation/licenses/{name}"), data, 0o644));
    let mut entries = vec![
        ("modelDescription.xml".into(), xml.into_bytes(), 0o644),
        (so, binary.to_vec(), 0o755),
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

/// Whether a packed entry also goes to the generated copy kept in git: the
/// XML, and if the version keeps its documentation, all but the binary, the
/// attachments (kept in git in the model's crate) and the licence texts
/// (their list, licenses/README.md, is kept).
fn kept_in_git(version: &Version, name: &str) -> bool {
    name == "modelDescription.xml"
        || (version.kept_docs
            && !name.starts_with("binaries/")
            && !name.starts_with("documentation/figures/")
            && !name.starts_with("documentation/reference/")
            && (!name.starts_with("documentation/licenses/")
                || name == "documentation/licenses/README.md"))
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
        let binary =
            std::fs::read(&lib).unwrap_or_else(|e| fail(format!("{}: {e}", lib.display())));
        let crates = licenses::linked_crates(&meta, fmu.package).unwrap_or_else(|e| fail(e));
        for version in &VERSIONS {
            let entries =
                files(&fmu, version, &binary, &crates, &generated_at).unwrap_or_else(|e| fail(e));
            let out_dir = dist.join(version.dir);
            std::fs::create_dir_all(&out_dir)
                .unwrap_or_else(|e| fail(format!("{}: {e}", out_dir.display())));
            let out = out_dir.join(format!("{}.fmu", fmu.model_identifier));
            zip_to(&out, &entries).unwrap_or_else(|e| fail(e));
            keep(generated, &fmu, version, &entries).unwrap_or_else(|e| fail(e));
            println!("fmu-pack: wrote {}", out.display());
        }
        if let Some(readme) = readme {
            splice_readme(readme, fmu.model_identifier, &(fmu.markdown)())
                .unwrap_or_else(|e| fail(e));
        }
    }
}

/// Writes the version's generated copy under `<generated>/<id>/`, the XML
/// with the fixed date [`date::FALLBACK`].
fn keep(
    generated: &Path,
    fmu: &Fmu,
    version: &Version,
    entries: &[(String, Vec<u8>, u32)],
) -> Result<(), String> {
    let dir = generated.join(fmu.model_identifier);
    for (name, data, _) in entries.iter().filter(|(n, ..)| kept_in_git(version, n)) {
        let (p, data) = if name == "modelDescription.xml" {
            let xml = (fmu.xml)(version.fmi, TOOL, date::FALLBACK)?;
            (dir.join(version.kept_xml), xml.into_bytes())
        } else {
            (
                dir.join(name.trim_start_matches("documentation/")),
                data.clone(),
            )
        };
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        std::fs::write(&p, data).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(())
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
