//! `cargo fmu check FILE.fmu...`: whether a packed FMU is whole and
//! consistent. Every fault is named; the exit status is 1 if there is one.
//!
//! - the archive opens and holds `modelDescription.xml`;
//! - the XML keeps the rules of the FMI 2.0 or 3.0 schema that a master
//!   relies on ([`crate::schema`]);
//! - each `binaries/<platform>/` folder holds the binary of every
//!   interface's `modelIdentifier`, with the platform's file extension, and
//!   there is at least one;
//! - each binary exports every function of the version and interfaces
//!   declared ([`crate::exports`]);
//! - the binary for this machine, if the FMU has one, accepts the XML's
//!   `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0) and refuses another
//!   ([`crate::token`]). This loads the binary: check only FMUs you trust.
//!   An FMU without a binary for this machine is checked without this step.

use crate::schema::Description;
use std::io::Read;
use std::path::Path;

/// The entries of an archive, by name.
pub struct Archive {
    pub files: Vec<(String, Vec<u8>)>,
}

impl Archive {
    fn open(path: &Path) -> Result<Archive, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
        let mut z =
            zip::ZipArchive::new(file).map_err(|e| format!("not a whole zip archive: {e}"))?;
        let mut files = Vec::new();
        for i in 0..z.len() {
            let mut f = z
                .by_index(i)
                .map_err(|e| format!("entry {i} of the archive is damaged: {e}"))?;
            if f.is_dir() {
                continue;
            }
            let name = f.name().to_string();
            let mut data = Vec::new();
            f.read_to_end(&mut data)
                .map_err(|e| format!("{name}: damaged in the archive: {e}"))?;
            files.push((name, data));
        }
        Ok(Archive { files })
    }

    pub fn get(&self, name: &str) -> Option<&[u8]> {
        self.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, d)| d.as_slice())
    }
}

/// A platform folder's binary extension, and whether this machine runs it.
fn platform(version: u8, folder: &str) -> Option<(&'static str, bool)> {
    let host = |os: &str, arch: &str| std::env::consts::OS == os && std::env::consts::ARCH == arch;
    Some(match (version, folder) {
        (2, "linux64") => (".so", host("linux", "x86_64") || host("linux", "aarch64")),
        (2, "linux32") => (".so", false),
        (2, "win64") => (".dll", host("windows", "x86_64")),
        (2, "win32") => (".dll", false),
        (2, "darwin64") => (".dylib", host("macos", "x86_64")),
        (3, f) => {
            let (arch, os) = f.split_once('-')?;
            let ext = match os {
                "linux" => ".so",
                "windows" => ".dll",
                "darwin" => ".dylib",
                _ => return None,
            };
            let rust_os = if os == "darwin" { "macos" } else { os };
            (ext, host(rust_os, arch))
        }
        _ => return None,
    })
}

/// Every fault of one FMU.
pub fn faults(path: &Path) -> Vec<String> {
    let archive = match Archive::open(path) {
        Ok(a) => a,
        Err(e) => return vec![e],
    };
    let Some(xml) = archive.get("modelDescription.xml") else {
        return vec!["no modelDescription.xml in the archive".into()];
    };
    let md = match Description::parse(xml) {
        Ok(md) => md,
        Err(e) => return vec![format!("modelDescription.xml: {e}")],
    };
    let mut out: Vec<String> = md
        .faults
        .iter()
        .map(|f| format!("modelDescription.xml: {f}"))
        .collect();
    let mut folders: Vec<&str> = archive
        .files
        .iter()
        .filter_map(|(n, _)| n.strip_prefix("binaries/")?.split_once('/').map(|(f, _)| f))
        .collect();
    folders.sort();
    folders.dedup();
    if folders.is_empty() {
        out.push("no binary: binaries/ holds no platform folder".into());
    }
    let mut host_binary = None;
    for folder in folders {
        let Some((ext, runs_here)) = platform(md.version, folder) else {
            out.push(format!(
                "binaries/{folder}/ is not a platform of FMI {}.0",
                md.version
            ));
            continue;
        };
        for id in md.model_identifiers() {
            let name = format!("binaries/{folder}/{id}{ext}");
            match archive.get(&name) {
                None => out.push(format!(
                    "{name} is missing (the modelIdentifier of the XML, on platform {folder})"
                )),
                Some(bytes) => {
                    out.extend(
                        crate::exports::missing(bytes, &md)
                            .into_iter()
                            .map(|f| format!("{name}: {f}")),
                    );
                    let same_arch = crate::exports::arch(bytes) == Some(std::env::consts::ARCH);
                    if runs_here && same_arch && host_binary.is_none() {
                        host_binary = Some((name, bytes));
                    }
                }
            }
        }
    }
    if let Some((name, bytes)) = host_binary {
        out.extend(
            crate::token::faults(bytes, &md)
                .into_iter()
                .map(|f| format!("{name}: {f}")),
        );
    }
    out
}

pub fn run(files: &[String]) -> i32 {
    if files.is_empty() {
        eprintln!("usage: cargo fmu check FILE.fmu...");
        return 2;
    }
    let mut bad = 0;
    for f in files {
        let path = Path::new(f);
        let found = std::panic::catch_unwind(|| faults(path)).unwrap_or_else(|_| {
            vec!["the checker failed on this file (a bug of cargo fmu)".into()]
        });
        if found.is_empty() {
            crate::say!("cargo fmu check: {f}: ok");
        } else {
            bad += 1;
            for fault in &found {
                eprintln!("cargo fmu check: {f}: {fault}");
            }
        }
    }
    i32::from(bad > 0)
}
