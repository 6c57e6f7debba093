//! The licences shipped in each FMU's `documentation/licenses/`: the
//! model's own (its crate's, [`Identity`]), and those of every crate statically linked into the FMU's
//! binary, found from `cargo metadata` (the cdylib's dependency graph,
//! normal dependencies only, proc-macros left out since they run at build
//! time and are not linked).

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

use crate::identity::Identity;

/// One linked crate from outside this workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct Crate {
    pub name: String,
    pub version: String,
    pub license: String,
    pub repository: String,
    /// (file name, text) of the licence files in the crate's source.
    pub files: Vec<(String, Vec<u8>)>,
    /// The platforms (FMI 3.0 names) whose binary links it, if not all.
    pub only_on: Vec<String>,
}

/// The crates of every platform's binary: (platform, its crates) in, one
/// list out, each crate once, marked with its platforms where not all link it.
pub fn union(per_platform: Vec<(&str, Vec<Crate>)>) -> Vec<Crate> {
    let n = per_platform.len();
    let mut all: BTreeMap<(String, String), (Crate, Vec<String>)> = BTreeMap::new();
    for (platform, crates) in per_platform {
        for c in crates {
            let key = (c.name.clone(), c.version.clone());
            all.entry(key)
                .or_insert_with(|| (c, Vec::new()))
                .1
                .push(platform.into());
        }
    }
    all.into_values()
        .map(|(mut c, on)| {
            c.only_on = if on.len() < n { on } else { Vec::new() };
            c
        })
        .collect()
}

/// The `cargo metadata` of the workspace of `manifest` (a `Cargo.toml`),
/// restricted to one platform of the FMUs' binaries (a target triple).
pub fn metadata(manifest: &Path, platform: &str) -> Result<Value, String> {
    run_metadata(manifest, &["--filter-platform", platform])
}

fn run_metadata(manifest: &Path, more: &[&str]) -> Result<Value, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1"])
        .args(more)
        .arg("--manifest-path")
        .arg(manifest)
        .output()
        .map_err(|e| format!("cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))
}

/// The `cargo metadata` of the workspace of `manifest`, for every platform.
pub fn metadata_all(manifest: &Path) -> Result<Value, String> {
    run_metadata(manifest, &[])
}

fn str_of<'a>(v: &'a Value, key: &str) -> &'a str {
    v.get(key).and_then(Value::as_str).unwrap_or("")
}

fn is_proc_macro(pkg: &Value) -> bool {
    pkg["targets"].as_array().into_iter().flatten().any(|t| {
        t["kind"]
            .as_array()
            .into_iter()
            .flatten()
            .any(|k| k == "proc-macro")
    })
}

/// Whether a resolve-graph edge is a normal (not dev, not build) dependency.
fn is_normal(dep: &Value) -> bool {
    dep["dep_kinds"]
        .as_array()
        .into_iter()
        .flatten()
        .any(|k| k["kind"].is_null())
}

/// The optional dependencies (by package name) that `node`'s enabled
/// features switch on: an implicit feature named after the dependency,
/// `dep:name`, or `name/feature` (not the weak `name?/feature`).
fn activated_optional(pkg: &Value, node: &Value) -> BTreeSet<String> {
    let enabled: Vec<&str> = node["features"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    let mut on: BTreeSet<String> = enabled.iter().map(|f| f.to_string()).collect();
    for f in &enabled {
        for item in pkg["features"][*f].as_array().into_iter().flatten() {
            let item = item.as_str().unwrap_or("");
            if let Some(dep) = item.strip_prefix("dep:") {
                on.insert(dep.into());
            } else if let Some((dep, _)) = item.split_once('/').filter(|(d, _)| !d.ends_with('?')) {
                on.insert(dep.into());
            }
        }
    }
    // Map dependency names (renames included) to package names.
    let mut out = BTreeSet::new();
    for d in pkg["dependencies"].as_array().into_iter().flatten() {
        let local = d["rename"].as_str().unwrap_or(str_of(d, "name"));
        if d["optional"].as_bool() == Some(true) && on.contains(local) {
            out.insert(str_of(d, "name").to_string());
        }
    }
    out
}

/// Whether `pkg` always (non-optionally) depends on package `name`.
fn required(pkg: &Value, name: &str) -> bool {
    pkg["dependencies"]
        .as_array()
        .into_iter()
        .flatten()
        .any(|d| str_of(d, "name") == name && d["kind"].is_null() && d["optional"] != true)
}

/// Licence files of a crate: LICENSE*, LICENCE*, COPYING*, NOTICE* and the
/// manifest's `license-file`, sorted by name.
fn licence_files(pkg: &Value) -> Result<Vec<(String, Vec<u8>)>, String> {
    let manifest = Path::new(str_of(pkg, "manifest_path"));
    let dir = manifest.parent().ok_or("manifest without a directory")?;
    licence_files_in(dir, pkg["license_file"].as_str())
}

/// The licence files in `dir` (LICENSE*, LICENCE*, COPYING*, NOTICE*) and
/// the `license_file` (relative to `dir`), sorted by name.
pub fn licence_files_in(
    dir: &Path,
    license_file: Option<&str>,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut paths = BTreeMap::new();
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let up = name.to_uppercase();
        let is_licence = ["LICENSE", "LICENCE", "COPYING", "NOTICE"]
            .iter()
            .any(|p| up.starts_with(p));
        if is_licence && e.path().is_file() {
            paths.insert(name, e.path());
        }
    }
    if let Some(f) = license_file {
        let p = dir.join(f);
        if let Some(name) = p.file_name() {
            paths.insert(name.to_string_lossy().into_owned(), p.clone());
        }
    }
    paths
        .into_iter()
        .map(|(n, p)| {
            std::fs::read(&p)
                .map(|t| (n, t))
                .map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect()
}

/// The crates outside the workspace linked into the cdylib `package`, by
/// name and version.
pub fn linked_crates(meta: &Value, package: &str) -> Result<Vec<Crate>, String> {
    let packages: BTreeMap<&str, &Value> = meta["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?
        .iter()
        .map(|p| (str_of(p, "id"), p))
        .collect();
    let nodes: BTreeMap<&str, &Value> = meta["resolve"]["nodes"]
        .as_array()
        .ok_or("cargo metadata: no resolve graph")?
        .iter()
        .map(|n| (str_of(n, "id"), n))
        .collect();
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    let root = packages
        .values()
        .find(|p| str_of(p, "name") == package && members.contains(str_of(p, "id")))
        .ok_or_else(|| format!("cargo metadata: no workspace package {package}"))?;

    let mut seen = BTreeSet::new();
    let mut todo = vec![str_of(root, "id")];
    while let Some(id) = todo.pop() {
        if !seen.insert(id) {
            continue;
        }
        let node = nodes
            .get(id)
            .ok_or_else(|| format!("no resolve node {id}"))?;
        // The resolve graph also lists optional dependencies whose feature is
        // off; only those a feature activates are linked.
        let this = packages[id];
        let optional_on = activated_optional(this, node);
        for dep in node["deps"].as_array().into_iter().flatten() {
            let pkg = str_of(dep, "pkg");
            let Some(p) = packages.get(pkg) else { continue };
            let name = str_of(p, "name");
            let linked = required(this, name) || optional_on.contains(name);
            if is_normal(dep) && linked && !is_proc_macro(p) {
                todo.push(pkg);
            }
        }
    }
    let mut out = Vec::new();
    for id in seen.into_iter().filter(|id| !members.contains(id)) {
        let p = packages[id];
        out.push(Crate {
            name: str_of(p, "name").into(),
            version: str_of(p, "version").into(),
            license: str_of(p, "license").into(),
            repository: str_of(p, "repository").into(),
            files: licence_files(p)?,
            only_on: Vec::new(),
        });
    }
    out.sort_by(|a, b| (&a.name, &a.version).cmp(&(&b.name, &b.version)));
    Ok(out)
}

/// "MIT OR Apache-2.0 (`LICENSE-MIT`, `LICENSE-APACHE`), at your option":
/// the licence, its files quoted by `quote`, and the choice an OR gives.
fn licensed_under(id: &Identity, quote: &str, where_: &str) -> String {
    let names: Vec<String> = id
        .licence_names()
        .iter()
        .map(|n| format!("{quote}{n}{quote}"))
        .collect();
    let mut s = format!(
        "{}This FMU is licensed under {}",
        if id.copyright.is_empty() {
            String::new()
        } else {
            format!("{}. ", id.copyright)
        },
        id.license_text()
    );
    if !names.is_empty() {
        s.push_str(&format!(" ({}{where_})", names.join(", ")));
    }
    if id.license.contains(" OR ") {
        s.push_str(", at your option");
    }
    s.push('.');
    s
}

/// The `documentation/licenses/` entries (path below it, bytes) for an FMU
/// whose binaries link `crates` (those of every platform): the model's own
/// licence files, the list, then each crate's files.
pub fn entries(model_identifier: &str, id: &Identity, crates: &[Crate]) -> Vec<(String, Vec<u8>)> {
    let mut out = id.licence_files.clone();
    out.push((
        "README.md".to_string(),
        index(model_identifier, id, crates).into_bytes(),
    ));
    for c in crates {
        for (name, text) in &c.files {
            out.push((format!("{}-{}/{name}", c.name, c.version), text.clone()));
        }
    }
    out
}

/// The licence entry point FMI 3.0 asks for in `documentation/licenses/`
/// (section 2.5: `license.{txt|html|spdx}`), as (file name, text): the
/// model's licence, and where the list of the linked crates is.
pub fn entry_point(model_identifier: &str, id: &Identity) -> (String, Vec<u8>) {
    let text = format!(
        "Licences of {model_identifier}.fmu\n\n{}\n\n\
         Its binaries, in binaries/, statically link the Rust standard library and the crates \
         listed, with their licences, in README.md in this directory; each crate's licence \
         files are in the directory named after the crate.\n",
        licensed_under(id, "", " in this directory")
    );
    ("license.txt".into(), text.into_bytes())
}

/// The list of licences, generated from the crates' metadata.
pub fn index(model_identifier: &str, id: &Identity, crates: &[Crate]) -> String {
    let mut s = format!(
        "# Licences of {model_identifier}.fmu\n\n{}\n\n\
         Its binaries, in `binaries/`, statically link the Rust \
         standard library (MIT OR Apache-2.0) and the crates below. This list is generated \
         by the packager from `cargo metadata` (the normal dependencies of the FMU's cdylib, \
         on every platform it is built for; a crate marked with platforms is linked on those only); \
         each crate's licence files, as published in it, are in the directory named after the \
         crate.\n\n\
         | crate | version | licence | source | files |\n|---|---|---|---|---|\n",
        licensed_under(id, "`", "")
    );
    for c in crates {
        let files: Vec<String> = c
            .files
            .iter()
            .map(|(n, _)| format!("`{}-{}/{n}`", c.name, c.version))
            .collect();
        let files = if files.is_empty() {
            "(the crate ships no licence file)".to_string()
        } else {
            files.join(", ")
        };
        let name = if c.only_on.is_empty() {
            c.name.clone()
        } else {
            format!("{} (on {} only)", c.name, c.only_on.join(", "))
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            name, c.version, c.license, c.repository, files
        ));
    }
    s
}
