//! A generic FMI 2.0 Co-Simulation export layer.
//!
//! A model implements [`Model`] and provides a static [`ModelInfo`] table; the
//! layer provides everything the standard requires: the C ABI (through the
//! `c_api.rs` template that each FMU crate includes), the call-sequence state
//! machine, value-reference dispatch, logging, time keeping and FMU state.
//! It knows nothing about hydraulics.

pub mod api;
pub mod bytes;
pub mod decl;
pub mod fmustate;
pub mod guid;
pub mod instance;
pub mod logging;
pub mod machine;
pub mod model;
pub mod table;
pub mod types;
pub mod units;
pub mod uri;

pub use bytes::{Reader, Writer};
pub use decl::Access;
pub use guid::guid;
pub use model::{Log, Model, NoLog, StepError, fresh, load, save};
pub use table::{
    BaseType, Causality, DefaultExperiment, EnumType, Initial, Kind, ModelInfo, Unit, Variability,
    Variable,
};
