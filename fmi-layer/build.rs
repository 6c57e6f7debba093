//! Turns `src/fmi2/c_api.rs`, the literal C ABI that cbindgen reads, into the
//! `export_fmu!` macro (`$OUT_DIR/export_fmu.rs`), so that a model crate
//! exports its FMU with one line and the signatures exist once.
use std::{env, fs, path::Path};

fn main() {
    println!("cargo::rerun-if-changed=src/fmi2/c_api.rs");
    let src = fs::read_to_string("src/fmi2/c_api.rs").expect("read src/fmi2/c_api.rs");
    // The template's own comment header stays out of the macro.
    let body: Vec<&str> = src
        .lines()
        .skip_while(|l| l.starts_with("//") || l.is_empty())
        .collect();
    assert!(
        body.iter().all(|l| !l.contains('$')),
        "src/fmi2/c_api.rs: no '$' outside the header comment"
    );
    let body = body
        .iter()
        .map(|l| l.replace("fmi_layer::", "$crate::"))
        .collect::<Vec<_>>()
        .join("\n");
    let out = format!(
        "/// Exports the FMI 2.0 Co-Simulation C ABI for one model type:\n\
         /// `fmi_layer::export_fmu!(my_crate::MyModel);` in the crate root of a\n\
         /// cdylib. The functions are generated from `src/fmi2/c_api.rs`.\n\
         #[macro_export]\n\
         macro_rules! export_fmu {{\n\
         ($model:ty) => {{\n\
         #[doc(hidden)]\n\
         pub type __Fmi2ExportModel = $model;\n\
         /// The FMI 2.0 C functions of this FMU.\n\
         #[doc(hidden)]\n\
         #[allow(non_snake_case, clippy::missing_safety_doc)]\n\
         pub mod __fmi2_functions {{\n\
         type FmuModel = super::__Fmi2ExportModel;\n\
         {body}\n\
         }}\n\
         }};\n\
         }}\n"
    );
    let dest = Path::new(&env::var("OUT_DIR").unwrap()).join("export_fmu.rs");
    fs::write(dest, out).expect("write export_fmu.rs");
}
