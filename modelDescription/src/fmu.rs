//! What the packer needs of one model, independent of its type: a model's
//! table behind function pointers, with its documentation sources.

use crate::Fmi;
use crate::identity::Identity;
use fmi_layer::{Model, ModelInfo};

/// One model to pack.
pub struct Fmu {
    pub model_identifier: &'static str,
    /// The cdylib's cargo package (its dependency graph gives the licences).
    pub package: String,
    /// The C header's value-reference constants of the model.
    pub vr_enum: fn() -> String,
    /// How many variables the table declares.
    pub n_variables: usize,
    /// modelDescription.xml for an FMI version, from the identity, the
    /// generation tool and date.
    pub xml: fn(Fmi, &Identity, &str, &str) -> Result<String, String>,
    /// documentation/variables.md.
    pub markdown: fn() -> String,
    /// documentation/index.html of a version (the doc's notes and page taken
    /// in that version), given the licence files' names.
    pub html: fn(&Doc, &Identity, &[String], Fmi) -> Result<String, String>,
    pub doc: Doc,
}

/// A model's documentation sources, in its crate.
#[derive(Debug, Clone, Default)]
pub struct Doc {
    /// The model's own notes (its README), shipped as documentation/model.md.
    pub notes: String,
    /// The page's sections beyond the notes (`documentation/page.html` in
    /// the model's crate; empty if it has none).
    pub page: String,
    /// Files shipped under documentation/ as they are (figures, reference
    /// result), by their path there.
    pub attachments: Vec<(String, Vec<u8>)>,
}

impl Doc {
    /// The notes as the FMU of version `fmi` ships them ([`crate::versioned`]).
    pub fn notes_for(&self, fmi: Fmi) -> Result<String, String> {
        crate::versioned::for_version(&self.notes, fmi).map_err(|e| format!("the README: {e}"))
    }

    /// The page's sections as the FMU of version `fmi` shows them.
    pub fn page_for(&self, fmi: Fmi) -> Result<String, String> {
        crate::versioned::for_version(&self.page, fmi)
            .map_err(|e| format!("documentation/page.html: {e}"))
    }
}

impl Fmu {
    /// The packer's view of the model `M`, exported by the cdylib `package`.
    pub fn of<M: Model>(package: &str, doc: Doc) -> Fmu {
        let info: &'static ModelInfo<M> = M::info();
        Fmu {
            model_identifier: info.model_identifier,
            package: package.to_string(),
            vr_enum: || crate::header::value_reference_enum(M::info()),
            n_variables: info.variables.len(),
            xml: |fmi, id, tool, date| crate::model_description(fmi, M::info(), id, tool, date),
            markdown: || crate::variables_markdown(M::info()),
            html: |doc, id, licences, fmi| {
                let attachments: Vec<&str> =
                    doc.attachments.iter().map(|(n, _)| n.as_str()).collect();
                let links = crate::page::Links {
                    attachments: &attachments,
                    licences,
                    identity: id,
                };
                let (notes, page) = (doc.notes_for(fmi)?, doc.page_for(fmi)?);
                crate::page::page(M::info(), &notes, &page, &links, fmi)
            },
            doc,
        }
    }
}
