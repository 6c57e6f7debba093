//! Generates `modelDescription.xml` for FMI 2.0 and FMI 3.0 (with quick-xml) and the variables
//! documentation from a model's static variable table, the same table the
//! runtime dispatches on. Nobody edits the XML by hand.

pub mod capabilities;
pub mod date;
pub mod docs;
pub mod fmu;
pub mod header;
pub mod identity;
pub mod licenses;
pub mod markdown;
pub mod math;
pub mod model_crate;
#[cfg(feature = "workspace-models")]
pub mod models;
pub mod pack;
pub mod packer;
pub mod page;
pub mod platforms;
mod structure;
pub mod versioned;
mod xml;
pub mod xml3;
mod xml_common;

pub use docs::variables_markdown;
pub use xml_common::{Fmi, model_description};

/// The text form of a causality, variability or initial, as FMI spells it.
pub fn lower_camel(debug: impl std::fmt::Debug) -> String {
    let s = format!("{debug:?}");
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => s,
    }
}
