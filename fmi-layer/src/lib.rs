//! A generic FMI export layer: FMI 2.0 and FMI 3.0, Co-Simulation, and
//! Model Exchange for models that opt in, from one variable table.
//!
//! A model implements [`Model`] and provides a static [`ModelInfo`] table; the
//! layer provides everything the standards require: the C ABI of both
//! versions (one line in the FMU's cdylib crate, [`export_fmu!`]), the
//! call-sequence state machines, value-reference dispatch, logging, time
//! keeping and FMU state. It knows nothing about hydraulics.
//!
//! The version-neutral core is the table ([`table`], [`decl`]), the
//! [`Model`] trait, the instance and its boundary, the FMU-state format,
//! logging, the number formatter ([`fmt`]) and the elementary functions
//! of the code that runs in an FMU ([`math`]). The two fronts, [`fmi2`] and
//! [`fmi3`], hold each standard's C types, its call-sequence table and the
//! bodies of its functions. Whatever the docs of an item do not tie to one
//! version serves both.
//!
//! # A whole model
//!
//! An integrator, `der(x) = u` from `x(0) = x0`: its state, its
//! [`Model`] implementation, its table, and the line that exports both
//! C ABIs. The `main` below then runs it through the exported FMI 3.0
//! functions, as a master would: instantiate, initialize, set the input,
//! step, read the output.
//!
//! ```
//! use fmi_layer::decl::{input, output, parameter};
//! use fmi_layer::{
//!     DefaultExperiment, Log, Model, ModelInfo, Reader, StepError, Variable, Writer, field,
//!     units,
//! };
//!
//! /// The parameter, the input and the state.
//! #[derive(Clone)]
//! pub struct Integrator {
//!     x0: f64,
//!     u: f64,
//!     x: f64,
//! }
//!
//! impl Model for Integrator {
//!     fn info() -> &'static ModelInfo<Self> {
//!         &INFO
//!     }
//!
//!     fn blank() -> Self {
//!         Integrator { x0: 0.0, u: 0.0, x: 0.0 }
//!     }
//!
//!     fn initialize(&mut self, _log: &mut dyn Log) -> Result<(), String> {
//!         self.x = self.x0;
//!         Ok(())
//!     }
//!
//!     fn do_step(&mut self, _t: f64, h: f64, _log: &mut dyn Log) -> Result<(), StepError> {
//!         self.x += h * self.u;
//!         Ok(())
//!     }
//!
//!     fn save_state(&self, w: &mut Writer) {
//!         w.f64(self.x);
//!     }
//!
//!     fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
//!         self.x = r.f64()?;
//!         Ok(())
//!     }
//! }
//!
//! // The value references are the positions: x0 is 0, u is 1, x is 2.
//! static VARIABLES: &[Variable<Integrator>] = &[
//!     parameter("x0", "Initial value").real("1", 0.0, field!(x0)),
//!     input("u", "Rate of x").real("1/s", 0.0, field!(u)),
//!     output("x", "The integral of u")
//!         .initial_depends_on(&["x0"])
//!         .real_out("1", |m| m.x),
//! ];
//!
//! pub static INFO: ModelInfo<Integrator> = ModelInfo {
//!     model_name: "Integrator",
//!     model_identifier: "Integrator",
//!     description: "der(x) = u",
//!     version: "1.0",
//!     variables: VARIABLES,
//!     units: &[units::ONE, units::PER_SECOND],
//!     enums: &[],
//!     log_categories: &[],
//!     default_experiment: DefaultExperiment {
//!         start_time: 0.0,
//!         stop_time: 1.0,
//!         tolerance: 1e-6,
//!         step_size: 0.1,
//!     },
//! };
//!
//! // In the crate root of the FMU's cdylib: fmi2Instantiate, fmi3DoStep
//! // and the other C functions of both versions, for Integrator.
//! fmi_layer::export_fmu!(Integrator);
//!
//! fn main() {
//!     use fmi_layer::fmi3::types::fmi3OK;
//!     use std::ptr::{null, null_mut};
//!
//!     fmi_layer::assert_table_ok::<Integrator>();
//!     // The instantiation token is the GUID the modelDescription carries.
//!     let token = std::ffi::CString::new(fmi_layer::guid(&INFO)).unwrap();
//!     // SAFETY: the arguments are what the standard asks of a master.
//!     unsafe {
//!         use __fmi3_functions::*;
//!         let fmu = fmi3InstantiateCoSimulation(
//!             c"doc".as_ptr(), token.as_ptr(), null(), 0, 0, 0, 0, null(), 0, null_mut(),
//!             None, None,
//!         );
//!         assert!(!fmu.is_null());
//!         assert_eq!(fmi3EnterInitializationMode(fmu, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
//!         assert_eq!(fmi3ExitInitializationMode(fmu), fmi3OK);
//!         assert_eq!(fmi3SetFloat64(fmu, [1].as_ptr(), 1, [2.0].as_ptr(), 1), fmi3OK);
//!         let (mut event, mut terminate, mut early, mut reached) = (0, 0, 0, 0.0);
//!         let status = fmi3DoStep(
//!             fmu, 0.0, 0.5, 1, &mut event, &mut terminate, &mut early, &mut reached,
//!         );
//!         assert_eq!((status, reached), (fmi3OK, 0.5));
//!         let mut x = [0.0];
//!         assert_eq!(fmi3GetFloat64(fmu, [2].as_ptr(), 1, x.as_mut_ptr(), 1), fmi3OK);
//!         assert_eq!(x, [1.0]);
//!         fmi3FreeInstance(fmu);
//!     }
//!     // The same binary is an FMI 2.0 FMU too.
//!     // SAFETY: fmi2GetVersion takes no argument.
//!     let version = unsafe { std::ffi::CStr::from_ptr(__fmi2_functions::fmi2GetVersion()) };
//!     assert_eq!(version, c"2.0");
//! }
//! ```
//!
//! A model's own crate writes the table the same way, and carries the test
//! of [`assert_table_ok`]; `cargo fmu new` writes such a crate, with Model
//! Exchange and a Jacobian besides.

#![warn(missing_docs)]

// The public API: the model trait, the table and its declarations, the
// status, the units, the fronts' C types, and `export_fmu!`.
pub mod decl;
pub mod fmt;
pub mod math;
pub mod memo;
pub mod status;
pub mod table;
pub mod units;

pub mod fmi2;
pub mod fmi3;

/// The FMI 2.0 C types (`fmi_layer::fmi2::types`), by their old path.
pub use fmi2::types;

// Internals.
pub(crate) mod bytes;
pub(crate) mod fmustate;
pub(crate) mod guid;
pub(crate) mod instance;
pub(crate) mod logging;
pub(crate) mod machine;
pub(crate) mod model;
pub(crate) mod uri;

pub use bytes::{Reader, Writer};

/// What the code generated by [`export_fmu!`] calls, and what the
/// workspace's own ABI tests inspect; not an API.
#[doc(hidden)]
pub mod export {
    pub mod api {
        pub use crate::fmi2::api::*;
    }
    pub mod me {
        pub use crate::fmi2::me::*;
    }
    pub use crate::fmi2::api::time_tolerance;
    pub use crate::fmi2::machine::Func;
    pub use crate::fmustate::deserialize;
    /// What the FMI 3.0 half of `export_fmu!` calls.
    pub mod fmi3 {
        pub mod api {
            pub use crate::fmi2::api::*;
        }
        pub mod me {
            pub use crate::fmi2::me::*;
        }
        pub mod api3 {
            pub use crate::fmi3::api::*;
        }
        pub use crate::fmi3::api::Type;
        pub use crate::fmi3::machine::Func;
    }
    pub use crate::guid::{FNV_OFFSET, fnv1a};
    pub use libc::{c_int, size_t};
}

include!(concat!(env!("OUT_DIR"), "/export_fmu.rs"));
pub use decl::Access;
pub use guid::guid;
pub use model::{DiscreteUpdate, Log, Model, NoLog, StepError, assert_table_ok, fresh, load, save};
pub use status::Status;
pub use table::{
    BaseType, Causality, DefaultExperiment, DisplayAs, EnumType, Initial, Kind, ModelInfo, Unit,
    Variability, Variable, Vr, fill_jacobian,
};
