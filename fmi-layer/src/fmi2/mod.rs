//! The FMI 2.0 front: its C types, its call-sequence table and the generic
//! bodies of its functions (Co-Simulation in `api.rs`, Model Exchange and
//! directional derivatives in `me.rs`). The C symbols themselves are in
//! `c_api.rs`, which `export_fmu!` expands.

pub(crate) mod api;
pub(crate) mod machine;
pub(crate) mod me;
pub mod types;
