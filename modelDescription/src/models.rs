//! The one list of the FMUs of this workspace, with what the packager
//! needs to know about each. `build-fmu.sh`, `scripts/memcheck.sh` and
//! the README tables read it (`fmu-pack list`); nothing else names them.

use crate::Fmi;
use fmi_layer::{Model, ModelInfo};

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
    /// modelDescription.xml for an FMI version, from the generation tool and date.
    pub xml: fn(Fmi, &str, &str) -> Result<String, String>,
    pub markdown: fn() -> String,
    /// documentation/index.html, given the licence files' names.
    pub html: fn(&Doc, &[String]) -> Result<String, String>,
    pub doc: Doc,
}

/// A model's documentation sources, in its crate.
pub struct Doc {
    /// The model's own notes (its README), shipped as documentation/model.md.
    pub notes: &'static str,
    /// The page's sections beyond the notes (`<crate>/documentation/page.html`).
    pub page: &'static str,
    /// Files shipped under documentation/ as they are (figures, reference
    /// result), by their path there.
    pub attachments: &'static [(&'static str, &'static [u8])],
}

impl Fmu {
    /// The model's notes, shipped in documentation/.
    pub fn notes(&self) -> &'static str {
        self.doc.notes
    }
}

fn entry<M: Model>(key: &'static str, package: &'static str, doc: Doc) -> Fmu {
    let info: &'static ModelInfo<M> = M::info();
    Fmu {
        key,
        model_identifier: info.model_identifier,
        package,
        cargo_lib: format!("lib{}.so", package.replace('-', "_")),
        vr_enum: || crate::header::value_reference_enum(M::info()),
        n_variables: info.variables.len(),
        xml: |fmi, tool, date| crate::model_description(fmi, M::info(), tool, date),
        markdown: || crate::variables_markdown(M::info()),
        html: |doc, licences| {
            let attachments: Vec<&str> = doc.attachments.iter().map(|(n, _)| *n).collect();
            let links = crate::page::Links {
                attachments: &attachments,
                licences,
            };
            crate::page::page(M::info(), doc.notes, doc.page, &links)
        },
        doc,
    }
}

/// `(path under documentation/, bytes)` of a file in `<crate>/documentation/`.
macro_rules! attach {
    ($krate:literal, $path:literal) => {
        (
            $path,
            include_bytes!(concat!("../../", $krate, "/documentation/", $path)) as &[u8],
        )
    };
}

/// Every FMU, plant first.
pub fn all() -> Vec<Fmu> {
    vec![
        entry::<fmu_plant::Plant>(
            "plant",
            "hydraulic-servo",
            Doc {
                notes: include_str!("../../fmu-plant/README.md"),
                page: include_str!("../../fmu-plant/documentation/page.html"),
                attachments: &[
                    attach!("fmu-plant", "figures/step.png"),
                    attach!("fmu-plant", "figures/bode.png"),
                    attach!("fmu-plant", "reference/HydraulicServo_in.csv"),
                    attach!("fmu-plant", "reference/HydraulicServo_ref.csv"),
                    attach!("fmu-plant", "reference/HydraulicServo_ref.opt"),
                ],
            },
        ),
        entry::<fmu_controller::Controller>(
            "controller",
            "integral-smc",
            Doc {
                notes: include_str!("../../fmu-controller/README.md"),
                page: include_str!("../../fmu-controller/documentation/page.html"),
                attachments: &[
                    attach!("fmu-controller", "figures/scenario5.png"),
                    attach!("fmu-controller", "figures/observer_1ms.png"),
                    attach!("fmu-controller", "reference/IntegralSMC_in.csv"),
                    attach!("fmu-controller", "reference/IntegralSMC_ref.csv"),
                    attach!("fmu-controller", "reference/IntegralSMC_ref.opt"),
                ],
            },
        ),
        entry::<fmu_dahlquist::Dahlquist>(
            "dahlquist",
            "dahlquist",
            Doc {
                notes: include_str!("../../fmu-dahlquist/README.md"),
                page: include_str!("../../fmu-dahlquist/documentation/page.html"),
                attachments: &[
                    attach!("fmu-dahlquist", "figures/decay.png"),
                    attach!("fmu-dahlquist", "reference/Dahlquist_ref.csv"),
                    attach!("fmu-dahlquist", "reference/Dahlquist_ref.opt"),
                ],
            },
        ),
    ]
}
