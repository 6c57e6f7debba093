//! The FMI 3.0 front: its C types, its call-sequence table and the bodies
//! of the functions that differ from FMI 2.0 (`api.rs`); the others forward
//! to the shared bodies with this front's function names. The C symbols
//! are in `c_api.rs`, which `export_fmu!` expands beside FMI 2.0's.
//!
//! Not offered, and declared so in the modelDescription: clocks, Scheduled
//! Execution, intermediate update, early return, Event Mode in
//! Co-Simulation, structural parameters (Configuration Mode), output
//! derivatives and per-element dependencies.

pub(crate) mod api;
pub(crate) mod machine;
pub mod types;

pub use api::TIME_VR;
