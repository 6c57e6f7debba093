//! What a model's crate says of its FMU, from `cargo metadata`: its identity
//! ([`Identity`]) and where its documentation is. `[package.metadata.fmu]`,
//! every key optional:
//!
//! - `copyright`: the XML's `copyright` (default: "Copyright (c) " and the
//!   authors);
//! - `license-files`: the model's licence files, relative to the manifest, in
//!   order (default: the `license-file`, else LICENSE*, LICENCE*, COPYING*
//!   and NOTICE* in the crate's folder, else in the workspace's root);
//! - `readme`: the model's notes (default: the package's `readme`, else
//!   `README.md` beside the manifest, else none);
//! - `documentation`: the folder with `page.html` and the attachments
//!   (default: `documentation` beside the manifest);
//! - `attachments`: the files of that folder shipped in the FMU's
//!   `documentation/`, in order (default: all but `page.html`, by path).

use crate::fmu::Doc;
use crate::identity::Identity;
use crate::licenses;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// One package of a `cargo metadata` answer, with its manifest's folder.
pub struct Package<'a> {
    pub json: &'a Value,
    pub dir: PathBuf,
    workspace_root: PathBuf,
}

fn text<'a>(v: &'a Value, key: &str) -> Option<&'a str> {
    v.get(key).and_then(Value::as_str)
}

fn strings(v: &Value, what: &str) -> Result<Option<Vec<String>>, String> {
    match v {
        Value::Null => Ok(None),
        Value::Array(a) => a
            .iter()
            .map(|x| {
                x.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| format!("[package.metadata.fmu] {what}: not a list of strings"))
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some),
        _ => Err(format!("[package.metadata.fmu] {what}: not a list")),
    }
}

impl<'a> Package<'a> {
    /// The package named `name` among the workspace members of `meta`.
    pub fn find(meta: &'a Value, name: &str) -> Result<Package<'a>, String> {
        let members: Vec<&str> = meta["workspace_members"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
            .collect();
        let json = meta["packages"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|p| {
                text(p, "name") == Some(name) && members.contains(&text(p, "id").unwrap_or(""))
            })
            .ok_or_else(|| format!("no package {name} in the workspace"))?;
        let manifest = Path::new(text(json, "manifest_path").unwrap_or(""));
        Ok(Package {
            json,
            dir: manifest.parent().unwrap_or(Path::new(".")).to_path_buf(),
            workspace_root: PathBuf::from(text(meta, "workspace_root").unwrap_or(".")),
        })
    }

    fn fmu(&self, key: &str) -> &Value {
        &self.json["metadata"]["fmu"][key]
    }

    /// Authors, licence, copyright and licence files.
    pub fn identity(&self) -> Result<Identity, String> {
        let authors: Vec<String> = strings(&self.json["authors"], "authors")?.unwrap_or_default();
        let license = text(self.json, "license")
            .map(str::to_string)
            .or_else(|| {
                text(self.json, "license_file").map(|f| {
                    format!(
                        "see {}",
                        Path::new(f)
                            .file_name()
                            .unwrap_or_default()
                            .to_string_lossy()
                    )
                })
            })
            .unwrap_or_default();
        let copyright = match self.fmu("copyright") {
            Value::Null => None,
            Value::String(s) => Some(s.as_str()),
            _ => return Err("[package.metadata.fmu] copyright: not a string".into()),
        };
        let copyright = Identity::copyright_or_authors(copyright, &authors);
        let licence_files = match strings(self.fmu("license-files"), "license-files")? {
            Some(list) => list
                .iter()
                .map(|f| {
                    let p = self.dir.join(f);
                    let name = p
                        .file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned();
                    std::fs::read(&p)
                        .map(|t| (name, t))
                        .map_err(|e| format!("license-files: {}: {e}", p.display()))
                })
                .collect::<Result<Vec<_>, _>>()?,
            None => {
                let own = licenses::licence_files_in(&self.dir, text(self.json, "license_file"))?;
                if own.is_empty() && self.workspace_root != self.dir {
                    licenses::licence_files_in(&self.workspace_root, None)?
                } else {
                    own
                }
            }
        };
        Ok(Identity {
            authors,
            license,
            copyright,
            licence_files,
        })
    }

    /// The notes, the page's sections and the attachments.
    pub fn doc(&self) -> Result<Doc, String> {
        let path = |key: &str| -> Result<Option<PathBuf>, String> {
            match self.fmu(key) {
                Value::Null => Ok(None),
                Value::String(s) => Ok(Some(self.dir.join(s))),
                _ => Err(format!("[package.metadata.fmu] {key}: not a string")),
            }
        };
        let readme = match path("readme")? {
            Some(p) => Some(p),
            None => text(self.json, "readme")
                .map(|r| self.dir.join(r))
                .or_else(|| Some(self.dir.join("README.md")).filter(|p| p.is_file())),
        };
        let notes = match readme {
            Some(p) => {
                std::fs::read_to_string(&p).map_err(|e| format!("readme: {}: {e}", p.display()))?
            }
            None => String::new(),
        };
        let folder = path("documentation")?.unwrap_or_else(|| self.dir.join("documentation"));
        let page_path = folder.join("page.html");
        let page = if page_path.is_file() {
            std::fs::read_to_string(&page_path)
                .map_err(|e| format!("{}: {e}", page_path.display()))?
        } else {
            String::new()
        };
        let names = match strings(self.fmu("attachments"), "attachments")? {
            Some(list) => list,
            None => {
                let mut all = Vec::new();
                if folder.is_dir() {
                    files_below(&folder, &folder, &mut all)?;
                }
                all.retain(|n| n != "page.html");
                all.sort();
                all
            }
        };
        let attachments = names
            .into_iter()
            .map(|n| {
                let p = folder.join(&n);
                std::fs::read(&p)
                    .map(|b| (n, b))
                    .map_err(|e| format!("attachment {}: {e}", p.display()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Doc {
            notes,
            page,
            attachments,
        })
    }
}

/// Every file below `dir`, as a `/`-separated path relative to `root`.
fn files_below(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files_below(root, &p, out)?;
        } else if p.is_file() {
            let rel = p.strip_prefix(root).unwrap_or(&p);
            let parts: Vec<String> = rel
                .iter()
                .map(|c| c.to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
    Ok(())
}
