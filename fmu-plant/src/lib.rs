//! The hydraulic servo plant of the paper, eqs. (1)–(3), as a pure-Rust model
//! for the generic FMI 2.0 and 3.0 layer (`fmi-layer`). The C exports live in the
//! separate `fmu-plant/cdylib` crate.
//!
//! - [`physics`]: parameters, valve flows (2)–(3), right-hand side (1a)–(1d);
//! - [`solver`]: the adaptive Dormand–Prince 5(4) integrator;
//! - [`trim`]: equilibria (the still start) and Jacobians;
//! - [`model`]: [`Plant`], the `fmi_layer::Model`, and its variable table.

// `!(x > 0.0)` is deliberate throughout: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod model;
pub mod physics;
pub mod solver;
pub mod trim;
pub mod valve;

pub use model::{INFO, P_START_DEFAULT, Plant, SolverSettings};
pub use physics::{Orifice, Params, State};
pub use solver::{Dopri5, Failure, Stats};
