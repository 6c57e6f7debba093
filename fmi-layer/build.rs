//! Turns the literal C ABIs that cbindgen reads, `src/fmi2/c_api.rs` and
//! `src/fmi3/c_api.rs`, into the `export_fmu!` macro
//! (`$OUT_DIR/export_fmu.rs`), so that a model crate exports both versions
//! of its FMU with one line and the signatures exist once.
use std::{env, fs, path::Path};

/// The body of one template: without its comment header, with
/// `fmi_layer::` read as `$crate::`.
fn template(path: &str) -> String {
    println!("cargo::rerun-if-changed={path}");
    let src = fs::read_to_string(path).unwrap_or_else(|e| panic!("read {path}: {e}"));
    let body: Vec<&str> = src
        .lines()
        .skip_while(|l| l.starts_with("//") || l.is_empty())
        .collect();
    assert!(
        body.iter().all(|l| !l.contains('$')),
        "{path}: no '$' outside the header comment"
    );
    body.iter()
        .map(|l| l.replace("fmi_layer::", "$crate::"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn main() {
    let fmi2 = template("src/fmi2/c_api.rs");
    let fmi3 = template("src/fmi3/c_api.rs");
    let out = format!(
        "/// Exports the FMI 2.0 and FMI 3.0 C ABIs for one model type:\n\
         /// `fmi_layer::export_fmu!(my_crate::MyModel);` in the crate root of a\n\
         /// cdylib. The functions are generated from `src/fmi2/c_api.rs` and\n\
         /// `src/fmi3/c_api.rs`.\n\
         ///\n\
         /// The crate must be built with `panic = \"unwind\"` (the default,\n\
         /// and what the workspace's `[profile.release]` says): the FMI\n\
         /// boundary catches a model's panic and turns it into fmi2Fatal or\n\
         /// fmi3Fatal, which needs unwinding. With `panic = \"abort\"` the\n\
         /// macro does not compile.\n\
         #[macro_export]\n\
         macro_rules! export_fmu {{\n\
         ($model:ty) => {{\n\
         #[cfg(panic = \"abort\")]\n\
         compile_error!(\"fmi_layer::export_fmu!: this crate is built with panic = \\\"abort\\\", \
         but the FMI boundary turns a panic into fmi2Fatal or fmi3Fatal by unwinding: set \
         panic = \\\"unwind\\\" in [profile.release] (and in any profile the FMU is built \
         with) of the workspace's Cargo.toml\");\n\
         #[doc(hidden)]\n\
         pub type __FmiLayerModel = $model;\n\
         /// The FMI 2.0 C functions of this FMU.\n\
         #[doc(hidden)]\n\
         #[allow(non_snake_case, clippy::missing_safety_doc)]\n\
         pub mod __fmi2_functions {{\n\
         type FmuModel = super::__FmiLayerModel;\n\
         {fmi2}\n\
         }}\n\
         /// The FMI 3.0 C functions of this FMU.\n\
         #[doc(hidden)]\n\
         #[allow(non_snake_case, clippy::missing_safety_doc)]\n\
         pub mod __fmi3_functions {{\n\
         type FmuModel = super::__FmiLayerModel;\n\
         {fmi3}\n\
         }}\n\
         }};\n\
         }}\n"
    );
    let dest = Path::new(&env::var("OUT_DIR").unwrap()).join("export_fmu.rs");
    fs::write(dest, out).expect("write export_fmu.rs");
}
