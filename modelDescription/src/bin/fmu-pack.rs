//! Packs the FMUs: `fmu-pack [--also TRIPLE=DIR]... <target-dir> <dist-dir> <generated-dir>
//! [README.md [HEADER.h]]`; `fmu-pack list` prints one line per FMU of the model list:
//! `<cdylib package> <cdylib file> <model identifier>` (what the scripts read).
//!
//! `<target-dir>` holds the x86-64 Linux cdylibs; each `--also` names another
//! platform's (`model_description::platforms`), with the `fmu-build.txt` that
//! says what built them. For each model it generates modelDescription.xml and
//! the documentation from the variable table, writes a copy under
//! `<generated-dir>/<id>/` (kept in git, so a change to the table shows in
//! review), and zips `<dist-dir>/<id>.fmu` (FMI 2.0: `binaries/linux64/`, and
//! `win64/` if built), `<dist-dir>/aarch64-linux/<id>.fmu` (FMI 2.0, the aarch64
//! binary in `binaries/linux64/`, if built) and `<dist-dir>/fmi3/<id>.fmu` (FMI
//! 3.0: every platform built, `binaries/x86_64-linux/` and so on; its XML is
//! kept as `modelDescription-fmi3.xml`), all with the same documentation,
//! with entries in a fixed order and fixed timestamps, so two builds give
//! the same bytes. `documentation/binaries.md` says what built each binary.
//! Its `generationDateAndTime` is
//! `SOURCE_DATE_EPOCH`, else the commit date of `HEAD`, else 1980-01-01
//! (`model_description::date`); the copy kept in git carries the fixed
//! 1980-01-01, so it changes only when the table does. `documentation/licenses/` holds the
//! project's licences and those of the crates linked into the binaries of
//! every platform, listed from `cargo metadata`. Given a README, it also rewrites the variables
//! tables between `<!-- variables:ID -->` and `<!-- /variables:ID -->` (a
//! model without markers has no README table), and given a header path it
//! writes the value-reference constants of every model there.

use model_description::models::{Fmu, all};
use model_description::{Fmi, date, licenses, platforms};
use platforms::Platform;
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

const TOOL: &str = concat!("hydraulic-servo-fmu fmu-pack ", env!("CARGO_PKG_VERSION"));

fn fail(msg: String) -> ! {
    eprintln!("fmu-pack: error: {msg}");
    std::process::exit(1)
}

/// What differs between a model's FMI 2.0 and FMI 3.0 archives.
struct Version {
    fmi: Fmi,
    /// The name of the XML's copy kept in git, in `<generated-dir>/<id>/`.
    kept_xml: &'static str,
    /// Whether the rest of the generated copy is written (FMI 3.0's
    /// documentation is FMI 2.0's but for the licence entry point).
    kept_docs: bool,
    /// Whether `documentation/licenses/` starts with the entry point
    /// `license.txt` (FMI 3.0, section 2.5).
    licence_entry_point: bool,
}

const V2: Version = Version {
    fmi: Fmi::V2,
    kept_xml: "modelDescription.xml",
    kept_docs: true,
    licence_entry_point: false,
};
const V3: Version = Version {
    fmi: Fmi::V3,
    kept_xml: "modelDescription-fmi3.xml",
    kept_docs: false,
    licence_entry_point: true,
};

/// One platform's built binaries: the folder with the cdylibs, and what built
/// them (its `fmu-build.txt`, if any).
struct Built {
    platform: &'static Platform,
    dir: PathBuf,
    info: String,
}

/// One archive: its folder below the dist folder, its version, and the
/// platforms whose binary it holds, each in the folder the version names.
struct Archive<'a> {
    dir: &'static str,
    version: &'static Version,
    binaries: Vec<(&'static str, &'a Built)>,
    /// Whether its XML and documentation go to the generated copy in git.
    kept: bool,
}

/// The archives of one model: FMI 2.0's main one (linux64, win64), FMI 2.0's
/// aarch64 one, FMI 3.0's one with every platform (see
/// `model_description::platforms`); an archive with no binary is not written.
fn archives(built: &[Built]) -> Vec<Archive<'_>> {
    let mut out = Vec::new();
    for p in &platforms::ALL {
        if !out
            .iter()
            .any(|a: &Archive| a.dir == p.fmi2_dir && a.version.fmi == Fmi::V2)
        {
            out.push(Archive {
                dir: p.fmi2_dir,
                version: &V2,
                binaries: Vec::new(),
                kept: p.fmi2_dir.is_empty(),
            });
        }
    }
    out.push(Archive {
        dir: "fmi3",
        version: &V3,
        binaries: Vec::new(),
        kept: true,
    });
    for b in built {
        for a in out.iter_mut() {
            let folder = match a.version.fmi {
                Fmi::V2 if a.dir == b.platform.fmi2_dir => b.platform.fmi2,
                Fmi::V3 => b.platform.fmi3,
                _ => continue,
            };
            a.binaries.push((folder, b));
        }
    }
    out
}

/// The archive's entries, in order: (name, bytes, Unix mode).
fn files(
    fmu: &Fmu,
    archive: &Archive,
    crates: &[licenses::Crate],
    generated: &str,
) -> Result<Vec<(String, Vec<u8>, u32)>, String> {
    let version = archive.version;
    let xml = (fmu.xml)(version.fmi, TOOL, generated).map_err(|e| format!("{}: {e}", fmu.key))?;
    let mut licences = licenses::entries(fmu.model_identifier, crates);
    if version.licence_entry_point {
        licences.insert(0, licenses::entry_point(fmu.model_identifier));
    }
    let names: Vec<String> = licences.iter().map(|(n, _)| n.clone()).collect();
    let html = (fmu.html)(&fmu.doc, &names).map_err(|e| format!("{}: {e}", fmu.key))?;
    let licence_files = licences
        .into_iter()
        .map(|(name, data)| (format!("documentation/licenses/{name}"), data, 0o644));
    let mut entries = vec![("modelDescription.xml".into(), xml.into_bytes(), 0o644)];
    let mut build_info = format!(
        "# The binaries of {}.fmu\n\nWhat built each binary in `binaries/`, as the build wrote it.\n",
        fmu.model_identifier
    );
    for (folder, b) in &archive.binaries {
        let name = format!(
            "binaries/{folder}/{}{}",
            fmu.model_identifier, b.platform.extension
        );
        let lib = b.dir.join(b.platform.cargo_file(&fmu.cargo_lib));
        let data = std::fs::read(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        build_info.push_str(&format!("\n## `{name}`\n\n{}\n", b.info.trim_end()));
        entries.push((name, data, 0o755));
    }
    entries.extend([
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
        (
            "documentation/binaries.md".into(),
            build_info.into_bytes(),
            0o644,
        ),
    ]);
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
            && name != "documentation/binaries.md"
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
    let mut args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    if args.len() == 1 && args[0] == Path::new("list") {
        for fmu in all() {
            println!("{} {} {}", fmu.package, fmu.cargo_lib, fmu.model_identifier);
        }
        return;
    }
    // --also TRIPLE=DIR: another platform's binaries (scripts/cross.sh).
    let mut others = Vec::new();
    while args.first().is_some_and(|a| a == Path::new("--also")) {
        let spec = args.get(1).map(|a| a.to_string_lossy().into_owned());
        let Some((triple, dir)) = spec.as_deref().and_then(|s| s.split_once('=')) else {
            fail("--also needs TRIPLE=DIR".into())
        };
        let platform = platforms::Platform::of(triple)
            .filter(|p| **p != platforms::X86_64_LINUX)
            .unwrap_or_else(|| {
                fail(format!(
                    "--also: {triple} is not one of the other platforms"
                ))
            });
        others.push((platform, PathBuf::from(dir)));
        args.drain(..2);
    }
    let (target, dist, generated, readme, header) = match args.as_slice() {
        [t, d, g] => (t, d, g, None, None),
        [t, d, g, r] => (t, d, g, Some(r), None),
        [t, d, g, r, h] => (t, d, g, Some(r), Some(h)),
        _ => fail(
            "usage: fmu-pack list | fmu-pack [--also TRIPLE=DIR]... <target-dir> <dist-dir> \
             <generated-dir> [README.md [HEADER.h]]"
                .into(),
        ),
    };
    if let Some(h) = header {
        let enums: Vec<String> = all().iter().map(|f| (f.vr_enum)()).collect();
        let text = model_description::header::value_references_h(&enums);
        std::fs::write(h, text).unwrap_or_else(|e| fail(format!("{}: {e}", h.display())));
    }
    std::fs::create_dir_all(dist).unwrap_or_else(|e| fail(format!("{}: {e}", dist.display())));
    let built: Vec<Built> = std::iter::once((&platforms::X86_64_LINUX, target.clone()))
        .chain(others)
        .map(|(platform, dir)| {
            let info = std::fs::read_to_string(dir.join("fmu-build.txt"))
                .unwrap_or_else(|_| format!("target: {}\n", platform.triple));
            Built {
                platform,
                dir,
                info,
            }
        })
        .collect();
    // The licences are those of every platform's binary, whichever are built,
    // so that the documentation does not depend on the build machine.
    let metas: Vec<(&str, serde_json::Value)> = platforms::ALL
        .iter()
        .map(|p| {
            (
                p.fmi3,
                licenses::metadata(p.triple).unwrap_or_else(|e| fail(e)),
            )
        })
        .collect();
    let generated_at = date::generation_date().unwrap_or_else(|e| fail(e));
    for fmu in all() {
        for b in &built {
            let lib = b.dir.join(b.platform.cargo_file(&fmu.cargo_lib));
            if !lib.is_file() {
                fail(format!(
                    "{} is missing: build it first ({})",
                    lib.display(),
                    if b.platform == &platforms::X86_64_LINUX {
                        "cargo build --release"
                    } else {
                        "scripts/cross.sh"
                    }
                ));
            }
        }
        let crates = licenses::union(
            metas
                .iter()
                .map(|(p, meta)| {
                    let c = licenses::linked_crates(meta, fmu.package).unwrap_or_else(|e| fail(e));
                    (*p, c)
                })
                .collect(),
        );
        for archive in archives(&built) {
            let out_dir = dist.join(archive.dir);
            let out = out_dir.join(format!("{}.fmu", fmu.model_identifier));
            if archive.binaries.is_empty() {
                // Not built this time: an archive left from an earlier build
                // would hold binaries of other sources.
                if out.is_file() {
                    std::fs::remove_file(&out)
                        .unwrap_or_else(|e| fail(format!("{}: {e}", out.display())));
                    println!(
                        "fmu-pack: removed {} (its platform is not built)",
                        out.display()
                    );
                }
                continue;
            }
            let entries = files(&fmu, &archive, &crates, &generated_at).unwrap_or_else(|e| fail(e));
            std::fs::create_dir_all(&out_dir)
                .unwrap_or_else(|e| fail(format!("{}: {e}", out_dir.display())));
            zip_to(&out, &entries).unwrap_or_else(|e| fail(e));
            if archive.kept {
                keep(generated, &fmu, archive.version, &entries).unwrap_or_else(|e| fail(e));
            }
            let folders: Vec<&str> = archive.binaries.iter().map(|(f, _)| *f).collect();
            println!("fmu-pack: wrote {} ({})", out.display(), folders.join(", "));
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
