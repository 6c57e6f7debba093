//! The one list of the FMUs of this workspace, with what the packager
//! needs to know about each. `build-fmu.sh`, `scripts/memcheck.sh` and
//! the README tables read it (`fmu-pack list`); nothing else names them.

use fmi2_export::{Model, ModelInfo};

/// What the packager and the docs need of one FMU, independent of its type.
pub struct Fmu {
    pub key: &'static str,
    pub model_identifier: &'static str,
    /// The cdylib's cargo package (its dependency graph gives the licences).
    pub package: &'static str,
    /// The cdylib's file name as cargo writes it (`lib<package>.so`, with
    /// `_` for `-`).
    pub cargo_lib: String,
    pub vr_enum: fn() -> String,
    /// How many variables the table declares.
    pub n_variables: usize,
    /// modelDescription.xml from the generation tool and date.
    pub xml: fn(&str, &str) -> Result<String, String>,
    pub markdown: fn() -> String,
    pub html: fn(&str) -> String,
    /// The model's own notes, shipped in documentation/.
    pub notes: &'static str,
}

fn entry<M: Model>(key: &'static str, package: &'static str, notes: &'static str) -> Fmu {
    let info: &'static ModelInfo<M> = M::info();
    Fmu {
        key,
        model_identifier: info.model_identifier,
        package,
        cargo_lib: format!("lib{}.so", package.replace('-', "_")),
        vr_enum: || crate::header::value_reference_enum(M::info()),
        n_variables: info.variables.len(),
        xml: |tool, date| crate::model_description(M::info(), tool, date),
        markdown: || crate::variables_markdown(M::info()),
        html: |notes| crate::variables_html(M::info(), notes),
        notes,
    }
}

/// Every FMU, plant first.
pub fn all() -> Vec<Fmu> {
    vec![
        entry::<fmu_plant::Plant>(
            "plant",
            "hydraulic-servo",
            include_str!("../../fmu-plant/README.md"),
        ),
        entry::<fmu_controller::Controller>(
            "controller",
            "integral-smc",
            include_str!("../../fmu-controller/README.md"),
        ),
        entry::<fmu_dahlquist::Dahlquist>(
            "dahlquist",
            "dahlquist",
            include_str!("../../fmu-dahlquist/README.md"),
        ),
    ]
}
