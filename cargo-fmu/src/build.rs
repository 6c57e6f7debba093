//! `cargo fmu build`: the model's cdylib for each target, then a small
//! packer program linked with the model (the model's table is Rust, so the
//! packer is compiled against it) that writes the FMUs.

use crate::args::Args;
use model_description::platforms::{self, Platform};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The checkout this tool was built from: the packer links its
/// `modelDescription`, and `cargo fmu new` points at its `fmi-layer`.
pub const CHECKOUT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const TOOL: &str = concat!("hydraulic-servo-fmu cargo-fmu ", env!("CARGO_PKG_VERSION"));

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn output(cmd: &mut Command) -> Result<String, String> {
    let out = cmd
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("{cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!("{cmd:?} failed ({})", out.status));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The package to export and its workspace's `cargo metadata` (no deps).
struct Target {
    manifest: PathBuf,
    package: String,
    /// The cdylib's crate name (`my_model`), what the binary is named after.
    lib_name: String,
    /// The package's folder.
    package_dir: PathBuf,
    /// What the packer links: (package, its folder, the model type's path).
    model: (String, PathBuf, String),
    target_dir: PathBuf,
    workspace_root: PathBuf,
}

/// A package's library target (`cargo metadata`): its crate name, with `_`
/// for `-`, and its crate types.
fn library(p: &Value) -> Option<(String, Vec<&str>)> {
    p["targets"].as_array()?.iter().find_map(|t| {
        let types: Vec<&str> = t["crate_types"]
            .as_array()?
            .iter()
            .filter_map(Value::as_str)
            .collect();
        types
            .iter()
            .any(|k| ["lib", "rlib", "cdylib", "dylib", "staticlib"].contains(k))
            .then(|| (t["name"].as_str().unwrap_or("").replace('-', "_"), types))
    })
}

fn find_package(manifest: &Path, package: Option<&str>) -> Result<Target, String> {
    let text = output(
        Command::new(cargo())
            .args([
                "metadata",
                "--format-version",
                "1",
                "--no-deps",
                "--manifest-path",
            ])
            .arg(manifest),
    )?;
    let meta: Value = serde_json::from_str(&text).map_err(|e| format!("cargo metadata: {e}"))?;
    let packages: Vec<&Value> = meta["packages"].as_array().into_iter().flatten().collect();
    let cdylib = |p: &&Value| -> Option<String> {
        library(p)
            .filter(|(_, types)| types.contains(&"cdylib"))
            .map(|(name, _)| name)
    };
    let canonical =
        std::fs::canonicalize(manifest).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let chosen: &Value = match package {
        Some(name) => packages
            .iter()
            .copied()
            .find(|p| p["name"] == name)
            .ok_or_else(|| format!("no package {name} in {}", manifest.display()))?,
        None => {
            let own = packages.iter().copied().find(|p| {
                p["manifest_path"].as_str().map(PathBuf::from) == Some(canonical.clone())
            });
            let with_cdylib: Vec<&Value> = packages
                .iter()
                .copied()
                .filter(|p| cdylib(p).is_some())
                .collect();
            match (own, with_cdylib.as_slice()) {
                (Some(p), _) => p,
                (None, [only]) => only,
                (None, many) => {
                    let names: Vec<&str> = many.iter().filter_map(|p| p["name"].as_str()).collect();
                    return Err(format!(
                        "{} is a workspace of several cdylib packages: name one with --package ({})",
                        manifest.display(),
                        names.join(", ")
                    ));
                }
            }
        }
    };
    let name = chosen["name"].as_str().unwrap_or("").to_string();
    let lib_name = cdylib(&chosen).ok_or_else(|| {
        format!(
            "package {name} has no cdylib: its Cargo.toml needs [lib] crate-type = [\"cdylib\", \"rlib\"] \
             and fmi_layer::export_fmu!(YourModel) in src/lib.rs"
        )
    })?;
    let has_rlib =
        library(chosen).is_some_and(|(_, types)| types.iter().any(|k| *k == "rlib" || *k == "lib"));
    let package_manifest = PathBuf::from(chosen["manifest_path"].as_str().unwrap_or(""));
    let package_dir = package_manifest
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let model = match chosen["metadata"]["fmu"]["model"].as_str() {
        // A cdylib-only crate names its model type, in a path dependency.
        Some(path) => {
            let krate = path.split("::").next().unwrap_or("");
            let dep = chosen["dependencies"]
                .as_array()
                .into_iter()
                .flatten()
                .find(|d| {
                    let name = d["rename"].as_str().or(d["name"].as_str()).unwrap_or("");
                    name.replace('-', "_") == krate
                })
                .ok_or_else(|| {
                    format!("[package.metadata.fmu] model = \"{path}\": {name} has no dependency {krate}")
                })?;
            let dir = dep["path"].as_str().ok_or_else(|| {
                format!(
                    "[package.metadata.fmu] model = \"{path}\": {krate} must be a path dependency"
                )
            })?;
            let dep_name = dep["name"].as_str().unwrap_or("").to_string();
            (
                dep_name,
                PathBuf::from(dir),
                format!("model::{}", path.split_once("::").map_or("", |(_, t)| t)),
            )
        }
        None if has_rlib => (
            name.clone(),
            package_dir.clone(),
            "model::__FmiLayerModel".into(),
        ),
        None => {
            return Err(format!(
                "package {name}: [lib] crate-type must also hold \"rlib\" (crate-type = [\"cdylib\", \"rlib\"]), \
                 or [package.metadata.fmu] must name the model type in a dependency \
                 (model = \"my_model::MyModel\"): the packer links the model's table"
            ));
        }
    };
    Ok(Target {
        manifest: canonical,
        package: name,
        lib_name,
        package_dir,
        model,
        target_dir: PathBuf::from(meta["target_directory"].as_str().unwrap_or("target")),
        workspace_root: PathBuf::from(meta["workspace_root"].as_str().unwrap_or(".")),
    })
}

fn host_triple() -> Result<String, String> {
    let v = output(Command::new("rustc").arg("-vV"))?;
    v.lines()
        .find_map(|l| l.strip_prefix("host: "))
        .map(str::to_string)
        .ok_or_else(|| "rustc -vV: no host line".into())
}

/// Builds the cdylib for `triple`; returns the file and what built it.
fn build_one(
    t: &Target,
    platform: &Platform,
    glibc: Option<&str>,
) -> Result<(PathBuf, String), String> {
    let linux = platform.triple.ends_with("-linux-gnu");
    let zig = glibc.filter(|_| linux);
    if zig.is_some() && zig_version().is_none() {
        return Err(format!(
            "--glibc for {} links with cargo-zigbuild, which needs zig: install the PyPI package \
             ziglang and set CARGO_ZIGBUILD_PYTHON_PATH to its Python, or put zig on the PATH",
            platform.triple
        ));
    }
    let mut cmd = Command::new(cargo());
    match zig {
        Some(v) => cmd
            .args(["zigbuild", "--target"])
            .arg(format!("{}.{v}", platform.triple)),
        None => cmd.args(["build", "--target", platform.triple]),
    };
    cmd.args([
        "--release",
        "--lib",
        "--message-format=json-render-diagnostics",
        "--manifest-path",
    ])
    .arg(&t.manifest)
    .args(["-p", &t.package]);
    eprintln!("cargo fmu: building {} for {}", t.package, platform.triple);
    let text = output(&mut cmd)?;
    let want = format!("{}{}{}", platform.prefix, t.lib_name, platform.extension);
    let file = text
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact")
        .flat_map(|m| m["filenames"].as_array().cloned().unwrap_or_default())
        .filter_map(|f| f.as_str().map(PathBuf::from))
        .find(|f| f.file_name().is_some_and(|n| n == want.as_str()))
        .ok_or_else(|| format!("cargo built no {want} for {}", platform.triple))?;
    let rustc = output(Command::new("rustc").arg("-V"))?;
    let mut info = format!("target: {}\ncompiler: {}\n", platform.triple, rustc.trim());
    if let Some(v) = zig {
        let version = zig_version().unwrap_or_else(|| "(version unknown)".into());
        info.push_str(&format!(
            "linker: zig {version} cc (cargo-zigbuild), glibc {v} symbol versions\n"
        ));
    }
    std::fs::write(file.with_file_name("fmu-build.txt"), &info)
        .map_err(|e| format!("{}: {e}", file.display()))?;
    Ok((file, info))
}

/// zig's version, as cargo-zigbuild finds it (the `ziglang` package of
/// `CARGO_ZIGBUILD_PYTHON_PATH`, else `zig` on the PATH).
fn zig_version() -> Option<String> {
    let mut cmd = match std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH") {
        Some(py) => {
            let mut c = Command::new(py);
            c.args(["-m", "ziglang", "version"]);
            c
        }
        None => {
            let mut c = Command::new("zig");
            c.arg("version");
            c
        }
    };
    let out = cmd.stderr(Stdio::null()).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// A binary built already: `DIR/<file>`, with `DIR/fmu-build.txt` if any.
fn prebuilt(t: &Target, platform: &Platform, dir: &Path) -> Result<(PathBuf, String), String> {
    let file = dir.join(format!(
        "{}{}{}",
        platform.prefix, t.lib_name, platform.extension
    ));
    if !file.is_file() {
        return Err(format!("{} is missing: build it first", file.display()));
    }
    let info = std::fs::read_to_string(dir.join("fmu-build.txt"))
        .unwrap_or_else(|_| format!("target: {}\n", platform.triple));
    Ok((file, info))
}

/// Writes the packer crate for the package; returns its manifest.
fn packer_crate(t: &Target) -> Result<PathBuf, String> {
    let dir = t.target_dir.join("fmu-packer").join(&t.package);
    std::fs::create_dir_all(dir.join("src")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let checkout = std::fs::canonicalize(CHECKOUT).map_err(|e| format!("{CHECKOUT}: {e}"))?;
    let toml = format!(
        "# Written by cargo fmu build: the model's packer. Do not edit.\n\
         [package]\nname = \"fmu-packer-{pkg_name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\
         # MSRV-aware: the dependencies it adds to the model's lock are ones this rustc compiles.\n\
         resolver = \"3\"\n\n\
         [workspace]\n\n\
         [dependencies]\n\
         model = {{ package = {pkg}, path = {dir} }}\n\
         model-description = {{ path = {md}, default-features = false }}\n",
        pkg = toml_str(&t.model.0),
        pkg_name = t.package,
        dir = toml_str(&t.model.1.to_string_lossy()),
        md = toml_str(&checkout.join("modelDescription").to_string_lossy()),
    );
    let main = format!(
        "// Written by cargo fmu build. Do not edit.\n\
         fn main() {{\n    model_description::packer::main::<{}>()\n}}\n",
        t.model.2
    );
    write_if_changed(&dir.join("Cargo.toml"), &toml)?;
    write_if_changed(&dir.join("src/main.rs"), &main)?;
    // The model's own lock, so the packer links the versions the cdylib does.
    let lock = t.workspace_root.join("Cargo.lock");
    let mtime = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if lock.is_file() && mtime(&lock) > mtime(&dir.join("Cargo.lock")) {
        std::fs::copy(&lock, dir.join("Cargo.lock"))
            .map_err(|e| format!("{}: {e}", lock.display()))?;
    }
    Ok(dir.join("Cargo.toml"))
}

fn toml_str(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn write_if_changed(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn absolute(p: &Path) -> Result<PathBuf, String> {
    if p.is_absolute() {
        return Ok(p.to_path_buf());
    }
    Ok(std::env::current_dir().map_err(|e| e.to_string())?.join(p))
}

pub fn run(a: Args) -> Result<(), String> {
    a.only(&[
        "manifest-path",
        "package",
        "fmi",
        "target",
        "out",
        "glibc",
        "binaries",
        "keep",
    ])?;
    if let Some(w) = a.positional.first() {
        return Err(format!("unexpected '{w}' (see cargo fmu help)"));
    }
    let manifest = PathBuf::from(a.one("manifest-path").unwrap_or("Cargo.toml"));
    if !manifest.is_file() {
        return Err(format!(
            "{} not found (give --manifest-path)",
            manifest.display()
        ));
    }
    let fmi: Vec<&str> = match a.one("fmi").unwrap_or("both") {
        "2" => vec!["2"],
        "3" => vec!["3"],
        "both" => vec!["2", "3"],
        other => return Err(format!("--fmi {other}: expected 2, 3 or both")),
    };
    let t = find_package(&manifest, a.one("package"))?;
    let platform_of = |triple: &str| -> Result<&'static Platform, String> {
        Platform::of(triple).ok_or_else(|| {
            let known: Vec<&str> = platforms::ALL.iter().map(|p| p.triple).collect();
            format!(
                "no FMI platform for the target {triple} (known: {})",
                known.join(", ")
            )
        })
    };
    let mut binaries = Vec::new();
    let mut given = Vec::new();
    for spec in a.all("binaries") {
        let (triple, dir) = spec
            .split_once('=')
            .ok_or_else(|| format!("--binaries {spec}: expected TRIPLE=DIR"))?;
        let p = platform_of(triple)?;
        binaries.push((p, prebuilt(&t, p, &absolute(Path::new(dir))?)?));
        given.push(p.triple);
    }
    let mut targets: Vec<String> = a.all("target").iter().map(|s| s.to_string()).collect();
    if targets.is_empty() && given.is_empty() {
        targets.push(host_triple()?);
    }
    for triple in targets.iter().filter(|t| !given.contains(&t.as_str())) {
        let p = platform_of(triple)?;
        binaries.push((p, build_one(&t, p, a.one("glibc"))?));
    }
    let out = absolute(
        &a.one("out")
            .map(PathBuf::from)
            .unwrap_or_else(|| t.target_dir.join("fmu")),
    )?;
    let keep = a.one("keep").map(|k| absolute(Path::new(k))).transpose()?;
    let packer = packer_crate(&t)?;
    eprintln!("cargo fmu: compiling the packer of {}", t.package);
    let packer_target = t.target_dir.join("fmu-packer").join("target");
    // The packer runs here, with the host's std: a std built from source for
    // the model's targets (cargo's build-std, set in the environment) is
    // not for it.
    let status = Command::new(cargo())
        .args(["build", "--quiet", "--manifest-path"])
        .arg(&packer)
        .arg("--target-dir")
        .arg(&packer_target)
        .env_remove("CARGO_UNSTABLE_BUILD_STD")
        .status()
        .map_err(|e| format!("cargo build (packer): {e}"))?;
    if !status.success() {
        return Err(format!(
            "the packer of {} did not compile (above); the model crate must depend on the fmi-layer of {}",
            t.package,
            std::fs::canonicalize(CHECKOUT)
                .unwrap_or_default()
                .display()
        ));
    }
    let request = json!({
        "manifest_path": t.manifest,
        "package": t.package,
        "binaries": binaries.iter().map(|(p, (file, info))| json!({
            "triple": p.triple, "file": file, "info": info,
        })).collect::<Vec<_>>(),
        "fmi": fmi,
        "out": out,
        "keep": keep,
        "tool": TOOL,
    });
    let req_path = packer.with_file_name("request.json");
    std::fs::write(&req_path, request.to_string())
        .map_err(|e| format!("{}: {e}", req_path.display()))?;
    let exe = packer_target.join("debug").join(format!(
        "fmu-packer-{}{}",
        t.package,
        std::env::consts::EXE_SUFFIX
    ));
    let status = Command::new(&exe)
        .arg(&req_path)
        .current_dir(&t.package_dir)
        .status()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if !status.success() {
        return Err(format!("packing {} failed (above)", t.package));
    }
    Ok(())
}
