//! The two FMUs of this workspace, by a short name, with what the packager
//! needs to know about each.

use fmi2_export::{Model, ModelInfo};

/// What the packager and the docs need of one FMU, independent of its type.
pub struct Fmu {
    pub key: &'static str,
    pub model_identifier: &'static str,
    /// The cdylib's package name (its dependency graph gives the licences).
    pub cargo_package: &'static str,
    /// The cdylib's file name as cargo writes it.
    pub cargo_lib: &'static str,
    pub xml: fn(&str) -> Result<String, String>,
    pub markdown: fn() -> String,
    pub html: fn(&str) -> String,
    /// The model's own notes, shipped in documentation/.
    pub notes: &'static str,
}

fn entry<M: Model>(
    key: &'static str,
    cargo_package: &'static str,
    cargo_lib: &'static str,
    notes: &'static str,
) -> Fmu {
    let info: &'static ModelInfo<M> = M::info();
    Fmu {
        key,
        model_identifier: info.model_identifier,
        cargo_package,
        cargo_lib,
        xml: |tool| crate::model_description(M::info(), tool),
        markdown: || crate::variables_markdown(M::info()),
        html: |notes| crate::variables_html(M::info(), notes),
        notes,
    }
}

/// Both FMUs, plant first.
pub fn all() -> Vec<Fmu> {
    vec![
        entry::<fmu_plant::Plant>(
            "plant",
            "hydraulic-servo",
            "libhydraulic_servo.so",
            include_str!("../../fmu-plant/README.md"),
        ),
        entry::<fmu_controller::Controller>(
            "controller",
            "integral-smc",
            "libintegral_smc.so",
            include_str!("../../fmu-controller/README.md"),
        ),
    ]
}
