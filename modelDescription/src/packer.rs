//! The program `cargo fmu build` links with a model to pack it:
//! `fn main() { model_description::packer::main::<the_crate::Model>() }`,
//! run with the path of a request in JSON:
//!
//! ```json
//! {"manifest_path": "…/Cargo.toml", "package": "my-model",
//!  "binaries": [{"triple": "x86_64-unknown-linux-gnu", "file": "…/libmy_model.so", "info": "…"}],
//!  "fmi": ["2", "3"], "out": "dist", "keep": null, "tool": "…"}
//! ```
//!
//! It reads the crate's identity and documentation ([`crate::model_crate`]),
//! the licences of the crates linked on every platform, and writes the
//! archives ([`crate::pack`]).

use crate::fmu::Fmu;
use crate::model_crate::Package;
use crate::pack::{Built, Request, pack};
use crate::platforms::{self, Platform};
use crate::{Fmi, date, licenses};
use fmi_layer::Model;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn field<'a>(v: &'a Value, key: &str) -> Result<&'a str, String> {
    v[key]
        .as_str()
        .ok_or_else(|| format!("request: '{key}' is not a string"))
}

/// The request's archives, for the model `M`.
pub fn request<M: Model>(json: &Value) -> Result<Request, String> {
    let manifest = PathBuf::from(field(json, "manifest_path")?);
    let package = field(json, "package")?;
    let meta = licenses::metadata_all(&manifest)?;
    let pkg = Package::find(&meta, package)?;
    let identity = pkg.identity()?;
    let doc = pkg.doc()?;
    let mut binaries = Vec::new();
    for b in json["binaries"].as_array().into_iter().flatten() {
        let triple = field(b, "triple")?;
        let platform: &'static Platform = Platform::of(triple)
            .ok_or_else(|| format!("request: no FMI platform for the target {triple}"))?;
        binaries.push(Built {
            platform,
            file: PathBuf::from(field(b, "file")?),
            info: field(b, "info")?.to_string(),
        });
    }
    let versions = json["fmi"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|v| match v.as_str() {
            Some("2") => Ok(Fmi::V2),
            Some("3") => Ok(Fmi::V3),
            _ => Err(format!("request: FMI version {v} is not 2 or 3")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    // The licences are those of every platform's binary, whichever are
    // built, so that the documentation does not depend on the build machine.
    let mut per_platform = Vec::new();
    for p in &platforms::ALL {
        let meta = licenses::metadata(&manifest, p.triple)?;
        per_platform.push((p.fmi3, licenses::linked_crates(&meta, package)?));
    }
    Ok(Request {
        fmu: Fmu::of::<M>(package, doc),
        identity,
        crates: licenses::union(per_platform),
        binaries,
        versions,
        out: PathBuf::from(field(json, "out")?),
        keep: json["keep"].as_str().map(PathBuf::from),
        tool: field(json, "tool")?.to_string(),
        date: date::generation_date()?,
    })
}

/// Reads the request named by the first argument and packs; exits 1 with
/// the reason on any fault.
pub fn main<M: Model>() {
    let run = || -> Result<Vec<String>, String> {
        let path = std::env::args()
            .nth(1)
            .ok_or("usage: <packer> REQUEST.json")?;
        let text = std::fs::read_to_string(Path::new(&path)).map_err(|e| format!("{path}: {e}"))?;
        let json: Value = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
        pack(&request::<M>(&json)?)
    };
    match run() {
        Ok(lines) => {
            for l in lines {
                println!("cargo fmu: {l}");
            }
        }
        Err(e) => {
            eprintln!("cargo fmu: error: {e}");
            std::process::exit(1);
        }
    }
}
