//! The one list of the FMUs of this workspace. `build-fmu.sh`,
//! `scripts/memcheck.sh` and the README tables read it (`fmu-pack list`);
//! our own tests check every model's page and XML through it.

use crate::fmu::{Doc, Fmu};
use crate::identity::Identity;

/// One FMU of this workspace: its key, and the packer's view of it.
pub struct WorkspaceFmu {
    pub key: &'static str,
    /// The cdylib's file name as cargo writes it on Linux.
    pub cargo_lib: String,
    pub fmu: Fmu,
}

impl std::ops::Deref for WorkspaceFmu {
    type Target = Fmu;
    fn deref(&self) -> &Fmu {
        &self.fmu
    }
}

/// This project's identity, as its models' `Cargo.toml` declare it
/// (`[package.metadata.fmu]`), for the tests that render pages and XML
/// without cargo.
pub fn project_identity() -> Identity {
    Identity {
        authors: Vec::new(),
        license: "MIT OR Apache-2.0".into(),
        copyright: "Copyright (c) 2026 The hydraulic-servo-fmu authors".into(),
        licence_files: vec![
            (
                "LICENSE-MIT".into(),
                include_bytes!("../../LICENSE-MIT").to_vec(),
            ),
            (
                "LICENSE-APACHE".into(),
                include_bytes!("../../LICENSE-APACHE").to_vec(),
            ),
        ],
    }
}

/// The workspace's `cargo metadata`, where each model's documentation is
/// declared (its cdylib's `[package.metadata.fmu]`, as `cargo fmu build` packs it).
fn workspace_metadata() -> serde_json::Value {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    crate::licenses::metadata_all(std::path::Path::new(manifest))
        .unwrap_or_else(|e| panic!("cargo metadata of the workspace: {e}"))
}

/// One model, with its documentation read from `meta` if given.
fn entry<M: fmi_layer::Model>(
    key: &'static str,
    package: &str,
    meta: Option<&serde_json::Value>,
) -> WorkspaceFmu {
    let doc = match meta {
        Some(meta) => crate::model_crate::Package::find(meta, package)
            .and_then(|p| p.doc())
            .unwrap_or_else(|e| panic!("{package}: {e}")),
        None => Doc::default(),
    };
    WorkspaceFmu {
        key,
        cargo_lib: format!("lib{}.so", package.replace('-', "_")),
        fmu: Fmu::of::<M>(package, doc),
    }
}

/// Every FMU, plant first, with its documentation.
pub fn all() -> Vec<WorkspaceFmu> {
    list(true)
}

/// Every FMU without reading its documentation (what `fmu-pack list` needs).
pub fn names() -> Vec<WorkspaceFmu> {
    list(false)
}

fn list(with_doc: bool) -> Vec<WorkspaceFmu> {
    // One `cargo metadata` for all the models.
    let meta = with_doc.then(workspace_metadata);
    let meta = meta.as_ref();
    vec![
        entry::<fmu_plant::Plant>("plant", "hydraulic-servo", meta),
        entry::<fmu_controller::Controller>("controller", "integral-smc", meta),
        entry::<fmu_dahlquist::Dahlquist>("dahlquist", "dahlquist", meta),
    ]
}
