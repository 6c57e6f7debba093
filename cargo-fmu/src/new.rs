//! `cargo fmu new PATH [--name NAME]`: a model crate to start from, a real
//! one: a mass-spring-damper with Co-Simulation and Model Exchange, a test of
//! its physics against the exact solution, the table's check, a README.

use crate::args::Args;
use std::path::Path;

const CARGO_TOML: &str = include_str!("../template/Cargo.toml.in");
const LIB_RS: &str = include_str!("../template/lib.rs.in");
const PHYSICS_RS: &str = include_str!("../template/physics.rs.in");
const README: &str = include_str!("../template/README.md.in");

/// `my-model` → `MyModel`: the model type and its FMU's identifier.
fn camel(package: &str) -> String {
    package
        .split(['-', '_'])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_uppercase().chain(c).collect::<String>())
                .unwrap_or_default()
        })
        .collect()
}

/// Whether `name` is a package name cargo takes and gives a model identifier:
/// ASCII letters, digits, `-` and `_`, starting with a letter.
fn valid(name: &str) -> bool {
    name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

pub fn run(a: Args) -> Result<(), String> {
    a.only(&["name"])?;
    let [path] = a.positional.as_slice() else {
        return Err("usage: cargo fmu new PATH [--name NAME]".into());
    };
    let path = Path::new(path);
    let default_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let package = a.one("name").map(str::to_string).unwrap_or(default_name);
    if !valid(&package) {
        return Err(format!(
            "'{package}' is not a package name (letters, digits, - and _, starting with a letter): give --name"
        ));
    }
    if path.exists()
        && path
            .read_dir()
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        return Err(format!("{} exists and is not empty", path.display()));
    }
    let layer = std::fs::canonicalize(Path::new(crate::build::CHECKOUT).join("fmi-layer"))
        .map_err(|e| format!("fmi-layer of {}: {e}", crate::build::CHECKOUT))?;
    let model = camel(&package);
    let fill = |t: &str| {
        t.replace("{{package}}", &package)
            .replace("{{crate}}", &package.replace('-', "_"))
            .replace("{{Model}}", &model)
            .replace("{{fmi_layer}}", &layer.to_string_lossy().replace('\\', "/"))
    };
    for (file, text) in [
        ("Cargo.toml", CARGO_TOML),
        ("src/lib.rs", LIB_RS),
        ("tests/physics.rs", PHYSICS_RS),
        ("README.md", README),
        (".gitignore", "/target\n"),
    ] {
        let p = path.join(file);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        std::fs::write(&p, fill(text)).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    crate::say!(
        "cargo fmu: wrote {} (model {model}); next: cd {0} && cargo test && cargo fmu build",
        path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_model_identifiers() {
        assert_eq!(camel("mass-spring_damper"), "MassSpringDamper");
        assert!(valid("msd2"));
        assert!(!valid("2msd") && !valid("m sd") && !valid(""));
    }
}
