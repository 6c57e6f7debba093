//! Packs one model's FMUs: for each FMI version asked for, the archives of
//! [`crate::platforms`] (FMI 2.0: `<out>/<id>.fmu` with `linux64/` and
//! `win64/`, `<out>/aarch64-linux/<id>.fmu`; FMI 3.0: `<out>/fmi3/<id>.fmu`
//! with every platform), each with modelDescription.xml, the documentation
//! generated from the table and the crate's notes, and the licences of the
//! model and of every crate linked into its binaries. Entries come in a fixed
//! order with fixed timestamps, so two builds give the same bytes.
//! `cargo fmu build` runs this, in a small program linked with the model.

use crate::fmu::{Doc, Fmu};
use crate::identity::Identity;
use crate::platforms::{self, Platform};
use crate::{Fmi, date, licenses};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// What differs between a model's FMI 2.0 and FMI 3.0 archives.
struct Version {
    fmi: Fmi,
    /// The name of the XML's copy kept for review, in `<keep>/<id>/`.
    kept_xml: &'static str,
    /// Whether the rest of the kept copy is written (FMI 3.0's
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

/// One platform's built binary, and what built it.
pub struct Built {
    pub platform: &'static Platform,
    pub file: PathBuf,
    /// What built it, shipped in documentation/binaries.md.
    pub info: String,
}

/// What to pack, and where.
pub struct Request {
    pub fmu: Fmu,
    pub identity: Identity,
    /// The licences' source: the crates linked on each platform (FMI 3.0
    /// name, crates), all platforms, whichever are built.
    pub crates: Vec<licenses::Crate>,
    pub binaries: Vec<Built>,
    pub versions: Vec<Fmi>,
    pub out: PathBuf,
    /// A folder for a copy of the XML and the documentation, kept in git
    /// by projects that review them (`<keep>/<id>/`).
    pub keep: Option<PathBuf>,
    pub tool: String,
    pub date: String,
}

/// One archive: its folder below the out folder, its version, and the
/// platforms whose binary it holds, each in the folder the version names.
struct Archive<'a> {
    dir: &'static str,
    version: &'static Version,
    binaries: Vec<(&'static str, &'a Built)>,
    /// Whether its XML and documentation go to the kept copy.
    kept: bool,
}

/// The archives of one model for the versions asked for; an archive with
/// no binary is not written.
fn archives<'a>(built: &'a [Built], versions: &[Fmi]) -> Vec<Archive<'a>> {
    let mut out = Vec::new();
    if versions.contains(&Fmi::V2) {
        for p in &platforms::ALL {
            if !out.iter().any(|a: &Archive| a.dir == p.fmi2_dir) {
                out.push(Archive {
                    dir: p.fmi2_dir,
                    version: &V2,
                    binaries: Vec::new(),
                    kept: p.fmi2_dir.is_empty(),
                });
            }
        }
    }
    if versions.contains(&Fmi::V3) {
        out.push(Archive {
            dir: "fmi3",
            version: &V3,
            binaries: Vec::new(),
            kept: true,
        });
    }
    // Each archive lists its binaries in the order of `platforms::ALL`.
    let mut built: Vec<&Built> = built.iter().collect();
    built.sort_by_key(|b| platforms::ALL.iter().position(|p| p == b.platform));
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

type Entry = (String, Vec<u8>, u32);

/// The archive's entries, in order: (name, bytes, Unix mode).
fn files(req: &Request, archive: &Archive) -> Result<Vec<Entry>, String> {
    let (fmu, id) = (&req.fmu, &req.identity);
    let version = archive.version;
    let xml = (fmu.xml)(version.fmi, id, &req.tool, &req.date)?;
    let mut licences = licenses::entries(fmu.model_identifier, id, &req.crates);
    if version.licence_entry_point {
        licences.insert(0, licenses::entry_point(fmu.model_identifier, id));
    }
    let names: Vec<String> = licences.iter().map(|(n, _)| n.clone()).collect();
    let html = (fmu.html)(&fmu.doc, id, &names, version.fmi)?;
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
        let data = std::fs::read(&b.file).map_err(|e| format!("{}: {e}", b.file.display()))?;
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
            fmu.doc.notes_for(version.fmi)?.into_bytes(),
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
            .map(|(name, data)| (format!("documentation/{name}"), data.clone(), 0o644)),
    );
    entries.extend(licence_files);
    Ok(entries)
}

/// Whether a packed entry also goes to the kept copy: the XML, and if the
/// version keeps its documentation, all but the binaries, the attachments
/// (in the model's crate already) and the licence texts (their list,
/// licenses/README.md, is kept).
fn kept(version: &Version, name: &str, doc: &Doc) -> bool {
    let attachment = name
        .strip_prefix("documentation/")
        .is_some_and(|n| doc.attachments.iter().any(|(a, _)| a == n));
    name == "modelDescription.xml"
        || (version.kept_docs
            && !name.starts_with("binaries/")
            && name != "documentation/binaries.md"
            && !attachment
            && (!name.starts_with("documentation/licenses/")
                || name == "documentation/licenses/README.md"))
}

fn zip_to(path: &Path, entries: &[Entry]) -> Result<(), String> {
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

/// Writes the archives; returns a line per archive written or removed.
pub fn pack(req: &Request) -> Result<Vec<String>, String> {
    let mut said = Vec::new();
    let id = req.fmu.model_identifier;
    for archive in archives(&req.binaries, &req.versions) {
        let out_dir = req.out.join(archive.dir);
        let out = out_dir.join(format!("{id}.fmu"));
        if archive.binaries.is_empty() {
            // Not built this time: an archive left from an earlier build
            // would hold binaries of other sources.
            if out.is_file() {
                std::fs::remove_file(&out).map_err(|e| format!("{}: {e}", out.display()))?;
                said.push(format!(
                    "removed {} (its platform is not built)",
                    out.display()
                ));
            }
            continue;
        }
        let entries = files(req, &archive)?;
        std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
        zip_to(&out, &entries)?;
        if let Some(keep_dir) = req.keep.as_deref().filter(|_| archive.kept) {
            keep(keep_dir, req, archive.version, &entries)?;
        }
        let folders: Vec<&str> = archive.binaries.iter().map(|(f, _)| *f).collect();
        said.push(format!("wrote {} ({})", out.display(), folders.join(", ")));
    }
    Ok(said)
}

/// Writes the version's kept copy under `<keep>/<id>/`, the XML with the
/// fixed date [`date::FALLBACK`], so it changes only when the table does.
fn keep(dir: &Path, req: &Request, version: &Version, entries: &[Entry]) -> Result<(), String> {
    let fmu = &req.fmu;
    let dir = dir.join(fmu.model_identifier);
    for (name, data, _) in entries.iter().filter(|(n, ..)| kept(version, n, &fmu.doc)) {
        let (p, data) = if name == "modelDescription.xml" {
            let xml = (fmu.xml)(version.fmi, &req.identity, &req.tool, date::FALLBACK)?;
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
